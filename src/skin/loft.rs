//! Evaluation of the loft (`super::surface`, which builds it): each strip's two monotone
//! maps from a ruling's position to its ends' knot values, the cubic Hermite across the strip
//! with the shared Bessel cross directions, and one lattice triangle's part of it.

use crate::geom::{Monotone, Point3, Scalar, V3, Vec3, cubic_hermite};

use super::curve::SmoothCurve;

/// Parameter tolerance of the correspondence's inverses (curve parameters run over
/// `0..segments`, so this is far below any length the mesh resolves).
const INVERSE_TOL: f64 = 1e-13;

/// One strip's correspondence: positions of its samples and the two maps.
#[derive(Clone, Debug)]
pub(super) struct StripMap {
    /// Position → lower curve knot value (unwrapped; [`SmoothCurve::knot`], in which the
    /// curve is C1, so the loft is too).
    pub(super) lower: Monotone,
    /// Position → upper curve knot value (unwrapped).
    pub(super) upper: Monotone,
    /// First unwrapped lower sample and the positions of the lower samples from it.
    pub(super) i0: usize,
    pub(super) rho: Vec<f64>,
    /// Likewise on the upper curve.
    pub(super) j0: usize,
    pub(super) sigma: Vec<f64>,
}

/// The surfaces of every strip of an assembly.
#[derive(Clone, Debug)]
pub struct Surfaces {
    pub(super) strips: Vec<StripMap>,
    /// Per curve: do the strips on either side share its cross direction (an interior curve
    /// that is not a crease)?
    pub(super) smooth: Vec<bool>,
}

impl StripMap {
    pub(super) fn rho(&self, i: usize) -> f64 {
        self.rho[i - self.i0]
    }

    pub(super) fn sigma(&self, j: usize) -> f64 {
        self.sigma[j - self.j0]
    }
}

/// The unit Bessel tangent at `b` of the chord-length parabola through `a`, `b`, `c`.
fn bessel<S: Scalar>(a: V3<S>, b: V3<S>, c: V3<S>) -> V3<S> {
    let (x, y) = (b - a, c - b);
    let (lx, ly) = (x.length(), y.length());
    let sum = lx + ly;
    (x.scale(ly / (lx * sum)) + y.scale(lx / (ly * sum))).normalize()
}

impl Surfaces {
    /// The point `S(r, s)` of strip `k`, with the curves' ranges ending at knot values `hi`
    /// (lower, upper; see [`SmoothCurve::eval_knot`]).
    pub(super) fn point<S: Scalar>(&self, curves: &[SmoothCurve], k: usize, r: S, s: S, hi: (f64, f64)) -> V3<S> {
        let m = &self.strips[k];
        let (t, u) = (m.lower.eval(r), m.upper.eval(r));
        let (cl, cu) = (&curves[k], &curves[k + 1]);
        let p = cl.eval_knot(t, hi.0);
        let q = cu.eval_knot(u, hi.1);
        let chord = q - p;
        let len = chord.length();
        let dp = if self.smooth[k] {
            let below = &self.strips[k - 1];
            let rb = below.upper.inverse(t, INVERSE_TOL);
            let cb = &curves[k - 1];
            let pb = cb.eval_knot(below.lower.eval(rb), f64::NAN);
            bessel(pb, p, q).scale(len)
        } else {
            chord
        };
        let dq = if self.smooth[k + 1] {
            let above = &self.strips[k + 1];
            let ra = above.lower.inverse(u, INVERSE_TOL);
            let ca = &curves[k + 2];
            let qa = ca.eval_knot(above.upper.eval(ra), f64::NAN);
            bessel(p, q, qa).scale(len)
        } else {
            chord
        };
        cubic_hermite(p, q, dp, dq, s)
    }
}

/// One lattice triangle's part of its strip's surface, as a map from the triangle's
/// barycentric parameters (u, v), b = (1 − u − v, u, v) on its corners V0, V1, V2
/// (`Lattice::parts`).
#[derive(Clone, Copy, Debug)]
pub struct OnStrip<'a> {
    pub(super) surfaces: &'a Surfaces,
    pub(super) curves: &'a [SmoothCurve],
    pub(super) k: usize,
    /// Is the apex on the upper curve (a T_A), or on the lower (a T_B)?
    pub(super) apex_upper: bool,
    /// The apex's position (T_A: q_j at s = 1; T_B: p_i at s = 0).
    pub(super) apex: f64,
    /// The base's curve parameters, from the base's first corner to its second (T_A:
    /// p_i → p_{i+1}; T_B: q_{j+1} → q_j).
    pub(super) params: [f64; 2],
    /// Where the triangle's range ends on each curve, as knot values (for one-sided
    /// tangents at corners).
    pub(super) hi: (f64, f64),
}

impl OnStrip<'_> {
    /// The surface point at (u, v), over any scalar. Singular only at the apex (call with
    /// the corner's record there).
    pub fn eval<S: Scalar>(&self, u: S, v: S) -> V3<S> {
        let m = &self.surfaces.strips[self.k];
        let one = S::cst(1.0);
        let [a, b] = self.params;
        let (r, s) = match self.apex_upper {
            true => {
                // apex V2 = q_j; base V0 → V1 on the lower curve
                let w = one - v;
                // at the apex every base point maps to it: any fraction will do
                let f = if w.val() > 0.0 { u / w } else { S::cst(0.5) };
                let c = &self.curves[self.k];
                let rf = m.lower.inverse(c.knot(f * (b - a) + a), INVERSE_TOL);
                (rf * w + v * self.apex, v)
            }
            false => {
                // apex V0 = p_i; base V1 = q_{j+1} → V2 = q_j on the upper curve
                let s = u + v;
                let g = if s.val() > 0.0 { v / s } else { S::cst(0.5) };
                let c = &self.curves[self.k + 1];
                let rg = m.upper.inverse(c.knot(g * (b - a) + a), INVERSE_TOL);
                ((one - s) * self.apex + rg * s, s)
            }
        };
        self.surfaces.point(self.curves, self.k, r, s, self.hi)
    }

    /// The point at (u, v) as a position.
    pub fn point(&self, u: f64, v: f64) -> Point3 {
        Point3(self.eval(u, v).val())
    }

    /// The unit normal at (u, v) (not at a corner: see [`OnStrip::corner_normal`]).
    pub fn normal(&self, u: f64, v: f64) -> Vec3 {
        let s = self.eval(crate::geom::Dual::var_u(u), crate::geom::Dual::var_v(v));
        let (su, sv) = s.grad();
        su.cross(sv).normalize_or_zero()
    }

    /// The unit normal at corner `c`: the limit from inside the triangle (a corner of a
    /// contour has one tangent plane on each side).
    pub fn corner_normal(&self, c: usize) -> Vec3 {
        const INSIDE: f64 = 1e-7;
        let at = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)][c];
        let third = 1.0 / 3.0;
        let (u, v) = (at.0 + (third - at.0) * INSIDE, at.1 + (third - at.1) * INSIDE);
        self.normal(u, v)
    }
}
