//! Fairing of raw contours: a cubic B-spline fitted to a curve's points within a stated
//! tolerance, used as the contour instead of the curve through every point.
//!
//! Why: a contour cut from a triangle mesh (a body scan, an STL, the MakeHuman torso) is a
//! polygon whose vertices sit where the cutting plane crosses the mesh's edges. Each vertex
//! turns by the angle between two facets, so the curve through every point has its curvature
//! concentrated in spikes at the facet kinks. The adaptive sampling then clusters samples
//! there, the assembly fans them, and the G1 patches of those slivers crease far below the
//! mesh tolerance — the facets, not the body. A designer's offsets table or a CAD section
//! has no such noise, and is kept exactly.
//!
//! The fit (least squares with a small second-difference penalty: P. H. C. Eilers,
//! B. D. Marx, "Flexible smoothing with B-splines and penalties", Statistical Science 11(2),
//! 1996; parameter correction by re-projection: J. Hoschek, "Intrinsic parametrization for
//! approximation", CAGD 5, 1988) uses uniform knots in chord length, periodic for a closed
//! curve and clamped with its end points kept for an open one, and the fewest control points
//! that bring every input point within the tolerance of the curve.
//!
//! [`FairMode::Auto`] never fairs a curve whose format holds designs
//! ([`Provenance::Design`]: airfoil files, offsets tables): an airfoil's curvature changes
//! fast at the nose by design, which no score of the points tells from noise. Otherwise it
//! fairs a curve only when its points are noisy: when the discrete
//! curvature κᵢ = ±θᵢ/ℓᵢ (θᵢ the turn at point i, ℓᵢ the mean of its two segments, signed
//! about the curve's mean plane) jumps from point to point — its total variation
//! Σ|κᵢ₊₁ − κᵢ| is at least [`FairOptions::roughness`] times Σ|κᵢ| — on a curve of at least [`FairOptions::min_points`]
//! points that turns by at least [`FairOptions::min_turn`] in all. A section sampled from a
//! smooth design varies its curvature slowly (0.01–0.5 on the Series 60 and Wigley stations);
//! a mesh cut turns at each facet (0.9–1.9 on the MakeHuman torso and the DTC stations). A
//! nearly straight curve is left alone: its noise cannot cluster samples. Corners (a turn
//! above the corner angle between two segments longer than the tolerance) stay corners: a
//! chine is design, not noise.

use faer::Side;
use faer::prelude::*;
use faer::sparse::{SparseColMat, Triplet};

use crate::contour::{Curve, Provenance};
use crate::geom::{Angle, BSpline, Point3, SplineCurve, Tolerance, Vec3, basis_functions, find_span};

/// When contours are faired.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FairMode {
    /// Fair the curves whose points are noisy (see the module documentation).
    Auto,
    /// Fair every curve without a corner.
    Always,
    /// Keep every curve through all its points.
    Off,
}

/// Fairing limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FairOptions {
    /// When to fair.
    pub mode: FairMode,
    /// Largest distance of an input point from the faired curve.
    pub tolerance: Tolerance,
    /// Auto: fair when the discrete curvature's total variation is at least this many
    /// times its sum.
    pub roughness: f64,
    /// Auto: curves with fewer points are kept (a table's few stations carry no facet noise).
    pub min_points: usize,
    /// Auto: curves turning by less than this in all are kept.
    pub min_turn: Angle,
}

impl FairOptions {
    /// Auto; 0.2 % of the model size; roughness 0.8; 24 points; 30° of turning.
    pub const DEFAULT: FairOptions = FairOptions {
        mode: FairMode::Auto,
        tolerance: Tolerance { abs_mm: 0.0, rel: 2e-3 },
        roughness: 0.8,
        min_points: 24,
        min_turn: Angle::radians(std::f64::consts::FRAC_PI_6),
    };
}

