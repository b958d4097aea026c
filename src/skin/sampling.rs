//! Adaptive sampling of each contour (method.md §7): a greedy walk along a dense evaluation
//! of the smooth curve that places a sample before any of these limits would be exceeded:
//! - turning angle between samples ≤ `max_turn` (∫κ ds over the interval);
//! - chordal deviation ≤ `chord_tolerance`, bounded by `L·θ/4` for an interval of length L
//!   turning by θ (twice a circular arc's sagitta Lθ/8 ≈ κΔs²/8);
//! - spacing ≤ `max_spacing`.
//!
//! Feature points are always samples: the ends of open curves, corners and inflections
//! (where the binormal flips). Neighbouring open curves that turn alike along their normalised
//! arc length (scaled copies of a section, helices on one axis) then share their samples'
//! arc-length fractions, so that a developable's rulings between them end on samples
//! (`share_fractions`). Neighbouring curves are then refined until their sample counts
//! are within `max_ratio` of each other, so that the fans between them stay reasonable.
//! Closed curves start their walk at a canonical point (the input point with the smallest
//! coordinates), so that rotating a curve's start index does not change its samples.

use crate::geom::{Angle, Point3, Tolerance, Vec3};

use super::curve::SmoothCurve;

/// Limits of adaptive sampling. Lengths are tolerances relative to the model's size.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct SamplingOptions {
    /// Largest turning angle between consecutive samples.
    pub max_turn: Angle,
    /// Largest chordal deviation of the curve from a segment between samples.
    pub chord_tolerance: Tolerance,
    /// Largest spacing between samples (arc length).
    pub max_spacing: Tolerance,
    /// Smallest spacing between samples (arc length): a turn concentrated in less than this
    /// (a raw mesh cut's near-duplicate points, a kink) gets one sample, not a cluster of
    /// samples a few micrometres apart whose patches would be slivers with a contour edge
    /// thousands of times shorter than their bridges. Only the ends of an open curve may be
    /// closer.
    pub min_spacing: Tolerance,
    /// Smallest spacing on a curve whose neighbours do not turn alike, as this fraction of the
    /// distance to its nearest neighbour times the tangent's turn (radians) between the two
    /// samples. There the assembly fans several samples to one of the neighbour's, and a fan's
    /// triangle whose contour edge is much shorter than its bridges, with the tangent planes
    /// turning across it, turns inside out (`curvature::GaussImage::inversion`): its two long
    /// bridges, a hair apart at one end, bow apart by more than the hair.
    pub fan_spacing: f64,
    /// Fewest intervals on a curve.
    pub min_intervals: usize,
    /// Largest ratio of sample counts of neighbouring curves.
    pub max_ratio: f64,
    /// Dense evaluation steps per input segment.
    pub steps_per_segment: usize,
}

impl SamplingOptions {
    /// 10°, 0.1 % of the model size, 5 % of the model size, 0.025 % of the model size (a
    /// quarter of the chordal tolerance), fans ¼ of the strip width per radian of turning, 4
    /// intervals, ratio 3.
    pub const DEFAULT: SamplingOptions = SamplingOptions {
        max_turn: Angle::radians(10.0 * std::f64::consts::PI / 180.0),
        chord_tolerance: Tolerance { abs_mm: 0.0, rel: 1e-3 },
        max_spacing: Tolerance { abs_mm: 0.0, rel: 0.05 },
        min_spacing: Tolerance {
            abs_mm: 0.0,
            rel: 2.5e-4,
        },
        fan_spacing: 0.25,
        min_intervals: 4,
        max_ratio: 3.0,
        steps_per_segment: 16,
    };

    /// Halve (or scale by `f`) every length and angle limit: a finer sampling.
    pub fn refined(mut self, f: f64) -> Self {
        self.max_turn = self.max_turn * f;
        self.chord_tolerance.abs_mm *= f;
        self.chord_tolerance.rel *= f * f;
        self.max_spacing.abs_mm *= f;
        self.max_spacing.rel *= f;
        self.min_spacing.abs_mm *= f;
        self.min_spacing.rel *= f;
        self.fan_spacing *= f;
        self
    }
}

impl Default for SamplingOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A sample on a contour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Curve parameter.
    pub u: f64,
    /// Position, millimetres.
    pub p: Point3,
    /// Unit tangent (of the segment starting here, at a corner).
    pub t: Vec3,
    /// Is this a corner of the input?
    pub corner: bool,
}

