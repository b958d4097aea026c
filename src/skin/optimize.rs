//! The assembly of patches: exact dynamic programming per strip, the baselines, and the joint
//! optimisation over all strips (method.md §2.1, §6).
//!
//! - [`StripCosts`] holds `∫∫K dA` of every candidate triangle of a strip, computed once by
//!   Gauss–Bonnet from per-edge caches (each bridge's and contour edge's `∫κ_g ds` and end
//!   tangents), so the DP's inner loop is a table look-up.
//! - [`dp`] is the exact shortest path over monotone lattice paths with edge weights
//!   `|∫∫_T K dA|`: open curves from (0,0) to (m−1,n−1); closed curves from every start row
//!   `(r, 0)` to `(r+m, n)` (every closed tiling has a bridge at q₀), by divide and conquer
//!   over r (optimal paths from different starts need not cross), O(mn log m).
//! - [`joint`] is block-coordinate descent with triangulation-dependent tangent planes (N2):
//!   each strip is re-solved with the normals of the current assembly and the move is kept only
//!   when the true total energy (normals recomputed from the new assembly) decreases. It
//!   starts from the better of the independent and arc-length assemblies, so it is never
//!   worse than either.

use std::f64::consts::PI;

use rayon::prelude::*;

use crate::geom::{Point3, Vec3};

use super::assembly::{Lattice, Step, StripPath, Tri};
use super::curvature::{bridge_terms, corner_angle};
use super::frames;
use super::patch::{Corner, Edge};

/// Signed `∫∫K dA` of every candidate triangle of one strip.
#[derive(Clone, Debug)]
#[cfg_attr(
    not(test),
    expect(
        dead_code,
        reason = "the signed integrals and the admissibility are kept for the tests that compare them with each patch's"
    )
)]
pub(super) struct StripCosts {
    m: usize,
    n: usize,
    closed: bool,
    /// T_A(i, j), row-major over i < rows_a, j < n.
    a: Vec<f64>,
    /// T_B(i, j), row-major over i < m, j < cols_b.
    b: Vec<f64>,
    /// Which candidates are admissible (see [`Admissible`]).
    ok: Admissible,
    /// The DP's edge weights ([`StripCosts::cost`]) laid out as `a` and `b`, so that the DP's
    /// inner loop reads them without index arithmetic.
    cost_a: Vec<f64>,
    cost_b: Vec<f64>,
}

/// The costs of one strip's last [`StripCosts::local`] call and the neighbouring fans they
/// were computed with (∞ marks a triangle that was outside the band, not computed).
#[derive(Clone, Debug, Default)]
pub(super) struct LocalCache {
    down: Vec<Option<Vec3>>,
    up: Vec<Option<Vec3>>,
    a: Vec<f64>,
    b: Vec<f64>,
}

/// Added to the DP weight of an inadmissible triangle: more than any patch's |∫∫K| can be
/// (4π, the whole Gauss sphere), so a path uses one only where no admissible path exists.
pub(super) const FOLD_PENALTY: f64 = 4.0 * PI;

/// Largest angle (radians) between a sheared candidate's plane and the tangent planes at its
/// corners ([`Admissible`]): 15°, where a developable's ruling triangles lie within a few
/// degrees of them and the torso's sheared slivers tilt by 35–50°.
pub(super) const SHEAR_TILT: f64 = 15.0 * PI / 180.0;

/// Which candidate triangles of a strip are admissible: the flat triangle's normal is within
/// `max_fold` of the geometric (triangulation-independent) tangent plane at each corner, and
/// neither of its bridges is a shear. A patch spanning a fold can have a small |∫∫K| (its
/// curvature cancels inside), so folds are excluded from the assembly by this rule rather than
/// by the energy.
///
/// A bridge longer than `max_skew` times the distance from the nearer of its ends to the
/// other curve (the larger of the two ends' nearest-sample distances) is a shear, and a
/// candidate with a sheared bridge must lie within [`SHEAR_TILT`] of the tangent planes, as a
/// developable's ruling triangle does (the tangent plane is constant along a ruling, however
/// oblique: a helix's tangent developable, an oblique cylinder). Where the surface keeps the
/// sign of its curvature (a body's hips, a bulb), Gauss–Bonnet fixes the sum of the patches'
/// ∫∫K, so Σ|∫∫K| barely tells triangulations apart and the descent may drift into a
/// correspondence sheared along the curves: fans of slivers 3–4 strip heights long, tilted
/// 35–50° from the tangent planes, whose side-vertex patches crease (the MakeHuman torso's
/// hips, 80 mm bridges across a 25 mm strip).
#[derive(Clone, Debug)]
pub(super) struct Admissible {
    a: Vec<bool>,
    b: Vec<bool>,
    n: usize,
    cols_b: usize,
    m: usize,
}

impl Admissible {
    #[cfg(test)]
    /// The admissibility of strip `k`'s candidates against the normals `n1`, folds only (no
    /// limit on shear).
    pub(super) fn new(lat: &Lattice, k: usize, n1: &frames::Normals, max_fold: f64) -> Self {
        Self::limited(lat, k, n1, max_fold, f64::INFINITY)
    }

