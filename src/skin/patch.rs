//! The curved triangular patch (TP): Nielson's side-vertex G1 interpolant (G.M. Nielson, "A
//! transfinite, visually continuous, triangular interpolant", in *Geometric Modeling:
//! Algorithms and New Trends*, SIAM 1987, pp. 235–246; formulas as in salvipeter/nielson and
//! ../shared/paper/method.md §3).
//!
//! A patch is fixed by its three corners (point + unit normal) and its three boundary edges.
//! Edges on a contour are the contour's smooth curve itself (so the surface interpolates the
//! contours exactly); bridge edges between two contours are cubic Hermite curves
//! `C(t) = p0·H0 + p1·H1 + d·T0·H2 + d·T1·H3` with `T_a` the chord projected into the tangent
//! plane at `p_a`. Each edge carries the normal fence
//! `N(t) = normalize(C'(t) × [(n0 × C'(0))(1−t) + (n1 × C'(1))t])`, which depends only on
//! the edge and its two end records, so two patches sharing an edge share its curve and its
//! fence: G1 across every edge. The interior is the side-vertex blend
//! `S(b) = Σ_i w_i S_i(b)`, `w_i = (b_j b_k)² / Σ_l (b_{l+1} b_{l+2})²`, where `S_i` is the
//! Hermite curve from `(V_i, n_i)` to the point of the opposite edge hit by the ray from `V_i`.

use crate::geom::{Jet, Point3, Scalar, V3, Vec3, cubic_hermite};

use super::curve::SmoothCurve;
use super::loft::OnStrip;

/// Tension of the Hermite curves ("fullness" in salvipeter/nielson); 1 is Nielson's choice.
pub(crate) const FULLNESS: f64 = 1.0;

/// A corner of a patch: a sample point and the unit normal of its tangent plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// Position.
    pub p: Point3,
    /// Unit normal.
    pub n: Vec3,
}

/// A boundary edge of a patch, parametrised by `t ∈ [0, 1]` from `a` to `b`.
#[derive(Clone, Copy, Debug)]
pub enum Edge<'a> {
    /// A piece of a contour: parameter `u = u0 + t (u1 − u0)` (u1 < u0 runs backwards; on a
    /// closed curve u may exceed the domain and wraps).
    Contour {
        /// The curve.
        curve: &'a SmoothCurve,
        /// Parameter at t = 0.
        u0: f64,
        /// Parameter at t = 1.
        u1: f64,
        /// Start record.
        a: Corner,
        /// End record.
        b: Corner,
    },
    /// A bridge between two contours: the Hermite cubic of the two records. Build it with
    /// [`Edge::bridge`], which precomputes the end derivatives.
    Bridge {
        /// Start record.
        a: Corner,
        /// End record.
        b: Corner,
        /// dC/dt at t = 0: `d·T0`.
        m0: Vec3,
        /// dC/dt at t = 1: `d·T1`.
        m1: Vec3,
    },
}

/// Hermite tangent direction at `p0` towards `p1`: the chord projected into the tangent plane
/// of the unit normal `n`, `(n × c) × n = c − n (n·c)`.
fn hermite_dir<S: Scalar>(n: V3<S>, chord: V3<S>) -> V3<S> {
    (chord - n.scale(n.dot(chord))).normalize()
}

/// The cubic Hermite curve with end points `p0`, `p1` and end derivatives `m0`, `m1` at
/// parameter `t`, and its derivative.
fn hermite_with<S: Scalar>(p0: V3<S>, p1: V3<S>, m0: V3<S>, m1: V3<S>, t: S) -> (V3<S>, V3<S>) {
    let pos = cubic_hermite(p0, p1, m0, m1, t);
    let t2 = t * t;
    let dh0 = t2 * 6.0 - t * 6.0;
    let dh2 = t2 * 3.0 - t * 4.0 + 1.0;
    let dh3 = t2 * 3.0 - t * 2.0;
    let der = (p1 - p0).scale(-dh0) + m0.scale(dh2) + m1.scale(dh3);
    (pos, der)
}

/// Point at parameter `t` of the Hermite curve from (p0, n0) to (p1, n1): end derivatives
/// the chord projected into each tangent plane, scaled to the chord's length.
fn hermite_point<S: Scalar>(p0: V3<S>, n0: V3<S>, p1: V3<S>, n1: V3<S>, t: S) -> V3<S> {
    let chord = p1 - p0;
    let d = chord.length() * FULLNESS;
    let m0 = hermite_dir(n0, chord).scale(d);
    let m1 = hermite_dir(n1, chord).scale(d);
    cubic_hermite(p0, p1, m0, m1, t)
}