struct Dense {
    u: f64,
    p: Point3,
    t: Vec3,
    s: f64,
    feature: bool,
}

fn dense(c: &SmoothCurve, steps: usize) -> Vec<Dense> {
    let pts = c.dense(steps);
    let n = c.segments();
    let mut out: Vec<Dense> = Vec::with_capacity(pts.len() + 1);
    let mut s = 0.0;
    for (k, (u, p)) in pts.iter().enumerate() {
        if k > 0 {
            s += p.distance(out[k - 1].p);
        }
        let node = (u.fract() == 0.0).then_some(*u as usize % c.points().len());
        let corner = node.is_some_and(|i| c.is_corner(i));
        out.push(Dense {
            u: *u,
            p: *p,
            t: c.tangent(*u, false),
            s,
            feature: corner,
        });
    }
    if c.is_closed() {
        // close the loop with the start again (parameter n)
        let p = out[0].p;
        s += p.distance(out.last().expect("non-empty").p);
        out.push(Dense {
            u: n as f64,
            p,
            t: out[0].t,
            s,
            feature: true,
        });
    } else {
        out[0].feature = true;
        out.last_mut().expect("non-empty").feature = true;
    }
    // inflections: the binormal t_k × t_{k+1} flips sign
    let mut prev_b: Option<Vec3> = None;
    for k in 1..out.len() {
        let b = out[k - 1].t.cross(out[k].t);
        if b.length() < 1e-9 {
            continue;
        }
        if let Some(pb) = prev_b
            && pb.dot(b) < 0.0
        {
            out[k - 1].feature = true;
        }
        prev_b = Some(b);
    }
    out
}

#[cfg(test)]
/// Sample one curve. `size` is the model size for the relative tolerances.
pub(super) fn sample_curve(c: &SmoothCurve, opts: &SamplingOptions, size: f64) -> Vec<Sample> {
    sample_walk(c, opts, size, 0.0).0
}

/// [`sample_curve`], with the dense walk it sampled as a [`Profile`]. `width` is the distance
/// to the nearest neighbouring curve for the fan spacing (0: no fan limit).
fn sample_walk(c: &SmoothCurve, opts: &SamplingOptions, size: f64, width: f64) -> (Vec<Sample>, Profile) {
    let mut d = dense(c, opts.steps_per_segment.max(2));
    if c.is_closed() {
        start_canonically(&mut d, c, opts.steps_per_segment.max(2));
    }
    let chord_tol = opts.chord_tolerance.at_size(size).max(1e-12);
    let max_sp = opts.max_spacing.at_size(size).max(1e-12);
    // turning between consecutive dense points, and its running sum, so that each test is O(1)
    let mut cum_turn = vec![0.0; d.len()];
    for m in 1..d.len() {
        cum_turn[m] = cum_turn[m - 1] + crate::geom::angle(d[m - 1].t, d[m].t);
    }
    let min_sp = opts.min_spacing.at_size(size).min(0.5 * max_sp);
    let corner_at = |k: usize| d[k].feature && is_node_corner(c, d[k].u);
    let mut chosen: Vec<usize> = vec![0];
    let mut last = 0usize;
    let mut k = 1;
    while k < d.len() {
        // An arc of length L whose tangent turns by θ in all lies within L·θ/4 of its chord
        // (a circular arc's sagitta is Lθ/8): a conservative, O(1) chordal-deviation test.
        let ok = |j: usize| -> bool {
            let len = d[j].s - d[last].s;
            let turn = cum_turn[j] - cum_turn[last];
            len <= max_sp && turn <= opts.max_turn.rad() && len * turn / 4.0 <= chord_tol
        };
        let far = |j: usize| {
            let fan = opts.fan_spacing * width * (cum_turn[j] - cum_turn[last]);
            d[j].s - d[last].s >= min_sp.max(fan.min(0.5 * max_sp))
        };
        if !ok(k) && k - 1 > last && far(k - 1) {
            last = k - 1;
            chosen.push(last);
            continue;
        }
        if d[k].feature {
            if far(k) || k == d.len() - 1 {
                last = k;
                chosen.push(k);
            } else if corner_at(k) && last != 0 && !corner_at(last) {
                // a corner just after a sample: the corner takes the sample's place
                last = k;
                *chosen.last_mut().expect("non-empty") = k;
            }
        }
        k += 1;
    }
    let end = d.len() - 1;
    if *chosen.last().expect("non-empty") != end {
        chosen.push(end);
    }
    // the end is exact: a sample just before it (not the start, not a corner) gives way
    if chosen.len() > 2 {
        let before = chosen[chosen.len() - 2];
        if d[end].s - d[before].s < min_sp && !corner_at(before) {
            chosen.remove(chosen.len() - 2);
        }
    }
    // enough intervals: split the longest until the minimum is reached
    let min_int = opts.min_intervals.max(if c.is_closed() { 3 } else { 1 });
    while chosen.len() - 1 < min_int {
        let Some(w) = (0..chosen.len() - 1)
            .max_by(|&a, &b| (d[chosen[a + 1]].s - d[chosen[a]].s).total_cmp(&(d[chosen[b + 1]].s - d[chosen[b]].s)))
        else {
            break;
        };
        let (a, b) = (chosen[w], chosen[w + 1]);
        if b - a < 2 {
            break;
        }
        chosen.insert(w + 1, (a + b) / 2);
    }
    if c.is_closed() {
        chosen.pop(); // the closing copy of the start
    }
    let samples = chosen
        .into_iter()
        .map(|k| Sample {
            u: d[k].u,
            p: d[k].p,
            t: d[k].t,
            corner: corner_at(k),
        })
        .collect();
    let profile = Profile {
        u: d.iter().map(|x| x.u).collect(),
        s: d.iter().map(|x| x.s).collect(),
        turn: cum_turn,
    };
    (samples, profile)
}

