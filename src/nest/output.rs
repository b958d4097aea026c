//! A nesting's files: nest.json (the placements) and nest.svg (the strip drawn).

use std::fmt::Write as _;

use super::instance::Instance;
use super::solve::{Nesting, placed_outline};

/// nest.json: `{"strip_width", "length", "density", "placements": [{"item", "copy", "x", "y",
/// "rotation_deg", "mirrored"}]}`, pretty-printed, keys in that order.
pub fn write_json(n: &Nesting) -> String {
    let mut s = serde_json::to_string_pretty(n).unwrap_or_default();
    s.push('\n');
    s
}

/// nest.svg: the strip (x to the right along its length, y up across it) with every placed
/// outline, in the instance's units.
pub fn write_svg(inst: &Instance, n: &Nesting) -> String {
    let (w, l) = (n.strip_width, n.length.max(f64::MIN_POSITIVE));
    let pad = 0.02 * w.max(l);
    let mut s = String::new();
    // a picture 1200 px along the strip, in proportion across it
    let (vw, vh) = (l + 2.0 * pad, w + 2.0 * pad);
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="{:.4} {:.4} {vw:.4} {vh:.4}" width="1200" height="{:.0}">"#,
        -pad,
        -pad,
        (1200.0 * vh / vw).ceil()
    );
    let _ = writeln!(
        s,
        "<title>{} — length {:.4}, density {:.4}</title>",
        escape(&inst.name),
        n.length,
        n.density
    );
    let stroke = 0.002 * w.max(l);
    // y up: the strip is drawn flipped about its middle
    let _ = writeln!(s, r#"<g transform="translate(0 {w:.4}) scale(1 -1)">"#);
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{l:.4}" height="{w:.4}" fill="none" stroke="#444" stroke-width="{stroke:.4}"/>"##
    );
    for p in &n.placements {
        let pts: Vec<String> = placed_outline(inst, p)
            .iter()
            .map(|q| format!("{:.4},{:.4}", q.x(), q.y()))
            .collect();
        let _ = writeln!(
            s,
            r##"<polygon id="item{}-{}" points="{}" fill="#9cc3e6" fill-opacity="0.7" stroke="#1f4e79" stroke-width="{stroke:.4}"/>"##,
            p.item,
            p.copy,
            pts.join(" ")
        );
    }
    s.push_str("</g>\n</svg>\n");
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
