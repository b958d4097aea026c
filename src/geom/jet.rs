//! Forward-mode automatic differentiation to second order in two variables, for exact
//! surface derivatives (S_u, S_v, S_uu, S_uv, S_vv) without finite differences.
//!
//! A [`Jet`] carries a value and its first and second partial derivatives with respect to
//! (u, v). Arithmetic follows the product, quotient and chain rules; code written once over
//! the [`Scalar`] trait evaluates plain `f64` values or jets.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// What the geometry kernels need of a number.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + std::fmt::Debug
{
    /// A constant.
    fn cst(v: f64) -> Self;
    /// The value part.
    fn val(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
}

impl Scalar for f64 {
    fn cst(v: f64) -> Self {
        v
    }
    fn val(self) -> f64 {
        self
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// A value with its derivatives in (u, v) up to second order.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Jet {
    /// f
    pub v: f64,
    /// ∂f/∂u
    pub u: f64,
    /// ∂f/∂v
    pub w: f64,
    /// ∂²f/∂u²
    pub uu: f64,
    /// ∂²f/∂u∂v
    pub uw: f64,
    /// ∂²f/∂v²
    pub ww: f64,
}

impl Jet {
    /// The variable u at value `x`.
    pub fn var_u(x: f64) -> Jet {
        Jet {
            v: x,
            u: 1.0,
            ..Jet::default()
        }
    }
    /// The variable v at value `x`.
    pub fn var_v(x: f64) -> Jet {
        Jet {
            v: x,
            w: 1.0,
            ..Jet::default()
        }
    }
    /// Apply a scalar function with value f, first derivative d1 and second d2 at self.v.
    fn chain(self, f: f64, d1: f64, d2: f64) -> Jet {
        Jet {
            v: f,
            u: d1 * self.u,
            w: d1 * self.w,
            uu: d1 * self.uu + d2 * self.u * self.u,
            uw: d1 * self.uw + d2 * self.u * self.w,
            ww: d1 * self.ww + d2 * self.w * self.w,
        }
    }
    /// 1/self.
    pub fn recip(self) -> Jet {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }
}

impl Scalar for Jet {
    fn cst(v: f64) -> Self {
        Jet { v, ..Jet::default() }
    }
    fn val(self) -> f64 {
        self.v
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        self.chain(s, 0.5 / s, -0.25 / (s * self.v))
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            u: self.u + o.u,
            w: self.w + o.w,
            uu: self.uu + o.uu,
            uw: self.uw + o.uw,
            ww: self.ww + o.ww,
        }
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            u: self.u - o.u,
            w: self.w - o.w,
            uu: self.uu - o.uu,
            uw: self.uw - o.uw,
            ww: self.ww - o.ww,
        }
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            u: self.u * o.v + self.v * o.u,
            w: self.w * o.v + self.v * o.w,
            uu: self.uu * o.v + 2.0 * self.u * o.u + self.v * o.uu,
            uw: self.uw * o.v + self.u * o.w + self.w * o.u + self.v * o.uw,
            ww: self.ww * o.v + 2.0 * self.w * o.w + self.v * o.ww,
        }
    }
}
impl Div for Jet {
    type Output = Jet;
    #[allow(clippy::suspicious_arithmetic_impl)] // a / b = a · (1/b), with the chain rule in recip
    fn div(self, o: Jet) -> Jet {
        self * o.recip()
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet {
            v: -self.v,
            u: -self.u,
            w: -self.w,
            uu: -self.uu,
            uw: -self.uw,
            ww: -self.ww,
        }
    }
}
impl Add<f64> for Jet {
    type Output = Jet;
    fn add(self, o: f64) -> Jet {
        Jet { v: self.v + o, ..self }
    }
}
impl Sub<f64> for Jet {
    type Output = Jet;
    fn sub(self, o: f64) -> Jet {
        Jet { v: self.v - o, ..self }
    }
}
impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, o: f64) -> Jet {
        Jet {
            v: self.v * o,
            u: self.u * o,
            w: self.w * o,
            uu: self.uu * o,
            uw: self.uw * o,
            ww: self.ww * o,
        }
    }
}
impl Div<f64> for Jet {
    type Output = Jet;
    fn div(self, o: f64) -> Jet {
        self * (1.0 / o)
    }
}