/// A closed curve's dense points (`steps` per segment, with the closing copy) rotated to
/// start at its smallest input point, lexicographically, so that the samples do not depend
/// on where the file starts the curve; the arc length counted from there.
fn start_canonically(d: &mut Vec<Dense>, c: &SmoothCurve, steps: usize) {
    let pts = c.points();
    let start = (0..pts.len())
        .min_by(|&a, &b| {
            let (p, q) = (pts[a].to_array(), pts[b].to_array());
            p[0].total_cmp(&q[0])
                .then(p[1].total_cmp(&q[1]))
                .then(p[2].total_cmp(&q[2]))
        })
        .unwrap_or(0);
    let k0 = start * steps;
    d.pop().expect("closed dense has a closing point");
    d.rotate_left(k0);
    // recompute arc length from the new start and append the closing copy
    let mut s = 0.0;
    for k in 0..d.len() {
        if k > 0 {
            s += d[k].p.distance(d[k - 1].p);
        }
        d[k].s = s;
    }
    let first = &d[0];
    let closing = Dense {
        u: first.u,
        p: first.p,
        t: first.t,
        s: s + first.p.distance(d[d.len() - 1].p),
        feature: true,
    };
    d[0].feature = true;
    d.push(closing);
}

fn is_node_corner(c: &SmoothCurve, u: f64) -> bool {
    u.fract() == 0.0 && c.is_corner(u as usize % c.points().len())
}

/// Per curve, the distance to its nearest neighbouring curve: the median over (at most 64 of)
/// its input points of the distance to each neighbour's polyline, the smaller of the two.
fn strip_widths(curves: &[SmoothCurve]) -> Vec<f64> {
    let polylines: Vec<Vec<(f64, Point3)>> = curves
        .iter()
        .map(|c| {
            let mut v: Vec<(f64, Point3)> = c.points().iter().map(|&p| (0.0, p)).collect();
            if c.is_closed() {
                v.push(v[0]);
            }
            v
        })
        .collect();
    (0..curves.len())
        .map(|k| {
            let pts = curves[k].points();
            let stride = pts.len().div_ceil(64).max(1);
            [k.wrapping_sub(1), k + 1]
                .into_iter()
                .filter(|&o| o < curves.len())
                .map(|o| {
                    let mut d: Vec<f64> = pts
                        .iter()
                        .step_by(stride)
                        .map(|&p| crate::geom::closest_on_polyline(&polylines[o], p).distance(p))
                        .collect();
                    d.sort_by(f64::total_cmp);
                    d[d.len() / 2]
                })
                .fold(f64::INFINITY, f64::min)
        })
        .map(|w| if w.is_finite() { w } else { 0.0 })
        .collect()
}