    /// The admissibility of strip `k`'s candidates against the normals `n1`: folds beyond
    /// `max_fold` (radians) and shears beyond `max_skew`.
    pub(super) fn limited(lat: &Lattice, k: usize, n1: &frames::Normals, max_fold: f64, max_skew: f64) -> Self {
        let (m, n, closed) = (lat.count(k), lat.count(k + 1), lat.closed());
        let rows_a = if closed { m } else { m - 1 };
        let cols_b = if closed { n } else { n - 1 };
        let (cos, cos_shear) = (max_fold.cos(), max_fold.min(SHEAR_TILT).cos());
        // a sheared candidate must lie in the tangent planes as a ruling does
        let check = |p: [crate::geom::Point3; 3], ns: [Vec3; 3], sheared: bool| -> bool {
            let c = if sheared { cos_shear } else { cos };
            match (p[1] - p[0]).cross(p[2] - p[0]).try_normalize() {
                Some(f) => ns.iter().all(|nn| f.dot(*nn) >= c),
                None => false,
            }
        };
        let (nl, nu) = (&n1.above[k], &n1.below[k + 1]);
        // each sample's distance to the nearest sample of the other curve
        let (mut near_lower, mut near_upper) = (vec![f64::INFINITY; m], vec![f64::INFINITY; n]);
        if max_skew.is_finite() {
            for (i, lo) in near_lower.iter_mut().enumerate() {
                for (j, up) in near_upper.iter_mut().enumerate() {
                    let d = lat.p(k, i).distance(lat.p(k + 1, j));
                    *lo = lo.min(d);
                    *up = up.min(d);
                }
            }
        }
        let sheared = |i: usize, j: usize| -> bool {
            let (i, j) = (i % m, j % n);
            max_skew.is_finite() && lat.p(k, i).distance(lat.p(k + 1, j)) > max_skew * near_lower[i].max(near_upper[j])
        };
        // a path that passes a crease bridge by is inadmissible: it contains (I, J) iff it
        // enters row I at a column ≤ J and leaves it at one ≥ J (on a closed strip, within
        // half a lap)
        let half = |d: i64| if closed { d.rem_euclid(n as i64) } else { d };
        let skips = |i: usize, j: usize| -> bool {
            lat.crossings[k].forced.iter().any(|&(fi, fj)| {
                let d = half(j as i64 - fj as i64);
                let ahead = if closed { d > 0 && 2 * d <= n as i64 } else { d > 0 };
                let behind = if closed { 2 * d > n as i64 } else { d < 0 };
                ((i + 1) % m == fi && ahead) || (i % m == fi && behind)
            })
        };
        let mut a = Vec::with_capacity(rows_a * n);
        for i in 0..rows_a {
            for j in 0..n {
                let t = Tri { step: Step::A, i, j };
                a.push(
                    check(
                        [lat.p(k, i), lat.p(k, i + 1), lat.p(k + 1, j)],
                        lat.corner_normals(k, t, nl, nu),
                        sheared(i, j) || sheared(i + 1, j),
                    ) && !skips(i, j),
                );
            }
        }
        let mut b = Vec::with_capacity(m * cols_b);
        for i in 0..m {
            for j in 0..cols_b {
                let t = Tri { step: Step::B, i, j };
                b.push(check(
                    [lat.p(k, i), lat.p(k + 1, j + 1), lat.p(k + 1, j)],
                    lat.corner_normals(k, t, nl, nu),
                    sheared(i, j) || sheared(i, j + 1),
                ));
            }
        }
        Admissible { a, b, n, cols_b, m }
    }

    /// Is triangle `t` admissible?
    pub(super) fn get(&self, t: Tri) -> bool {
        match t.step {
            Step::A => self.a[(t.i % self.m) * self.n + t.j % self.n],
            Step::B => self.b[(t.i % self.m) * self.cols_b + t.j % self.n],
        }
    }
}

impl StripCosts {
    /// The costs from the signed integrals `a` and `b` (layouts as the fields').
    fn assemble(m: usize, n: usize, closed: bool, a: Vec<f64>, b: Vec<f64>, ok: &Admissible) -> Self {
        let cols_b = if closed { n } else { n - 1 };
        // |∫∫K| + the fold penalty of each candidate, in the layout of its signed integral
        let costs = |signed: &[f64], step: Step, cols: usize| -> Vec<f64> {
            signed
                .iter()
                .enumerate()
                .map(|(x, &v)| {
                    let t = Tri {
                        step,
                        i: x / cols,
                        j: x % cols,
                    };
                    v.abs() + if ok.get(t) { 0.0 } else { FOLD_PENALTY }
                })
                .collect()
        };
        let (cost_a, cost_b) = (costs(&a, Step::A, n), costs(&b, Step::B, cols_b));
        StripCosts {
            m,
            n,
            closed,
            a,
            b,
            ok: ok.clone(),
            cost_a,
            cost_b,
        }
    }

    /// [`StripCosts::cost`] of the A triangles of row `i` (unwrapped), by column `j < n`.
    fn row_a(&self, i: usize) -> &[f64] {
        let r = i % self.m;
        &self.cost_a[r * self.n..(r + 1) * self.n]
    }

    /// [`StripCosts::cost`] of the B triangles of row `i` (unwrapped), by column.
    fn row_b(&self, i: usize) -> &[f64] {
        let cols = if self.closed { self.n } else { self.n - 1 };
        let r = i % self.m;
        &self.cost_b[r * cols..(r + 1) * cols]
    }

