//! report.html: the job's report for people, filled into a template (templates/report.html by
//! default) by plain `{{name}}` substitution. Everything is inline: the pattern SVG as markup,
//! the strain map as a `data:` PNG, so the page opens offline. A placeholder the template uses
//! but flatloft does not know is an error naming it.

use base64::Engine as _;

use super::skin::Report;

/// Escape text for HTML.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn pct(v: f64) -> String {
    format!("{:.4}%", v * 100.0)
}

/// `v` with `digits` significant digits.
fn sig(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (digits - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

fn row(cells: &[String]) -> String {
    let mut s = String::from("<tr>");
    for c in cells {
        s.push_str("<td>");
        s.push_str(c);
        s.push_str("</td>");
    }
    s.push_str("</tr>\n");
    s
}

/// What the page shows besides the report.
#[derive(Debug)]
pub struct Figures<'a> {
    /// The pattern SVG document (its XML declaration is dropped when inlined).
    pub pattern_svg: &'a str,
    /// The profile that drew it.
    pub pattern_profile: &'a str,
    /// strain.png bytes.
    pub strain_png: &'a [u8],
    /// The strain at the ramp's ends.
    pub strain_end: f64,
}

/// A template placeholder flatloft does not fill.
#[derive(Debug, thiserror::Error)]
#[error("the report template uses `{{{{{0}}}}}`, which flatloft does not know; known: {1}")]
pub struct TemplateError(pub String, pub String);

/// Fill `template`.
pub fn render(template: &str, report: &Report, fig: &Figures) -> Result<String, TemplateError> {
    let e = escape;
    let s = &report.skin;
    let faired: Vec<&super::skin::FairReport> = report.curves.iter().filter_map(|c| c.faired.as_ref()).collect();
    let curves = if faired.is_empty() {
        report.curves.len().to_string()
    } else {
        format!(
            "{} ({} faired, input points within {:.3} {})",
            report.curves.len(),
            faired.len(),
            faired.iter().map(|f| f.max_deviation).fold(0.0, f64::max),
            e(&report.input.units)
        )
    };
    let summary = [
        ("Correspondence", e(&s.correspondence)),
        ("Curves", curves),
        ("Patches", s.patches.to_string()),
        (
            "Patches across a fold",
            if s.fold_patches == 0 {
                "0".to_string()
            } else {
                format!("<span class=\"bad\">{}</span>", s.fold_patches)
            },
        ),
        (
            "Patches turned inside out",
            if s.inverted_patches == 0 {
                "0".to_string()
            } else {
                format!("<span class=\"bad\">{}</span>", s.inverted_patches)
            },
        ),
        ("Samples pruned (inside-out patches)", s.pruned_samples.to_string()),
        ("Pieces", report.pieces.len().to_string()),
        ("G1 max normal jump (rad)", format!("{:.3e}", s.g1_max_normal_jump_rad)),
        (
            "Interpolation max error",
            format!("{:.3e} {}", s.interpolation_max_error, e(&report.input.units)),
        ),
        ("Mesh", format!("{} vertices, {} faces", s.mesh.vertices, s.mesh.faces)),
        ("Time", format!("{:.0} ms", report.timings_ms.values().sum::<f64>())),
    ];
    let summary_rows: String = summary
        .iter()
        .map(|(k, v)| format!("<tr><th>{k}</th><td>{v}</td></tr>\n"))
        .collect();
    let base = s.baseline_arclength_energy;
    let vs = |v: f64| {
        if base > 0.0 {
            format!("{:.1}%", 100.0 * v / base)
        } else {
            "—".into()
        }
    };
    let energy_rows: String = [
        ("joint (all strips together)", s.joint_energy),
        ("independent (per strip)", s.baseline_independent_energy),
        ("arc-length (plain loft)", s.baseline_arclength_energy),
    ]
    .iter()
    .map(|(k, v)| {
        let chosen = if k.starts_with(s.correspondence.as_str()) {
            " (chosen)"
        } else {
            ""
        };
        row(&[format!("{k}{chosen}"), format!("{v:.6}"), vs(*v)])
    })
    .collect();
    let piece_rows: String = report
        .pieces
        .iter()
        .map(|p| {
            let strip = p.strip.map(|[a, b]| format!("{a}–{b}")).unwrap_or_default();
            let floor = p.floor.as_ref().map(|f| pct(f.milnor)).unwrap_or_else(|| "—".into());
            let over = p
                .max_over_floor
                .map(|r| format!("{r:.2}"))
                .unwrap_or_else(|| "—".into());
            let bad = |n: usize| {
                if n == 0 {
                    "<span class=\"ok\">0</span>".to_string()
                } else {
                    format!("<span class=\"bad\">{n}</span>")
                }
            };
            row(&[
                e(&p.id),
                strip,
                sig(p.area_3d, 5),
                sig(p.area_2d, 5),
                pct(p.strain.max_stretch),
                pct(p.strain.max_compression),
                pct(p.strain.rms),
                p.seam_mismatch.map(pct).unwrap_or_else(|| "—".into()),
                p.cut
                    .as_ref()
                    .map(|c| format!("{} → {} ({})", c.lower_sample, c.upper_sample, e(&c.chosen)))
                    .unwrap_or_else(|| "—".into()),
                floor,
                over,
                p.check
                    .as_ref()
                    .map(|c| {
                        let class = if c.agrees { "ok" } else { "bad" };
                        format!("<span class=\"{class}\">{}</span>", pct(c.max_abs))
                    })
                    .unwrap_or_else(|| "—".into()),
                bad(p.flipped_triangles),
                bad(p.boundary_self_intersections),
            ])
        })
        .collect();
    let file_rows: String = report
        .outputs
        .iter()
        .map(|o| row(&[e(&o.file), e(o.profile.as_deref().unwrap_or("—")), o.bytes.to_string()]))
        .collect();
    let warnings = if report.warnings.is_empty() {
        "<p>None.</p>".to_string()
    } else {
        let items: String = report.warnings.iter().map(|w| format!("<li>{}</li>", e(w))).collect();
        format!("<ul>{items}</ul>")
    };
    let svg = fig
        .pattern_svg
        .find("<svg")
        .map(|i| &fig.pattern_svg[i..])
        .unwrap_or(fig.pattern_svg);
    let png = format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(fig.strain_png)
    );
    let values: Vec<(&str, String)> = vec![
        ("job", e(&report.job)),
        ("file", e(&report.input.file)),
        ("format", e(&report.input.format)),
        ("units", e(&report.input.units)),
        ("hash", e(&report.input.hash)),
        ("tool", format!("{} {}", report.tool.name, report.tool.version)),
        ("summary_rows", summary_rows),
        ("energy_rows", energy_rows),
        ("piece_rows", piece_rows),
        ("check_tolerance", pct(crate::flatten::cdt::AGREEMENT)),
        ("pattern_profile", e(fig.pattern_profile)),
        ("pattern_svg", svg.to_string()),
        ("strain_end", pct(fig.strain_end)),
        ("strain_png", png),
        ("file_rows", file_rows),
        ("warnings", warnings),
    ];
    let mut out = String::with_capacity(template.len() + svg.len() + fig.strain_png.len() * 4 / 3 + 4096);
    let mut rest = template;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        let Some(j) = after.find("}}") else {
            out.push_str(&rest[i..]);
            rest = "";
            break;
        };
        let key = after[..j].trim();
        match values.iter().find(|(k, _)| *k == key) {
            Some((_, v)) => out.push_str(v),
            None => {
                let known: Vec<&str> = values.iter().map(|(k, _)| *k).collect();
                return Err(TemplateError(key.to_string(), known.join(", ")));
            }
        }
        rest = &after[j + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.291536, 4), "0.2915");
        assert_eq!(sig(1648526.07, 5), "1648526");
        assert_eq!(sig(12.3456, 3), "12.3");
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
    }
}