/// Insert samples in the longest intervals of `s` (by chord) until it has `target` samples.
pub(super) fn refine_to(c: &SmoothCurve, s: &mut Vec<Sample>, target: usize) {
    while s.len() < target {
        let n = s.len();
        let intervals = if c.is_closed() { n } else { n - 1 };
        let Some(w) = (0..intervals).max_by(|&a, &b| {
            let la = s[a].p.distance(s[(a + 1) % n].p);
            let lb = s[b].p.distance(s[(b + 1) % n].p);
            la.total_cmp(&lb).then(b.cmp(&a))
        }) else {
            return;
        };
        let (u0, mut u1) = (s[w].u, s[(w + 1) % n].u);
        if u1 <= u0 {
            u1 += c.segments() as f64; // wraps around a closed curve
        }
        let mut um = 0.5 * (u0 + u1);
        if um >= c.segments() as f64 && c.is_closed() {
            um -= c.segments() as f64;
        }
        let sample = Sample {
            u: um,
            p: c.point(um),
            t: c.tangent(um, false),
            corner: false,
        };
        s.insert(w + 1, sample);
    }
}

/// A curve's arc length and turning as functions of its parameter (the dense walk of
/// [`sample_curve`]), to map an open curve's samples to arc-length fractions and back.
struct Profile {
    u: Vec<f64>,
    s: Vec<f64>,
    turn: Vec<f64>,
}

impl Profile {
    fn length(&self) -> f64 {
        *self.s.last().expect("a dense walk is not empty")
    }

    /// Arc-length fraction of parameter `u` (linear between dense points).
    fn fraction_at(&self, u: f64) -> f64 {
        let (k, t) = locate(&self.u, u);
        (self.s[k - 1] + t * (self.s[k] - self.s[k - 1])) / self.length().max(f64::MIN_POSITIVE)
    }

    /// Parameter at arc-length fraction `f`, and the fraction of the whole turning there.
    fn at_fraction(&self, f: f64) -> (f64, f64) {
        let (k, t) = locate(&self.s, f.clamp(0.0, 1.0) * self.length());
        let total = *self.turn.last().expect("not empty");
        let turn = self.turn[k - 1] + t * (self.turn[k] - self.turn[k - 1]);
        (
            self.u[k - 1] + t * (self.u[k] - self.u[k - 1]),
            if total > 0.0 { turn / total } else { f },
        )
    }

    /// Do two curves turn alike along their normalised arc length (within `tol` of the whole
    /// turning at every one of `probes` fractions)? Then equal arc-length fractions are
    /// corresponding points: scaled copies of one section (a tapered wing, a cone cut by
    /// parallel planes), two helices on one axis with one pitch.
    fn turns_like(&self, other: &Profile, tol: f64, probes: usize) -> bool {
        (0..=probes).all(|i| {
            let f = i as f64 / probes as f64;
            (self.at_fraction(f).1 - other.at_fraction(f).1).abs() <= tol
        })
    }
}

/// The interval `k − 1 .. k` of the increasing `xs` holding `x`, and where in it (0..1).
fn locate(xs: &[f64], x: f64) -> (usize, f64) {
    let k = xs.partition_point(|v| *v <= x).clamp(1, xs.len() - 1);
    let (x0, x1) = (xs[k - 1], xs[k]);
    (
        k,
        if x1 > x0 {
            ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
        } else {
            0.0
        },
    )
}

/// Has the curve no interior corner?
fn is_smooth(c: &SmoothCurve) -> bool {
    (1..c.points().len() - 1).all(|k| !c.is_corner(k))
}

/// Chains of neighbouring open curves that turn alike ([`Profile::turns_like`]) share their
/// samples' arc-length fractions ([`share_chain`]), so that the rulings of a developable
/// between them find both ends on samples and the pairing is not bent by unequal counts.
/// Curves with interior corners keep their own samples. `profiles` are the curves' walks.
fn share_fractions(curves: &[SmoothCurve], profiles: &[Profile], all: &mut [Vec<Sample>]) {
    if curves.len() < 2 || curves[0].is_closed() {
        return; // a set's curves are all open or all closed
    }
    let smooth = is_smooth;
    let mut k = 0;
    while k < curves.len() {
        // the chain k..end of consecutive curves that all turn like its first (so that a long
        // run of slowly changing sections does not drift along one chain)
        let mut end = k + 1;
        while end < curves.len()
            && smooth(&curves[end - 1])
            && smooth(&curves[end])
            && profiles[k].turns_like(&profiles[end], SHARE_TURN_TOL, SHARE_PROBES)
        {
            end += 1;
        }
        if end - k >= 2 {
            share_chain(&curves[k..end], &profiles[k..end], &mut all[k..end]);
        }
        k = end;
    }
}

