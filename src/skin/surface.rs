//! The skin's surface between the chosen rulings: a cubic Hermite loft along a continuous
//! correspondence.
//!
//! The assembly (`optimize`) chooses, per strip, which samples of the lower curve P join
//! which of the upper curve Q: a monotone lattice path, the discrete correspondence that
//! minimises the Gaussian curvature jointly over the strips. Its patches only score that
//! choice. The surface is built from the choice itself:
//!
//! - **A continuous correspondence.** A sample first sits at the middle of its fan of
//!   bridges along the path (an open strip's end samples at its first and last bridge, a
//!   crease bridge's samples at that bridge); its partner on the other curve is that curve's
//!   samples interpolated at the same place, so the pairs increase strictly on both curves.
//!   Each pair's free end then moves to where its ruling is developable, det(P′, Q′, Q − P)
//!   = 0, if such a place lies between its neighbours ([`to_rulings`]). The pairs are spaced
//!   by their normalised distance in the plane of the two curves' knot values, and two
//!   monotone C1 cubics (Fritsch–Carlson, [`Monotone`]) through them map a position `r` to
//!   each curve: `t = T_P(r)`, `u = T_Q(r)`, in the knot parameters in which the contours
//!   are C1. The ruling at `r` joins `P(T_P(r))` to `Q(T_Q(r))`.
//! - **A Hermite loft across the strip.** `S(r, s) = H0(s) P + H1(s) Q + H2(s) D_P + H3(s) D_Q`,
//!   with the cross derivatives `D` along one direction shared by the two strips that meet
//!   on a curve: the Bessel tangent (the derivative of the chord-length parabola) through
//!   the three points that the correspondences join there, scaled by each strip's own
//!   ruling length. Both strips' tangent planes on the curve are then spanned by the curve's
//!   tangent and that direction: G1 across the curve. On the first and last curve, and on
//!   crease curves, `D` is the ruling itself, so the surface is ruled there.
//!
//! Where the rulings are those of a developable surface (cones, cylinders, tangent
//! developables, a wing's conical panels), the three points are collinear and each `S(r, ·)`
//! is a straight ruling, exact at the pairs and interpolated between them. Elsewhere it is
//! the smooth surface of those rulings, without the wrinkles a patch interpolant puts
//! between them.
//!
//! The mesh's lattice triangles ([`Surfaces::mesh_paths`]) tile the (r, s) domain: a
//! triangle's corners sit at their samples' positions (s = 0 on P, 1 on Q), and any
//! strictly increasing positions keep a monotone path's triangles disjoint. A triangle maps
//! a point radially from its apex (the corner alone on its curve): the base point at edge
//! fraction `f` is the curve parameter interpolated linearly between the base's samples, as
//! on the patches' contour edges, so a contour edge is the same curve points from both
//! strips and the mesh stays watertight. In long fans that map is far from affine, which the
//! tessellation, the refinement and the check's lift inherit: the reason the loft is not yet
//! the default (docs/method.md).

use crate::geom::{Monotone, MonotoneError, Vec3};

use super::assembly::{Lattice, Step, StripPath, Tri};
use super::curve::SmoothCurve;
use super::loft::{OnStrip, StripMap, Surfaces};

/// Why an assembly has no loft surface.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// A strip's positions do not increase (a path that is not monotone).
    #[error("strip {strip}: its correspondence is not monotone ({source})")]
    NotMonotone {
        /// The strip.
        strip: usize,
        /// What the interpolant refused.
        source: MonotoneError,
    },
}

/// The sample positions of one side of a strip: `fans[x]` is the (first, last) position of
/// the bridges at sample `x0 + x`.
fn positions(fans: &[(usize, usize)], closed: bool, total: usize, forced: &[(usize, usize)]) -> Vec<f64> {
    let mut pos: Vec<f64> = fans.iter().map(|&(a, b)| 0.5 * (a + b) as f64).collect();
    let last = pos.len() - 1;
    if closed {
        // the first and last sample are one: its fan runs from the end of the path round to
        // the start
        let mid = 0.5 * (fans[last].0 as f64 - total as f64 + fans[0].1 as f64);
        pos[0] = mid;
        pos[last] = mid + total as f64;
    } else {
        pos[0] = 0.0;
        pos[last] = total as f64;
    }
    for &(x, q) in forced {
        pos[x] = q as f64;
        if closed && x == 0 {
            pos[last] = (q + total) as f64;
        }
        if closed && x == last {
            pos[0] = q as f64 - total as f64;
        }
    }
    pos
}