/// A value with its first partial derivatives in (u, v): a cheaper [`Jet`] for normals.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Dual {
    /// f
    pub v: f64,
    /// ∂f/∂u
    pub u: f64,
    /// ∂f/∂v
    pub w: f64,
}

impl Dual {
    /// The variable u at value `x`.
    pub fn var_u(x: f64) -> Dual {
        Dual { v: x, u: 1.0, w: 0.0 }
    }
    /// The variable v at value `x`.
    pub fn var_v(x: f64) -> Dual {
        Dual { v: x, u: 0.0, w: 1.0 }
    }
}

impl Scalar for Dual {
    fn cst(v: f64) -> Self {
        Dual { v, u: 0.0, w: 0.0 }
    }
    fn val(self) -> f64 {
        self.v
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        let d = 0.5 / s;
        Dual {
            v: s,
            u: d * self.u,
            w: d * self.w,
        }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            u: self.u + o.u,
            w: self.w + o.w,
        }
    }
}
impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            u: self.u - o.u,
            w: self.w - o.w,
        }
    }
}
impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            u: self.u * o.v + self.v * o.u,
            w: self.w * o.v + self.v * o.w,
        }
    }
}
impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        let r = 1.0 / o.v;
        Dual {
            v: self.v * r,
            u: (self.u - self.v * r * o.u) * r,
            w: (self.w - self.v * r * o.w) * r,
        }
    }
}
impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            u: -self.u,
            w: -self.w,
        }
    }
}
impl Add<f64> for Dual {
    type Output = Dual;
    fn add(self, o: f64) -> Dual {
        Dual { v: self.v + o, ..self }
    }
}
impl Sub<f64> for Dual {
    type Output = Dual;
    fn sub(self, o: f64) -> Dual {
        Dual { v: self.v - o, ..self }
    }
}
impl Mul<f64> for Dual {
    type Output = Dual;
    fn mul(self, o: f64) -> Dual {
        Dual {
            v: self.v * o,
            u: self.u * o,
            w: self.w * o,
        }
    }
}
impl Div<f64> for Dual {
    type Output = Dual;
    fn div(self, o: f64) -> Dual {
        self * (1.0 / o)
    }
}

/// A 3-vector over any [`Scalar`] (positions and directions inside the kernels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<S>(pub S, pub S, pub S);

impl<S: Scalar> V3<S> {
    /// A constant vector.
    pub fn cst(v: crate::geom::Vec3) -> Self {
        V3(S::cst(v.x), S::cst(v.y), S::cst(v.z))
    }
    /// The value part as a plain vector.
    pub fn val(self) -> crate::geom::Vec3 {
        crate::geom::Vec3::new(self.0.val(), self.1.val(), self.2.val())
    }
    /// Dot product.
    pub fn dot(self, o: Self) -> S {
        self.0 * o.0 + self.1 * o.1 + self.2 * o.2
    }
    /// Cross product.
    pub fn cross(self, o: Self) -> Self {
        V3(
            self.1 * o.2 - self.2 * o.1,
            self.2 * o.0 - self.0 * o.2,
            self.0 * o.1 - self.1 * o.0,
        )
    }
    /// Euclidean length.
    pub fn length(self) -> S {
        self.dot(self).sqrt()
    }
    /// Unit vector (the caller guarantees a non-zero length).
    pub fn normalize(self) -> Self {
        let l = self.length();
        V3(self.0 / l, self.1 / l, self.2 / l)
    }
    /// Multiply by a scalar.
    pub fn scale(self, s: S) -> Self {
        V3(self.0 * s, self.1 * s, self.2 * s)
    }
}

impl<S: Scalar> Add for V3<S> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        V3(self.0 + o.0, self.1 + o.1, self.2 + o.2)
    }
}
impl<S: Scalar> Sub for V3<S> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        V3(self.0 - o.0, self.1 - o.1, self.2 - o.2)
    }
}

