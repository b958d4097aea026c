//! The convex hull of points in the plane.

use super::Point2;

/// Convex hull of `pts`, counter-clockwise, without collinear points (Andrew's monotone chain).
pub fn convex_hull(pts: &[Point2]) -> Vec<Point2> {
    let mut p: Vec<Point2> = pts.to_vec();
    p.sort_by(|a, b| a.x().total_cmp(&b.x()).then(a.y().total_cmp(&b.y())));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Point2, a: Point2, b: Point2| (a - o).perp_dot(b - o);
    let push = |h: &mut Vec<Point2>, q: Point2| {
        while h.len() >= 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
            h.pop();
        }
        h.push(q);
    };
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    for &q in &p {
        push(&mut lower, q);
    }
    for &q in p.iter().rev() {
        push(&mut upper, q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}
