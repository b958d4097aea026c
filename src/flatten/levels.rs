//! Plane sections of a flattened piece: where its 3D surface crosses the planes
//! `axis = level`, traced on the flat piece. A shipyard marks these on a plate: the frame
//! (station, x = const) and waterline (z = const) lines that position it on the hull.
//!
//! The section is taken on the piece's triangle mesh, where the coordinate is linear over
//! each triangle, so each crossed triangle holds one straight segment, whose ends lie on
//! its edges at the linearly interpolated crossing. The same interpolation on the flat
//! triangle places the segment in 2D. The segments are chained through the edges they share
//! into polylines. Pure and deterministic: levels ascending, and each polyline started at
//! its first boundary edge in face order (a closed section at its first face).

use std::collections::HashMap;

use crate::geom::{Point2, Point3};

/// One traced section: the level (model mm along the axis) and the 2D polyline (the piece's
/// own plane, mm). A section that closes on itself repeats its first point at the end.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// The plane's coordinate along the axis.
    pub level: f64,
    /// The polyline on the flat piece.
    pub points: Vec<Point2>,
}

/// Why sections are not traced.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LevelsError {
    /// The spacing would give more planes across the piece than `MAX_LEVELS`.
    #[error("a spacing of {spacing} mm gives {count:.0} planes across the piece (at most {MAX_LEVELS})")]
    TooMany {
        /// The spacing asked for.
        spacing: f64,
        /// The planes it would give (counted in floating point: it may be past any integer).
        count: f64,
    },
}

/// Most planes traced across one piece: beyond this the spacing is a mistake (a spacing given
/// in metres for a model in millimetres), not a marking plan.
pub(super) const MAX_LEVELS: usize = 2000;

/// The sections of the mesh (`positions`, `faces`, with flat coordinates `uv`) by the planes
/// `axis = k · spacing` (axis 0, 1, 2 for x, y, z; every integer k whose plane crosses the
/// mesh). A plane through a vertex counts the vertex as above it, so each crossed triangle
/// gives exactly one segment. `spacing` ≤ 0 gives none.
pub(super) fn sections(
    positions: &[Point3],
    faces: &[[u32; 3]],
    uv: &[Point2],
    axis: usize,
    spacing: f64,
) -> Result<Vec<Section>, LevelsError> {
    if !(spacing > 0.0 && spacing.is_finite()) || positions.is_empty() {
        return Ok(Vec::new());
    }
    let f: Vec<f64> = positions.iter().map(|p| p.to_array()[axis]).collect();
    let (lo, hi) = f
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    // planes strictly inside (lo, hi]: one through the lowest vertex only touches the mesh;
    // counted before the integers k are formed, which could overflow
    let (first, last) = ((lo / spacing).floor() + 1.0, (hi / spacing).floor());
    let count = last - first + 1.0;
    if count.is_nan() || count > MAX_LEVELS as f64 {
        return Err(LevelsError::TooMany { spacing, count });
    }
    if count < 1.0 {
        return Ok(Vec::new());
    }
    let (first, last) = (first as i64, last as i64);
    let mut out = Vec::new();
    for k in first..=last {
        let level = k as f64 * spacing;
        for points in trace(&f, faces, uv, level) {
            // a plane through a peak or a corner vertex only touches it
            let p0 = points[0];
            if points.iter().any(|p| p.distance(p0) > 1e-9 * spacing) {
                out.push(Section { level, points });
            }
        }
    }
    Ok(out)
}