/// A fairing tolerance outside (0, [`FairOptions::MAX_TOLERANCE`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("must be a fraction of the model size above 0 and below {max}, found {0}", max = FairOptions::MAX_TOLERANCE)]
pub struct BadTolerance(pub f64);

impl FairOptions {
    /// Largest fairing tolerance accepted, as a fraction of the model size.
    pub const MAX_TOLERANCE: f64 = 0.1;

    /// The default options with `mode` and a tolerance of `rel` times the model size, which
    /// must be above 0 and below [`FairOptions::MAX_TOLERANCE`].
    pub fn with(mode: FairMode, rel: f64) -> Result<FairOptions, BadTolerance> {
        if !(rel.is_finite() && rel > 0.0 && rel < Self::MAX_TOLERANCE) {
            return Err(BadTolerance(rel));
        }
        let mut o = FairOptions::DEFAULT;
        o.mode = mode;
        o.tolerance.rel = rel;
        Ok(o)
    }
}

impl Default for FairOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What fairing did to one curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fairing {
    /// Control points of the fitted B-spline.
    pub control_points: usize,
    /// Largest distance of an input point from the faired curve, mm.
    pub max_deviation: f64,
    /// The input's roughness (see the module documentation).
    pub roughness: f64,
}

/// Parameter corrections per fit.
const CORRECTIONS: usize = 3;
/// Second-difference penalty relative to the mean diagonal of BᵀB (regularises spans with
/// few points; small enough not to pull the curve off well-covered points).
const PENALTY: f64 = 1e-4;
/// Growth of the control-point count between attempts.
const GROWTH: f64 = 1.25;

/// A curve that was to be faired but that no B-spline fits within the tolerance (its noise is
/// coarser than the tolerance): it is kept through every point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unfitted {
    /// Its roughness.
    pub roughness: f64,
    /// The tolerance, mm.
    pub tolerance: f64,
}

/// What fairing did to one curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Kept through every point by the mode's rule.
    Kept,
    /// Faired.
    Faired(Fairing),
    /// To be faired, but no fit met the tolerance: kept through every point.
    Unfitted(Unfitted),
}

impl Outcome {
    /// What was done, if the curve was faired.
    pub fn faired(&self) -> Option<&Fairing> {
        match self {
            Outcome::Faired(f) => Some(f),
            _ => None,
        }
    }
}

/// The faired curve of `c` (its points at the B-spline's knots, the spline as its exact
/// definition) and what was done; `Ok(None)` when the mode's rule keeps `c` as it is, `Err`
/// when `c` was to be faired but no fit met the tolerance. `size` is the model size for the
/// relative tolerance; `corner_angle` (radians) is the contour corner limit: corners stay
/// corners (the spans between them are fitted apart and joined C0 there).
pub(super) fn fair(
    c: &Curve,
    opts: &FairOptions,
    size: f64,
    corner_angle: f64,
) -> Result<Option<(Curve, Fairing)>, Unfitted> {
    let n = c.points.len();
    let designed = c.provenance == Provenance::Design && opts.mode == FairMode::Auto;
    if opts.mode == FairMode::Off || designed || c.spline.is_some() || n < 4 {
        return Ok(None);
    }
    let tol = opts.tolerance.at_size(size);
    if tol.is_nan() || tol <= 0.0 {
        return Ok(None);
    }
    let corners = corners(&c.points, c.closed, corner_angle, tol);
    let (rough, turn) = roughness(&c.points, c.closed, &corners);
    if opts.mode == FairMode::Auto
        && (n < opts.min_points || turn < opts.min_turn.rad() || rough.is_nan() || rough < opts.roughness)
    {
        return Ok(None);
    }
    let unfitted = Unfitted {
        roughness: rough,
        tolerance: tol,
    };
    let fitted = if c.closed && corners.is_empty() {
        let (params, period) = chord_params(&c.points, true);
        fit_fewest(&c.points, true, &params, period, tol)
    } else {
        fit_spans(&c.points, c.closed, &corners, tol)
    };
    let (spline, _, dev, controls) = fitted.ok_or(unfitted)?;
    let faired = curve_at_knots(c, spline).ok_or(unfitted)?;
    Ok(Some((
        faired,
        Fairing {
            control_points: controls,
            max_deviation: dev,
            roughness: rough,
        },
    )))
}