    /// Costs of strip `k` with normals `nl` (lower curve) and `nu` (upper curve).
    pub(super) fn new(lat: &Lattice, k: usize, nl: &[Vec3], nu: &[Vec3], ok: &Admissible) -> Self {
        let (m, n, closed) = (lat.count(k), lat.count(k + 1), lat.closed());
        let cl = |i: usize| Corner {
            p: lat.p(k, i),
            n: nl[i % m],
        };
        let cu = |j: usize| Corner {
            p: lat.p(k + 1, j),
            n: nu[j % n],
        };
        // contour edges (forward), their κ_g integrals and unit end tangents
        let contour = |c: usize, count: usize, corner: &dyn Fn(usize) -> Corner| -> Vec<(f64, Vec3, Vec3)> {
            let edges = if closed { count } else { count - 1 };
            (0..edges)
                .map(|i| {
                    let q = lat.contour_quad(c, i);
                    let (t0, t1) = q.ends;
                    (
                        q.geodesic_curvature(corner(i).n, corner(i + 1).n),
                        t0.normalize_or_zero(),
                        t1.normalize_or_zero(),
                    )
                })
                .collect()
        };
        let ep = contour(k, m, &cl);
        let eq = contour(k + 1, n, &cu);
        // bridges p_i → q_j
        let br: Vec<(f64, Vec3, Vec3)> = (0..m * n)
            .into_par_iter()
            .map(|x| {
                let (a, b) = (cl(x / n), cu(x % n));
                let (g, t0, t1) = bridge_terms(&Edge::bridge(a, b));
                (g, t0.normalize_or_zero(), t1.normalize_or_zero())
            })
            .collect();
        let bidx = |i: usize, j: usize| (i % m) * n + (j % n);
        let rows_a = if closed { m } else { m - 1 };
        let cols_b = if closed { n } else { n - 1 };
        let mut a = Vec::with_capacity(rows_a * n);
        for i in 0..rows_a {
            for j in 0..n {
                let (kp, tp0, tp1) = ep[i];
                let (k0, t00, t01) = br[bidx(i, j)];
                let (k1, t10, t11) = br[bidx(i + 1, j)];
                let th = corner_angle(tp0, t00, nl[i % m])
                    + corner_angle(t10, -tp1, nl[(i + 1) % m])
                    + corner_angle(-t01, -t11, nu[j % n]);
                a.push(th - PI - (kp + k1 - k0));
            }
        }
        let mut b = Vec::with_capacity(m * cols_b);
        for i in 0..m {
            for j in 0..cols_b {
                let (kq, tq0, tq1) = eq[j];
                let (k0, t00, t01) = br[bidx(i, j)];
                let (k1, t10, t11) = br[bidx(i, j + 1)];
                let th = corner_angle(t10, t00, nl[i % m])
                    + corner_angle(-tq1, -t11, nu[(j + 1) % n])
                    + corner_angle(-t01, tq0, nu[j % n]);
                b.push(th - PI - (k1 - kq - k0));
            }
        }
        // triangles at a corner sample take the plane of their side of its crease, and their
        // bridges there leave in it (or along the crease): the per-edge terms above assume
        // one plane per sample, so these few are integrated whole
        let corner = |c: usize, x: usize, count: usize| lat.planes[c][x % count].is_some();
        for i in 0..rows_a {
            for j in 0..n {
                if corner(k, i, m) || corner(k, i + 1, m) || corner(k + 1, j, n) {
                    let t = Tri { step: Step::A, i, j };
                    a[i * n + j] = lat.gauss_bonnet(k, t, lat.corner_normals(k, t, nl, nu));
                }
            }
        }
        for i in 0..m {
            for j in 0..cols_b {
                if corner(k, i, m) || corner(k + 1, j, n) || corner(k + 1, j + 1, n) {
                    let t = Tri { step: Step::B, i, j };
                    b[i * cols_b + j] = lat.gauss_bonnet(k, t, lat.corner_normals(k, t, nl, nu));
                }
            }
        }
        StripCosts::assemble(m, n, closed, a, b, ok)
    }

    /// Costs of strip `k` where each triangle's corner normals come from its own bridges (the
    /// local rulings) combined with the neighbouring strips' current fan directions
    /// (`fans`): a strip re-solved this way sees the coupling through the curves it shares.
    ///
    /// A triangle's cost depends on the strip's geometry and on the fans of the neighbouring
    /// strips at its corners (`f.down[k]` at its lower samples, `f.up[k + 1]` at its upper
    /// ones); `cache` keeps an earlier call's costs with those fans, and each triangle whose
    /// fans are unchanged takes its cost from there (exactly the value it would compute).
    pub(super) fn local(
        lat: &Lattice,
        k: usize,
        f: &frames::Fans,
        fallback: &frames::Normals,
        ok: &Admissible,
        band: Option<&Band>,
        cache: &mut Option<LocalCache>,
    ) -> Self {
        let inside = |i: usize, j: usize| band.is_none_or(|b| b.contains(i, j));
        let (m, n, closed) = (lat.count(k), lat.count(k + 1), lat.closed());
        let rows_a = if closed { m } else { m - 1 };
        let cols_b = if closed { n } else { n - 1 };
        let dir = |from: crate::geom::Point3, to: crate::geom::Point3| (to - from).try_normalize();
        let lower_n = |i: usize, up: Option<Vec3>| {
            let s = &lat.samples[k][i % m];
            frames::normal(
                s.t,
                up,
                if lat.creases[k] { None } else { f.down[k][i % m] },
                fallback.above[k][i % m],
            )
        };
        let upper_n = |j: usize, down: Option<Vec3>| {
            let s = &lat.samples[k + 1][j % n];
            frames::normal(
                s.t,
                if lat.creases[k + 1] { None } else { f.up[k + 1][j % n] },
                down,
                fallback.below[k + 1][j % n],
            )
        };
        let mean = |a: Option<Vec3>, b: Option<Vec3>| match (a, b) {
            (Some(x), Some(y)) => (x + y).try_normalize(),
            (x, y) => x.or(y),
        };
        let cost_of = |t: Tri, normals: [Vec3; 3]| lat.gauss_bonnet(k, t, lat.with_planes(k, t, normals));
        let prev = cache.take().filter(|c| c.down.len() == m && c.up.len() == n);
        // the cached cost of a triangle whose neighbouring fans are unchanged
        let (down, up) = (&f.down[k], &f.up[k + 1]);
        let same = |lower: &[usize], upper: &[usize]| {
            prev.as_ref().filter(|c| {
                lower.iter().all(|&i| c.down[i % m] == down[i % m]) && upper.iter().all(|&j| c.up[j % n] == up[j % n])
            })
        };
        // inadmissible candidates carry the fold penalty anyway: skip their quadrature
        let a: Vec<f64> = (0..rows_a * n)
            .into_par_iter()
            .map(|x| {
                let (i, j) = (x / n, x % n);
                let t = Tri { step: Step::A, i, j };
                if !(inside(i, j) && inside(i + 1, j)) {
                    return f64::INFINITY; // outside the band: not a candidate
                }
                if !ok.get(t) {
                    return 0.0;
                }
                if let Some(c) = same(&[i, i + 1], &[j])
                    && c.a[x].is_finite()
                {
                    return c.a[x];
                }
                let (p0, p1, q) = (lat.p(k, i), lat.p(k, i + 1), lat.p(k + 1, j));
                let n0 = lower_n(i, dir(p0, q));
                let n1 = lower_n(i + 1, dir(p1, q));
                let nq = upper_n(j, mean(dir(q, p0), dir(q, p1)));
                cost_of(t, [n0, n1, nq])
            })
            .collect();
        let b: Vec<f64> = (0..m * cols_b)
            .into_par_iter()
            .map(|x| {
                let (i, j) = (x / cols_b, x % cols_b);
                let t = Tri { step: Step::B, i, j };
                if !(inside(i, j) && inside(i, j + 1)) {
                    return f64::INFINITY;
                }
                if !ok.get(t) {
                    return 0.0;
                }
                if let Some(c) = same(&[i], &[j, j + 1])
                    && c.b[x].is_finite()
                {
                    return c.b[x];
                }
                let (p, q0, q1) = (lat.p(k, i), lat.p(k + 1, j), lat.p(k + 1, j + 1));
                let np = lower_n(i, mean(dir(p, q0), dir(p, q1)));
                let n0 = upper_n(j, dir(q0, p));
                let n1 = upper_n(j + 1, dir(q1, p));
                cost_of(t, [np, n1, n0])
            })
            .collect();
        *cache = Some(LocalCache {
            down: down.clone(),
            up: up.clone(),
            a: a.clone(),
            b: b.clone(),
        });
        StripCosts::assemble(m, n, closed, a, b, ok)
    }