/// Give every curve of a chain of curves that turn alike the same arc-length fractions.
///
/// Every sample of the chain marks its fraction, with its local spacing h (to the nearer of its
/// neighbours on its own curve). Marks closer together than a quarter of the smaller spacing
/// form one cluster; the cluster's fraction is that of a curve's end if it holds one, else
/// the mean. Every curve then has exactly one sample per cluster, at that fraction: a sample
/// moves by at most a quarter of its spacing, and between the clusters the union of the
/// chain's samples is at least as fine as each curve's own. A chain whose union would exceed
/// [`SHARE_GROWTH`] times its finest curve's count keeps its own samples.
fn share_chain(curves: &[SmoothCurve], profiles: &[Profile], all: &mut [Vec<Sample>]) {
    let mut marks: Vec<(f64, f64)> = Vec::new();
    for (j, samples) in all.iter().enumerate() {
        let f: Vec<f64> = samples.iter().map(|x| profiles[j].fraction_at(x.u)).collect();
        for i in 0..f.len() {
            let before = if i > 0 { f[i] - f[i - 1] } else { f64::INFINITY };
            let after = if i + 1 < f.len() {
                f[i + 1] - f[i]
            } else {
                f64::INFINITY
            };
            marks.push((f[i], before.min(after)));
        }
    }
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut shared: Vec<f64> = Vec::new();
    let mut i = 0;
    while i < marks.len() {
        let (start, mut h, mut sum) = (marks[i].0, marks[i].1, marks[i].0);
        let mut j = i + 1;
        while j < marks.len() && marks[j].0 - start < SHARE_MERGE * h.min(marks[j].1) {
            h = h.min(marks[j].1);
            sum += marks[j].0;
            j += 1;
        }
        let cluster = &marks[i..j];
        let end = cluster.iter().map(|m| m.0).find(|f| *f <= 0.0 || *f >= 1.0);
        shared.push(end.unwrap_or(sum / cluster.len() as f64));
        i = j;
    }
    let finest = all.iter().map(Vec::len).max().unwrap_or(0);
    if shared.len() as f64 > SHARE_GROWTH * finest as f64 {
        return;
    }
    for (j, samples) in all.iter_mut().enumerate() {
        let c = &curves[j];
        // the ends stay exactly where they were (flags included): they are the curve's ends
        let (first, last) = (samples[0], samples[samples.len() - 1]);
        *samples = shared
            .iter()
            .map(|&f| match f {
                f if f <= 0.0 => first,
                f if f >= 1.0 => last,
                f => {
                    let u = profiles[j].at_fraction(f).0;
                    Sample {
                        u,
                        p: c.point(u),
                        t: c.tangent(u, false),
                        corner: false,
                    }
                }
            })
            .collect();
    }
}

/// Largest difference of normalised turning at which two curves count as turning alike.
const SHARE_TURN_TOL: f64 = 0.02;
/// Fractions at which the turning is compared.
const SHARE_PROBES: usize = 64;
/// Marks closer than this fraction of the local spacing are one shared sample.
const SHARE_MERGE: f64 = 0.25;
/// A chain shares its fractions only if that gives no curve more than this many times the
/// samples of the chain's finest: always for two curves, for a longer chain only where their
/// fractions mostly coincide (slowly changing sections whose fractions drift apart would
/// otherwise pile up samples).
const SHARE_GROWTH: f64 = 2.0;