/// Which samples a pair of the correspondence joins (indices from the strip's first sample
/// on each curve).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Owner {
    /// A lower sample, its partner on the upper curve free.
    Lower(usize),
    /// An upper sample, its partner on the lower curve free.
    Upper(usize),
    /// A lower and an upper sample joined by a ruling both keep (an open strip's ends, a
    /// crease bridge, a bridge both samples' fans are centred on).
    Both(usize, usize),
}

/// One ruling of the correspondence: knot values on the lower and upper curve.
#[derive(Clone, Copy, Debug)]
struct Pair {
    owner: Owner,
    tau: f64,
    ups: f64,
}

/// Piecewise-linear interpolation of `ys` over increasing `xs` at `x`; with `period =
/// Some((px, py))` the data repeat shifted by the period (`xs`, `ys` then hold one lap and
/// its closing knot).
fn interp(xs: &[f64], ys: &[f64], x: f64, period: Option<(f64, f64)>) -> f64 {
    let (laps, (px, py)) = match period {
        Some((px, py)) => (((x - xs[0]) / px).floor(), (px, py)),
        None => (0.0, (0.0, 0.0)),
    };
    let xr = x - laps * px;
    let n = xs.len();
    let k = xs.partition_point(|&v| v <= xr).clamp(1, n - 1) - 1;
    let f = ((xr - xs[k]) / (xs[k + 1] - xs[k])).clamp(0.0, 1.0);
    ys[k] + f * (ys[k + 1] - ys[k]) + laps * py
}

/// Sweeps of [`to_rulings`] over a strip's pairs.
const RULING_SWEEPS: usize = 3;
/// Points at which a ruling's developability defect is tried across its bracket.
const RULING_TRIES: usize = 16;
/// The bracket of a pair's free end keeps this fraction of the gap to each neighbour.
const RULING_MARGIN: f64 = 0.05;

/// The developability defect of the ruling from `p` (curve tangent `tp`) to `q` (tangent
/// `tq`): `det(tp, tq, q − p)` over the product of the lengths, the sine-like quantity that
/// vanishes exactly when the tangent plane is the same along the ruling (a developable
/// ruling: do Carmo, *Differential Geometry of Curves and Surfaces*, §3-5).
fn defect(p: Vec3, tp: Vec3, q: Vec3, tq: Vec3) -> f64 {
    let c = q - p;
    let den = tp.length() * tq.length() * c.length();
    if den > 0.0 { tp.cross(tq).dot(c) / den } else { 0.0 }
}

/// A point of `curve` at knot value `tau` and its derivative there.
fn with_tangent(curve: &SmoothCurve, tau: f64) -> (Vec3, Vec3) {
    let d = curve.eval_knot(crate::geom::Dual::var_u(tau), f64::NAN);
    (d.val(), d.grad().0)
}

/// The root of `g` in `[lo, hi]` nearest `near`, by a scan of [`RULING_TRIES`] steps and
/// bisection of each sign change; None where `g` keeps its sign.
fn nearest_root(g: impl Fn(f64) -> f64, lo: f64, hi: f64, near: f64) -> Option<f64> {
    let mut best: Option<f64> = None;
    let mut prev = (lo, g(lo));
    for step in 1..=RULING_TRIES {
        let x = lo + (hi - lo) * step as f64 / RULING_TRIES as f64;
        let cur = (x, g(x));
        if prev.1 * cur.1 <= 0.0 {
            let (mut a, mut b) = (prev, cur);
            for _ in 0..50 {
                let mid = 0.5 * (a.0 + b.0);
                let gm = g(mid);
                if a.1 * gm <= 0.0 {
                    b = (mid, gm);
                } else {
                    a = (mid, gm);
                }
            }
            let root = 0.5 * (a.0 + b.0);
            if best.is_none_or(|r| (root - near).abs() < (r - near).abs()) {
                best = Some(root);
            }
        }
        prev = cur;
    }
    best
}

