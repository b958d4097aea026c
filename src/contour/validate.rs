//! Validation: from a reader's [`RawSet`] to the model's invariants, or a located error.
//!
//! In order: curve count; closure (from the file, the options, or the geometry); finite
//! coordinates; conversion to millimetres; repeated points dropped and near-duplicate points
//! merged (both warned); distinct-point
//! count and zero length; self-intersection; consistent direction of neighbouring curves
//! (reversed with a warning, as VTK does not); the point limit.

use rstar::PointDistance;
use rstar::primitives::{GeomWithData, Line};

use super::{
    ContourSet, Curve, ErrorKind, Located, Location, Provenance, RawCurve, RawSet, ReadOptions, Source, Warning,
};
use crate::geom::{Aabb3, LengthUnit, Point3, SplineCurve, Tolerance, Vec3};

/// Tolerances of validation.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ValidateOptions {
    /// Points closer than this (relative to the model size) are the same point.
    pub tolerance: Tolerance,
    /// A station-table curve whose gap from last to first point is at most this many times
    /// its largest segment is taken as closed (when the file does not say).
    pub closure_gap_factor: f64,
    /// Consecutive points of a polyline closer than this fraction of the curve's median
    /// segment are merged into their midpoint (warned). A mesh cut puts two points a few
    /// hundredths of a millimetre apart where the plane passes next to a mesh vertex; the
    /// smooth curve through them hooks, and the surface folds there. Exact curve definitions
    /// (splines) are never merged.
    pub near_duplicate_fraction: f64,
}

impl ValidateOptions {
    /// Default factor for closure detection.
    pub const DEFAULT_CLOSURE_GAP_FACTOR: f64 = 2.0;
    /// Default fraction for near-duplicate points: 5 % (the MakeHuman torso cut's artefacts
    /// are 0.4–4.4 % of its spacing; a designed point is rarely a twentieth of its
    /// neighbours' spacing from the next).
    pub const DEFAULT_NEAR_DUPLICATE_FRACTION: f64 = 0.05;
}

impl Default for ValidateOptions {
    fn default() -> Self {
        ValidateOptions {
            tolerance: Tolerance::DEFAULT,
            closure_gap_factor: Self::DEFAULT_CLOSURE_GAP_FACTOR,
            near_duplicate_fraction: Self::DEFAULT_NEAR_DUPLICATE_FRACTION,
        }
    }
}

fn curve_at(i: usize, c: &RawCurve, point: Option<usize>) -> Location {
    let line = point.and_then(|p| c.lines.get(p).copied()).or(match c.origin {
        Location::Line(l) | Location::LineCol(l, _) => Some(l),
        _ => None,
    });
    match (&c.origin, point) {
        (Location::Entity { .. }, None) => c.origin.clone(),
        _ => Location::Curve {
            index: i,
            name: c.name.clone(),
            point,
            line,
        },
    }
}