    #[cfg(test)]
    /// Signed ∫∫K of triangle `t` (unwrapped indices).
    pub(super) fn signed(&self, t: Tri) -> f64 {
        match t.step {
            Step::A => self.a[(t.i % self.m) * self.n + t.j % self.n],
            Step::B => {
                let cols = if self.closed { self.n } else { self.n - 1 };
                self.b[(t.i % self.m) * cols + t.j % self.n]
            }
        }
    }

    #[cfg(test)]
    /// The DP edge weight of triangle `t`: |∫∫K|, plus [`FOLD_PENALTY`] if inadmissible.
    pub(super) fn cost(&self, t: Tri) -> f64 {
        self.signed(t).abs() + if self.ok.get(t) { 0.0 } else { FOLD_PENALTY }
    }

    #[cfg(test)]
    /// Total cost of a path.
    pub(super) fn path_cost(&self, p: &StripPath) -> f64 {
        p.triangles().into_iter().map(|t| self.cost(t)).sum()
    }
}

/// The lattice nodes a banded DP may use: per row i of an open strip, the columns
/// `lo[i] ..= hi[i]` (a band of half-width `w` around a reference path).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Band {
    lo: Vec<usize>,
    hi: Vec<usize>,
    n: usize,
}

impl Band {
    /// The band of half-width `w` columns around `path` (an open strip of `m` × `n` samples).
    pub(super) fn around(path: &StripPath, m: usize, n: usize, w: usize) -> Band {
        let mut lo = vec![usize::MAX; m];
        let mut hi = vec![0; m];
        for (i, j) in path.bridges() {
            lo[i] = lo[i].min(j.saturating_sub(w));
            hi[i] = hi[i].max((j + w).min(n - 1));
        }
        Band { lo, hi, n }
    }

    /// Is node (i, j) inside?
    pub(super) fn contains(&self, i: usize, j: usize) -> bool {
        i < self.lo.len() && j >= self.lo[i] && j <= self.hi[i]
    }

    /// Does `path` run along the band's edge anywhere the lattice goes on (so a wider band
    /// might hold a better path)?
    pub(super) fn touched_by(&self, path: &StripPath) -> bool {
        path.bridges()
            .into_iter()
            .any(|(i, j)| (j == self.lo[i] && j > 0) || (j == self.hi[i] && j + 1 < self.n))
    }
}

/// Shortest lattice path from `start` over `rows × cols` steps (A moves rows, B columns).
fn shortest(costs: &StripCosts, start: (usize, usize), rows: usize, cols: usize) -> (f64, StripPath) {
    shortest_within(costs, start, rows, cols, None)
}

/// [`shortest`] restricted, when `bounds` is given, to the columns `lo[r] ..= hi[r]` of each
/// local row r (0 ..= rows).
fn shortest_within(
    costs: &StripCosts,
    start: (usize, usize),
    rows: usize,
    cols: usize,
    bounds: Option<(&[usize], &[usize])>,
) -> (f64, StripPath) {
    let w = cols + 1;
    let mut d = vec![f64::INFINITY; (rows + 1) * w];
    let mut from = vec![0u8; (rows + 1) * w]; // 1 = came by A, 2 = by B
    let range = |r: usize| match bounds {
        Some((lo, hi)) => (lo[r], hi[r].min(cols)),
        None => (0, cols),
    };
    d[0] = 0.0;
    let n = costs.n;
    let wrap = |j: usize| if j >= n { j - n } else { j };
    for r in 0..=rows {
        let (c_lo, c_hi) = range(r);
        let next = if r < rows { Some(range(r + 1)) } else { None };
        let i = start.0 + r;
        let row_a = if r < rows { costs.row_a(i) } else { &[] };
        let row_b = costs.row_b(i);
        for c in c_lo..=c_hi {
            let here = d[r * w + c];
            if !here.is_finite() {
                continue;
            }
            let j = start.1 + c;
            if let Some((n_lo, n_hi)) = next
                && (n_lo..=n_hi).contains(&c)
            {
                let v = here + row_a[wrap(j)];
                let slot = (r + 1) * w + c;
                if v < d[slot] {
                    d[slot] = v;
                    from[slot] = 1;
                }
            }
            if c < c_hi {
                let v = here + row_b[wrap(j)];
                let slot = r * w + c + 1;
                if v < d[slot] {
                    d[slot] = v;
                    from[slot] = 2;
                }
            }
        }
    }
    let mut steps = Vec::with_capacity(rows + cols);
    let (mut r, mut c) = (rows, cols);
    while r > 0 || c > 0 {
        match from[r * w + c] {
            1 => {
                steps.push(Step::A);
                r -= 1;
            }
            _ => {
                steps.push(Step::B);
                c -= 1;
            }
        }
    }
    steps.reverse();
    (d[rows * w + cols], StripPath { start, steps })
}

