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

/// A rectangle found inside a polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct BoxFit {
    /// The rectangle's centre.
    pub centre: [f64; 2],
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
    inv: [f64; 2],
}

impl Frame {
    fn new(angle: f64, half: [f64; 2]) -> Frame {
        Frame {
            cos: angle.cos(),
            sin: angle.sin(),
            inv: [1.0 / half[0], 1.0 / half[1]],
        }
    }
    fn to_local(self, p: [f64; 2]) -> [f64; 2] {
        let x = self.cos * p[0] + self.sin * p[1];
        let y = -self.sin * p[0] + self.cos * p[1];
        [x * self.inv[0], y * self.inv[1]]
    }
    fn to_plane(self, q: [f64; 2]) -> [f64; 2] {
        let (x, y) = (q[0] / self.inv[0], q[1] / self.inv[1]);
        [self.cos * x - self.sin * y, self.sin * x + self.cos * y]
    }
}

/// Chebyshev distance from the origin to the segment `a`–`b`: the minimum over the segment
/// of max(|x|, |y|), a convex piecewise-linear function of the segment's parameter whose
/// minimum lies at an end or where one of |x|, |y| turns or where they are equal.
fn chebyshev_to_segment(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let f = |t: f64| (a[0] + t * d[0]).abs().max((a[1] + t * d[1]).abs());
    let mut best = f(0.0).min(f(1.0));
    let mut try_t = |num: f64, den: f64| {
        if den != 0.0 {
            let t = num / den;
            if (0.0..=1.0).contains(&t) {
                best = best.min(f(t));
            }
        }
    };
    try_t(-a[0], d[0]);
    try_t(-a[1], d[1]);
    try_t(a[1] - a[0], d[0] - d[1]);
    try_t(-(a[0] + a[1]), d[0] + d[1]);
    best
}