/// Validate and convert to millimetres.
pub(super) fn validate(
    raw: RawSet,
    source: &Source,
    opts: &ReadOptions,
) -> Result<(ContourSet, Vec<Warning>), Located> {
    let vopts = &opts.validate;
    let mut warnings = raw.warnings;
    if raw.curves.len() < 2 {
        return Err(Located::new(
            Location::File,
            ErrorKind::TooFewCurves {
                count: raw.curves.len(),
            },
        ));
    }
    let total: usize = raw.curves.iter().map(|c| c.points.len()).sum();
    if total > opts.limits.max_points {
        return Err(Located::new(
            Location::File,
            ErrorKind::TooManyPoints {
                count: total,
                limit: opts.limits.max_points,
            },
        ));
    }
    let unit = match (opts.unit, raw.unit) {
        (Some(u), Some(f)) if u != f => {
            warnings.push(Warning {
                at: Location::File,
                message: format!("the file says {f}; read as {u} as asked"),
            });
            u
        }
        (Some(u), _) => u,
        (None, Some(f)) => f,
        (None, None) => {
            warnings.push(Warning {
                at: Location::File,
                message: "the file gives no unit; assuming mm (pass --units or write the unit in the file)".into(),
            });
            LengthUnit::Mm
        }
    };
    // finite coordinates, before anything measures them
    for (i, c) in raw.curves.iter().enumerate() {
        if let Some(p) = c.points.iter().position(|p| !p.is_finite()) {
            return Err(Located::new(
                curve_at(i, c, Some(p)),
                ErrorKind::NonFinite(format!("{:?}", c.points[p].to_array())),
            ));
        }
    }
    let scale = unit.mm_per_unit();
    // coordinates whose squares would overflow (or lose every digit of a length) refused
    // before anything measures them
    for (i, c) in raw.curves.iter().enumerate() {
        if let Some(p) = c
            .points
            .iter()
            .position(|p| p.to_array().iter().any(|v| (v * scale).abs() > MAX_COORDINATE_MM))
        {
            return Err(Located::new(
                curve_at(i, c, Some(p)),
                ErrorKind::OutOfRange {
                    point: c.points[p].to_array(),
                    limit_mm: MAX_COORDINATE_MM,
                },
            ));
        }
    }
    let mut bb = Aabb3::EMPTY;
    for c in &raw.curves {
        for p in &c.points {
            bb.add(p.scaled(scale));
        }
    }
    let tol = vopts.tolerance.at_size(bb.diagonal());
    let closure = decide_closure(&raw.curves, opts, vopts, &mut warnings)?;

    let mut curves = Vec::with_capacity(raw.curves.len());
    let mut trees = Vec::with_capacity(raw.curves.len());
    for (i, rc) in raw.curves.iter().enumerate() {
        let (curve, tree) = clean_curve(i, rc, closure[i], scale, tol, vopts, &mut warnings)?;
        curves.push(curve);
        trees.push(tree);
    }
    orient(&mut curves, &mut warnings);
    coincident(&curves, &trees)?;
    let name = raw
        .name
        .filter(|n| !n.trim().is_empty())
        .unwrap_or_else(|| source.stem().to_string());
    let set = ContourSet { name, unit, curves };
    debug_assert_eq!(set.check_invariants(), Ok(()));
    Ok((set, warnings))
}

/// Curve `i` in millimetres (`scale` per unit of the file), its repeated and near-duplicate
/// points dropped within `tol` (each drop a warning), checked for too few points and for
/// crossing itself; with its segments' tree for the coincidence test.
fn clean_curve(
    i: usize,
    rc: &RawCurve,
    closed: bool,
    scale: f64,
    tol: f64,
    vopts: &ValidateOptions,
    warnings: &mut Vec<Warning>,
) -> Result<(Curve, SegmentTree), Located> {
    let name = if rc.name.is_empty() {
        format!("C{i}")
    } else {
        rc.name.clone()
    };
    let rc_named = RawCurve {
        name: name.clone(),
        ..rc.clone()
    };
    let mut pts: Vec<Point3> = Vec::with_capacity(rc.points.len());
    let mut kept_idx: Vec<usize> = Vec::with_capacity(rc.points.len());
    let mut dropped = 0usize;
    for (k, p) in rc.points.iter().enumerate() {
        let q = p.scaled(scale);
        if pts.last().is_some_and(|l| l.distance(q) <= tol) {
            dropped += 1;
            continue;
        }
        pts.push(q);
        kept_idx.push(k);
    }
    if dropped > 0 {
        warnings.push(Warning {
            at: curve_at(i, &rc_named, None),
            message: format!("dropped {dropped} repeated consecutive point(s)"),
        });
    }
    if closed && pts.len() > 1 && pts[0].distance(*pts.last().expect("len > 1")) <= tol {
        pts.pop();
        kept_idx.pop();
        warnings.push(Warning {
            at: curve_at(i, &rc_named, None),
            message: "closed curve repeated its first point at the end; dropped the repeat".into(),
        });
    }
    if rc.spline.is_none() && rc.provenance == Provenance::Unstated {
        let merged = merge_near_duplicates(&mut pts, &mut kept_idx, closed, vopts.near_duplicate_fraction);
        if !merged.is_empty() {
            let list: Vec<String> = merged.iter().map(|(a, b, d)| format!("{a}/{b} ({d:.3} mm)")).collect();
            warnings.push(Warning {
                at: curve_at(i, &rc_named, Some(merged[0].0)),
                message: format!(
                    "merged {} run(s) of points, each closer than {} % of the curve's median spacing to the next, into one point each: points {}",
                    merged.len(),
                    vopts.near_duplicate_fraction * 100.0,
                    list.join(", ")
                ),
            });
        }
    }
    let need = if closed { 3 } else { 2 };
    if pts.len() == 1 && rc.points.len() > 1 {
        return Err(Located::new(curve_at(i, &rc_named, None), ErrorKind::ZeroLength));
    }
    if pts.len() < need {
        return Err(Located::new(
            curve_at(i, &rc_named, None),
            ErrorKind::TooFewPoints { distinct: pts.len() },
        ));
    }
    // the exact definition follows the points that were kept
    let spline = rc.spline.as_ref().and_then(|sc| {
        let params: Option<Vec<f64>> = kept_idx.iter().map(|&k| sc.params.get(k).copied()).collect();
        let mut spline = sc.spline.clone();
        spline.map_points(|p| p.scaled(scale));
        Some(SplineCurve {
            spline,
            params: params?,
        })
    });
    let curve = Curve {
        name,
        closed,
        points: pts,
        spline,
        origin: curve_at(i, &rc_named, None),
        provenance: rc.provenance,
    };
    let tree = segment_tree(&curve);
    match self_intersection(&curve, &tree, tol) {
        Crossing::None => {}
        Crossing::At(a, b) => {
            let n = curve.points.len();
            return Err(Located::new(
                curve_at(i, &rc_named, Some(kept_idx[a])),
                ErrorKind::SelfIntersection {
                    a,
                    a_end: (a + 1) % n,
                    b,
                    b_end: (b + 1) % n,
                },
            ));
        }
        Crossing::Tangled { pairs } => {
            return Err(Located::new(
                curve_at(i, &rc_named, None),
                ErrorKind::Tangled {
                    pairs,
                    segments: curve.segment_count(),
                },
            ));
        }
    }
    Ok((curve, tree))
}