/// The fit with the fewest control points whose points all lie within `tol`: the spline,
/// each point's parameter, the largest distance and the control-point count.
fn fit_fewest(
    points: &[Point3],
    closed: bool,
    params: &[f64],
    period: f64,
    tol: f64,
) -> Option<(BSpline, Vec<f64>, f64, usize)> {
    let n = points.len();
    let least = if closed { 6 } else { 4 };
    let most = ((3 * n) / 4).max(least);
    let mut count = least.max(n / 8);
    while count <= most {
        if let Some((spline, t, dev)) = fit(points, closed, params, period, count)
            && dev <= tol
        {
            return Some((spline, t, dev, count));
        }
        count = ((count as f64 * GROWTH).ceil() as usize).max(count + 1);
    }
    None
}

/// Open cubic fits of the spans between `corners` (and the ends of an open curve), joined
/// into one spline with a triple knot at each corner (C0 there, the corner point kept).
fn fit_spans(p: &[Point3], closed: bool, corners: &[usize], tol: f64) -> Option<(BSpline, Vec<f64>, f64, usize)> {
    let n = p.len();
    // breakpoints as unwrapped indices
    let mut breaks: Vec<usize> = if closed {
        let mut b = corners.to_vec();
        b.push(corners[0] + n);
        b
    } else {
        let mut b = vec![0];
        b.extend(corners.iter().copied());
        b.push(n - 1);
        b
    };
    breaks.dedup();
    let mut knots: Vec<f64> = Vec::new();
    let mut control: Vec<Point3> = Vec::new();
    let mut t = vec![0.0; n];
    let (mut offset, mut dev, mut controls) = (0.0, 0.0f64, 0);
    for w in breaks.windows(2) {
        let pts: Vec<Point3> = (w[0]..=w[1]).map(|i| p[i % n]).collect();
        let (params, len) = chord_params(&pts, false);
        let (sp, ts, d, count) = fit_fewest(&pts, false, &params, len, tol)?;
        dev = dev.max(d);
        controls += if control.is_empty() { count } else { count - 1 };
        for (k, &u) in ts.iter().enumerate() {
            let i = (w[0] + k) % n;
            if !(closed && k == ts.len() - 1) {
                t[i] = offset + u;
            }
        }
        let kn = sp.knots();
        if knots.is_empty() {
            knots.extend(kn[..kn.len() - 1].iter().map(|k| k + offset));
            control.extend_from_slice(sp.control_points());
        } else {
            // the previous span's end knot (×3 kept) is this span's start
            knots.extend(kn[4..kn.len() - 1].iter().map(|k| k + offset));
            control.extend_from_slice(&sp.control_points()[1..]);
        }
        offset += len;
    }
    knots.push(offset);
    if !closed {
        t[n - 1] = offset;
    }
    let spline = BSpline::new(3, knots, control, Vec::new()).ok()?;
    Some((spline, t, dev, controls))
}

/// The points where the polygon turns by more than `corner_angle` between two segments longer
/// than `min_len` (a turn between shorter ones is a raw cut's near-duplicate point).
fn corners(p: &[Point3], closed: bool, corner_angle: f64, min_len: f64) -> Vec<usize> {
    let n = p.len();
    let range = if closed { 0..n } else { 1..n - 1 };
    range
        .into_iter()
        .filter(|&i| {
            let (a, b) = (p[i] - p[(i + n - 1) % n], p[(i + 1) % n] - p[i]);
            a.length() > min_len && b.length() > min_len && a.angle_between(b) > corner_angle
        })
        .collect()
}

