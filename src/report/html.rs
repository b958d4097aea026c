//! report.html: the job's report for people, rendered from a template (templates/report.html
//! by default) with minijinja, so that a user's template can lay out and restyle every table
//! from the report's own fields (see the template's head for its context and filters).
//! Everything is inline: the pattern SVG as markup, the strain map as a `data:` PNG, so the
//! page opens offline. Text is HTML-escaped; a name the template uses but the context lacks
//! is an error naming it.

use base64::Engine as _;
use minijinja::value::Value;

use super::skin::Report;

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

/// What the page shows besides the report.
#[derive(Debug)]
pub(super) struct Figures<'a> {
    /// The pattern SVG document (its XML declaration is dropped when inlined).
    pub pattern_svg: &'a str,
    /// The profile that drew it.
    pub pattern_profile: &'a str,
    /// strain.png bytes.
    pub strain_png: &'a [u8],
    /// The strain at the ramp's ends.
    pub strain_end: f64,
}

/// A report template that cannot be rendered: its syntax, or a name it uses that the context
/// lacks, with the line.
#[derive(Debug, thiserror::Error)]
#[error("the report template: {0}")]
pub struct TemplateError(String);

impl From<minijinja::Error> for TemplateError {
    fn from(e: minijinja::Error) -> Self {
        TemplateError(e.to_string())
    }
}

/// The most a template may nest loops, includes and calls, and the most instructions it may
/// run: a user's template is data, and its cost is bounded like any input's.
const MAX_DEPTH: usize = 64;
const MAX_FUEL: u64 = 50_000_000;

/// The template environment: strict about unknown names (absent fields test false), HTML auto-escaping, and the
/// number-formatting filters the default template uses.
fn environment() -> minijinja::Environment<'static> {
    let mut env = minijinja::Environment::new();
    // an unknown name is an error, but a report field that is absent (an optional one)
    // tests false in `if`
    env.set_undefined_behavior(minijinja::UndefinedBehavior::SemiStrict);
    env.set_auto_escape_callback(|_| minijinja::AutoEscape::Html);
    env.set_recursion_limit(MAX_DEPTH);
    env.set_fuel(Some(MAX_FUEL));
    env.set_keep_trailing_newline(true);
    env.add_filter("pct", |v: f64| pct(v));
    env.add_filter("sig", |v: f64, digits: i32| sig(v, digits));
    env.add_filter("fixed", |v: f64, decimals: usize| format!("{v:.decimals$}"));
    env.add_filter("sci", |v: f64| format!("{v:.3e}"));
    env
}

/// Check that `template` parses (before a service starts with it; names are checked when it
/// renders).
pub fn check(template: &str) -> Result<(), TemplateError> {
    environment().template_from_named_str("report.html", template)?;
    Ok(())
}

/// Fill `template`.
pub(super) fn render(template: &str, report: &Report, fig: &Figures) -> Result<String, TemplateError> {
    let env = environment();
    let tmpl = env.template_from_named_str("report.html", template)?;
    let svg = fig
        .pattern_svg
        .find("<svg")
        .map(|i| &fig.pattern_svg[i..])
        .unwrap_or(fig.pattern_svg);
    let png = format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(fig.strain_png)
    );
    let ctx = minijinja::context! {
        report => Value::from_serialize(report),
        pattern_svg => Value::from_safe_string(svg.to_string()),
        pattern_profile => fig.pattern_profile,
        strain_png => Value::from_safe_string(png),
        strain_end => fig.strain_end,
        scale_quantile => crate::export::SCALE_QUANTILE,
        check_tolerance => crate::flatten::AGREEMENT,
        time_ms => report.timings_ms.values().sum::<f64>(),
    };
    Ok(tmpl.render(ctx)?)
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
    fn the_built_in_template_parses_and_a_broken_one_is_refused() {
        check(crate::export::REPORT_TEMPLATE).unwrap();
        let e = check("<p>{% for p in report.pieces %}</p>").unwrap_err();
        assert!(e.to_string().contains("report.html:1"), "{e}");
    }
}
