//! Where text goes on a part: the largest rectangle of a given shape and direction that fits
//! inside the part's outline and clear of its other markings.
//!
//! The search is the pole-of-inaccessibility quadtree of Garcia-Castellanos & Lombardo,
//! "Poles of inaccessibility: a calculation algorithm for the remotest places on earth",
//! Scottish Geographical Journal 123 (2007), as Mapbox's `polylabel` runs it, but in the
//! rectangle's own norm: the plane is turned so the text runs along x and scaled so the
//! rectangle becomes a unit square, where the distance is Chebyshev (L∞) and the largest
//! square about a point reaches exactly that distance. It is written here rather than taken
//! from the `polylabel` crate because that crate measures Euclidean distance, whose pole
//! centres the largest *circle*: on a long, slender part a line of text is many times wider
//! than tall and fits best far from that centre, and the circle's radius says nothing of
//! how large the text may be.

use std::collections::BinaryHeap;

use crate::geom::{Point2, Vec2};

/// A rectangle found inside a polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct BoxFit {
    /// The rectangle's centre.
    pub centre: Point2,
    /// The scale: the rectangle `centre ± scale · half` (in its turned frame) fits.
    pub scale: f64,
}

/// Most quadtree cells one search visits: its cost is known before it starts.
pub(super) const MAX_CELLS: usize = 20_000;

/// The frame in which the rectangle `± half` turned by `angle` is the unit square.
#[derive(Clone, Copy)]
struct Frame {
    cos: f64,
    sin: f64,
    inv: Vec2,
}

impl Frame {
    fn new(angle: f64, half: Vec2) -> Frame {
        Frame {
            cos: angle.cos(),
            sin: angle.sin(),
            inv: Vec2::new(1.0 / half.x, 1.0 / half.y),
        }
    }
    fn to_local(self, p: Point2) -> Point2 {
        let x = self.cos * p.x() + self.sin * p.y();
        let y = -self.sin * p.x() + self.cos * p.y();
        Point2::new(x * self.inv.x, y * self.inv.y)
    }
    fn to_plane(self, q: Point2) -> Point2 {
        let (x, y) = (q.x() / self.inv.x, q.y() / self.inv.y);
        Point2::new(self.cos * x - self.sin * y, self.sin * x + self.cos * y)
    }
}

/// Chebyshev distance from the origin to the segment `a`–`b`: the minimum over the segment
/// of max(|x|, |y|), a convex piecewise-linear function of the segment's parameter whose
/// minimum lies at an end or where one of |x|, |y| turns or where they are equal.
fn chebyshev_to_segment(a: Vec2, b: Vec2) -> f64 {
    let d = b - a;
    let f = |t: f64| (a.x + t * d.x).abs().max((a.y + t * d.y).abs());
    let mut best = f(0.0).min(f(1.0));
    let mut try_t = |num: f64, den: f64| {
        if den != 0.0 {
            let t = num / den;
            if (0.0..=1.0).contains(&t) {
                best = best.min(f(t));
            }
        }
    };
    try_t(-a.x, d.x);
    try_t(-a.y, d.y);
    try_t(a.y - a.x, d.x - d.y);
    try_t(-(a.x + a.y), d.x + d.y);
    best
}