/// The polygon's roughness Σ|κᵢ₊₁ − κᵢ| / Σ|κᵢ| over its interior points (all points of a
/// closed one) but the corners, and its total turn Σθᵢ (radians). κᵢ is signed about the
/// polygon's mean plane (Newell's normal; of the polygon closed by its chord when open), so
/// that a zigzag counts as rough.
fn roughness(p: &[Point3], closed: bool, corners: &[usize]) -> (f64, f64) {
    let n = p.len();
    let mut normal = Vec3::ZERO;
    for i in 0..n {
        normal += p[i].0.cross(p[(i + 1) % n].0);
    }
    let range = if closed { 0..n } else { 1..n.saturating_sub(1) };
    let (mut kappa, mut turn) = (Vec::with_capacity(n), 0.0);
    for i in range.filter(|i| !corners.contains(i)) {
        let (a, b) = (p[i] - p[(i + n - 1) % n], p[(i + 1) % n] - p[i]);
        let l = 0.5 * (a.length() + b.length());
        let theta = a.angle_between(b);
        turn += theta;
        let sign = if a.cross(b).dot(normal) < 0.0 { -1.0 } else { 1.0 };
        kappa.push(if l > 0.0 { sign * theta / l } else { 0.0 });
    }
    let m = kappa.len();
    if m < 2 {
        return (0.0, turn);
    }
    let pairs = if closed { m } else { m - 1 };
    let tv: f64 = (0..pairs).map(|i| (kappa[(i + 1) % m] - kappa[i]).abs()).sum();
    let sum: f64 = kappa.iter().map(|k| k.abs()).sum();
    (if sum > 0.0 { tv / sum } else { 0.0 }, turn)
}

/// Chord-length parameters of the points and the parameter length (including the closing
/// chord of a closed curve).
fn chord_params(p: &[Point3], closed: bool) -> (Vec<f64>, f64) {
    let mut t = Vec::with_capacity(p.len());
    let mut s = 0.0;
    for (i, q) in p.iter().enumerate() {
        if i > 0 {
            s += q.distance(p[i - 1]);
        }
        t.push(s);
    }
    if closed {
        s += p[p.len() - 1].distance(p[0]);
    }
    (t, s)
}

/// The cubic B-spline with `count` control points on uniform knots over `[0, period]`:
/// periodic (its control polygon wrapped by 3) or clamped.
fn knots(closed: bool, period: f64, count: usize) -> Vec<f64> {
    if closed {
        let h = period / count as f64;
        (0..count + 7).map(|j| (j as f64 - 3.0) * h).collect()
    } else {
        let spans = count - 3;
        let mut k = vec![0.0; 4];
        k.extend((1..spans).map(|j| period * j as f64 / spans as f64));
        k.extend([period; 4]);
        k
    }
}