/// Sample every curve, share the samples of neighbours that turn alike, and balance
/// neighbouring counts to within `max_ratio`.
pub(super) fn sample_all(curves: &[SmoothCurve], opts: &SamplingOptions, size: f64) -> Vec<Vec<Sample>> {
    use rayon::prelude::*;
    let (mut all, profiles): (Vec<Vec<Sample>>, Vec<Profile>) =
        curves.par_iter().map(|c| sample_walk(c, opts, size, 0.0)).unzip();
    // curves whose neighbour turns alike pair sample to sample (no fans): they keep the plain
    // walk; every other curve is walked again with the fan spacing of its strips' width
    let smooth = is_smooth;
    let alike = |k: usize| {
        !curves[k].is_closed()
            && smooth(&curves[k])
            && [k.wrapping_sub(1), k + 1].iter().any(|&o| {
                o < curves.len()
                    && smooth(&curves[o])
                    && profiles[k].turns_like(&profiles[o], SHARE_TURN_TOL, SHARE_PROBES)
            })
    };
    let widths = strip_widths(curves);
    let again: Vec<(usize, Vec<Sample>)> = (0..curves.len())
        .into_par_iter()
        .filter(|&k| !alike(k))
        .map(|k| (k, sample_walk(&curves[k], opts, size, widths[k]).0))
        .collect();
    for (k, s) in again {
        all[k] = s;
    }
    share_fractions(curves, &profiles, &mut all);
    for _ in 0..curves.len() * 4 {
        let mut changed = false;
        for k in 0..all.len().saturating_sub(1) {
            let (a, b) = (all[k].len(), all[k + 1].len());
            if (a as f64) * opts.max_ratio < b as f64 {
                let target = (b as f64 / opts.max_ratio).ceil() as usize;
                refine_to(&curves[k], &mut all[k], target);
                changed = true;
            } else if (b as f64) * opts.max_ratio < a as f64 {
                let target = (a as f64 / opts.max_ratio).ceil() as usize;
                refine_to(&curves[k + 1], &mut all[k + 1], target);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contour::synth;
    use std::f64::consts::FRAC_PI_4;

    fn smooth(set: &crate::contour::ContourSet) -> Vec<SmoothCurve> {
        set.curves.iter().map(|c| SmoothCurve::new(c, 0.5)).collect()
    }

    /// A curve that turns sharply where its neighbour does not (a rounded square of corner
    /// radius 0.5 mm, 25 mm above a circle: a raw cut's hook) gets at most one sample in each
    /// rounded corner, where without the fan limit it gets a cluster whose fans turn inside out;
    /// the circle, which turns gently, keeps its samples.
    #[test]
    fn a_sharp_turn_that_the_neighbour_lacks_is_not_fanned_into_slivers() {
        use std::f64::consts::{FRAC_PI_2, TAU};
        let circle: Vec<Point3> = (0..72)
            .map(|k| {
                let a = TAU * k as f64 / 72.0;
                Point3::new(60.0 * a.cos(), 60.0 * a.sin(), 0.0)
            })
            .collect();
        // a square of side 100 with corners rounded to 0.5 mm: straight sides every 5 mm, five
        // points on each quarter circle
        let (h, r) = (50.0, 0.5);
        let mut square = Vec::new();
        for side in 0..4 {
            let rot = |x: f64, y: f64| {
                let a = FRAC_PI_2 * side as f64;
                Point3::new(x * a.cos() - y * a.sin(), x * a.sin() + y * a.cos(), 25.0)
            };
            for k in 0..20 {
                square.push(rot(h, -h + r + (2.0 * (h - r)) * k as f64 / 20.0));
            }
            for k in 0..5 {
                let a = FRAC_PI_2 * k as f64 / 5.0;
                square.push(rot(h - r + r * a.cos(), h - r + r * a.sin()));
            }
        }
        let curves = [
            SmoothCurve::new(&synth::curve("circle".into(), true, circle), FRAC_PI_4),
            SmoothCurve::new(&synth::curve("square".into(), true, square), FRAC_PI_4),
        ];
        let size = 150.0;
        let in_corners = |s: &[Sample]| {
            s.iter()
                .filter(|x| x.p.to_vec().truncate().abs().min_element() > h - r - 1e-9)
                .count()
        };
        let plain = SamplingOptions {
            fan_spacing: 0.0,
            ..SamplingOptions::default()
        };
        let without = sample_all(&curves, &plain, size);
        let with = sample_all(&curves, &SamplingOptions::default(), size);
        eprintln!(
            "corner samples: {} without the fan limit, {} with; circle {}",
            in_corners(&without[1]),
            in_corners(&with[1]),
            with[0].len()
        );
        assert!(in_corners(&without[1]) >= 4 * 5, "{}", in_corners(&without[1]));
        assert!(in_corners(&with[1]) <= 4, "{}", in_corners(&with[1]));
        assert_eq!(with[0].len(), without[0].len());
    }

    /// A turn concentrated in a few micrometres (a mesh cut's near-duplicate points with a
    /// kink between them) gets one sample, not a cluster: no two samples are closer than the
    /// minimum spacing, and the curve's ends stay.
    #[test]
    fn a_kink_in_a_tiny_segment_gets_one_sample() {
        let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
        // a smooth arc of 10 mm segments, with a 0.01 mm step across it in the middle
        let mut pts: Vec<Point3> = (0..6).map(|k| p(10.0 * k as f64, 0.02 * (k * k) as f64)).collect();
        pts.push(p(50.0, 0.51));
        pts.extend((6..12).map(|k| p(10.0 * k as f64, 0.02 * (k * k) as f64)));
        let c = synth::curve("kink".into(), false, pts);
        let sc = SmoothCurve::new(&c, std::f64::consts::FRAC_PI_4);
        let opts = SamplingOptions::default();
        let size = 110.0;
        let s = sample_curve(&sc, &opts, size);
        let min_sp = opts.min_spacing.at_size(size);
        // consecutive samples are at least the minimum spacing apart (by chord, which is at
        // most their arc), but for the last interval
        for w in s.windows(2) {
            assert!(
                w[0].p.distance(w[1].p) >= min_sp * 0.999 || w[1].u == sc.segments() as f64,
                "{:?}",
                (w[0].u, w[1].u)
            );
        }
        assert_eq!((s[0].u, s[s.len() - 1].u), (0.0, sc.segments() as f64));
        // without the limit the kink draws a cluster
        let mut no_limit = opts;
        no_limit.min_spacing = Tolerance { abs_mm: 0.0, rel: 0.0 };
        let t = sample_curve(&sc, &no_limit, size);
        let closest = t
            .windows(2)
            .map(|w| w[0].p.distance(w[1].p))
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest < min_sp,
            "the test needs a cluster without the limit: {closest}"
        );
    }

    /// Two helices on one axis with one pitch (a tangent developable's curves) turn alike:
    /// they get the same count, at the same arc-length fractions, and every limit of each
    /// curve's own sampling still holds within the quarter-spacing a shared sample may move.
    #[test]
    fn curves_that_turn_alike_share_their_fractions() {
        let set = synth::helix_tangent_developable(100.0, 30.0, &[20.0, 80.0], 0.75, 40);
        let curves = smooth(&set);
        let opts = SamplingOptions::default();
        let size = 500.0;
        let own: Vec<usize> = curves.iter().map(|c| sample_curve(c, &opts, size).len()).collect();
        assert_ne!(own[0], own[1], "the test needs curves sampled differently on their own");
        let all = sample_all(&curves, &opts, size);
        assert_eq!(all[0].len(), all[1].len());
        assert!(all[0].len() >= own[0].max(own[1]));
        let profiles: Vec<Profile> = curves.iter().map(|c| sample_walk(c, &opts, size, 0.0).1).collect();
        for (a, b) in all[0].iter().zip(&all[1]) {
            let (fa, fb) = (profiles[0].fraction_at(a.u), profiles[1].fraction_at(b.u));
            assert!((fa - fb).abs() < 1e-9, "{fa} vs {fb}");
        }
        for (c, s) in curves.iter().zip(&all) {
            assert_eq!((s[0].u, s[s.len() - 1].u), (0.0, c.segments() as f64), "the ends stay");
            let max_gap = s.windows(2).map(|w| w[0].p.distance(w[1].p)).fold(0.0, f64::max);
            assert!(max_gap <= 1.25 * opts.max_spacing.at_size(size), "{max_gap}");
        }
    }

    /// Wigley stations do not turn alike (the bilge moves along them): each keeps its own.
    #[test]
    fn curves_that_turn_differently_keep_their_own_samples() {
        let set = synth::wigley(6000.0, 600.0, 375.0, 5, 13);
        let curves = smooth(&set);
        let opts = SamplingOptions::default();
        let (own, profiles): (Vec<Vec<Sample>>, Vec<Profile>) =
            curves.iter().map(|c| sample_walk(c, &opts, 6000.0, 0.0)).unzip();
        let mut shared = own.clone();
        share_fractions(&curves, &profiles, &mut shared);
        assert_eq!(own, shared);
    }
}
