//! Closed polygons in the plane: their area and perimeter, the cut line offset from an
//! outline, and the crossings that make one invalid.

use crate::geom::{Point2, distance_to_segment_2d};

/// Signed area of a closed polygon (positive counter-clockwise).
pub fn signed_area(p: &[Point2]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| p[i].to_vec().perp_dot(p[(i + 1) % n].to_vec()))
        .sum::<f64>()
        / 2.0
}

/// Perimeter of a closed polygon.
pub fn perimeter(p: &[Point2]) -> f64 {
    let n = p.len();
    (0..n).map(|i| p[i].distance(p[(i + 1) % n])).sum()
}

/// Offset a counter-clockwise polygon outward by `d` ≥ 0: the boundary of its Minkowski sum
/// with a disk of radius `d`, with mitre joins, bevelled at corners sharper than 60° (where a
/// mitre would reach farther than 2d). i_overlay's outline (exact on its i64 grid) resolves
/// the overlaps that concave stretches of short edges produce, so the result is simple; a
/// notch narrower than 2d closes over. The outer contour is returned, counter-clockwise.
pub(super) fn offset_outward(p: &[Point2], d: f64) -> Vec<Point2> {
    use i_overlay::mesh::float::outline::offset::OutlineOffset;
    use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};
    if d <= 0.0 || p.len() < 3 {
        return p.to_vec();
    }
    let style = OutlineStyle::new(d).line_join(LineJoin::Miter(std::f64::consts::FRAC_PI_3));
    let coords: Vec<[f64; 2]> = p.iter().map(|q| q.to_array()).collect();
    let shapes = coords.outline_as::<i64>(&style);
    let mut outer: Vec<Point2> = shapes
        .into_iter()
        .filter_map(|s| s.into_iter().next())
        .map(|c| c.into_iter().map(Point2::from).collect::<Vec<_>>())
        .max_by(|a, b| signed_area(a).abs().total_cmp(&signed_area(b).abs()))
        .unwrap_or_else(|| p.to_vec());
    if signed_area(&outer) < 0.0 {
        outer.reverse();
    }
    // the outline bevels near-straight turns (two points a fraction of a millimetre apart
    // where a mitre has one): drop the points that lie on their neighbours' chord
    simplify_closed(&outer, OFFSET_TOLERANCE_MM)
}

/// Largest distance a point of an offset cut line may be dropped from (mm): well below a
/// cutting table's resolution.
pub(super) const OFFSET_TOLERANCE_MM: f64 = 0.005;

/// Drop, in one pass, each vertex of a closed polygon that lies within `tol` of the chord
/// from the last kept vertex to the next one; corners and curvature stay.
fn simplify_closed(p: &[Point2], tol: f64) -> Vec<Point2> {
    let n = p.len();
    if n < 4 {
        return p.to_vec();
    }
    let mut kept = vec![p[0]];
    for i in 1..n {
        let (a, b) = (*kept.last().expect("non-empty"), p[(i + 1) % n]);
        if distance_to_segment_2d(p[i], a, b) >= tol {
            kept.push(p[i]);
        }
    }
    if kept.len() < 3 { p.to_vec() } else { kept }
}

/// Count properly crossing pairs of edges of a closed polygon.
pub(super) fn self_crossings(p: &[Point2]) -> usize {
    let idx: Vec<u32> = (0..p.len() as u32).collect();
    crate::flatten::crossings(&idx, p)
}

/// Distance from `x` to the closed polygon `p`'s outline.
pub(super) fn distance_to_polygon(x: Point2, p: &[Point2]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| distance_to_segment_2d(x, p[i], p[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}
