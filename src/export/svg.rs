//! SVG cutting file (laser cutters, plotters): `width`/`height` in mm with a matching viewBox
//! (1 unit = 1 mm, y flipped so the sheet's y runs up), hairline strokes, no fills, one colour
//! per operation: cut (outlines), mark (seam lines shared with a neighbouring piece) and
//! engrave (labels). Coordinates with 3 fixed decimals, so the file is byte-stable.

use std::io::{self, Write};

use super::layout::Placed;

/// Colours and stroke of the SVG profile.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgStyle {
    /// Stroke width, mm (a hairline: 0.01).
    pub stroke_mm: f64,
    /// Colour of cut lines.
    pub cut: String,
    /// Colour of marking lines.
    pub mark: String,
    /// Colour of engraved labels.
    pub engrave: String,
    /// Label height, mm.
    pub text_mm: f64,
}

impl Default for SvgStyle {
    fn default() -> Self {
        SvgStyle {
            stroke_mm: 0.01,
            cut: "#ff0000".into(),
            mark: "#0000ff".into(),
            engrave: "#000000".into(),
            text_mm: 8.0,
        }
    }
}

/// One piece to draw: its outline, marking polylines (in the piece's own plane, mm) and label.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgPiece {
    /// Closed outline.
    pub outline: Vec<[f64; 2]>,
    /// Open marking polylines (seams, rulings).
    pub marks: Vec<Vec<[f64; 2]>>,
    /// Label, e.g. `piece-3`.
    pub label: String,
}

fn f3(v: f64) -> String {
    let s = format!("{v:.3}");
    if s == "-0.000" { "0.000".into() } else { s }
}

/// Write the pieces placed on a sheet `width` × `height` mm.
pub fn write(
    w: &mut impl Write,
    pieces: &[SvgPiece],
    placed: &[Placed],
    width: f64,
    height: f64,
    style: &SvgStyle,
) -> io::Result<()> {
    let pt = |p: [f64; 2]| format!("{},{}", f3(p[0]), f3(height - p[1]));
    writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}mm" height="{}mm" viewBox="0 0 {} {}">"#,
        f3(width),
        f3(height),
        f3(width),
        f3(height)
    )?;
    writeln!(
        w,
        r#"<title>flatloft pattern, {} piece(s), units mm</title>"#,
        pieces.len()
    )?;
    let sw = f3(style.stroke_mm);
    // engrave and mark before cut: inner operations first, the outline last
    for (p, at) in pieces.iter().zip(placed) {
        writeln!(w, r#"<g id="{}">"#, p.label)?;
        for m in &p.marks {
            let pts: Vec<String> = m.iter().map(|q| pt(at.map(*q))).collect();
            writeln!(
                w,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{sw}"/>"#,
                pts.join(" "),
                style.mark
            )?;
        }
        let c = [
            (at.bbox[0][0] + at.bbox[1][0]) / 2.0,
            (at.bbox[0][1] + at.bbox[1][1]) / 2.0,
        ];
        writeln!(
            w,
            r#"<text x="{}" y="{}" font-family="sans-serif" font-size="{}" text-anchor="middle" fill="none" stroke="{}" stroke-width="{sw}">{}</text>"#,
            f3(c[0]),
            f3(height - c[1]),
            f3(style.text_mm),
            style.engrave,
            p.label
        )?;
        let pts: Vec<String> = p.outline.iter().map(|q| pt(at.map(*q))).collect();
        writeln!(
            w,
            r#"<polygon points="{}" fill="none" stroke="{}" stroke-width="{sw}"/>"#,
            pts.join(" "),
            style.cut
        )?;
        writeln!(w, "</g>")?;
    }
    writeln!(w, "</svg>")
}