impl<'a> Edge<'a> {
    /// The Hermite bridge from `a` to `b`.
    pub fn bridge(a: Corner, b: Corner) -> Edge<'a> {
        let chord = b.p - a.p;
        let d = chord.length() * FULLNESS;
        let m0 = a.n.cross(chord).cross(a.n).normalize_or_zero() * d;
        let m1 = b.n.cross(chord).cross(b.n).normalize_or_zero() * d;
        Edge::Bridge { a, b, m0, m1 }
    }

    /// Start and end records.
    pub fn ends(&self) -> (Corner, Corner) {
        match *self {
            Edge::Contour { a, b, .. } | Edge::Bridge { a, b, .. } => (a, b),
        }
    }

    /// The same edge traversed the other way.
    pub fn reversed(&self) -> Edge<'a> {
        match *self {
            Edge::Contour { curve, u0, u1, a, b } => Edge::Contour {
                curve,
                u0: u1,
                u1: u0,
                a: b,
                b: a,
            },
            // the same curve backwards (C(1 − t)); exactly Edge::bridge(b, a) for a plain bridge
            Edge::Bridge { a, b, m0, m1 } => Edge::Bridge {
                a: b,
                b: a,
                m0: -m1,
                m1: -m0,
            },
        }
    }

    /// Position and derivative `dC/dt` at `t`.
    pub fn eval<S: Scalar>(&self, t: S) -> (V3<S>, V3<S>) {
        match *self {
            Edge::Contour { curve, u0, u1, .. } => {
                let (seg, s, du) = contour_param(curve, u0, u1, t);
                let pos = curve.eval_in(seg, s);
                // dC/dt = dC/ds · du/dt
                let der = contour_derivative(curve, seg, s).scale(S::cst(du));
                (pos, der)
            }
            Edge::Bridge { a, b, m0, m1 } => hermite_with(V3::cst(a.p.0), V3::cst(b.p.0), V3::cst(m0), V3::cst(m1), t),
        }
    }

    /// Position, first and second derivative at `t` (plain numbers, analytic).
    pub fn derivs(&self, t: f64) -> (Vec3, Vec3, Vec3) {
        match *self {
            Edge::Contour { curve, u0, u1, .. } => {
                let (seg, s, du) = contour_param(curve, u0, u1, t);
                let (d1, d2) = curve.derivs_in(seg, s);
                (curve.eval_in(seg, s).val(), d1 * du, d2 * (du * du))
            }
            Edge::Bridge { a, b, m0, m1 } => {
                let chord = b.p - a.p;
                let (t2, t3) = (t * t, t * t * t);
                let pos = a.p.0 * (2.0 * t3 - 3.0 * t2 + 1.0)
                    + b.p.0 * (3.0 * t2 - 2.0 * t3)
                    + m0 * (t3 - 2.0 * t2 + t)
                    + m1 * (t3 - t2);
                let d1 = chord * (6.0 * t - 6.0 * t2) + m0 * (3.0 * t2 - 4.0 * t + 1.0) + m1 * (3.0 * t2 - 2.0 * t);
                let d2 = chord * (6.0 - 12.0 * t) + m0 * (6.0 * t - 4.0) + m1 * (6.0 * t - 2.0);
                (pos, d1, d2)
            }
        }
    }

    /// The two end vectors of the fence blend, `n0 × C'(0)` and `n1 × C'(1)`.
    pub fn fence_ends(&self) -> (Vec3, Vec3) {
        let (a, b) = self.ends();
        (a.n.cross(self.derivs(0.0).1), b.n.cross(self.derivs(1.0).1))
    }

    /// The normal fence at `t` given the derivative `d = C'(t)` there.
    pub fn fence<S: Scalar>(&self, t: S, d: V3<S>) -> V3<S> {
        let (c0, c1) = self.fence_ends();
        fence_with(c0, c1, t, d)
    }
}

/// The fence `normalize(C'(t) × [c0 (1 − t) + c1 t])` from precomputed end vectors.
pub(super) fn fence_with<S: Scalar>(c0: Vec3, c1: Vec3, t: S, d: V3<S>) -> V3<S> {
    let blend = V3::cst(c0).scale(S::cst(1.0) - t) + V3::cst(c1).scale(t);
    d.cross(blend).normalize()
}