/// The polylines of one level.
fn trace(f: &[f64], faces: &[[u32; 3]], uv: &[Point2], level: f64) -> Vec<Vec<Point2>> {
    let above = |v: u32| f[v as usize] >= level;
    let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    // each crossed face: its two crossed edges
    let mut crossed: Vec<(usize, [(u32, u32); 2])> = Vec::new();
    for (i, t) in faces.iter().enumerate() {
        let mut e = Vec::with_capacity(2);
        for j in 0..3 {
            let (a, b) = (t[j], t[(j + 1) % 3]);
            if above(a) != above(b) {
                e.push(key(a, b));
            }
        }
        if let [a, b] = e[..] {
            crossed.push((i, [a, b]));
        }
    }
    if crossed.is_empty() {
        return Vec::new();
    }
    // the crossed faces on each crossed edge (one on the boundary, two inside)
    let mut on_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (c, (_, es)) in crossed.iter().enumerate() {
        for e in es {
            on_edge.entry(*e).or_default().push(c);
        }
    }
    let point = |(a, b): (u32, u32)| {
        let (fa, fb) = (f[a as usize], f[b as usize]);
        let t = ((level - fa) / (fb - fa)).clamp(0.0, 1.0);
        let (p, q) = (uv[a as usize], uv[b as usize]);
        p + t * (q - p)
    };
    let mut used = vec![false; crossed.len()];
    let mut lines = Vec::new();
    // open sections first, from their boundary ends, then closed ones
    let starts: Vec<(usize, (u32, u32))> = crossed
        .iter()
        .enumerate()
        .flat_map(|(c, (_, es))| es.iter().map(move |e| (c, *e)))
        .filter(|(_, e)| on_edge[e].len() == 1)
        .chain(crossed.iter().enumerate().map(|(c, (_, es))| (c, es[0])))
        .collect();
    for (c0, e0) in starts {
        if used[c0] {
            continue;
        }
        let mut line = vec![point(e0)];
        let (mut c, mut entry) = (c0, e0);
        loop {
            used[c] = true;
            let es = crossed[c].1;
            let exit = if es[0] == entry { es[1] } else { es[0] };
            line.push(point(exit));
            match on_edge[&exit].iter().find(|&&n| n != c && !used[n]) {
                Some(&n) => (c, entry) = (n, exit),
                None => break,
            }
        }
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flatten::mesh::TriMesh;

    fn flat_of(m: &TriMesh) -> Vec<Point2> {
        m.positions.iter().map(|p| Point2::new(p.0.x, p.0.y)).collect()
    }

    fn length(p: &[Point2]) -> f64 {
        p.windows(2).map(|w| w[1].distance(w[0])).sum()
    }

    #[test]
    fn a_plane_square_is_cut_into_straight_full_width_lines() {
        // 300 x 200 mm, 7 x 5 grid; stations every 50 mm: x = 50 .. 300 cross it (x = 300 is
        // its far edge, through vertices, which count as above: no crossing there)
        let m = TriMesh::grid(7, 5, |u, v| Point3::new(300.0 * u, 200.0 * v, 0.0));
        let uv = flat_of(&m);
        let s = sections(&m.positions, &m.faces, &uv, 0, 50.0).unwrap();
        let levels: Vec<f64> = s.iter().map(|x| x.level).collect();
        assert_eq!(levels, [50.0, 100.0, 150.0, 200.0, 250.0, 300.0]);
        for x in &s[..5] {
            assert!((length(&x.points) - 200.0).abs() < 1e-9, "{x:?}");
            assert!(x.points.iter().all(|p| (p.x() - x.level).abs() < 1e-9), "{x:?}");
        }
        // the plane through the last column touches only the far edge's vertices
        assert!(length(&s[5].points) < 1e-9 || (length(&s[5].points) - 200.0).abs() < 1e-9);
    }

    #[test]
    fn a_cylinder_band_unrolls_its_waterlines_into_arcs_of_the_right_length() {
        // a quarter of a cylinder of radius 1000 mm, axis z, height 600 mm, unrolled exactly
        let r = 1000.0;
        let q = std::f64::consts::FRAC_PI_2;
        let m = TriMesh::grid(31, 7, |u, v| {
            Point3::new(r * (q * u).cos(), r * (q * u).sin(), 600.0 * v)
        });
        let uv: Vec<Point2> = (0..31)
            .flat_map(|i| (0..7).map(move |j| Point2::new(r * q * i as f64 / 30.0, 600.0 * j as f64 / 6.0)))
            .collect();
        assert_eq!(uv.len(), m.positions.len());
        let s = sections(&m.positions, &m.faces, &uv, 2, 250.0).unwrap();
        assert_eq!(s.len(), 2, "z = 250, 500");
        for x in &s {
            assert!((length(&x.points) - r * q).abs() < 1e-6, "{}", length(&x.points));
            assert!(x.points.iter().all(|p| (p.y() - x.level).abs() < 1e-9));
        }
        // the stations (x = const) of the same band are its rulings, straight and 600 long
        let st = sections(&m.positions, &m.faces, &uv, 0, 400.0).unwrap();
        assert_eq!(st.iter().map(|x| x.level).collect::<Vec<_>>(), [400.0, 800.0]);
        for x in &st {
            assert!((length(&x.points) - 600.0).abs() < 1e-6);
        }
    }

    #[test]
    fn a_closed_section_closes_and_a_mad_spacing_is_refused() {
        // a pyramid-like tent: z = 100 − |x| − |y| over a square; z = 50 is a closed diamond
        let m = TriMesh::grid(21, 21, |u, v| {
            let (x, y) = (200.0 * u - 100.0, 200.0 * v - 100.0);
            Point3::new(x, y, 100.0 - x.abs() - y.abs())
        });
        let uv = flat_of(&m);
        let s = sections(&m.positions, &m.faces, &uv, 2, 50.0).unwrap();
        let closed: Vec<&Section> = s.iter().filter(|x| x.level == 50.0).collect();
        assert_eq!(closed.len(), 1);
        let p = &closed[0].points;
        assert_eq!(p.first(), p.last(), "closed");
        // the diamond |x| + |y| = 50 has perimeter 4 · 50 · √2
        assert!((length(p) - 200.0 * 2f64.sqrt()).abs() < 1e-6, "{}", length(p));
        let e = sections(&m.positions, &m.faces, &uv, 0, 0.01).unwrap_err();
        assert!(matches!(e, LevelsError::TooMany { count: 20000.0, .. }), "{e:?}");
        assert!(sections(&m.positions, &m.faces, &uv, 0, 0.0).unwrap().is_empty());
    }
}
