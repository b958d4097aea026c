//! Non-uniform rational B-spline curves in 3D: validation, evaluation by de Boor's algorithm
//! and sampling to a polyline within a chord tolerance.
//!
//! Reference: L. Piegl, W. Tiller, *The NURBS Book*, 2nd ed., Springer 1997 — A2.1 (FindSpan)
//! and the de Boor recurrence of §3.2 / A4.1 applied in homogeneous coordinates for weights.

use super::{Point3, Vec3, distance_to_segment};

/// A B-spline curve of degree `degree` with `knots.len() == control.len() + degree + 1`.
/// `weights` is empty for a non-rational curve, else one positive weight per control point.
#[derive(Clone, Debug, PartialEq)]
pub struct BSpline {
    degree: usize,
    knots: Vec<f64>,
    control: Vec<Point3>,
    weights: Vec<f64>,
}

/// An exact curve definition (a DXF SPLINE) with the parameter of each point of the curve's
/// polyline, so that the smooth contour can follow the spline itself between the points.
#[derive(Clone, Debug, PartialEq)]
pub struct SplineCurve {
    /// The B-spline.
    pub spline: BSpline,
    /// Parameter of each polyline point, in order.
    pub params: Vec<f64>,
}

impl SplineCurve {
    /// The same curve traversed backwards (points reversed: parameters reversed and mapped to
    /// the reversed spline's `a + b − u`).
    pub fn reversed(&self) -> SplineCurve {
        let (a, b) = self.spline.domain();
        SplineCurve {
            spline: self.spline.reversed(),
            params: self.params.iter().rev().map(|u| a + b - u).collect(),
        }
    }
}

/// Why a B-spline definition was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BSplineError {
    /// Degree 0 or above 15.
    #[error("degree {0} is not supported; accepted: 1 to 15")]
    Degree(usize),
    /// Too few control points for the degree.
    #[error("{points} control points for degree {degree}; need at least degree + 1")]
    TooFewControlPoints {
        /// Control points given.
        points: usize,
        /// Degree.
        degree: usize,
    },
    /// Knot count does not match.
    #[error("{knots} knots for {points} control points of degree {degree}; need points + degree + 1")]
    KnotCount {
        /// Knots given.
        knots: usize,
        /// Control points.
        points: usize,
        /// Degree.
        degree: usize,
    },
    /// Knots decrease, are not finite, or the domain is empty.
    #[error("knot vector must be finite, non-decreasing and span a non-empty domain")]
    Knots,
    /// Weights count or value is wrong.
    #[error("weights must be positive and finite, one per control point")]
    Weights,
    /// A control point is NaN or infinite.
    #[error("control point {0} is not finite")]
    NonFinite(usize),
}