/// Even-odd containment of `p` in the closed polygon `poly`.
pub(super) fn contains(poly: &[Point2], p: Point2) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y() > p.y()) != (b.y() > p.y()) {
            let x = a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
            if p.x() < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// The polygon and obstacles in the square's frame.
struct Local {
    poly: Vec<Point2>,
    segments: Vec<[Point2; 2]>,
}

impl Local {
    /// Signed Chebyshev distance from `c` to the nearest edge or obstacle: positive inside.
    fn signed(&self, c: Point2) -> f64 {
        let n = self.poly.len();
        let rel = |p: Point2| p - c;
        let mut d = f64::INFINITY;
        for i in 0..n {
            d = d.min(chebyshev_to_segment(rel(self.poly[i]), rel(self.poly[(i + 1) % n])));
        }
        if !contains(&self.poly, c) {
            return -d;
        }
        for s in &self.segments {
            d = d.min(chebyshev_to_segment(rel(s[0]), rel(s[1])));
        }
        d
    }
}

/// A square cell of the search, ordered by the most any point in it could reach.
struct Cell {
    centre: Point2,
    half: f64,
    distance: f64,
}

impl Cell {
    fn new(centre: Point2, half: f64, local: &Local) -> Cell {
        Cell {
            centre,
            half,
            distance: local.signed(centre),
        }
    }
    /// Distance is 1-Lipschitz in the Chebyshev norm, and every point of the cell lies
    /// within `half` of its centre in that norm.
    fn potential(&self) -> f64 {
        self.distance + self.half
    }
}

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.potential().total_cmp(&other.potential()).is_eq()
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cell {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.potential()
            .total_cmp(&other.potential())
            // equal potentials: the lower, then the left cell first, so the search is deterministic
            .then(other.centre.y().total_cmp(&self.centre.y()))
            .then(other.centre.x().total_cmp(&self.centre.x()))
    }
}

/// The largest rectangle `centre ± scale · half`, turned by `angle` (radians from x), that
/// lies inside the closed polygon `poly` and crosses none of `obstacles`, to within
/// `tolerance` of its scale, or the first found of scale `cap` or more (a caller that uses
/// no larger scale has no use for a larger box); `None` when the polygon has no interior.
/// `seeds` are points tried first, so that a good answer found early prunes the search.
pub(super) fn largest_box(
    poly: &[Point2],
    obstacles: &[[Point2; 2]],
    half: Vec2,
    angle: f64,
    tolerance: f64,
    cap: f64,
    seeds: &[Point2],
) -> Option<BoxFit> {
    if poly.len() < 3 || !(half.x > 0.0 && half.y > 0.0) {
        return None;
    }
    let frame = Frame::new(angle, half);
    let local = Local {
        poly: poly.iter().map(|&p| frame.to_local(p)).collect(),
        segments: obstacles.iter().map(|s| s.map(|p| frame.to_local(p))).collect(),
    };
    let far = Point2::new(f64::INFINITY, f64::INFINITY);
    let (lo, hi) = local
        .poly
        .iter()
        .fold((far, Point2(-far.0)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let size = (hi.x() - lo.x()).min(hi.y() - lo.y());
    if size.is_nan() || size <= 0.0 {
        return None;
    }
    let mut heap = BinaryHeap::new();
    let h = size / 2.0;
    let mut y = lo.y();
    while y < hi.y() {
        let mut x = lo.x();
        while x < hi.x() {
            heap.push(Cell::new(Point2::new(x + h, y + h), h, &local));
            x += size;
        }
        y += size;
    }
    let mut best = Cell::new(Point2((lo.0 + hi.0) / 2.0), 0.0, &local);
    for &s in seeds {
        let c = Cell::new(frame.to_local(s), 0.0, &local);
        if c.distance > best.distance {
            best = c;
        }
    }
    let mut visited = 0;
    while let Some(cell) = heap.pop() {
        if best.distance >= cap {
            break;
        }
        visited += 1;
        if cell.distance > best.distance {
            best = Cell::new(cell.centre, 0.0, &local);
        }
        // the heap gives the cell that could reach farthest first: once that cannot beat the
        // best by the tolerance, no cell can
        if cell.potential() - best.distance <= tolerance || visited >= MAX_CELLS {
            break;
        }
        let q = cell.half / 2.0;
        for (dx, dy) in [(-q, -q), (q, -q), (-q, q), (q, q)] {
            heap.push(Cell::new(cell.centre + Vec2::new(dx, dy), q, &local));
        }
    }
    (best.distance > 0.0).then(|| BoxFit {
        centre: frame.to_plane(best.centre),
        scale: best.distance,
    })
}

/// The largest scale of the rectangle `centre ± scale · half` turned by `angle` about a
/// fixed centre that stays inside `poly` and off `obstacles` (0 when the centre is outside).
pub(super) fn box_scale_at(poly: &[Point2], obstacles: &[[Point2; 2]], half: Vec2, angle: f64, centre: Point2) -> f64 {
    if poly.len() < 3 || !(half.x > 0.0 && half.y > 0.0) {
        return 0.0;
    }
    let frame = Frame::new(angle, half);
    let local = Local {
        poly: poly.iter().map(|&p| frame.to_local(p)).collect(),
        segments: obstacles.iter().map(|s| s.map(|p| frame.to_local(p))).collect(),
    };
    local.signed(frame.to_local(centre)).max(0.0)
}

/// The corners of the rectangle `centre ± half` turned by `angle`, counter-clockwise.
pub(super) fn corners(centre: Point2, half: Vec2, angle: f64) -> [Point2; 4] {
    let (c, s) = (angle.cos(), angle.sin());
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[u, v]| {
        let (x, y) = (u * half.x, v * half.y);
        Point2::new(centre.x() + c * x - s * y, centre.y() + s * x + c * y)
    })
}

/// How far the line through `p` along the unit direction `d` runs before it meets the closed
/// polygon `poly`, ahead of `p` and behind it (infinite where it meets none).
pub(super) fn ray_distances(poly: &[Point2], p: Point2, d: Vec2) -> (f64, f64) {
    let n = poly.len();
    let (mut ahead, mut back) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let e = b - a;
        let den = d.perp_dot(e);
        if den == 0.0 {
            continue;
        }
        let w = a - p;
        let t = w.perp_dot(e) / den;
        let u = w.perp_dot(d) / den;
        if (0.0..=1.0).contains(&u) {
            if t >= 0.0 {
                ahead = ahead.min(t);
            } else {
                back = back.min(-t);
            }
        }
    }
    (ahead, back)
}