/// Merge runs of consecutive points of `pts` each closer than `fraction` of the median
/// segment to the next into one point: their centroid, or an open curve's end point when the
/// run holds it (the ends stay where they are). On a closed curve a run may wrap past the
/// last point; the curve keeps its first point's run first. `kept` holds each point's index in
/// the input and keeps the first of a run. Returns the runs as (first input index, last input
/// index, distance between them in mm), in input order.
fn merge_near_duplicates(
    pts: &mut Vec<Point3>,
    kept: &mut Vec<usize>,
    closed: bool,
    fraction: f64,
) -> Vec<(usize, usize, f64)> {
    let n = pts.len();
    let need = if closed { 4 } else { 3 };
    if n < need || fraction <= 0.0 {
        return Vec::new();
    }
    let segs = if closed { n } else { n - 1 };
    let gap = |k: usize| pts[k].distance(pts[(k + 1) % n]);
    let mut lengths: Vec<f64> = (0..segs).map(gap).collect();
    lengths.sort_by(f64::total_cmp);
    let limit = fraction * lengths[segs / 2];
    // a closed curve is walked from a point that starts a run (the median segment is longer
    // than the limit, so one exists)
    let start = if closed {
        (0..n).find(|&k| gap((k + n - 1) % n) >= limit).unwrap_or(0)
    } else {
        0
    };
    let mut runs: Vec<Vec<usize>> = Vec::new();
    for step in 0..n {
        let k = (start + step) % n;
        // the walk's previous point is k − 1 (mod n): joined when it is within the limit
        let joins = runs
            .last()
            .is_some_and(|run| gap(*run.last().expect("a run is not empty")) < limit);
        if joins {
            runs.last_mut().expect("just seen").push(k);
        } else {
            runs.push(vec![k]);
        }
    }
    if runs.len() == n {
        return Vec::new();
    }
    // the run holding input point 0 first again
    if let Some(r0) = runs.iter().position(|r| r.contains(&0)) {
        runs.rotate_left(r0);
    }
    let mut merged = Vec::new();
    let (mut out, mut out_idx) = (Vec::with_capacity(runs.len()), Vec::with_capacity(runs.len()));
    for run in &runs {
        let (first, last) = (run[0], run[run.len() - 1]);
        let p = if !closed && first == 0 {
            pts[0]
        } else if !closed && last == n - 1 {
            pts[n - 1]
        } else {
            let w = vec![1.0 / run.len() as f64; run.len()];
            Point3::affine(&run.iter().map(|&k| pts[k]).collect::<Vec<_>>(), &w)
        };
        if run.len() > 1 {
            merged.push((kept[first], kept[last], pts[first].distance(pts[last])));
        }
        out.push(p);
        out_idx.push(kept[first]);
    }
    merged.sort_by_key(|m| m.0);
    *pts = out;
    *kept = out_idx;
    merged
}

