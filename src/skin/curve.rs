//! Each contour as a smooth curve: a centripetal Catmull–Rom spline through every input point
//! (Yuksel, Schaefer, Keyser, "Parameterization and applications of Catmull–Rom curves",
//! CAD 43(7), 2011), written as cubic Hermite segments so that derivatives are exact. Nodes
//! whose polyline turning angle exceeds the corner limit keep a real corner (one-sided
//! tangents, "natural" end conditions C'' = 0 on each side).
//!
//! The global parameter `u` runs over `[0, segments]`; segment `i` joins input points `i` and
//! `i + 1` (mod n for closed curves) with local parameter `s = u − i`.

use crate::contour::Curve;
use crate::geom::{Point3, Scalar, V3, Vec3};

/// One cubic Hermite segment: end points and end derivatives with respect to `s ∈ [0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    p0: Vec3,
    p1: Vec3,
    m0: Vec3,
    m1: Vec3,
}

/// A smooth contour curve through the input points.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothCurve {
    segs: Vec<Segment>,
    closed: bool,
    /// Input points that are corners (tangent discontinuities).
    corners: Vec<bool>,
    /// The input points, millimetres.
    points: Vec<Point3>,
    /// Cumulative knot values at the segments' starts (and the end): segment `i` spans
    /// `knots[i]..knots[i + 1]` of the parameter in which the curve is C1 at its smooth nodes
    /// (the centripetal knots of the Catmull–Rom spline, the B-spline's own), where the
    /// segment parameter `u` is only G1.
    knots: Vec<f64>,
}

/// Cumulative sums of `spans`, from 0.
fn cumulative(spans: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut k = vec![0.0];
    for s in spans {
        let last = k[k.len() - 1];
        k.push(last + s);
    }
    k
}

impl SmoothCurve {
    /// The curve through `c`'s points; nodes turning more than `corner_angle` radians are corners.
    pub fn new(c: &Curve, corner_angle: f64) -> Self {
        if let Some(exact) = c.spline.as_ref().and_then(|sc| Self::from_spline(c, sc, corner_angle)) {
            return exact;
        }
        let p: Vec<Vec3> = c.points.iter().map(|q| q.0).collect();
        let n = p.len();
        let closed = c.closed;
        let nseg = if closed { n } else { n - 1 };
        let at = |i: isize| p[i.rem_euclid(n as isize) as usize];
        // centripetal knot spacing Δ_i = |P_{i+1} − P_i|^½ for segment i
        let delta: Vec<f64> = (0..nseg)
            .map(|i| (at(i as isize + 1) - at(i as isize)).length().sqrt())
            .collect();
        let dseg = |i: isize| -> f64 {
            if closed {
                delta[i.rem_euclid(n as isize) as usize]
            } else {
                delta[i.clamp(0, nseg as isize - 1) as usize]
            }
        };
        let mut corners = vec![false; n];
        for (k, corner) in corners.iter_mut().enumerate() {
            let interior = closed || (k > 0 && k + 1 < n);
            if !interior {
                continue;
            }
            let (a, b) = (at(k as isize) - at(k as isize - 1), at(k as isize + 1) - at(k as isize));
            let ang = a.angle_between(b);
            *corner = ang > corner_angle;
        }
        // tangent dP/dt at node k (centripetal Catmull–Rom), None at ends and corners
        let smooth_tangent = |k: usize| -> Option<Vec3> {
            let interior = closed || (k > 0 && k + 1 < n);
            if !interior || corners[k] {
                return None;
            }
            let k = k as isize;
            let (d0, d1) = (dseg(k - 1), dseg(k));
            let (pm, p0, pp) = (at(k - 1), at(k), at(k + 1));
            Some((p0 - pm) / d0 - (pp - pm) / (d0 + d1) + (pp - p0) / d1)
        };
        let tangents: Vec<Option<Vec3>> = (0..n).map(smooth_tangent).collect();
        let mut segs = Vec::with_capacity(nseg);
        for (i, &d) in delta.iter().enumerate() {
            let (a, b) = (i, (i + 1) % n);
            let chord = p[b] - p[a];
            let (ta, tb) = (tangents[a].map(|t| t * d), tangents[b].map(|t| t * d));
            // natural end conditions where a tangent is missing: C''(end) = 0
            let (m0, m1) = match (ta, tb) {
                (Some(x), Some(y)) => (x, y),
                (None, Some(y)) => ((chord * 3.0 - y) * 0.5, y),
                (Some(x), None) => (x, (chord * 3.0 - x) * 0.5),
                (None, None) => (chord, chord),
            };
            segs.push(Segment {
                p0: p[a],
                p1: p[b],
                m0,
                m1,
            });
        }
        SmoothCurve {
            segs,
            closed,
            corners,
            points: c.points.clone(),
            knots: cumulative(delta.iter().copied()),
        }
    }