/// Move the free end of every pair to where its ruling is developable, if there is such a
/// place between its neighbours' (the root of [`defect`] nearest where it is). Where there
/// is none (a doubly curved surface has no developable rulings), the pair stays the
/// assembly's. `period` is the knot period of (lower, upper) on closed strips, whose last
/// pair is the first one lap on.
fn to_rulings(lower: &SmoothCurve, upper: &SmoothCurve, pairs: &mut [Pair], period: Option<(f64, f64)>) {
    let n = pairs.len();
    let count = if period.is_some() { n - 1 } else { n };
    for x in 0..count {
        let (prev, next) = match (x, period) {
            (0, Some((pt, pu))) => {
                let p = pairs[n - 2];
                (
                    Pair {
                        tau: p.tau - pt,
                        ups: p.ups - pu,
                        ..p
                    },
                    pairs[1],
                )
            }
            (0, None) => continue,
            _ if x + 1 == n => continue,
            _ => (pairs[x - 1], pairs[x + 1]),
        };
        let cur = pairs[x];
        // the root, on `free`, of the defect of the ruling from `fixed` at `at`, between the
        // neighbours' `lo` and `hi` (the defect is symmetric in its two ends)
        let solve = |fixed: &SmoothCurve, at: f64, free: &SmoothCurve, lo: f64, now: f64, hi: f64| {
            let (p, tp) = with_tangent(fixed, at);
            let g = |y: f64| {
                let (q, tq) = with_tangent(free, y);
                defect(p, tp, q, tq)
            };
            let (a, b) = (lo + RULING_MARGIN * (now - lo), hi - RULING_MARGIN * (hi - now));
            nearest_root(g, a, b, now)
        };
        match cur.owner {
            Owner::Lower(_) => {
                if let Some(u) = solve(lower, cur.tau, upper, prev.ups, cur.ups, next.ups) {
                    pairs[x].ups = u;
                }
            }
            Owner::Upper(_) => {
                if let Some(t) = solve(upper, cur.ups, lower, prev.tau, cur.tau, next.tau) {
                    pairs[x].tau = t;
                }
            }
            Owner::Both(..) => {}
        }
        if let (0, Some((pt, pu))) = (x, period) {
            pairs[n - 1].tau = pairs[0].tau + pt;
            pairs[n - 1].ups = pairs[0].ups + pu;
        }
    }
}

/// The place of every sample of strip `k` along its `path` ([`positions`]), lower and upper,
/// and the number of steps.
fn path_positions(lat: &Lattice, k: usize, path: &StripPath) -> (Vec<f64>, Vec<f64>, usize) {
    let closed = lat.closed();
    let bridges = path.bridges();
    let total = bridges.len() - 1;
    let (i0, j0) = path.start;
    let (i1, j1) = bridges[total];
    let mut lower = vec![(usize::MAX, 0usize); i1 - i0 + 1];
    let mut upper = vec![(usize::MAX, 0usize); j1 - j0 + 1];
    let (mut fl, mut fu) = (Vec::new(), Vec::new());
    for (q, &(i, j)) in bridges.iter().enumerate() {
        let (a, b) = (&mut lower[i - i0], &mut upper[j - j0]);
        a.0 = a.0.min(q);
        a.1 = a.1.max(q);
        b.0 = b.0.min(q);
        b.1 = b.1.max(q);
        if lat.is_crease_bridge(k, i, j) {
            fl.push((i - i0, q));
            fu.push((j - j0, q));
        }
    }
    (
        positions(&lower, closed, total, &fl),
        positions(&upper, closed, total, &fu),
        total,
    )
}

