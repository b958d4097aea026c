//! Nearest points: on a segment, on a polyline, and the cross direction between two
//! neighbours.

use super::{Point2, Point3, Vec3};

/// The point of the segment `a`–`b` closest to `p` (`a` when the segment is a point).
pub fn closest_on_segment(p: Point3, a: Point3, b: Point3) -> Point3 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 == 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

/// Distance from `p` to the segment `a`–`b`.
pub fn distance_to_segment(p: Point3, a: Point3, b: Point3) -> f64 {
    p.distance(closest_on_segment(p, a, b))
}

/// Distance from `p` to the segment `a`–`b` of the plane.
pub fn distance_to_segment_2d(p: Point2, a: Point2, b: Point2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * ab)
}

/// The point closest to `p` of the polyline through the points of `dense` (points with
/// their curve parameters); the first point of the closest segment on a tie.
pub fn closest_on_polyline(dense: &[(f64, Point3)], p: Point3) -> Point3 {
    let mut best = (f64::INFINITY, dense[0].1);
    for w in dense.windows(2) {
        let q = closest_on_segment(p, w[0].1, w[1].1);
        let d = q.distance(p);
        if d < best.0 {
            best = (d, q);
        }
    }
    best.1
}

/// The cross direction (pointing up) from the unit directions `up` and `down` towards the
/// neighbouring curves: their difference, or the one that exists.
pub fn cross_direction(up: Option<Vec3>, down: Option<Vec3>) -> Option<Vec3> {
    match (up, down) {
        (Some(u), Some(w)) => Some(u - w),
        (Some(u), None) => Some(u),
        (None, Some(w)) => Some(-w),
        (None, None) => None,
    }
}