/// Closure of every curve: the option, then the file, then the geometry (for station tables).
fn decide_closure(
    curves: &[RawCurve],
    opts: &ReadOptions,
    vopts: &ValidateOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Vec<bool>, Located> {
    if let Some(c) = opts.closed {
        return Ok(vec![c; curves.len()]);
    }
    let looks_closed = |c: &RawCurve| {
        let n = c.points.len();
        if n < 4 {
            return false;
        }
        let max_seg = c.points.windows(2).map(|w| w[0].distance(w[1])).fold(0.0, f64::max);
        c.points[0].distance(c.points[n - 1]) <= vopts.closure_gap_factor * max_seg
    };
    let undecided: Vec<usize> = (0..curves.len()).filter(|&i| curves[i].closed.is_none()).collect();
    let guess = !undecided.is_empty() && undecided.iter().all(|&i| looks_closed(&curves[i]));
    if !undecided.is_empty() {
        warnings.push(Warning {
            at: Location::File,
            message: if guess {
                format!("the file does not say whether curves are closed; each curve's end is within {}x its largest spacing of its start, so all are read as closed (--open overrides)", vopts.closure_gap_factor)
            } else {
                "the file does not say whether curves are closed; read as open curves (--closed overrides)".into()
            },
        });
    }
    let closure: Vec<bool> = curves.iter().map(|c| c.closed.unwrap_or(guess)).collect();
    let n_closed = closure.iter().filter(|c| **c).count();
    if n_closed != 0 && n_closed != closure.len() {
        return Err(Located::new(
            Location::File,
            ErrorKind::MixedClosure {
                open: closure.len() - n_closed,
                closed: n_closed,
            },
        ));
    }
    Ok(closure)
}

/// Distance between segments `p0p1` and `q0q1` (Ericson, *Real-Time Collision Detection*, §5.1.9).
pub(super) fn segment_distance(p0: Point3, p1: Point3, q0: Point3, q1: Point3) -> f64 {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t);
    if a <= f64::MIN_POSITIVE && e <= f64::MIN_POSITIVE {
        return p0.distance(q0);
    }
    if a <= f64::MIN_POSITIVE {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= f64::MIN_POSITIVE {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p0 + d1 * s).distance(q0 + d2 * t)
}

/// What the self-intersection test found.
enum Crossing {
    /// The curve is simple.
    None,
    /// The first pair of segments that meet.
    At(usize, usize),
    /// More pairs of segments overlap in their boxes than the test may look at.
    Tangled {
        /// Pairs looked at before it stopped.
        pairs: u64,
    },
}

/// Pairs of segments whose boxes overlap that the self-intersection test looks at, per
/// segment: a section curve's segment overlaps its few neighbours; thousands of long segments
/// crossing one region (a scan's noise wider than its spacing, a hyperboloid's rulings) would
/// make the test quadratic.
const PAIRS_PER_SEGMENT: u64 = 32;

/// A curve's segments in a bulk-loaded R*-tree, each with its index. It is built once per
/// curve and outlives `orient` (which may reverse a curve and so renumber its segments: the
/// coincidence test asks only for distances).
type SegmentTree = rstar::RTree<GeomWithData<Line<[f64; 3]>, usize>>;

/// The bounding box of segment `i` of `c`, grown by `by` on every side.
fn segment_box(c: &Curve, i: usize, by: f64) -> rstar::AABB<[f64; 3]> {
    let (a, b) = c.segment(i);
    let (lo, hi) = (a.0.min(b.0) - by, a.0.max(b.0) + by);
    rstar::AABB::from_corners([lo.x, lo.y, lo.z], [hi.x, hi.y, hi.z])
}

/// See [`SegmentTree`].
fn segment_tree(c: &Curve) -> SegmentTree {
    rstar::RTree::bulk_load(
        (0..c.segment_count())
            .map(|i| {
                let (a, b) = c.segment(i);
                GeomWithData::new(Line::new(a.to_array(), b.to_array()), i)
            })
            .collect(),
    )
}

/// The first pair (in index order) of non-adjacent segments closer than `tol`. The segments'
/// boxes, grown by `tol`, go into a bulk-loaded R*-tree (rstar), and each segment asks it for
/// the boxes that meet its own: O(n log n) to build, O(log n + k) a query for k boxes met, so
/// a curve whose segments all overlap along one axis (a zigzag) costs no more than any other.
fn self_intersection(c: &Curve, tree: &SegmentTree, tol: f64) -> Crossing {
    let n = c.points.len();
    let m = c.segment_count();
    let adjacent = |i: usize, j: usize| {
        let d = i.abs_diff(j);
        d <= 1 || (c.closed && d == n - 1)
    };
    let budget = PAIRS_PER_SEGMENT * m as u64 + 1024;
    let mut pairs = 0u64;
    for i in 0..m {
        let (a0, a1) = c.segment(i);
        let mut first: Option<usize> = None;
        for j in tree
            .locate_in_envelope_intersecting(&segment_box(c, i, tol))
            .map(|g| g.data)
        {
            pairs += 1;
            if pairs > budget {
                return Crossing::Tangled { pairs };
            }
            if j > i && !adjacent(i, j) && first.is_none_or(|f| j < f) {
                let (b0, b1) = c.segment(j);
                if segment_distance(a0, a1, b0, b1) <= tol {
                    first = Some(j);
                }
            }
        }
        if let Some(j) = first {
            return Crossing::At(i, j);
        }
    }
    // Adjacent segments folding back onto each other (a spike) also self-overlap.
    for i in 0..m {
        let j = i + 1;
        if j >= m && !c.closed {
            break;
        }
        let (a0, a1) = c.segment(i);
        let (_, b1) = c.segment(j % m);
        let (u, v) = (a0 - a1, b1 - a1);
        if u.cross(v).length() <= tol * (u.length() + v.length()) && u.dot(v) > 0.0 {
            return Crossing::At(i.min(j % m), i.max(j % m));
        }
    }
    Crossing::None
}

/// Newell's normal of a closed polygon (area-weighted; zero for a degenerate one).
pub(super) fn newell_normal(points: &[Point3]) -> Vec3 {
    let n = points.len();
    let mut v = Vec3::ZERO;
    for i in 0..n {
        let (a, b) = (points[i].0, points[(i + 1) % n].0);
        v += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    v * 0.5
}

/// Neighbouring curves that lie on top of each other: every point of each is within
/// `COINCIDENT_FRACTION` of the shorter curve's length from the other curve. (Distinct
/// contours are much further apart: stations a tenth of the hull's length, plank laps a few
/// percent of their length.)
fn coincident(curves: &[Curve], trees: &[SegmentTree]) -> Result<(), Located> {
    for (i, w) in curves.windows(2).enumerate() {
        let tol = COINCIDENT_FRACTION * w[0].length().min(w[1].length());
        // every point of `a` within `tol` of a segment of `b` (R*-tree range query)
        let within = |a: &Curve, b: usize| {
            a.points.iter().all(|p| {
                trees[b]
                    .nearest_neighbor(&p.to_array())
                    .is_some_and(|g| g.geom().distance_2(&p.to_array()) <= tol * tol)
            })
        };
        if within(&w[0], i + 1) && within(&w[1], i) {
            return Err(Located::new(
                w[1].origin.clone(),
                ErrorKind::CoincidentCurves {
                    a: i,
                    a_name: w[0].name.clone(),
                    b: i + 1,
                    b_name: w[1].name.clone(),
                    tol,
                },
            ));
        }
    }
    Ok(())
}

/// The largest coordinate accepted, mm (1000 km): far beyond any hull, wing or garment, and
/// far below where squared lengths overflow or the validation's tolerances underflow.
pub(super) const MAX_COORDINATE_MM: f64 = 1e12;

/// See [`coincident`].
const COINCIDENT_FRACTION: f64 = 0.005;

/// Samples per curve for the orientation test.
const ORIENT_SAMPLES: usize = 33;

/// `n` points at equal arc-length fractions along an open polyline (ends included).
fn resample(c: &Curve, n: usize) -> Vec<Point3> {
    let mut cum = vec![0.0];
    for w in c.points.windows(2) {
        cum.push(cum.last().expect("non-empty") + w[0].distance(w[1]));
    }
    let total = *cum.last().expect("non-empty");
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    for k in 0..n {
        let s = total * k as f64 / (n - 1) as f64;
        while seg + 2 < cum.len() && cum[seg + 1] < s {
            seg += 1;
        }
        let len = cum[seg + 1] - cum[seg];
        let t = if len > 0.0 {
            ((s - cum[seg]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(c.points[seg].lerp(c.points[seg + 1], t));
    }
    out
}

/// Make every curve run the same way as the one before it: open curves by their end points,
/// closed curves by the sense of rotation (Newell normal).
fn orient(curves: &mut [Curve], warnings: &mut Vec<Warning>) {
    for i in 1..curves.len() {
        let (prev, cur) = curves.split_at_mut(i);
        let (a, b) = (&prev[i - 1], &mut cur[0]);
        let reverse = if b.closed {
            newell_normal(&a.points).dot(newell_normal(&b.points)) < 0.0
        } else {
            // Compare the curves at equal arc-length fractions, both ways round: robust for
            // C-shaped curves (airfoils) whose two ends are close together.
            let (pa, pb) = (resample(a, ORIENT_SAMPLES), resample(b, ORIENT_SAMPLES));
            let same: f64 = pa.iter().zip(&pb).map(|(p, q)| p.distance(*q)).sum();
            let swapped: f64 = pa.iter().zip(pb.iter().rev()).map(|(p, q)| p.distance(*q)).sum();
            swapped < same
        };
        if reverse {
            b.points.reverse();
            if b.closed {
                // keep the start point where it was
                b.points.rotate_right(1);
            }
            warnings.push(Warning {
                at: b.origin.clone(),
                message: format!(
                    "curve runs against its neighbour '{}' ({}); reversed it",
                    a.name,
                    if b.closed {
                        "opposite sense of rotation"
                    } else {
                        "its ends match the neighbour's ends swapped"
                    }
                ),
            });
            b.spline = b.spline.as_ref().map(|sc| {
                let mut r = sc.reversed();
                if b.closed {
                    r.params.rotate_right(1);
                }
                r
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open_curve(points: Vec<Point3>) -> Curve {
        Curve {
            name: "c".into(),
            closed: false,
            points,
            spline: None,
            origin: Location::File,
            provenance: Provenance::Unstated,
        }
    }

    #[test]
    fn self_intersection_finds_the_first_crossing_and_stops_on_a_tangle() {
        let p = |x, y, z| Point3::new(x, y, z);
        // a simple zigzag whose segments all span x: simple, each box meets its neighbours
        let zig: Vec<Point3> = (0..20_000)
            .map(|i| p(f64::from(i % 2) * 1000.0, f64::from(i) * 0.01, 0.0))
            .collect();
        assert!(matches!(
            {
                let c = open_curve(zig);
                self_intersection(&c, &segment_tree(&c), 1e-4)
            },
            Crossing::None
        ));
        // a bow tie crosses between segments 0 and 2
        let bow = vec![p(0., 0., 0.), p(1., 1., 0.), p(1., 0., 0.), p(0., 1., 0.)];
        assert!(matches!(
            {
                let c = open_curve(bow);
                self_intersection(&c, &segment_tree(&c), 1e-6)
            },
            Crossing::At(0, 2)
        ));
        // rulings of one family of a hyperboloid, joined along its rims: pairwise skew (the
        // curve is simple), but every long segment's box meets every other's
        let n = 4000;
        let mut h = Vec::new();
        for k in 0..n {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
            let (bottom, top) = (p(a.cos(), a.sin(), -1.0), p((a + 1.0).cos(), (a + 1.0).sin(), 1.0));
            if k % 2 == 0 {
                h.extend([bottom, top])
            } else {
                h.extend([top, bottom])
            }
        }
        assert!(matches!(
            {
                let c = open_curve(h);
                self_intersection(&c, &segment_tree(&c), 1e-9)
            },
            Crossing::Tangled { .. }
        ));
    }

    #[test]
    fn segment_distance_cases() {
        let p = |x, y, z| Point3::new(x, y, z);
        assert_eq!(
            segment_distance(p(0., 0., 0.), p(1., 0., 0.), p(0.5, -1., 1.), p(0.5, 1., 1.)),
            1.0
        );
        assert_eq!(
            segment_distance(p(0., 0., 0.), p(1., 0., 0.), p(2., 0., 0.), p(3., 0., 0.)),
            1.0
        );
        assert!(segment_distance(p(0., 0., 0.), p(1., 1., 0.), p(0., 1., 0.), p(1., 0., 0.)) < 1e-15);
    }
}