/// Per absolute row i of `p` (from its start row to start + rows), the columns it visits:
/// (row → (min, max)).
fn visited(p: &StripPath) -> Vec<(usize, usize)> {
    let (mut i, mut j) = (0usize, 0usize);
    let mut out = vec![(0usize, 0usize)];
    for s in &p.steps {
        match s {
            Step::A => {
                i += 1;
                out.push((j, j));
            }
            Step::B => {
                j += 1;
                out[i].1 = j;
            }
        }
    }
    out
}

/// A start row and the columns its optimal path visits per row (see [`visited`]).
type Bound = (usize, Vec<(usize, usize)>);

/// The exact optimum of one strip for the given costs.
///
/// Closed strips: the optimum over every start row r of the path (r, 0) → (r + m, n).
/// Optimal paths from different start rows need not cross (exchange argument: the costs
/// depend only on the cell), so the path from a row between a and b can be sought between
/// the optimal paths from a and b; solving the middle row first and recursing on both halves
/// costs O(m n log m) instead of O(m² n) (Maes, "On a cyclic string-to-string correction
/// problem", IPL 35, 1990).
pub(super) fn dp(costs: &StripCosts) -> (f64, StripPath) {
    let (m, n) = (costs.m, costs.n);
    if !costs.closed {
        return shortest(costs, (0, 0), m - 1, n - 1);
    }
    let first = shortest(costs, (0, 0), m, n);
    let mut best = first.clone();
    let last = StripPath {
        start: (m, 0),
        steps: first.1.steps.clone(),
    };
    // (start row a, its path's visited columns per row), for the two ends of each interval
    let mut stack: Vec<(Bound, Bound)> = vec![((0, visited(&first.1)), (m, visited(&last)))];
    while let Some(((a, va), (b, vb))) = stack.pop() {
        if b - a <= 1 {
            continue;
        }
        let r = (a + b) / 2;
        // at absolute row i the path from r lies right of (or on) b's leftmost column and left
        // of (or on) a's rightmost column
        let lo: Vec<usize> = (0..=m)
            .map(|k| {
                let i = r + k;
                if i >= b { vb[i - b].0 } else { 0 }
            })
            .collect();
        let hi: Vec<usize> = (0..=m)
            .map(|k| {
                let i = r + k;
                if i <= a + m { va[i - a].1 } else { n }
            })
            .collect();
        let cand = shortest_within(costs, (r, 0), m, n, Some((&lo, &hi)));
        if !cand.0.is_finite() {
            // cannot happen for optimal bounding paths; fall back to the full search
            let full = shortest(costs, (r, 0), m, n);
            if full.0 < best.0 {
                best = full.clone();
            }
            let vr = visited(&full.1);
            stack.push(((a, va), (r, vr.clone())));
            stack.push(((r, vr), (b, vb)));
            continue;
        }
        if cand.0 < best.0 {
            best = cand.clone();
        }
        let vr = visited(&cand.1);
        stack.push(((a, va), (r, vr.clone())));
        stack.push(((r, vr), (b, vb)));
    }
    (best.0, best.1.canonical_closed(m))
}

#[cfg(test)]
/// The closed-strip optimum by trying every start row in full (O(m² n)), for testing [`dp`].
pub(super) fn dp_every_start(costs: &StripCosts) -> (f64, StripPath) {
    let m = costs.m;
    let mut best: Option<(f64, StripPath)> = None;
    for r in 0..m {
        let cand = shortest(costs, (r, 0), m, costs.n);
        if best.as_ref().is_none_or(|b| cand.0 < b.0) {
            best = Some(cand);
        }
    }
    let (c, p) = best.expect("m ≥ 3 start rows");
    (c, p.canonical_closed(m))
}