/// Even-odd containment of `p` in the closed polygon `poly`.
pub(super) fn contains(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// The polygon and obstacles in the square's frame.
struct Local {
    poly: Vec<[f64; 2]>,
    segments: Vec<[[f64; 2]; 2]>,
}

impl Local {
    /// Signed Chebyshev distance from `c` to the nearest edge or obstacle: positive inside.
    fn signed(&self, c: [f64; 2]) -> f64 {
        let n = self.poly.len();
        let rel = |p: [f64; 2]| [p[0] - c[0], p[1] - c[1]];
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
    centre: [f64; 2],
    half: f64,
    distance: f64,
}

impl Cell {
    fn new(centre: [f64; 2], half: f64, local: &Local) -> Cell {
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
            .then(other.centre[1].total_cmp(&self.centre[1]))
            .then(other.centre[0].total_cmp(&self.centre[0]))
    }
}

/// The largest rectangle `centre ± scale · half`, turned by `angle` (radians from x), that
/// lies inside the closed polygon `poly` and crosses none of `obstacles`, to within
/// `tolerance` of its scale, or the first found of scale `cap` or more (a caller that uses
/// no larger scale has no use for a larger box); `None` when the polygon has no interior.
/// `seeds` are points tried first, so that a good answer found early prunes the search.
pub(super) fn largest_box(
    poly: &[[f64; 2]],
    obstacles: &[[[f64; 2]; 2]],
    half: [f64; 2],
    angle: f64,
    tolerance: f64,
    cap: f64,
    seeds: &[[f64; 2]],
) -> Option<BoxFit> {
    if poly.len() < 3 || !(half[0] > 0.0 && half[1] > 0.0) {
        return None;
    }
    let frame = Frame::new(angle, half);
    let local = Local {
        poly: poly.iter().map(|&p| frame.to_local(p)).collect(),
        segments: obstacles.iter().map(|s| s.map(|p| frame.to_local(p))).collect(),
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &local.poly {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let size = (hi[0] - lo[0]).min(hi[1] - lo[1]);
    if size.is_nan() || size <= 0.0 {
        return None;
    }
    let mut heap = BinaryHeap::new();
    let h = size / 2.0;
    let mut y = lo[1];
    while y < hi[1] {
        let mut x = lo[0];
        while x < hi[0] {
            heap.push(Cell::new([x + h, y + h], h, &local));
            x += size;
        }
        y += size;
    }
    let mut best = Cell::new([(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0], 0.0, &local);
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
            heap.push(Cell::new([cell.centre[0] + dx, cell.centre[1] + dy], q, &local));
        }
    }
    (best.distance > 0.0).then(|| BoxFit {
        centre: frame.to_plane(best.centre),
        scale: best.distance,
    })
}

/// The largest scale of the rectangle `centre ± scale · half` turned by `angle` about a
/// fixed centre that stays inside `poly` and off `obstacles` (0 when the centre is outside).
pub(super) fn box_scale_at(
    poly: &[[f64; 2]],
    obstacles: &[[[f64; 2]; 2]],
    half: [f64; 2],
    angle: f64,
    centre: [f64; 2],
) -> f64 {
    if poly.len() < 3 || !(half[0] > 0.0 && half[1] > 0.0) {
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
pub(super) fn corners(centre: [f64; 2], half: [f64; 2], angle: f64) -> [[f64; 2]; 4] {
    let (c, s) = (angle.cos(), angle.sin());
    [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[u, v]| {
        let (x, y) = (u * half[0], v * half[1]);
        [centre[0] + c * x - s * y, centre[1] + s * x + c * y]
    })
}

/// How far the line through `p` along the unit direction `d` runs before it meets the closed
/// polygon `poly`, ahead of `p` and behind it (infinite where it meets none).
pub(super) fn ray_distances(poly: &[[f64; 2]], p: [f64; 2], d: [f64; 2]) -> (f64, f64) {
    let n = poly.len();
    let (mut ahead, mut back) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let den = d[0] * e[1] - d[1] * e[0];
        if den == 0.0 {
            continue;
        }
        let w = [a[0] - p[0], a[1] - p[1]];
        let t = (w[0] * e[1] - w[1] * e[0]) / den;
        let u = (w[0] * d[1] - w[1] * d[0]) / den;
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
pub(super) fn chord(poly: &[[f64; 2]], p: [f64; 2], angle: f64) -> Option<[[f64; 2]; 2]> {
    if !contains(poly, p) {
        return None;
    }
    let d = [angle.cos(), angle.sin()];
    let (ahead, back) = ray_distances(poly, p, d);
    (back.is_finite() && ahead.is_finite()).then(|| {
        [
            [p[0] - back * d[0], p[1] - back * d[1]],
            [p[0] + ahead * d[0], p[1] + ahead * d[1]],
        ]
    })
}

#[cfg(test)]
/// Whether the segment `a`–`b` stays inside `poly`, crossing and touching none of its edges.
pub(super) fn segment_inside(poly: &[[f64; 2]], a: [f64; 2], b: [f64; 2]) -> bool {
    contains(poly, a) && contains(poly, b) && !crosses_boundary(poly, a, b)
}

#[cfg(test)]
fn crosses_boundary(poly: &[[f64; 2]], a: [f64; 2], b: [f64; 2]) -> bool {
    let n = poly.len();
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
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

    fn rect(w: f64, h: f64) -> Vec<[f64; 2]> {
        vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
    }

    #[test]
    fn a_box_of_the_polygons_own_shape_fills_it() {
        let p = rect(200.0, 50.0);
        let f = largest_box(&p, &[], [100.0, 25.0], 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 1.0).abs() < 1e-5, "{f:?}");
        assert!((f.centre[0] - 100.0).abs() < 1e-3 && (f.centre[1] - 25.0).abs() < 1e-3);
    }

    #[test]
    fn a_square_in_a_long_band_is_as_high_as_the_band() {
        let p = rect(1000.0, 40.0);
        let f = largest_box(&p, &[], [1.0, 1.0], 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 20.0).abs() < 1e-4, "{f:?}");
        // turned 45°, the square's diagonal spans the band's height
        let g = largest_box(
            &p,
            &[],
            [1.0, 1.0],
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
        let l = vec![
            [0.0, 0.0],
            [300.0, 0.0],
            [300.0, 20.0],
            [20.0, 20.0],
            [20.0, 300.0],
            [0.0, 300.0],
        ];
        let f = largest_box(&l, &[], [10.0, 1.0], 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
        assert!((f.scale - 10.0).abs() < 1e-3, "{f:?}");
        assert!(f.centre[0] > 99.0 && f.centre[1] < 20.0, "{f:?}");
    }

    #[test]
    fn obstacles_are_kept_clear() {
        let p = rect(100.0, 100.0);
        let wall = [[[50.0, -1.0], [50.0, 101.0]]];
        let f = largest_box(&p, &wall, [1.0, 1.0], 0.0, 1e-6, f64::INFINITY, &[]).unwrap();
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
            let poly: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let t = i as f64 / n as f64 * std::f64::consts::TAU;
                    let r = 20.0 + 80.0 * rnd();
                    [r * t.cos(), r * t.sin()]
                })
                .collect();
            let half = [1.0 + 4.0 * rnd(), 1.0];
            let angle = rnd() * 3.0;
            let f = largest_box(&poly, &[], half, angle, 1e-4, f64::INFINITY, &[]).unwrap();
            let c = corners(f.centre, [half[0] * f.scale * 0.999, half[1] * f.scale * 0.999], angle);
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
                    let q = [i as f64 * 2.0, j as f64 * 2.0];
                    assert!(box_scale_at(&poly, &[], half, angle, q) <= f.scale + 1e-3);
                }
            }
        }
    }

    #[test]
    fn chords_run_edge_to_edge() {
        let p = rect(100.0, 50.0);
        let c = chord(&p, [30.0, 20.0], 0.0).unwrap();
        assert!((c[0][0] - 0.0).abs() < 1e-12 && (c[1][0] - 100.0).abs() < 1e-12);
        assert!(chord(&p, [130.0, 20.0], 0.0).is_none());
    }
}
