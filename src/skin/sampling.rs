//! Adaptive sampling of each contour (method.md §7): a greedy walk along a dense evaluation
//! of the smooth curve that places a sample before any of these limits would be exceeded:
//! - turning angle between samples ≤ `max_turn` (∫κ ds over the interval);
//! - chordal deviation ≤ `chord_tolerance`, bounded by `L·θ/4` for an interval of length L
//!   turning by θ (twice a circular arc's sagitta Lθ/8 ≈ κΔs²/8);
//! - spacing ≤ `max_spacing`.
//!
//! Feature points are always samples: the ends of open curves, corners and inflections
//! (where the binormal flips). Neighbouring curves are then refined until their sample counts
//! are within `max_ratio` of each other, so that the fans between them stay reasonable.
//! Closed curves start their walk at a canonical point (the input point with the smallest
//! coordinates), so that rotating a curve's start index does not change its samples.

use crate::geom::{Point3, Tolerance, Vec3};

use super::curve::SmoothCurve;

/// Limits of adaptive sampling. Lengths are tolerances relative to the model's size.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct SamplingOptions {
    /// Largest turning angle between consecutive samples, radians.
    pub max_turn: f64,
    /// Largest chordal deviation of the curve from a segment between samples.
    pub chord_tolerance: Tolerance,
    /// Largest spacing between samples (arc length).
    pub max_spacing: Tolerance,
    /// Fewest intervals on a curve.
    pub min_intervals: usize,
    /// Largest ratio of sample counts of neighbouring curves.
    pub max_ratio: f64,
    /// Dense evaluation steps per input segment.
    pub steps_per_segment: usize,
}

impl SamplingOptions {
    /// 10°, 0.1 % of the model size, 5 % of the model size, 4 intervals, ratio 3.
    pub const DEFAULT: SamplingOptions = SamplingOptions {
        max_turn: 10.0 * std::f64::consts::PI / 180.0,
        chord_tolerance: Tolerance { abs_mm: 0.0, rel: 1e-3 },
        max_spacing: Tolerance { abs_mm: 0.0, rel: 0.05 },
        min_intervals: 4,
        max_ratio: 3.0,
        steps_per_segment: 16,
    };

    /// Halve (or scale by `f`) every length and angle limit: a finer sampling.
    pub fn refined(mut self, f: f64) -> Self {
        self.max_turn *= f;
        self.chord_tolerance.abs_mm *= f;
        self.chord_tolerance.rel *= f * f;
        self.max_spacing.abs_mm *= f;
        self.max_spacing.rel *= f;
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

/// Sample one curve. `size` is the model size for the relative tolerances.
pub fn sample_curve(c: &SmoothCurve, opts: &SamplingOptions, size: f64) -> Vec<Sample> {
    let mut d = dense(c, opts.steps_per_segment.max(2));
    if c.is_closed() {
        // canonical start: the smallest input point, lexicographically
        let pts = c.points();
        let start = (0..pts.len())
            .min_by(|&a, &b| {
                let (p, q) = (pts[a].to_array(), pts[b].to_array());
                p[0].total_cmp(&q[0])
                    .then(p[1].total_cmp(&q[1]))
                    .then(p[2].total_cmp(&q[2]))
            })
            .unwrap_or(0);
        let k0 = start * opts.steps_per_segment.max(2);
        let last = d.pop().expect("closed dense has a closing point");
        let _ = last;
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
    let chord_tol = opts.chord_tolerance.at_size(size).max(1e-12);
    let max_sp = opts.max_spacing.at_size(size).max(1e-12);
    let total = d.last().map(|x| x.s).unwrap_or(0.0);
    // turning between consecutive dense points, and its running sum, so that each test is O(1)
    let mut cum_turn = vec![0.0; d.len()];
    for m in 1..d.len() {
        cum_turn[m] = cum_turn[m - 1] + crate::geom::angle(d[m - 1].t, d[m].t);
    }
    let mut chosen: Vec<usize> = vec![0];
    let mut last = 0usize;
    let mut k = 1;
    while k < d.len() {
        // An arc of length L whose tangent turns by θ in all lies within L·θ/4 of its chord
        // (a circular arc's sagitta is Lθ/8): a conservative, O(1) chordal-deviation test.
        let ok = |j: usize| -> bool {
            let len = d[j].s - d[last].s;
            let turn = cum_turn[j] - cum_turn[last];
            len <= max_sp && turn <= opts.max_turn && len * turn / 4.0 <= chord_tol
        };
        if !ok(k) && k - 1 > last {
            last = k - 1;
            chosen.push(last);
            continue;
        }
        if d[k].feature {
            last = k;
            chosen.push(k);
        }
        k += 1;
    }
    if *chosen.last().expect("non-empty") != d.len() - 1 {
        chosen.push(d.len() - 1);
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
    let _ = total;
    if c.is_closed() {
        chosen.pop(); // the closing copy of the start
    }
    chosen
        .into_iter()
        .map(|k| Sample {
            u: d[k].u,
            p: d[k].p,
            t: d[k].t,
            corner: d[k].feature && is_node_corner(c, d[k].u),
        })
        .collect()
}

fn is_node_corner(c: &SmoothCurve, u: f64) -> bool {
    u.fract() == 0.0 && c.is_corner(u as usize % c.points().len())
}

/// Insert samples in the longest intervals of `s` (by chord) until it has `target` samples.
pub fn refine_to(c: &SmoothCurve, s: &mut Vec<Sample>, target: usize) {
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

/// Sample every curve and balance neighbouring counts to within `max_ratio`.
pub fn sample_all(curves: &[SmoothCurve], opts: &SamplingOptions, size: f64) -> Vec<Vec<Sample>> {
    let mut all: Vec<Vec<Sample>> = curves.iter().map(|c| sample_curve(c, opts, size)).collect();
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