    /// The curve that is the file's spline itself (a DXF SPLINE "used as it is"): between
    /// consecutive points — which include every knot — a polynomial B-spline of degree ≤ 3 is
    /// one cubic, which the Hermite segment with the spline's end derivatives reproduces
    /// exactly. Corners are where the one-sided derivatives turn by more than `corner_angle`.
    /// None (the Catmull–Rom fallback) for rational splines, degree above 3, or parameters that
    /// do not match the points.
    fn from_spline(c: &Curve, sc: &crate::geom::SplineCurve, corner_angle: f64) -> Option<Self> {
        let sp = &sc.spline;
        let n = c.points.len();
        if sp.is_rational() || sp.degree() > 3 || sc.params.len() != n || n < 2 {
            return None;
        }
        let (a, b) = sp.domain();
        let period = b - a;
        let nseg = if c.closed { n } else { n - 1 };
        let d = sp.derivative();
        // dC/du just inside [u0, u1] at its start (or end), for u past the domain on the
        // closing segment of a closed curve
        let wrap = |u: f64| if c.closed && u > b { u - period } else { u };
        let deriv = |u0: f64, u1: f64, at_end: bool| -> Vec3 {
            let h = u1 - u0;
            match &d {
                Some(d) => {
                    let u = if at_end { u1 - 1e-9 * h } else { u0 + 1e-9 * h };
                    d.eval(wrap(u)).0
                }
                None => (sp.eval(wrap(u1)).0 - sp.eval(wrap(u0)).0) / h,
            }
        };
        let mut segs = Vec::with_capacity(nseg);
        let mut ends = Vec::with_capacity(nseg);
        let mut spans = Vec::with_capacity(nseg);
        for i in 0..nseg {
            let j = (i + 1) % n;
            let (u0, mut u1) = (sc.params[i], sc.params[j]);
            if u1 <= u0 {
                if !c.closed {
                    return None;
                }
                u1 += period; // the closing segment runs on to the domain's end
            }
            let h = u1 - u0;
            let (d0, d1) = (deriv(u0, u1, false), deriv(u0, u1, true));
            segs.push(Segment {
                p0: c.points[i].0,
                p1: c.points[j].0,
                m0: d0 * h,
                m1: d1 * h,
            });
            ends.push((d0, d1));
            spans.push(h);
        }
        let mut corners = vec![false; n];
        for (k, corner) in corners.iter_mut().enumerate() {
            let interior = c.closed || (k > 0 && k + 1 < n);
            if interior {
                let before = ends[(k + nseg - 1) % nseg].1;
                let after = ends[k % nseg].0;
                *corner = before.angle_between(after) > corner_angle;
            }
        }
        Some(SmoothCurve {
            segs,
            closed: c.closed,
            corners,
            points: c.points.clone(),
            knots: cumulative(spans.into_iter()),
        })
    }

    /// Number of segments; the parameter domain is `[0, segments]`.
    pub fn segments(&self) -> usize {
        self.segs.len()
    }

    /// The knot value of segment parameter `u` (piecewise linear; closed curves wrap by the
    /// total knot length per lap).
    pub fn knot<S: Scalar>(&self, u: S) -> S {
        let n = self.segs.len() as f64;
        let total = self.knots[self.segs.len()];
        let (laps, i) = self.lap_and_segment(u.val(), n);
        let local = u - (laps * n + i as f64);
        local * (self.knots[i + 1] - self.knots[i]) + (self.knots[i] + laps * total)
    }

    /// The point at knot value `tau` ([`SmoothCurve::knot`]); when `tau` is exactly
    /// `end_at` and on a node, on the segment that ends there (so that a range ending at a
    /// corner takes the corner's incoming tangent).
    pub fn eval_knot<S: Scalar>(&self, tau: S, end_at: f64) -> V3<S> {
        let n = self.segs.len();
        let total = self.knots[n];
        let tv = tau.val();
        let laps = if self.closed { (tv / total).floor() } else { 0.0 };
        let tr = tv - laps * total;
        let mut i = self.knots.partition_point(|&k| k <= tr).clamp(1, n) - 1;
        if tv == end_at && tr == self.knots[i] && (i > 0 || self.closed) {
            i = (i + n - 1) % n;
        }
        let start = if tr < self.knots[i] {
            self.knots[i] - total
        } else {
            self.knots[i]
        };
        let span = self.knots[i + 1] - self.knots[i];
        self.eval_in(i, (tau - (start + laps * total)) / span)
    }

    /// The total knot length (one lap of a closed curve).
    pub fn knot_length(&self) -> f64 {
        self.knots[self.segs.len()]
    }

    /// Laps (closed curves) and the segment of parameter `u`.
    fn lap_and_segment(&self, u: f64, n: f64) -> (f64, usize) {
        let laps = if self.closed { (u / n).floor() } else { 0.0 };
        let i = (u - laps * n).floor().clamp(0.0, n - 1.0) as usize;
        (laps, i)
    }

    /// Closed curves wrap around.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The input points.
    pub fn points(&self) -> &[Point3] {
        &self.points
    }

    /// Is input point `k` a corner?
    pub fn is_corner(&self, k: usize) -> bool {
        self.corners[k]
    }

