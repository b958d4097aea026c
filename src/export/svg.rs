//! SVG cutting file (laser cutters, plotters): `width`/`height` in mm with a matching viewBox
//! (1 unit = 1 mm, y flipped so the sheet's y runs up), hairline strokes, no fills, one colour
//! per operation from the profile: mark (match marks, grain line, rulings), engrave (labels,
//! as stroked single-line glyphs rather than font text, so the laser needs no font) and cut
//! (the outline), in that order per piece: inner operations before the outer cut.
//! Coordinates with 3 fixed decimals, so the file is byte-stable.

use std::io::{self, Write};

use super::profile::Colors;
use super::sheet::Sheet;
use crate::geom::Point2;

fn f3(v: f64) -> String {
    let s = format!("{v:.3}");
    if s == "-0.000" { "0.000".into() } else { s }
}

/// Stroke width of every line, mm: a hairline, which laser drivers read as "vector cut".
pub(super) const HAIRLINE_MM: f64 = 0.01;

/// Write the sheet. `title` goes into the `<title>` element.
pub(super) fn write(w: &mut impl Write, sheet: &Sheet, colors: &Colors, title: &str) -> io::Result<()> {
    let height = sheet.height;
    let pts = |line: &[Point2]| -> String {
        line.iter()
            .map(|p| format!("{},{}", f3(p.x()), f3(height - p.y())))
            .collect::<Vec<_>>()
            .join(" ")
    };
    writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}mm" height="{h}mm" viewBox="0 0 {w} {h}">"#,
        w = f3(sheet.width),
        h = f3(height),
    )?;
    let title: String = title
        .chars()
        .map(|c| if "<>&\"'".contains(c) { '_' } else { c })
        .collect();
    writeln!(w, "<title>{title}, {} piece(s), units mm</title>", sheet.pieces.len())?;
    let sw = f3(HAIRLINE_MM);
    let c = colors;
    for p in &sheet.pieces {
        writeln!(w, r#"<g id="{}">"#, p.id())?;
        writeln!(
            w,
            r#"<g class="mark" fill="none" stroke="{}" stroke-width="{sw}">"#,
            c.mark
        )?;
        for m in p.marks.iter().chain(&p.rulings).chain(std::iter::once(&p.grain)) {
            writeln!(w, r#"<polyline points="{}"/>"#, pts(m))?;
        }
        for l in &p.sections {
            writeln!(w, r#"<polyline points="{}"/>"#, pts(&l.points))?;
        }
        writeln!(w, "</g>")?;
        writeln!(
            w,
            r#"<g class="engrave" fill="none" stroke="{}" stroke-width="{sw}">"#,
            c.engrave
        )?;
        for s in p.strokes() {
            writeln!(w, r#"<polyline points="{}"/>"#, pts(&s))?;
        }
        if let Some(l) = &p.leader {
            writeln!(w, r#"<polyline points="{}"/>"#, pts(l))?;
        }
        writeln!(w, "</g>")?;
        writeln!(
            w,
            r#"<polygon class="cut" points="{}" fill="none" stroke="{}" stroke-width="{sw}"/>"#,
            pts(&p.cut),
            c.cut
        )?;
        writeln!(w, "</g>")?;
    }
    writeln!(w, "</svg>")
}