/// Least-squares fit of `count` control points to `points` at parameters `params`, then
/// [`CORRECTIONS`] rounds of re-projecting each point onto the curve and fitting again.
/// Returns the spline, the final parameters and the largest point-to-curve distance.
fn fit(points: &[Point3], closed: bool, params: &[f64], period: f64, count: usize) -> Option<(BSpline, Vec<f64>, f64)> {
    let kn = knots(closed, period, count);
    let total = if closed { count + 3 } else { count };
    let unknown = |j: usize| if closed { j % count } else { j };
    // a closed curve's parameters may run past its period after a correction
    let wrap = |u: f64| if closed { u.rem_euclid(period) } else { u };
    let mut t = params.to_vec();
    let mut spline = None;
    for round in 0..=CORRECTIONS {
        // the normal equations are banded (each point meets 4 control points, cyclically when
        // closed): a sparse Cholesky keeps memory and time linear in the control points
        let mut a: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(16 * points.len() + 9 * count + 2);
        let mut diag = 0.0;
        let mut rhs = Mat::<f64>::zeros(count, 3);
        for (q, &u) in points.iter().zip(&t) {
            let span = find_span(3, &kn, total, wrap(u));
            let b = basis_functions(3, &kn, span, wrap(u).clamp(kn[3], kn[total]));
            for r in 0..4 {
                let jr = unknown(span - 3 + r);
                for s in 0..4 {
                    let js = unknown(span - 3 + s);
                    a.push(Triplet::new(jr, js, b[r] * b[s]));
                    if jr == js {
                        diag += b[r] * b[s];
                    }
                }
                for d in 0..3 {
                    rhs[(jr, d)] += b[r] * q.0[d];
                }
            }
        }
        let mean_diag = diag / count as f64;
        let lambda = PENALTY * mean_diag;
        // second differences c_{j−1} − 2c_j + c_{j+1} (cyclic when closed)
        let rows = if closed { count } else { count - 2 };
        for r in 0..rows {
            let idx = [r % count, (r + 1) % count, (r + 2) % count];
            let w = [1.0, -2.0, 1.0];
            for x in 0..3 {
                for y in 0..3 {
                    a.push(Triplet::new(idx[x], idx[y], lambda * w[x] * w[y]));
                }
            }
        }
        if !closed {
            // the end points are kept: a stiff spring on the first and last control points
            let big = 1e8 * mean_diag.max(1.0);
            for (j, q) in [(0, points[0]), (count - 1, points[points.len() - 1])] {
                a.push(Triplet::new(j, j, big));
                for d in 0..3 {
                    rhs[(j, d)] += big * q.0[d];
                }
            }
        }
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(count, count, &a).ok()?;
        let llt = a.sp_cholesky(Side::Lower).ok()?;
        let mut c = rhs;
        llt.solve_in_place(c.as_mut());
        let mut control: Vec<Point3> = (0..count)
            .map(|j| Point3(Vec3::new(c[(j, 0)], c[(j, 1)], c[(j, 2)])))
            .collect();
        if closed {
            control.extend_from_within(..3);
        }
        if !control.iter().all(|p| p.is_finite()) {
            return None;
        }
        let sp = BSpline::new(3, kn.clone(), control, Vec::new()).ok()?;
        if round < CORRECTIONS {
            correct(&sp, points, &mut t, closed, period);
        }
        spline = Some(sp);
    }
    let sp = spline?;
    let dev = points
        .iter()
        .zip(&t)
        .map(|(q, &u)| sp.eval(wrap(u)).distance(*q))
        .fold(0.0, f64::max);
    Some((sp, t, dev))
}

/// One Newton step of each point's parameter towards its foot on the curve (Hoschek's
/// correction, with the spline's exact derivative), limited to a quarter of the distance to
/// the neighbouring parameters so that the order is kept. A closed curve's parameters stay
/// unwrapped (the first may go below 0); they are evaluated modulo the period.
fn correct(sp: &BSpline, points: &[Point3], t: &mut [f64], closed: bool, period: f64) {
    let Some(d1) = sp.derivative() else { return };
    let n = t.len();
    let old = t.to_vec();
    let wrap = |u: f64| if closed { u.rem_euclid(period) } else { u };
    for i in 0..n {
        let u = old[i];
        let prev = match (i > 0, closed) {
            (true, _) => old[i - 1],
            (false, true) => old[n - 1] - period,
            (false, false) => 0.0,
        };
        let next = match (i + 1 < n, closed) {
            (true, _) => old[i + 1],
            (false, true) => old[0] + period,
            (false, false) => period,
        };
        let d = d1.eval(wrap(u)).0;
        let l2 = d.length_squared();
        if l2 <= 0.0 || !l2.is_finite() {
            continue;
        }
        let step = (points[i] - sp.eval(wrap(u))).dot(d) / l2;
        let v = (u + step).clamp(u - 0.25 * (u - prev).max(0.0), u + 0.25 * (next - u).max(0.0));
        t[i] = if closed { v } else { v.clamp(0.0, period) };
    }
    if !closed {
        // the ends stay at the ends
        t[0] = 0.0;
        t[n - 1] = period;
    }
}