/// The position of every sample (`counts` lower and upper, a closed strip's last the first
/// a lap on) from the `pairs` at positions `r`, each with the `laps` its samples were moved
/// by.
fn sample_places(
    pairs: &[Pair],
    laps: &[[i64; 2]],
    r: &[f64],
    counts: (usize, usize),
    closed: bool,
) -> (Vec<f64>, Vec<f64>) {
    let span = r[r.len() - 1];
    let (nl, nu) = if closed { (counts.0 - 1, counts.1 - 1) } else { counts };
    let (rho, sigma) = (counts.0, counts.1);
    let mut rho_r = vec![f64::NAN; rho];
    let mut sigma_r = vec![f64::NAN; sigma];
    // a sample moved back a lap sits a lap on in the strip's own indices
    let put = |v: &mut Vec<f64>, x: usize, lap: i64, n: usize, at: f64| {
        let index = x as i64 - lap * n as i64;
        if (0..v.len() as i64).contains(&index) {
            v[index as usize] = at;
        }
    };
    for ((x, p), l) in pairs.iter().enumerate().zip(laps) {
        let shift = |lap: i64| r[x] - lap as f64 * span;
        match p.owner {
            Owner::Lower(a) => put(&mut rho_r, a, 0, nl, shift(l[0])),
            Owner::Upper(b) => put(&mut sigma_r, b, 0, nu, shift(l[1])),
            Owner::Both(a, b) => {
                put(&mut rho_r, a, 0, nl, shift(l[0]));
                put(&mut sigma_r, b, 0, nu, shift(l[1]));
            }
        }
    }
    if closed {
        // the closing sample is the first one a lap on
        for v in [&mut rho_r, &mut sigma_r] {
            let n = v.len() - 1;
            if v[n].is_nan() {
                v[n] = v[0] + span;
            }
            if v[0].is_nan() {
                v[0] = v[n] - span;
            }
        }
    }
    (rho_r, sigma_r)
}

impl StripMap {
    /// The correspondence of strip `k` from the assembly's `path`.
    ///
    /// Each sample first sits at the middle of its fan of bridges along the path (see
    /// [`positions`]); its partner on the other curve is the piecewise-linear interpolation
    /// of that curve's samples at the same place, and a lower and an upper sample at the same
    /// place share one pair. [`to_rulings`] then moves each free partner to where its ruling is
    /// developable, and the pairs are spaced by their normalised distance in the (lower,
    /// upper) knot plane, so that neither map is steep where the other is flat.
    fn new(lat: &Lattice, k: usize, path: &StripPath) -> Result<StripMap, MonotoneError> {
        let closed = lat.closed();
        let (rho, sigma, total) = path_positions(lat, k, path);
        let (i0, j0) = path.start;
        let (i1, j1) = (i0 + rho.len() - 1, j0 + sigma.len() - 1);
        let (cl, cu) = (&lat.curves[k], &lat.curves[k + 1]);
        let tl: Vec<f64> = (i0..=i1).map(|i| cl.knot(lat.u(k, i))).collect();
        let tu: Vec<f64> = (j0..=j1).map(|j| cu.knot(lat.u(k + 1, j))).collect();
        let knot_period = closed.then(|| (cl.knot_length(), cu.knot_length()));
        let lap = |c: Option<(f64, f64)>, pick: fn((f64, f64)) -> f64| c.map(|p| (total as f64, pick(p)));
        let (pl, pu) = (lap(knot_period, |p| p.0), lap(knot_period, |p| p.1));
        // every sample's place along the path (one lap of a closed strip, each sample once,
        // with the lap it was moved by), a lower and an upper sample at one place paired
        let (nl, nu) = if closed {
            (rho.len() - 1, sigma.len() - 1)
        } else {
            (rho.len(), sigma.len())
        };
        let base = rho[0].min(sigma[0]);
        let wrap = |p: f64| -> (f64, i64) {
            if closed && p >= base + total as f64 {
                (p - total as f64, -1)
            } else {
                (p, 0)
            }
        };
        let mut events: Vec<(f64, i64, Owner)> = (0..nl)
            .map(|x| {
                let (p, l) = wrap(rho[x]);
                (p, l, Owner::Lower(x))
            })
            .chain((0..nu).map(|y| {
                let (p, l) = wrap(sigma[y]);
                (p, l, Owner::Upper(y))
            }))
            .collect();
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        if closed {
            let (p, l, o) = events[0];
            events.push((p + total as f64, l + 1, o));
        }
        let (kl, ku) = knot_period.unwrap_or((0.0, 0.0));
        let mut pairs: Vec<(f64, Pair, [i64; 2])> = Vec::with_capacity(events.len());
        for (at, lap, owner) in events {
            let (pair, laps) = match owner {
                Owner::Lower(x) => (
                    Pair {
                        owner,
                        tau: tl[x] + lap as f64 * kl,
                        ups: interp(&sigma, &tu, at, pu),
                    },
                    [lap, 0],
                ),
                Owner::Upper(y) => (
                    Pair {
                        owner,
                        tau: interp(&rho, &tl, at, pl),
                        ups: tu[y] + lap as f64 * ku,
                    },
                    [0, lap],
                ),
                Owner::Both(..) => unreachable!("events are single samples"),
            };
            match pairs.last_mut() {
                Some((p, last, l)) if (at - *p).abs() <= 1e-9 => {
                    let merged = match (last.owner, owner) {
                        (Owner::Lower(x), Owner::Upper(y)) => Some((x, y, [l[0], laps[1]])),
                        (Owner::Upper(y), Owner::Lower(x)) => Some((x, y, [laps[0], l[1]])),
                        _ => None,
                    };
                    if let Some((x, y, ll)) = merged {
                        *last = Pair {
                            owner: Owner::Both(x, y),
                            tau: tl[x] + ll[0] as f64 * kl,
                            ups: tu[y] + ll[1] as f64 * ku,
                        };
                        *l = ll;
                    }
                }
                _ => pairs.push((at, pair, laps)),
            }
        }
        let laps: Vec<[i64; 2]> = pairs.iter().map(|p| p.2).collect();
        let pairs: Vec<(f64, Pair)> = pairs.into_iter().map(|(a, p, _)| (a, p)).collect();
        let mut pairs: Vec<Pair> = pairs.into_iter().map(|(_, p)| p).collect();
        for _ in 0..RULING_SWEEPS {
            to_rulings(cl, cu, &mut pairs, knot_period);
        }
        // positions: the pairs' normalised distance in the knot plane, one unit per pair on
        // average
        let (st, su) = (
            (tl[tl.len() - 1] - tl[0]).max(f64::MIN_POSITIVE),
            (tu[tu.len() - 1] - tu[0]).max(f64::MIN_POSITIVE),
        );
        let mut r = vec![0.0];
        for w in pairs.windows(2) {
            let d = ((w[1].tau - w[0].tau) / st).hypot((w[1].ups - w[0].ups) / su);
            r.push(r[r.len() - 1] + d * pairs.len() as f64);
        }
        let span = r[r.len() - 1];
        let period = |p: Option<(f64, f64)>, pick: fn((f64, f64)) -> f64| p.map(|p| (span, pick(p)));
        let (rho_r, sigma_r) = sample_places(&pairs, &laps, &r, (rho.len(), sigma.len()), closed);
        let taus: Vec<f64> = pairs.iter().map(|p| p.tau).collect();
        let ups: Vec<f64> = pairs.iter().map(|p| p.ups).collect();
        Ok(StripMap {
            lower: Monotone::new(r.clone(), taus, period(knot_period, |p| p.0))?,
            upper: Monotone::new(r, ups, period(knot_period, |p| p.1))?,
            i0,
            rho: rho_r,
            j0,
            sigma: sigma_r,
        })
    }
}