/// The segment and local parameter at `t` of the contour edge from `u0` to `u1` (the curve
/// parameter `u = u0 + t (u1 − u0)`), and `du/dt`. The segment is always one of the edge's own,
/// so that at a sample on an input node the end derivative is one-sided into the edge: at a
/// corner each side keeps its own tangent (the next segment's, which `floor(u)` picks at the
/// far end, belongs to the neighbouring edge).
pub(super) fn contour_param<S: Scalar>(curve: &SmoothCurve, u0: f64, u1: f64, t: S) -> (usize, S, f64) {
    let u = t * (u1 - u0) + u0;
    let (lo, hi) = (u0.min(u1), u0.max(u1));
    let first = lo.floor();
    let ui = u.val().floor().clamp(first, (hi.ceil() - 1.0).max(first));
    let n = curve.segments();
    let seg = if curve.is_closed() {
        (ui as usize) % n
    } else {
        (ui.max(0.0) as usize).min(n - 1)
    };
    (seg, u - ui, u1 - u0)
}

/// dC/ds of a contour segment at local parameter `s`, generic over the scalar.
fn contour_derivative<S: Scalar>(curve: &SmoothCurve, seg: usize, s: S) -> V3<S> {
    curve.derivative_in(seg, s)
}

/// A Nielson side-vertex patch. Vertex `i`'s opposite edge `edges[i]` runs from vertex
/// `i + 1` to vertex `i + 2` (mod 3); the vertices are counter-clockwise about the normals.
#[derive(Clone, Copy, Debug)]
pub struct Patch<'a> {
    /// Corners V0, V1, V2.
    pub corners: [Corner; 3],
    /// Edge opposite each corner: E0 = V1→V2, E1 = V2→V0, E2 = V0→V1.
    pub edges: [Edge<'a>; 3],
    /// Each edge's fence end vectors (`Edge::fence_ends`), computed once.
    fences: [(Vec3, Vec3); 3],
    /// The part of the strip's loft surface this triangle covers (`super::surface`): then
    /// the surface is that loft, and the side-vertex blend and the bridges' Hermite curves
    /// only describe the assembly's scoring.
    on: Option<OnStrip<'a>>,
}