impl BSpline {
    /// A validated B-spline. Pass an empty `weights` for a polynomial (non-rational) curve;
    /// weights that are all 1 are treated as polynomial.
    pub fn new(degree: usize, knots: Vec<f64>, control: Vec<Point3>, weights: Vec<f64>) -> Result<Self, BSplineError> {
        if degree == 0 || degree > 15 {
            return Err(BSplineError::Degree(degree));
        }
        if control.len() < degree + 1 {
            return Err(BSplineError::TooFewControlPoints {
                points: control.len(),
                degree,
            });
        }
        if knots.len() != control.len() + degree + 1 {
            return Err(BSplineError::KnotCount {
                knots: knots.len(),
                points: control.len(),
                degree,
            });
        }
        if knots.iter().any(|k| !k.is_finite()) || knots.windows(2).any(|w| w[1] < w[0]) {
            return Err(BSplineError::Knots);
        }
        if knots[control.len()] <= knots[degree] {
            return Err(BSplineError::Knots);
        }
        if let Some(i) = control.iter().position(|p| !p.is_finite()) {
            return Err(BSplineError::NonFinite(i));
        }
        let weights = if weights.iter().all(|w| *w == 1.0) {
            Vec::new()
        } else {
            if weights.len() != control.len() || weights.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
                return Err(BSplineError::Weights);
            }
            weights
        };
        Ok(BSpline {
            degree,
            knots,
            control,
            weights,
        })
    }

    /// Degree of the curve.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knot vector.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The control points.
    pub fn control_points(&self) -> &[Point3] {
        &self.control
    }

    /// The parameter domain `[u_p, u_n]`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.control.len()])
    }

    /// The same curve traversed backwards: parameter `u` becomes `a + b - u` on the domain `[a, b]`.
    pub fn reversed(&self) -> BSpline {
        let (a, b) = self.domain();
        BSpline {
            degree: self.degree,
            knots: self.knots.iter().rev().map(|k| a + b - k).collect(),
            control: self.control.iter().rev().copied().collect(),
            weights: self.weights.iter().rev().copied().collect(),
        }
    }

    /// True for a rational curve (weights not all equal).
    pub fn is_rational(&self) -> bool {
        !self.weights.is_empty()
    }

    /// The derivative curve dC/du of a polynomial curve of degree ≥ 2, with control "points"
    /// holding the derivative vectors (NURBS Book §3.3, eq. 3.4:
    /// `Q_i = p (P_{i+1} − P_i) / (u_{i+p+1} − u_{i+1})` on the knots without the end ones).
    /// None for rational or degree-1 curves (a line's derivative is its chord per span).
    pub fn derivative(&self) -> Option<BSpline> {
        let p = self.degree;
        if self.is_rational() || p < 2 {
            return None;
        }
        let q: Vec<Point3> = (0..self.control.len() - 1)
            .map(|i| {
                let du = self.knots[i + p + 1] - self.knots[i + 1];
                let d = if du > 0.0 {
                    (self.control[i + 1].0 - self.control[i].0) * (p as f64 / du)
                } else {
                    Vec3::ZERO
                };
                Point3(d)
            })
            .collect();
        BSpline::new(p - 1, self.knots[1..self.knots.len() - 1].to_vec(), q, Vec::new()).ok()
    }

    /// Apply `f` to every control point (a change of unit or a rigid motion).
    pub fn map_points(&mut self, f: impl Fn(Point3) -> Point3) {
        for p in &mut self.control {
            *p = f(*p);
        }
    }

    /// The knot span index `k` with `u_k <= u < u_{k+1}` (NURBS Book A2.1), clamped to the domain.
    fn span(&self, u: f64) -> usize {
        find_span(self.degree, &self.knots, self.control.len(), u)
    }

    /// The point at parameter `u` (clamped to the domain), by de Boor's algorithm in
    /// homogeneous coordinates.
    pub fn eval(&self, u: f64) -> Point3 {
        let (a, b) = self.domain();
        let u = u.clamp(a, b);
        let p = self.degree;
        let k = self.span(u);
        let rational = !self.weights.is_empty();
        // d[j] = (w P, w) for control points k-p ..= k
        let mut d: Vec<(Vec3, f64)> = (0..=p)
            .map(|j| {
                let i = j + k - p;
                let w = if rational { self.weights[i] } else { 1.0 };
                (self.control[i].0 * w, w)
            })
            .collect();
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = j + k - p;
                let denom = self.knots[i + p + 1 - r] - self.knots[i];
                let alpha = if denom > 0.0 { (u - self.knots[i]) / denom } else { 0.0 };
                d[j] = (
                    d[j - 1].0 * (1.0 - alpha) + d[j].0 * alpha,
                    d[j - 1].1 * (1.0 - alpha) + d[j].1 * alpha,
                );
            }
        }
        Point3(d[p].0 / d[p].1)
    }

    /// Sample the curve as a polyline whose chords deviate from the curve by at most `tol`
    /// (measured at span midpoints, recursively halved, at most 2^`max_depth` pieces per knot
    /// span). Every distinct knot in the domain is a sample, so corners at multiple knots are kept.
    /// `Err(n)` as soon as more than `max_points` samples would be made (`n` of them so far).
    pub fn sample(&self, tol: f64, max_depth: u32, max_points: usize) -> Result<Vec<(f64, Point3)>, usize> {
        let (a, b) = self.domain();
        let mut breaks: Vec<f64> = self.knots.iter().copied().filter(|k| *k >= a && *k <= b).collect();
        breaks.dedup();
        // at least `degree` pieces per span so that the midpoint test cannot miss a wiggle
        let pieces = self.degree.max(2);
        // a point per piece at least: too many is refused before any is made
        let least = breaks.len().saturating_mul(pieces);
        if least > max_points {
            return Err(least);
        }
        let mut out = vec![(a, self.eval(a))];
        for w in breaks.windows(2) {
            for s in 0..pieces {
                let u0 = w[0] + (w[1] - w[0]) * s as f64 / pieces as f64;
                let u1 = w[0] + (w[1] - w[0]) * (s + 1) as f64 / pieces as f64;
                let p0 = out.last().expect("out starts non-empty").1;
                self.refine(u0, p0, u1, self.eval(u1), tol, max_depth, &mut out);
                if out.len() > max_points {
                    return Err(out.len());
                }
            }
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn refine(&self, u0: f64, p0: Point3, u1: f64, p1: Point3, tol: f64, depth: u32, out: &mut Vec<(f64, Point3)>) {
        let um = 0.5 * (u0 + u1);
        let pm = self.eval(um);
        if depth > 0 && distance_to_segment(pm, p0, p1) > tol {
            self.refine(u0, p0, um, pm, tol, depth - 1, out);
            self.refine(um, pm, u1, p1, tol, depth - 1, out);
        } else {
            out.push((u1, p1));
        }
    }
}

/// The knot span index `k` with `u_k <= u < u_{k+1}` of a B-spline of degree `p` with
/// `controls` control points on `knots` (NURBS Book A2.1), clamped to the domain
/// `[u_p, u_controls]`: the last non-empty span at its end.
pub(crate) fn find_span(p: usize, knots: &[f64], controls: usize, u: f64) -> usize {
    let n = controls - 1;
    if u >= knots[n + 1] {
        // last non-empty span
        let mut k = n;
        while k > p && knots[k] >= knots[n + 1] {
            k -= 1;
        }
        return k;
    }
    if u <= knots[p] {
        let mut k = p;
        while k < n && knots[k + 1] <= knots[p] {
            k += 1;
        }
        return k;
    }
    // binary search in [p, n]
    let (mut lo, mut hi) = (p, n + 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if u < knots[mid] {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    lo
}

/// The `p + 1` basis functions of degree `p` that are nonzero at `u` in knot span `span`
/// (`N_{span−p,p} … N_{span,p}`; NURBS Book A2.2).
pub(crate) fn basis_functions(p: usize, knots: &[f64], span: usize, u: f64) -> Vec<f64> {
    let mut n = vec![0.0; p + 1];
    let (mut left, mut right) = (vec![0.0; p + 1], vec![0.0; p + 1]);
    n[0] = 1.0;
    for j in 1..=p {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            let den = right[r + 1] + left[j - r];
            let tmp = if den > 0.0 { n[r] / den } else { 0.0 };
            n[r] = saved + right[r + 1] * tmp;
            saved = left[j - r] * tmp;
        }
        n[j] = saved;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derivative_curve_matches_central_differences() {
        let sp = BSpline::new(
            3,
            vec![0., 0., 0., 0., 0.7, 1.5, 1.5, 2., 2., 2., 2.],
            (0..7)
                .map(|i| Point3::new(i as f64 * 10.0, ((i * 7) % 5) as f64, (i * i) as f64))
                .collect(),
            vec![],
        )
        .unwrap();
        let d = sp.derivative().expect("polynomial, degree 3");
        assert_eq!(d.degree(), 2);
        for k in 1..40 {
            let u = k as f64 * 0.05;
            let h = 1e-6;
            let fd = (sp.eval(u + h).0 - sp.eval(u - h).0) / (2.0 * h);
            assert!((d.eval(u).0 - fd).length() < 1e-5 * (1.0 + fd.length()), "{u}");
        }
        assert!(quarter_circle().derivative().is_none(), "rational");
    }

    fn quarter_circle() -> BSpline {
        // Exact rational quadratic quarter circle of radius 2 (NURBS Book Ex. 7.1).
        let w = std::f64::consts::FRAC_1_SQRT_2;
        BSpline::new(
            2,
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            vec![
                Point3::new(2.0, 0.0, 0.0),
                Point3::new(2.0, 2.0, 0.0),
                Point3::new(0.0, 2.0, 0.0),
            ],
            vec![1.0, w, 1.0],
        )
        .unwrap()
    }

    #[test]
    fn rational_quarter_circle_is_exact() {
        let c = quarter_circle();
        for i in 0..=20 {
            let p = c.eval(i as f64 / 20.0);
            assert!((p.to_vec().length() - 2.0).abs() < 1e-12, "{p:?}");
        }
        let s = c.sample(1e-4, 12, 1 << 20).unwrap();
        for w in s.windows(2) {
            let mid = w[0].1.midpoint(w[1].1);
            assert!(2.0 - mid.to_vec().length() <= 1e-4 + 1e-12);
        }
    }

    #[test]
    fn clamped_cubic_interpolates_ends_and_is_linear_precise() {
        let pts: Vec<Point3> = (0..6).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
        let knots = vec![0., 0., 0., 0., 1., 2., 3., 3., 3., 3.];
        let c = BSpline::new(3, knots, pts, vec![]).unwrap();
        assert_eq!(c.eval(0.0), Point3::new(0.0, 0.0, 0.0));
        assert!(c.eval(3.0).distance(Point3::new(5.0, 0.0, 0.0)) < 1e-12);
        assert!(c.eval(1.7).coord(1).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_definitions() {
        let p = vec![Point3::ORIGIN, Point3::new(1., 0., 0.)];
        assert_eq!(
            BSpline::new(1, vec![0., 0., 1.], p.clone(), vec![]),
            Err(BSplineError::KnotCount {
                knots: 3,
                points: 2,
                degree: 1
            })
        );
        assert_eq!(
            BSpline::new(1, vec![0., 1., 0., 1.], p.clone(), vec![]),
            Err(BSplineError::Knots)
        );
        assert_eq!(
            BSpline::new(3, vec![0.; 6], p, vec![]),
            Err(BSplineError::TooFewControlPoints { points: 2, degree: 3 })
        );
    }
}