#[cfg(test)]
/// Every monotone path of an open strip (for testing the DP): C(m+n−2, m−1) of them.
pub(super) fn brute_force(costs: &StripCosts) -> f64 {
    fn go(c: &StripCosts, i: usize, j: usize, m: usize, n: usize) -> f64 {
        if i == m - 1 && j == n - 1 {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        if i < m - 1 {
            best = best.min(c.cost(Tri { step: Step::A, i, j }) + go(c, i + 1, j, m, n));
        }
        if j < n - 1 {
            best = best.min(c.cost(Tri { step: Step::B, i, j }) + go(c, i, j + 1, m, n));
        }
        best
    }
    go(costs, 0, 0, costs.m, costs.n)
}

/// A curve by arc length: its dense points (16 a segment, from the input's first point) and
/// the arc-length fraction of each, closing back to the first point on a closed curve.
struct ByArc {
    points: Vec<Point3>,
    fractions: Vec<f64>,
    closed: bool,
}

impl ByArc {
    const STEPS: usize = 16;

    fn new(lat: &Lattice, k: usize) -> ByArc {
        let c = &lat.curves[k];
        let mut points: Vec<Point3> = c.dense(Self::STEPS).into_iter().map(|(_, p)| p).collect();
        if c.is_closed() {
            points.push(points[0]);
        }
        let mut cum = vec![0.0];
        for w in points.windows(2) {
            cum.push(cum.last().expect("non-empty") + w[0].distance(w[1]));
        }
        let total = cum.last().expect("non-empty").max(f64::MIN_POSITIVE);
        ByArc {
            points,
            fractions: cum.iter().map(|s| s / total).collect(),
            closed: c.is_closed(),
        }
    }

    /// The fraction of curve parameter `u`.
    fn fraction_of(&self, u: f64) -> f64 {
        let x = u * Self::STEPS as f64;
        let i = (x.floor() as usize).min(self.fractions.len() - 1);
        let next = self.fractions.get(i + 1).copied().unwrap_or(1.0);
        self.fractions[i] + (x - i as f64) * (next - self.fractions[i])
    }

    /// The point at arc-length fraction `f` (taken modulo 1 on a closed curve).
    fn at(&self, f: f64) -> Point3 {
        let f = if self.closed {
            f.rem_euclid(1.0)
        } else {
            f.clamp(0.0, 1.0)
        };
        let i = self
            .fractions
            .partition_point(|&x| x <= f)
            .clamp(1, self.fractions.len() - 1);
        let (f0, f1) = (self.fractions[i - 1], self.fractions[i]);
        let t = if f1 > f0 { (f - f0) / (f1 - f0) } else { 0.0 };
        self.points[i - 1].lerp(self.points[i], t)
    }
}

/// The shift of `upper`'s arc-length fraction that brings its points nearest to `lower`'s
/// (least squares over equal fractions), as a loft aligns the starts of closed sections
/// before it pairs them: a grid of candidate shifts, then a finer grid about the best.
fn aligned_shift(lower: &ByArc, upper: &ByArc) -> f64 {
    const N: usize = 256;
    let cost = |d: f64| -> f64 {
        (0..N)
            .map(|j| {
                let f = j as f64 / N as f64;
                lower.at(f).distance(upper.at(f + d)).powi(2)
            })
            .sum()
    };
    let best = |candidates: &mut dyn Iterator<Item = f64>| -> f64 {
        candidates
            .map(|d| (d, cost(d)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0.0, |(d, _)| d)
    };
    let coarse = best(&mut (0..N).map(|j| j as f64 / N as f64));
    let step = 1.0 / (N * N) as f64;
    best(&mut (0..=2 * N).map(|j| coarse + (j as f64 - N as f64) * step)).rem_euclid(1.0)
}

/// The arc-length pairing of a plain loft: both curves walked from corresponding start points,
/// always advancing on the curve whose next sample is nearer in arc-length fraction. Open
/// curves start at their first points; a closed upper curve's start is shifted to the
/// fraction nearest the lower one's (`aligned_shift`), so a file that starts its closed
/// sections at different places does not give the loft a twist.
pub(super) fn arclength_path(lat: &Lattice, k: usize) -> StripPath {
    let (m, n) = (lat.count(k), lat.count(k + 1));
    let (lower, upper) = (ByArc::new(lat, k), ByArc::new(lat, k + 1));
    let closed = lat.closed();
    let shift = if closed { aligned_shift(&lower, &upper) } else { 0.0 };
    // each sample's fraction from its curve's aligned origin
    let fractions = |arc: &ByArc, k: usize, origin: f64| -> Vec<f64> {
        lat.samples[k]
            .iter()
            .map(|s| {
                let f = arc.fraction_of(s.u);
                if closed { (f - origin).rem_euclid(1.0) } else { f }
            })
            .collect()
    };
    let (fp, fq) = (fractions(&lower, k, 0.0), fractions(&upper, k + 1, shift));
    let first = |f: &[f64]| (0..f.len()).min_by(|&a, &b| f[a].total_cmp(&f[b])).unwrap_or(0);
    let (rows, cols) = if closed { (m, n) } else { (m - 1, n - 1) };
    // fraction of sample `idx` steps after `start`, increasing along the walk
    let frac = |f: &[f64], start: usize, idx: usize, count: usize| -> f64 {
        f[(start + idx) % count] + if closed && idx >= count { 1.0 } else { 0.0 }
    };
    let (s0p, s0q) = if closed { (first(&fp), first(&fq)) } else { (0, 0) };
    let (mut r, mut c) = (0, 0);
    let mut steps = Vec::with_capacity(rows + cols);
    while r < rows || c < cols {
        let step = if r == rows || (c < cols && frac(&fp, s0p, r + 1, m) > frac(&fq, s0q, c + 1, n)) {
            Step::B
        } else {
            Step::A
        };
        match step {
            Step::A => r += 1,
            Step::B => c += 1,
        }
        steps.push(step);
    }
    StripPath {
        start: (s0p, s0q),
        steps,
    }
}

/// Which correspondence to build.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Correspondence {
    /// Joint optimisation over all strips (the paper's method; default).
    Joint,
    /// Per-strip optimum with fixed, triangulation-independent tangent planes.
    Independent,
    /// Equal arc-length pairing (a plain loft).
    Arclength,
}

crate::geom::display_as_choice!(Correspondence);

/// An assembly scored with its own tangent planes.
#[derive(Clone, Debug)]
pub struct Scored {
    /// One path per strip.
    pub paths: Vec<StripPath>,
    /// N2 normals of this assembly, per curve and sample, both sides.
    pub normals: frames::Normals,
    /// The fan directions these normals come from.
    pub fans: frames::Fans,
    /// Σ over patches of |∫∫K dA| with those normals.
    pub energy: f64,
    /// Per strip.
    pub strip_energy: Vec<f64>,
    /// Per strip, |∫∫K dA| of each triangle of its path (in path order).
    pub tri_energy: Vec<Vec<f64>>,
    /// Inadmissible (folded) triangles used.
    pub folds: usize,
    /// The loft surface along this assembly's correspondence (`super::surface`), once it is
    /// the chosen one; without it the surface is the scoring patches'.
    pub surfaces: Option<std::sync::Arc<super::loft::Surfaces>>,
    /// With a loft surface, `paths` are its mesh's triangulation
    /// ([`super::loft::Surfaces::mesh_paths`]) and these the assembly's own.
    pub assembly: Option<Vec<StripPath>>,
}

impl Scored {
    /// The patch of triangle `t` of strip `k`: on the loft surface if this assembly has one,
    /// else the scoring patch with this assembly's tangent planes.
    pub fn patch<'a>(&'a self, lat: &'a Lattice, k: usize, t: Tri) -> super::patch::Patch<'a> {
        match &self.surfaces {
            Some(s) => lat.patch_on(k, t, s.triangle(lat, k, t)),
            None => lat.patch(k, t, &self.normals.above[k], &self.normals.below[k + 1]),
        }
    }

    /// Ordering of assemblies: fewer folds first, then lower energy.
    pub fn better_than(&self, other: &Scored) -> bool {
        self.folds < other.folds || (self.folds == other.folds && self.energy < other.energy * (1.0 - 1e-12))
    }
}

/// Score an assembly with the normals derived from it (the "true" energy).
pub(super) fn score(lat: &Lattice, paths: Vec<StripPath>, fallback: &frames::Normals, ok: &[Admissible]) -> Scored {
    // one representation per closed tiling, whatever produced it
    let paths: Vec<StripPath> = paths
        .into_iter()
        .enumerate()
        .map(|(k, p)| canonical(lat, k, p))
        .collect();
    let (fans, normals) = frames::from_assembly(lat, &paths, fallback);
    let tri_energy = (0..paths.len())
        .into_par_iter()
        .map(|k| triangle_energies(lat, k, &paths[k], &normals, None))
        .collect();
    Scored::new(paths, fans, normals, tri_energy, ok)
}

/// `prev` with strip `k`'s path replaced by `path`, rescored: only the fans of strip `k`,
/// the normals of curves `k` and `k + 1` and the energies of strips `k − 1 ..= k + 1` can
/// change, so only those are recomputed (the result equals [`score`] of the new paths).
fn rescore_strip(
    lat: &Lattice,
    prev: &Scored,
    k: usize,
    path: StripPath,
    fallback: &frames::Normals,
    ok: &[Admissible],
) -> Scored {
    let mut paths = prev.paths.clone();
    paths[k] = canonical(lat, k, path);
    let mut fans = prev.fans.clone();
    fans.set_strip(lat, k, &paths[k]);
    let mut normals = prev.normals.clone();
    normals.update_strip(lat, k, &fans, fallback);
    let near: Vec<usize> = (k.saturating_sub(1)..=(k + 1).min(paths.len() - 1)).collect();
    let fresh: Vec<(usize, Vec<f64>)> = near
        .par_iter()
        .map(|&s| (s, triangle_energies(lat, s, &paths[s], &normals, Some(prev))))
        .collect();
    let mut tri_energy = prev.tri_energy.clone();
    for (s, e) in fresh {
        tri_energy[s] = e;
    }
    Scored::new(paths, fans, normals, tri_energy, ok)
}

/// The one representation of a closed tiling ([`StripPath::canonical_closed`]); open paths
/// as they are.
fn canonical(lat: &Lattice, k: usize, p: StripPath) -> StripPath {
    if lat.closed() {
        p.canonical_closed(lat.count(k))
    } else {
        p
    }
}

/// |∫∫K dA| of each of strip `k`'s patches with `normals`. A triangle that `prev` scored in
/// the same strip with the same three corner normals keeps its value from there (the same
/// computation on the same inputs).
fn triangle_energies(
    lat: &Lattice,
    k: usize,
    path: &StripPath,
    normals: &frames::Normals,
    prev: Option<&Scored>,
) -> Vec<f64> {
    let known: std::collections::HashMap<Tri, f64> = prev
        .map(|p| {
            p.paths[k]
                .triangles()
                .into_iter()
                .zip(p.tri_energy[k].iter().copied())
                .collect()
        })
        .unwrap_or_default();
    path.triangles()
        .into_iter()
        .map(|t| {
            let now = lat.corner_normals(k, t, &normals.above[k], &normals.below[k + 1]);
            if let (Some(p), Some(&e)) = (prev, known.get(&t))
                && lat.corner_normals(k, t, &p.normals.above[k], &p.normals.below[k + 1]) == now
            {
                return e;
            }
            lat.gauss_bonnet(k, t, now).abs()
        })
        .collect()
}

impl Scored {
    fn new(
        paths: Vec<StripPath>,
        fans: frames::Fans,
        normals: frames::Normals,
        tri_energy: Vec<Vec<f64>>,
        ok: &[Admissible],
    ) -> Scored {
        let strip_energy: Vec<f64> = tri_energy.iter().map(|e| e.iter().sum()).collect();
        let folds = paths
            .iter()
            .enumerate()
            .map(|(k, p)| p.triangles().into_iter().filter(|t| !ok[k].get(*t)).count())
            .sum();
        Scored {
            energy: strip_energy.iter().sum(),
            strip_energy,
            tri_energy,
            paths,
            normals,
            fans,
            folds,
            surfaces: None,
            assembly: None,
        }
    }
}

/// [`independent`], taking strip `k`'s optimum from `known[k]` where it is given (a strip
/// whose samples, planes and admissibility are those of an earlier lattice's, whose optimum
/// it is).
pub(super) fn independent_reusing(
    lat: &Lattice,
    n1: &frames::Normals,
    ok: &[Admissible],
    known: &[Option<StripPath>],
) -> Vec<StripPath> {
    (0..lat.len() - 1)
        .map(|k| match known.get(k) {
            Some(Some(p)) => p.clone(),
            _ => dp(&StripCosts::new(lat, k, &n1.above[k], &n1.below[k + 1], &ok[k])).1,
        })
        .collect()
}

/// The local-ruling move for strip `k`: the exact DP, or, with `band = Some(w)` on an open
/// strip, the DP restricted to a band of half-width `w` around the current path, doubled while
/// the optimum runs along the band's edge. `cache` carries the strip's costs from one call
/// to the next.
#[allow(clippy::too_many_arguments)]
fn local_move(
    lat: &Lattice,
    k: usize,
    fan: &frames::Fans,
    fallback: &frames::Normals,
    ok: &Admissible,
    current: &StripPath,
    band: Option<usize>,
    cache: &mut Option<LocalCache>,
) -> StripPath {
    let (m, n) = (lat.count(k), lat.count(k + 1));
    let Some(mut w) = band.filter(|_| !lat.closed()) else {
        return dp(&StripCosts::local(lat, k, fan, fallback, ok, None, cache)).1;
    };
    loop {
        let b = Band::around(current, m, n, w);
        let (cost, path) = dp(&StripCosts::local(lat, k, fan, fallback, ok, Some(&b), cache));
        if cost.is_finite() && !b.touched_by(&path) || w >= n {
            return path;
        }
        w *= 2;
    }
}

/// Result of the joint descent.
#[derive(Clone, Debug)]
pub(super) struct JointResult {
    /// The final assembly.
    pub best: Scored,
    /// Sweeps made.
    pub sweeps: usize,
    /// Moves accepted.
    pub accepted: usize,
}

/// Block-coordinate descent from `start` (method.md §6 option 2). Sweeps forward then
/// backward until no strip improves or `max_sweeps` is reached.
pub(super) fn joint(
    lat: &Lattice,
    start: Scored,
    fallback: &frames::Normals,
    ok: &[Admissible],
    max_sweeps: usize,
    band: Option<usize>,
    dirty: Option<&[bool]>,
) -> JointResult {
    let mut cur = start;
    let strips = cur.paths.len();
    let (mut sweeps, mut accepted) = (0, 0);
    // a strip's optimum can only move when it or a neighbour changed since it was solved; a
    // start that is already a descent's result on all but the `dirty` strips solves those first
    let mut clock = 1usize;
    let mut changed_at: Vec<usize> = match dirty {
        Some(d) if d.len() == strips => d.iter().map(|&x| usize::from(x)).collect(),
        _ => vec![1usize; strips],
    };
    let mut solved_at = vec![0usize; strips];
    // each strip's last local-ruling costs, reused where the neighbouring fans did not change
    let mut local_cache: Vec<Option<LocalCache>> = vec![None; strips];
    while sweeps < max_sweeps {
        sweeps += 1;
        let mut improved = false;
        let order: Vec<usize> = if sweeps % 2 == 1 {
            (0..strips).collect()
        } else {
            (0..strips).rev().collect()
        };
        for k in order {
            let near = k.saturating_sub(1)..=(k + 1).min(strips - 1);
            if near.clone().all(|s| changed_at[s] <= solved_at[k]) {
                continue;
            }
            solved_at[k] = clock;
            // two moves per strip: the DP with the current tangent planes held fixed, and the
            // DP with local-ruling tangent planes coupled to the neighbours' current fans
            let fixed = dp(&StripCosts::new(
                lat,
                k,
                &cur.normals.above[k],
                &cur.normals.below[k + 1],
                &ok[k],
            ))
            .1;
            let fan = &cur.fans;
            let local = local_move(lat, k, fan, fallback, &ok[k], &cur.paths[k], band, &mut local_cache[k]);
            let mut best: Option<Scored> = None;
            for path in [fixed, local] {
                if path == cur.paths[k] || best.as_ref().is_some_and(|b| b.paths[k] == path) {
                    continue;
                }
                let cand = rescore_strip(lat, &cur, k, path, fallback, ok);
                if best.as_ref().is_none_or(|b| cand.better_than(b)) {
                    best = Some(cand);
                }
            }
            if let Some(cand) = best
                && cand.better_than(&cur)
            {
                cur = cand;
                accepted += 1;
                improved = true;
                clock += 1;
                changed_at[k] = clock;
            }
        }
        if !improved {
            break;
        }
    }
    JointResult {
        best: cur,
        sweeps,
        accepted,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_tiling_has_one_representation() {
        use Step::{A, B};
        // m = 4, n = 3: the fan at q0 split between the end and the start of the path
        let p = StripPath {
            start: (1, 0),
            steps: vec![A, B, A, B, B, A, A],
        };
        let q = StripPath {
            start: (3, 0),
            steps: vec![A, A, A, B, A, B, B],
        };
        let tris = |p: &StripPath| {
            let mut t: Vec<(u8, usize, usize)> =
                p.triangles().iter().map(|t| (t.step as u8, t.i % 4, t.j % 3)).collect();
            t.sort();
            t
        };
        assert_eq!(tris(&p), tris(&q), "the same triangles");
        let (cp, cq) = (p.clone().canonical_closed(4), q.clone().canonical_closed(4));
        assert_eq!(cp, cq);
        assert_eq!(tris(&cp), tris(&p));
        assert_eq!(cp.steps.last(), Some(&B));
    }

    #[test]
    fn band_holds_its_path_and_sees_its_edges() {
        let path = StripPath {
            start: (0, 0),
            steps: vec![Step::A, Step::B, Step::A, Step::B, Step::B, Step::A],
        };
        let (m, n) = (4, 4);
        let b = Band::around(&path, m, n, 1);
        for (i, j) in path.bridges() {
            assert!(b.contains(i, j));
        }
        assert!(!b.touched_by(&path), "the path is the band's centre");
        let tight = Band::around(&path, m, n, 0);
        let other = StripPath {
            start: (0, 0),
            steps: vec![Step::B, Step::B, Step::B, Step::A, Step::A, Step::A],
        };
        assert!(!other.bridges().iter().all(|&(i, j)| tight.contains(i, j)));
        assert!(Band::around(&other, m, n, 0).touched_by(&other) || n <= 1);
    }
}
