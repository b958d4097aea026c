//! HP-GL / PLT for pen plotters and knife cutters: `IN;PA;`, one pen (`SP n;`) per operation,
//! `PU x,y;` to move and `PD x,y,…;` to draw, in plotter units (40 per mm for HP-GL's
//! 0.025 mm unit), ending `PU;SP0;` (and `PG;` when the profile asks for the page command).
//! Per piece the marks and text are drawn before the outline is cut, so the material does
//! not move under the pen after it is cut free.

use std::io::{self, Write};

use super::profile::Pens;
use super::sheet::Sheet;
use crate::geom::Point2;

fn units(p: Point2, per_mm: f64) -> (i64, i64) {
    ((p.x() * per_mm).round() as i64, (p.y() * per_mm).round() as i64)
}

fn stroke(w: &mut impl Write, pts: &[Point2], closed: bool, per_mm: f64) -> io::Result<()> {
    let Some(&first) = pts.first() else {
        return Ok(());
    };
    let (x, y) = units(first, per_mm);
    write!(w, "PU{x},{y};PD")?;
    let rest = pts[1..].iter().chain(closed.then_some(&first));
    let coords: Vec<String> = rest
        .map(|&p| {
            let (x, y) = units(p, per_mm);
            format!("{x},{y}")
        })
        .collect();
    writeln!(w, "{};", coords.join(","))
}

/// Write the sheet.
pub(super) fn write(mut w: impl Write, sheet: &Sheet, pens: &Pens) -> io::Result<()> {
    let k = pens.units_per_mm;
    writeln!(w, "IN;PA;")?;
    for p in &sheet.pieces {
        writeln!(w, "SP{};", pens.mark)?;
        for m in p.marks.iter().chain(&p.rulings).chain(std::iter::once(&p.grain)) {
            stroke(&mut w, m, false, k)?;
        }
        for l in &p.sections {
            stroke(&mut w, &l.points, false, k)?;
        }
        writeln!(w, "SP{};", pens.text)?;
        for s in p.strokes() {
            stroke(&mut w, &s, false, k)?;
        }
        if let Some(l) = &p.leader {
            stroke(&mut w, l, false, k)?;
        }
        writeln!(w, "SP{};", pens.cut)?;
        stroke(&mut w, &p.cut, true, k)?;
    }
    write!(w, "PU;SP0;")?;
    if pens.page_feed {
        write!(w, "PG;")?;
    }
    writeln!(w)
}