impl Surfaces {
    /// The surfaces of `paths` on `lat`.
    pub fn new(lat: &Lattice, paths: &[StripPath]) -> Result<Surfaces, SurfaceError> {
        let strips = paths
            .iter()
            .enumerate()
            .map(|(k, p)| StripMap::new(lat, k, p).map_err(|source| SurfaceError::NotMonotone { strip: k, source }))
            .collect::<Result<Vec<_>, _>>()?;
        let n = lat.len();
        let smooth = (0..n).map(|c| c > 0 && c + 1 < n && !lat.creases[c]).collect();
        Ok(Surfaces { strips, smooth })
    }

    /// The mesh's triangulation of each strip: its two curves' samples merged by position,
    /// so that every bridge lies close to a ruling (the DP's own paths have fans, whose
    /// bridges cross many rulings and make long curved triangles on the loft). The surface
    /// is the same whichever triangulation covers it; a crease bridge (equal positions) is
    /// kept, since a tie advances the lower curve first.
    pub fn mesh_paths(&self, paths: &[StripPath]) -> Vec<StripPath> {
        self.strips
            .iter()
            .zip(paths)
            .map(|(m, p)| {
                let (mut i, mut j) = p.start;
                let (i1, j1) = (m.i0 + m.rho.len() - 1, m.j0 + m.sigma.len() - 1);
                let mut steps = Vec::with_capacity(p.steps.len());
                while i < i1 || j < j1 {
                    let a = j >= j1 || (i < i1 && m.rho(i + 1) <= m.sigma(j + 1));
                    if a {
                        steps.push(Step::A);
                        i += 1;
                    } else {
                        steps.push(Step::B);
                        j += 1;
                    }
                }
                StripPath { start: p.start, steps }
            })
            .collect()
    }