    fn locate(&self, u: f64) -> usize {
        let n = self.segs.len();
        (u.floor().max(0.0) as usize).min(n - 1)
    }

    /// Position at parameter `u` (any [`Scalar`], so that derivatives follow).
    pub fn eval<S: Scalar>(&self, u: S) -> V3<S> {
        let i = self.locate(u.val());
        self.eval_in(i, u - i as f64)
    }

    /// Position on segment `i` at local parameter `s` (may be slightly outside [0, 1]).
    pub fn eval_in<S: Scalar>(&self, i: usize, s: S) -> V3<S> {
        let g = &self.segs[i];
        crate::geom::cubic_hermite(V3::cst(g.p0), V3::cst(g.p1), V3::cst(g.m0), V3::cst(g.m1), s)
    }

    /// Position as a point.
    pub fn point(&self, u: f64) -> Point3 {
        Point3(self.eval(u).val())
    }

    /// The derivative with respect to `u` on segment `i` at local `s`, over any scalar.
    pub fn derivative_in<S: Scalar>(&self, i: usize, s: S) -> V3<S> {
        let g = &self.segs[i];
        crate::geom::cubic_hermite_derivative(g.p0, g.p1, g.m0, g.m1, s)
    }

    /// First and second derivative with respect to `u` on segment `i` at local `s`.
    pub fn derivs_in(&self, i: usize, s: f64) -> (Vec3, Vec3) {
        let g = &self.segs[i];
        let d1 = g.p0 * (6.0 * s * s - 6.0 * s)
            + g.p1 * (6.0 * s - 6.0 * s * s)
            + g.m0 * (3.0 * s * s - 4.0 * s + 1.0)
            + g.m1 * (3.0 * s * s - 2.0 * s);
        let d2 = g.p0 * (12.0 * s - 6.0) + g.p1 * (6.0 - 12.0 * s) + g.m0 * (6.0 * s - 4.0) + g.m1 * (6.0 * s - 2.0);
        (d1, d2)
    }

    /// Unit tangent at parameter `u`. At a corner node the tangent of the segment that starts
    /// there is returned; `side_before` asks for the one that ends there.
    pub fn tangent(&self, u: f64, side_before: bool) -> Vec3 {
        let n = self.segs.len();
        let mut i = self.locate(u);
        let mut s = u - i as f64;
        if side_before && s <= 0.0 && (i > 0 || self.closed) {
            i = (i + n - 1) % n;
            s = 1.0;
        }
        let (d1, _) = self.derivs_in(i, s);
        d1.normalize_or_zero()
    }

    /// `k` points per segment (plus the end for open curves) with their parameters: a dense
    /// polyline for measuring and searching.
    pub fn dense(&self, per_segment: usize) -> Vec<(f64, Point3)> {
        let n = self.segs.len();
        let mut out = Vec::with_capacity(n * per_segment + 1);
        for i in 0..n {
            for k in 0..per_segment {
                let s = k as f64 / per_segment as f64;
                out.push((i as f64 + s, Point3(self.eval_in(i, s).val())));
            }
        }
        if !self.closed {
            out.push((n as f64, Point3(self.segs[n - 1].p1)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(points: Vec<Point3>, closed: bool) -> Curve {
        crate::contour::synth::curve("c".into(), closed, points)
    }

    #[test]
    fn interpolates_every_input_point_and_is_g1() {
        let pts: Vec<Point3> = (0..12)
            .map(|k| {
                let t = k as f64 * 0.5;
                Point3::new(10.0 * t.cos(), 7.0 * t.sin(), t * t)
            })
            .collect();
        let c = SmoothCurve::new(&curve(pts.clone(), false), 1.0);
        for (k, p) in pts.iter().enumerate() {
            assert!(c.point(k as f64).distance(*p) < 1e-12);
        }
        for k in 1..11 {
            let a = c.tangent(k as f64, true);
            let b = c.tangent(k as f64, false);
            assert!(
                (a - b).length() < 1e-12,
                "tangent jump at node {k}: {}",
                (a - b).length()
            );
        }
    }

    #[test]
    fn closed_circle_is_close_to_round() {
        let n = 24;
        let pts: Vec<Point3> = (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                Point3::new(5.0 * t.cos(), 5.0 * t.sin(), 0.0)
            })
            .collect();
        let c = SmoothCurve::new(&curve(pts, true), 1.0);
        for (_, p) in c.dense(10) {
            assert!((p.to_vec().length() - 5.0).abs() < 2e-3);
        }
    }

    #[test]
    fn corners_are_kept() {
        let pts = vec![
            Point3::new(0., 0., 0.),
            Point3::new(1., 0., 0.),
            Point3::new(1., 1., 0.),
            Point3::new(1., 2., 0.),
        ];
        let c = SmoothCurve::new(&curve(pts, false), 0.5);
        assert!(c.is_corner(1));
        assert!(c.tangent(1.0, true).angle_between(Vec3::X) < 1e-9);
        assert!(c.tangent(1.0, false).angle_between(Vec3::Y) < 1e-9);
    }
}