/// The contour of the fitted spline: its points at the distinct knots of its domain (a
/// closed curve's last one, which closes it, left out, and its points starting at the knot
/// nearest the input's first point), the spline with their parameters.
fn curve_at_knots(c: &Curve, spline: BSpline) -> Option<Curve> {
    let (a, b) = spline.domain();
    let mut params: Vec<f64> = Vec::new();
    for &k in spline.knots() {
        if k >= a && k <= b && params.last().is_none_or(|&l| k > l) {
            params.push(k);
        }
    }
    if c.closed {
        params.pop();
        // start where the input starts (a cut's position is given from the first point)
        let first = params
            .iter()
            .enumerate()
            .min_by(|a, b| {
                spline
                    .eval(*a.1)
                    .distance(c.points[0])
                    .total_cmp(&spline.eval(*b.1).distance(c.points[0]))
            })
            .map_or(0, |(i, _)| i);
        params.rotate_left(first);
    }
    let points: Vec<Point3> = params.iter().map(|&u| spline.eval(u)).collect();
    let n = points.len();
    let segs = if c.closed { n } else { n - 1 };
    if n < 2 || (0..segs).any(|i| points[i].distance(points[(i + 1) % n]) <= 0.0) {
        return None;
    }
    Some(Curve {
        name: c.name.clone(),
        closed: c.closed,
        points,
        spline: Some(SplineCurve { spline, params }),
        origin: c.origin.clone(),
        provenance: c.provenance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contour::synth;

    /// A circle of radius `r` through `n` points whose radius wobbles by `noise` (every
    /// third point out, the others in: facet-like noise).
    fn circle(n: usize, r: f64, noise: f64) -> Vec<Point3> {
        (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                let rr = r + noise * if i % 3 == 0 { 1.0 } else { -0.5 };
                Point3::new(rr * a.cos(), rr * a.sin(), 0.0)
            })
            .collect()
    }

    const SIZE: f64 = 800.0; // tolerance 1.6 mm

    #[test]
    fn a_noisy_closed_curve_is_faired_within_the_tolerance() {
        let c = synth::curve("c".into(), true, circle(90, 100.0, 0.3));
        let (f, info) = fair(&c, &FairOptions::default(), SIZE, 0.5).unwrap().expect("faired");
        assert!(info.max_deviation <= 1.6, "{info:?}");
        assert!(info.roughness >= 0.8, "{info:?}");
        assert!(info.control_points < 90, "{info:?}");
        // the faired curve is near the true circle (r = 100 − 0.3·0/… on average), far
        // smoother than the wobble: its radius stays within the wobble's band
        for p in &f.points {
            let r = (p.0.x * p.0.x + p.0.y * p.0.y).sqrt();
            assert!((r - 100.0).abs() < 0.35, "radius {r}");
        }
        let sc = f.spline.as_ref().unwrap();
        assert_eq!(sc.params.len(), f.points.len());
        for (u, p) in sc.params.iter().zip(&f.points) {
            assert!(sc.spline.eval(*u).distance(*p) < 1e-12);
        }
    }

    #[test]
    fn a_smooth_curve_is_kept_in_auto_and_faired_when_asked() {
        let c = synth::curve("c".into(), true, circle(90, 100.0, 0.0));
        assert_eq!(fair(&c, &FairOptions::default(), SIZE, 0.5), Ok(None));
        let always = FairOptions {
            mode: FairMode::Always,
            ..FairOptions::default()
        };
        let (_, info) = fair(&c, &always, SIZE, 0.5).unwrap().expect("faired");
        assert!(info.max_deviation <= 1.6 && info.roughness < 0.1, "{info:?}");
        let off = FairOptions {
            mode: FairMode::Off,
            ..FairOptions::default()
        };
        let noisy = synth::curve("c".into(), true, circle(90, 100.0, 0.3));
        assert_eq!(fair(&noisy, &off, SIZE, 0.5), Ok(None));
    }

    #[test]
    fn a_designed_curve_is_kept_in_auto_however_rough_and_faired_when_asked() {
        let mut c = synth::curve("c".into(), true, circle(90, 100.0, 0.3));
        c.provenance = Provenance::Design;
        assert_eq!(fair(&c, &FairOptions::default(), SIZE, 0.5), Ok(None));
        let always = FairOptions {
            mode: FairMode::Always,
            ..FairOptions::default()
        };
        assert!(fair(&c, &always, SIZE, 0.5).unwrap().is_some());
    }

    #[test]
    fn an_open_curve_keeps_its_ends_and_its_corner() {
        // a parabola with a ±0.2 mm zigzag and a 60° chine at x = 100
        let pts: Vec<Point3> = (0..41)
            .map(|i| {
                let x = i as f64 * 5.0;
                let chine = if x > 100.0 { (x - 100.0) * 1.7 } else { 0.0 };
                Point3::new(x, 0.002 * x * x + chine + if i % 2 == 0 { 0.2 } else { -0.2 }, 0.0)
            })
            .collect();
        let c = synth::curve("c".into(), false, pts.clone());
        let (f, info) = fair(&c, &FairOptions::default(), SIZE, 0.5).unwrap().expect("faired");
        assert!(info.max_deviation <= 1.6, "{info:?}");
        assert!(f.points[0].distance(pts[0]) < 1e-6);
        assert!(f.points.last().unwrap().distance(pts[40]) < 1e-6);
        assert!(
            f.points.iter().any(|p| p.distance(pts[20]) < 1e-6),
            "the corner point is kept"
        );
        // and it is still a corner of the smooth contour
        let sc = crate::skin::curve::SmoothCurve::new(&f, 0.5);
        assert_eq!((0..f.points.len()).filter(|&k| sc.is_corner(k)).count(), 1);
    }

    #[test]
    fn noise_coarser_than_the_tolerance_is_reported_not_faired() {
        // a 3 mm wobble cannot be fitted within 0.16 mm by fewer control points than points
        let c = synth::curve("c".into(), true, circle(90, 100.0, 3.0));
        let tight = FairOptions {
            tolerance: Tolerance { abs_mm: 0.0, rel: 2e-4 },
            ..FairOptions::default()
        };
        // (a corner limit above the wobble's 65° turns: no point is a corner)
        let e = fair(&c, &tight, SIZE, 1.5).unwrap_err();
        assert!(e.roughness >= 0.8 && (e.tolerance - 0.16).abs() < 1e-12, "{e:?}");
    }

    #[test]
    fn a_closed_curve_with_a_corner_starts_where_its_input_starts() {
        // a noisy circle with a notch (a sharp corner) at its 45th point; the input starts at 0
        let mut pts = circle(90, 100.0, 0.3);
        pts[45] = Point3::new(-80.0, 0.0, 0.0);
        let c = synth::curve("c".into(), true, pts.clone());
        let (f, _) = fair(&c, &FairOptions::default(), SIZE, 0.5).unwrap().expect("faired");
        assert!(f.points[0].distance(pts[0]) < 1.6, "{:?}", f.points[0]);
        assert!(
            f.points.iter().any(|p| p.distance(pts[45]) < 1e-6),
            "the corner is kept"
        );
        let sc = crate::skin::curve::SmoothCurve::new(&f, 0.5);
        assert!((0..f.points.len()).any(|k| sc.is_corner(k)));
        // the contour closes: its last segment runs back to its first point
        let n = sc.segments() as f64;
        assert!(sc.point(n).distance(f.points[0]) < 1e-9);
    }
}