    /// Triangle `t` of strip `k` on this surface.
    pub fn triangle<'a>(&'a self, lat: &'a Lattice, k: usize, t: Tri) -> OnStrip<'a> {
        let m = &self.strips[k];
        let (apex, base) = match t.step {
            Step::A => (m.sigma(t.j), [m.rho(t.i), m.rho(t.i + 1)]),
            Step::B => (m.rho(t.i), [m.sigma(t.j + 1), m.sigma(t.j)]),
        };
        let params = match t.step {
            Step::A => [lat.u(k, t.i), lat.u(k, t.i + 1)],
            Step::B => [lat.u(k + 1, t.j + 1), lat.u(k + 1, t.j)],
        };
        let hi = apex.max(base[0]).max(base[1]);
        OnStrip {
            surfaces: self,
            curves: &lat.curves,
            k,
            apex_upper: t.step == Step::A,
            apex,
            params,
            hi: (m.lower.eval(hi), m.upper.eval(hi)),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::contour::{ContourSet, synth};
    use crate::geom::Point3;
    use crate::skin::{Skin, SkinOptions, SurfaceKind, skin};

    fn lofted(set: &ContourSet) -> Skin {
        skin(set, &SkinOptions::default().with_surface(SurfaceKind::Loft)).expect("skins")
    }

    /// The relative radial misfit of `p` from the elliptic cone x²/a² + y²/b² = s², with the
    /// scale s = 1 − (1 − taper) z / height of [`synth::elliptic_cone`].
    fn off_cone(p: Point3, a: f64, b: f64, height: f64, taper: f64) -> f64 {
        let scale = 1.0 - (1.0 - taper) * p.0.z / height;
        ((p.0.x / a).powi(2) + (p.0.y / b).powi(2)).sqrt() / scale - 1.0
    }

    /// On a cone sampled differently at each level, with rotated starts, the loft follows
    /// the cone's own rulings: inside the strips it lies on the cone to the sections'
    /// interpolation error, and its ∫∫|K| is below the scoring patches'.
    #[test]
    fn the_loft_of_a_cone_lies_on_the_cone() {
        let (a, b, height, taper) = (300.0, 200.0, 400.0, 0.6);
        let set = synth::elliptic_cone(a, b, height, taper, 3, &[40, 31, 52], 0.3);
        let s = lofted(&set);
        let lat = &s.lattice;
        let mut worst: f64 = 0.0;
        for (k, path) in s.chosen.paths.iter().enumerate() {
            for t in path.triangles() {
                let p = s.chosen.patch(lat, k, t);
                for (u, v) in [(0.2, 0.2), (0.5, 0.3), (0.1, 0.8), (0.33, 0.33)] {
                    worst = worst.max(off_cone(p.point(u, v), a, b, height, taper).abs());
                }
            }
        }
        let patches = skin(&set, &SkinOptions::default()).unwrap();
        println!(
            "misfit {worst:e}; ∫∫|K| loft {:e}, patches {:e}",
            s.total_abs_curvature, patches.total_abs_curvature
        );
        assert!(worst < 1e-3, "{worst}");
        assert!(s.total_abs_curvature < patches.total_abs_curvature);
    }

    /// G1 by construction: across every bridge (one smooth surface per strip) and across
    /// every interior curve (one cross direction on both sides), on closed and open,
    /// developable and doubly curved sections; and the contours are interpolated exactly.
    #[test]
    fn the_loft_is_g1_and_interpolates() {
        let sets = [
            synth::elliptic_cone(300.0, 200.0, 400.0, 0.6, 4, &[40, 31, 52], 0.3),
            synth::sphere_zone(500.0, &[-0.6, -0.2, 0.3, 0.7], 36),
            synth::wigley(2000.0, 300.0, 150.0, 7, 17),
        ];
        for set in &sets {
            let s = lofted(set);
            assert!(
                s.g1_max_normal_jump < 1e-9,
                "{}: G1 {:e}",
                set.name,
                s.g1_max_normal_jump
            );
            assert!(
                s.interpolation_max_error < 1e-9 * s.size,
                "{}: interpolation {:e}",
                set.name,
                s.interpolation_max_error
            );
            assert!(s.chosen.surfaces.is_some() && s.chosen.assembly.is_some());
        }
    }
}