impl<'a> Patch<'a> {
    /// The patch of three corners and their opposite edges.
    pub fn new(corners: [Corner; 3], edges: [Edge<'a>; 3]) -> Self {
        let fences = edges.map(|e| e.fence_ends());
        Patch {
            corners,
            edges,
            fences,
            on: None,
        }
    }

    /// The triangle of the loft surface `on`, with its corners' normals the surface's.
    pub(super) fn on_strip(mut corners: [Corner; 3], edges: [Edge<'a>; 3], on: OnStrip<'a>) -> Self {
        for (c, corner) in corners.iter_mut().enumerate() {
            corner.n = on.corner_normal(c);
        }
        let mut p = Patch::new(corners, edges);
        p.on = Some(on);
        p
    }

    /// Point and unit normal at parameter `t` of boundary edge `e` (E0 = V1→V2, E1 = V2→V0,
    /// E2 = V0→V1): from the edge's own curve and fence, the same from either side.
    pub fn edge_point(&self, e: usize, t: f64) -> (Point3, Vec3) {
        let (u, v) = edge_uv(e, t);
        if let Some(c) = self.corner_at(u, v) {
            return (c.p, c.n);
        }
        match &self.on {
            Some(o) => (o.point(u, v), o.normal(u, v)),
            None => (Point3(self.edges[e].derivs(t).0), self.edge_normal(e, t)),
        }
    }

    /// Unit normal at (u, v) from first derivatives (cheaper than [`Patch::frame`]); the
    /// corner's normal at a corner.
    pub fn normal(&self, u: f64, v: f64) -> Vec3 {
        if let Some(c) = self.corner_at(u, v) {
            return c.n;
        }
        if let Some(o) = &self.on {
            return o.normal(u, v);
        }
        let s = self.eval(crate::geom::Dual::var_u(u), crate::geom::Dual::var_v(v));
        let (su, sv) = s.grad();
        su.cross(sv).normalize_or_zero()
    }

    /// Point and unit normal at (u, v) from one evaluation (the corner's at a corner).
    pub fn point_normal(&self, u: f64, v: f64) -> (Point3, Vec3) {
        if let Some(c) = self.corner_at(u, v) {
            return (c.p, c.n);
        }
        let s = self.eval(crate::geom::Dual::var_u(u), crate::geom::Dual::var_v(v));
        let (su, sv) = s.grad();
        (Point3(s.val()), su.cross(sv).normalize_or_zero())
    }

    /// Unit normal at parameter `t` of boundary edge `e` (E0 = V1→V2, E1 = V2→V0, E2 = V0→V1):
    /// the edge's fence, which is the patch's normal there (the G1 contract, checked by
    /// `patch_normal_on_an_edge_is_the_fence`), without the interior blend.
    pub fn edge_normal(&self, e: usize, t: f64) -> Vec3 {
        if self.on.is_some() {
            return self.edge_point(e, t).1;
        }
        let d = self.edges[e].derivs(t).1;
        fence_with(self.fences[e].0, self.fences[e].1, t, V3::cst(d)).val()
    }

    /// The patch point at barycentric coordinates given through parameters (u, v):
    /// b = (1 − u − v, u, v). Singular exactly at the corners (call [`Patch::point`] there).
    pub fn eval<S: Scalar>(&self, u: S, v: S) -> V3<S> {
        if let Some(o) = &self.on {
            return o.eval(u, v);
        }
        let b = [S::cst(1.0) - u - v, u, v];
        let mut num = V3(S::cst(0.0), S::cst(0.0), S::cst(0.0));
        let mut den = S::cst(0.0);
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let wjk = b[j] * b[k];
            let w = wjk * wjk;
            if (b[j] + b[k]).val() <= 0.0 {
                continue; // at vertex i; its weight is zero
            }
            let ti = b[k] / (b[j] + b[k]);
            let e = &self.edges[i];
            let (q, dq) = e.eval(ti);
            let nq = fence_with(self.fences[i].0, self.fences[i].1, ti, dq);
            let c = self.corners[i];
            let s = hermite_point(V3::cst(c.p.0), V3::cst(c.n), q, nq, S::cst(1.0) - b[i]);
            num = num + s.scale(w);
            den = den + w;
        }
        V3(num.0 / den, num.1 / den, num.2 / den)
    }

    /// The point at (u, v), exact at the corners.
    pub fn point(&self, u: f64, v: f64) -> Point3 {
        if let Some(c) = self.corner_at(u, v) {
            return c.p;
        }
        Point3(self.eval(u, v).val())
    }

    fn corner_at(&self, u: f64, v: f64) -> Option<Corner> {
        match (u, v) {
            (0.0, 0.0) => Some(self.corners[0]),
            (1.0, 0.0) => Some(self.corners[1]),
            (0.0, 1.0) => Some(self.corners[2]),
            _ => None,
        }
    }

    /// Point, unit normal and the derivatives (S_u, S_v, S_uu, S_uv, S_vv) at (u, v), by
    /// automatic differentiation. At a corner the normal is the corner's and the
    /// derivatives are `None`.
    pub fn frame(&self, u: f64, v: f64) -> (Point3, Vec3, Option<[Vec3; 5]>) {
        if let Some(c) = self.corner_at(u, v) {
            return (c.p, c.n, None);
        }
        let s = self.eval(Jet::var_u(u), Jet::var_v(v));
        let (su, sv) = (s.du(), s.dv());
        let n = su.cross(sv).normalize_or_zero();
        let [suu, suv, svv] = s.second();
        (Point3(s.val()), n, Some([su, sv, suu, suv, svv]))
    }
}

/// Barycentric (u, v) of parameter `t` along edge `e` of a patch (E0 = V1→V2, E1 = V2→V0,
/// E2 = V0→V1), with b = (1 − u − v, u, v).
pub(super) fn edge_uv(e: usize, t: f64) -> (f64, f64) {
    match e {
        0 => (1.0 - t, t),
        1 => (0.0, 1.0 - t),
        _ => (t, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At a corner sample, an edge's end derivative is its own side's: the edge ending at the
    /// corner arrives along the incoming segment, the one leaving it starts along the outgoing
    /// one (`floor(u)` alone would give the arriving edge the outgoing tangent).
    #[test]
    fn a_contour_edge_ending_at_a_corner_keeps_its_own_tangent() {
        let pts = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(10.0, 0.0, 0.0),
            Point3::new(20.0, 0.0, 0.0),
            Point3::new(20.0, 10.0, 0.0),
            Point3::new(20.0, 20.0, 0.0),
        ];
        let c = crate::contour::synth::curve("L".into(), false, pts);
        let curve = SmoothCurve::new(&c, std::f64::consts::FRAC_PI_4);
        assert!(curve.is_corner(2));
        let corner = |p: Point3| Corner { p, n: Vec3::Z };
        let edge = |u0: f64, u1: f64| Edge::Contour {
            curve: &curve,
            u0,
            u1,
            a: corner(curve.point(u0)),
            b: corner(curve.point(u1)),
        };
        let (arriving, leaving) = (edge(0.5, 2.0), edge(2.0, 3.5));
        let (_, end, _) = arriving.derivs(1.0);
        let (_, start, _) = leaving.derivs(0.0);
        assert!(end.normalize().dot(Vec3::X) > 0.999, "arrives along +x: {end:?}");
        assert!(start.normalize().dot(Vec3::Y) > 0.999, "leaves along +y: {start:?}");
        // the generic evaluation agrees
        let (_, d) = arriving.eval(1.0_f64);
        assert!((d.val() - end).length() < 1e-9 * end.length());
    }
}