/// The chord of `poly` through `p` along the direction `angle`: the stretch of the line that
/// contains `p` and lies inside the polygon (`None` when `p` is outside).
pub(super) fn chord(poly: &[Point2], p: Point2, angle: f64) -> Option<[Point2; 2]> {
    if !contains(poly, p) {
        return None;
    }
    let d = Vec2::new(angle.cos(), angle.sin());
    let (ahead, back) = ray_distances(poly, p, d);
    (back.is_finite() && ahead.is_finite()).then(|| [p - back * d, p + ahead * d])
}

#[cfg(test)]
/// Whether the segment `a`–`b` stays inside `poly`, crossing and touching none of its edges.
pub(super) fn segment_inside(poly: &[Point2], a: Point2, b: Point2) -> bool {
    contains(poly, a) && contains(poly, b) && !crosses_boundary(poly, a, b)
}

#[cfg(test)]
fn crosses_boundary(poly: &[Point2], a: Point2, b: Point2) -> bool {
    let n = poly.len();
    let orient = |p: Point2, q: Point2, r: Point2| (q - p).perp_dot(r - p);
    (0..n).any(|i| {
        let (c, d) = (poly[i], poly[(i + 1) % n]);
        let (o1, o2) = (orient(a, b, c), orient(a, b, d));
        let (o3, o4) = (orient(c, d, a), orient(c, d, b));
        o1 * o2 <= 0.0 && o3 * o4 <= 0.0 && !(o1 == 0.0 && o2 == 0.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(w: f64, h: f64) -> Vec<Point2> {
        vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
            .into_iter()
            .map(Point2::from)
            .collect()
    }

    #[test]
    fn a_box_of_the_polygons_own_shape_fills_it() {
        let p = rect(200.0, 50.0);
        let f = largest_box(&p, &[], Vec2::new(100.0, 25.0), 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 1.0).abs() < 1e-5, "{f:?}");
        assert!((f.centre.x() - 100.0).abs() < 1e-3 && (f.centre.y() - 25.0).abs() < 1e-3);
    }

    #[test]
    fn a_square_in_a_long_band_is_as_high_as_the_band() {
        let p = rect(1000.0, 40.0);
        let f = largest_box(&p, &[], Vec2::ONE, 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 20.0).abs() < 1e-4, "{f:?}");
        // turned 45°, the square's diagonal spans the band's height
        let g = largest_box(
            &p,
            &[],
            Vec2::ONE,
            std::f64::consts::FRAC_PI_4,
            1e-6,
            f64::INFINITY,
            &[],
        )
        .unwrap();
        assert!((g.scale - 20.0 / 2f64.sqrt()).abs() < 1e-4, "{g:?}");
    }

    #[test]
    fn a_wide_box_goes_to_the_wide_end_of_an_l() {
        // an L: a 300 × 20 foot and a 20 × 300 leg; a 10:1 box fits only along the foot
        let l = [
            [0.0, 0.0],
            [300.0, 0.0],
            [300.0, 20.0],
            [20.0, 20.0],
            [20.0, 300.0],
            [0.0, 300.0],
        ]
        .map(Point2::from);
        let f = largest_box(&l, &[], Vec2::new(10.0, 1.0), 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 10.0).abs() < 1e-3, "{f:?}");
        assert!(f.centre.x() > 99.0 && f.centre.y() < 20.0, "{f:?}");
    }

    #[test]
    fn obstacles_are_kept_clear() {
        let p = rect(100.0, 100.0);
        let wall = [[Point2::new(50.0, -1.0), Point2::new(50.0, 101.0)]];
        let f = largest_box(&p, &wall, Vec2::ONE, 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 25.0).abs() < 1e-3, "{f:?}");
    }

    #[test]
    fn the_found_box_lies_inside_random_polygons() {
        // star polygons with random radii: every box found is inside, and no grid point
        // finds a larger one
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..30 {
            let n = 5 + (rnd() * 20.0) as usize;
            let poly: Vec<Point2> = (0..n)
                .map(|i| {
                    let t = i as f64 / n as f64 * std::f64::consts::TAU;
                    let r = 20.0 + 80.0 * rnd();
                    Point2::new(r * t.cos(), r * t.sin())
                })
                .collect();
            let half = Vec2::new(1.0 + 4.0 * rnd(), 1.0);
            let angle = rnd() * 3.0;
            let f = largest_box(&poly, &[], half, angle, 1e-4, f64::INFINITY, &[]).unwrap();
            let c = corners(f.centre, half * f.scale * 0.999, angle);
            for k in 0..4 {
                assert!(segment_inside(&poly, c[k], c[(k + 1) % 4]), "{poly:?} {f:?}");
            }
            let capped = largest_box(&poly, &[], half, angle, 1e-4, 0.5 * f.scale, &[]).unwrap();
            assert!(
                capped.scale >= 0.5 * f.scale
                    && box_scale_at(&poly, &[], half, angle, capped.centre) >= capped.scale - 1e-9
            );
            for i in -50..=50 {
                for j in -50..=50 {
                    let q = Point2::new(i as f64 * 2.0, j as f64 * 2.0);
                    assert!(box_scale_at(&poly, &[], half, angle, q) <= f.scale + 1e-3);
                }
            }
        }
    }

    #[test]
    fn chords_run_edge_to_edge() {
        let p = rect(100.0, 50.0);
        let c = chord(&p, Point2::new(30.0, 20.0), 0.0).unwrap();
        assert!((c[0].x() - 0.0).abs() < 1e-12 && (c[1].x() - 100.0).abs() < 1e-12);
        assert!(chord(&p, Point2::new(130.0, 20.0), 0.0).is_none());
    }
}
