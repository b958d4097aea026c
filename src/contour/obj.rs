//! Wavefront OBJ polylines: `v x y z` vertices and one curve per `l` element, in file order.
//! An `l` whose last index repeats its first is a closed curve. Indices may be negative
//! (relative to the end, as OBJ allows) and may carry `/vt` parts, which are ignored. The
//! curve is named after the latest `o` or `g` statement. Faces and other statements are
//! ignored (counted in a warning).

use super::{ErrorKind, Located, Location, RawCurve, RawSet, ReadOptions, ReadResult, Warning, text};
use crate::geom::Point3;

/// Read OBJ `l` polylines.
pub(super) fn read(bytes: &[u8], opts: &ReadOptions) -> ReadResult<RawSet> {
    let src = text::utf8(bytes)?;
    let mut verts: Vec<Point3> = Vec::new();
    let mut curves: Vec<RawCurve> = Vec::new();
    let mut name = String::new();
    let mut skipped = 0usize;
    let mut budget = text::PointBudget::new(opts.limits.max_points);
    for (n, line) in text::numbered_lines(src) {
        let l = line.split('#').next().unwrap_or("").trim();
        let mut it = l.split_whitespace();
        let Some(tag) = it.next() else {
            continue;
        };
        match tag {
            "v" => {
                let mut c = [0.0; 3];
                for (i, v) in c.iter_mut().enumerate() {
                    let cell = it
                        .next()
                        .ok_or_else(|| Located::syntax(n, "a 'v' line needs 3 coordinates: v x y z"))?;
                    *v = text::number(cell, Location::LineCol(n, i + 2))?;
                }
                budget.take(1, || Location::Line(n))?;
                verts.push(Point3::new(c[0], c[1], c[2]));
            }
            "o" | "g" => name = it.collect::<Vec<_>>().join(" "),
            "l" => {
                let mut idx: Vec<usize> = Vec::new();
                for tok in it {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        Located::syntax(
                            n,
                            format!(
                                "'{}' is not a vertex index; 'l' takes integers (1-based, or negative from the end)",
                                text::truncate(tok, 20)
                            ),
                        )
                    })?;
                    let k = if i > 0 {
                        i - 1
                    } else if i < 0 {
                        verts.len() as i64 + i
                    } else {
                        -1
                    };
                    if k < 0 || k >= verts.len() as i64 {
                        return Err(Located::syntax(
                            n,
                            format!(
                                "vertex index {i} is out of range: {} vertices are defined before this line",
                                verts.len()
                            ),
                        ));
                    }
                    idx.push(k as usize);
                }
                if idx.len() < 2 {
                    return Err(Located::syntax(n, "an 'l' element needs at least 2 vertex indices"));
                }
                let closed = idx.len() > 3 && idx.first() == idx.last();
                if closed {
                    idx.pop();
                }
                let cname = if name.is_empty() { String::new() } else { name.clone() };
                let mut rc = RawCurve::new(cname, Location::Line(n));
                rc.closed = Some(closed);
                rc.points = idx.iter().map(|&k| verts[k]).collect();
                rc.lines = vec![n; idx.len()];
                curves.push(rc);
            }
            _ => skipped += 1,
        }
    }
    let mut warnings = Vec::new();
    if skipped > 0 {
        warnings.push(Warning {
            at: Location::File,
            message: format!("ignored {skipped} statement(s) other than v, l, o, g"),
        });
    }
    if curves.is_empty() {
        return Err(Located::new(
            Location::File,
            ErrorKind::Syntax(format!(
                "no 'l' polyline in the file ({} vertices); contours are read from 'l' elements",
                verts.len()
            )),
        ));
    }
    Ok(RawSet {
        name: None,
        unit: None,
        curves,
        warnings,
        order: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_open_and_closed_lines() {
        let t = "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3 1\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nl -3 -2/5 -1 -3\n";
        let r = read(t.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(r.curves.len(), 2);
        assert_eq!(r.curves[0].closed, Some(true));
        assert_eq!(r.curves[0].points.len(), 3);
        assert_eq!(r.curves[1].name, "b");
        assert_eq!(r.curves[1].points[0], Point3::new(0.0, 0.0, 1.0));
    }
}