impl V3<Dual> {
    /// The (u, v) derivatives as plain vectors.
    pub fn grad(self) -> (crate::geom::Vec3, crate::geom::Vec3) {
        (
            crate::geom::Vec3::new(self.0.u, self.1.u, self.2.u),
            crate::geom::Vec3::new(self.0.w, self.1.w, self.2.w),
        )
    }
}

impl V3<Jet> {
    /// The u-derivative as a plain vector.
    pub fn du(self) -> crate::geom::Vec3 {
        crate::geom::Vec3::new(self.0.u, self.1.u, self.2.u)
    }
    /// The v-derivative as a plain vector.
    pub fn dv(self) -> crate::geom::Vec3 {
        crate::geom::Vec3::new(self.0.w, self.1.w, self.2.w)
    }
    /// Second derivatives (uu, uv, vv) as plain vectors.
    pub fn second(self) -> [crate::geom::Vec3; 3] {
        let g = |f: fn(&Jet) -> f64| crate::geom::Vec3::new(f(&self.0), f(&self.1), f(&self.2));
        [g(|j| j.uu), g(|j| j.uw), g(|j| j.ww)]
    }
}

/// The cubic Hermite curve with end points `p0`, `p1` and end derivatives `m0`, `m1` at
/// parameter `t`: `p0 H0 + p1 H1 + m0 H2 + m1 H3` with `H0 = 2t³ − 3t² + 1`,
/// `H1 = 3t² − 2t³`, `H2 = t³ − 2t² + t`, `H3 = t³ − t²`.
pub fn cubic_hermite<S: Scalar>(p0: V3<S>, p1: V3<S>, m0: V3<S>, m1: V3<S>, t: S) -> V3<S> {
    let t2 = t * t;
    let t3 = t2 * t;
    let h0 = t3 * 2.0 - t2 * 3.0 + 1.0;
    let h1 = t2 * 3.0 - t3 * 2.0;
    let h2 = t3 - t2 * 2.0 + t;
    let h3 = t3 - t2;
    p0.scale(h0) + p1.scale(h1) + m0.scale(h2) + m1.scale(h3)
}

/// The derivative of [`cubic_hermite`] with respect to `t`: `p0 H0' + p1 H1' + m0 H2' + m1 H3'`
/// with `H0' = 6t² − 6t = −H1'`, `H2' = 3t² − 4t + 1`, `H3' = 3t² − 2t`.
pub fn cubic_hermite_derivative<S: Scalar>(
    p0: crate::geom::Vec3,
    p1: crate::geom::Vec3,
    m0: crate::geom::Vec3,
    m1: crate::geom::Vec3,
    t: S,
) -> V3<S> {
    let t2 = t * t;
    let h0 = t2 * 6.0 - t * 6.0;
    let h2 = t2 * 3.0 - t * 4.0 + 1.0;
    let h3 = t2 * 3.0 - t * 2.0;
    V3::cst(p0 - p1).scale(h0) + V3::cst(m0).scale(h2) + V3::cst(m1).scale(h3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_rational_function() {
        // f = u² v / (1 + u) at (2, 3)
        let (u, v) = (Jet::var_u(2.0), Jet::var_v(3.0));
        let f = u * u * v / (u + 1.0);
        assert!((f.v - 4.0).abs() < 1e-12);
        // ∂f/∂u = v (u² + 2u)/(1+u)² = 3·8/9
        assert!((f.u - 24.0 / 9.0).abs() < 1e-12);
        // ∂f/∂v = u²/(1+u) = 4/3
        assert!((f.w - 4.0 / 3.0).abs() < 1e-12);
        // ∂²f/∂u² = 2v/(1+u)³ = 6/27
        assert!((f.uu - 6.0 / 27.0).abs() < 1e-12);
        // ∂²f/∂u∂v = (u²+2u)/(1+u)² = 8/9
        assert!((f.uw - 8.0 / 9.0).abs() < 1e-12);
        assert!(f.ww.abs() < 1e-15);
        let s = (u * v).sqrt(); // sqrt(6)
        assert!((s.u - 3.0 / (2.0 * 6f64.sqrt())).abs() < 1e-12);
    }
}
