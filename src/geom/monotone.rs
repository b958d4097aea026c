//! Monotone piecewise-cubic interpolation (F.N. Fritsch and R.E. Carlson, "Monotone piecewise
//! cubic interpolation", SIAM J. Numer. Anal. 17(2), 1980, with the weighted harmonic-mean
//! slopes of F.N. Fritsch and J. Butland, SIAM J. Sci. Stat. Comput. 5(2), 1984: the PCHIP
//! rule). Through strictly increasing data it is strictly increasing and C1, so it can be
//! inverted; the skin's correspondence maps are of this kind.

use super::jet::Scalar;

/// A strictly increasing C1 cubic through `(x_k, y_k)`, optionally periodic: then
/// `f(x + px) = f(x) + py` for the period `(px, py)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Monotone {
    x: Vec<f64>,
    y: Vec<f64>,
    m: Vec<f64>,
    period: Option<(f64, f64)>,
}

/// Why knots do not make a [`Monotone`].
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MonotoneError {
    /// Fewer than two knots.
    #[error("a monotone interpolant needs at least two knots, got {0}")]
    TooFew(usize),
    /// Knot `k` does not increase strictly from knot `k − 1` in x or in y, or is not finite.
    #[error("knot {0} does not increase strictly in x and y")]
    NotIncreasing(usize),
}

/// The PCHIP slope between secants `d0` (over `h0`) and `d1` (over `h1`), both positive.
fn harmonic(h0: f64, d0: f64, h1: f64, d1: f64) -> f64 {
    let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
    (w1 + w2) / (w1 / d0 + w2 / d1)
}

impl Monotone {
    /// Through the knots; with `period = Some((px, py))` the last knot must be the first
    /// shifted by one period (`x_n = x_0 + px`, `y_n = y_0 + py`), and the slopes wrap.
    pub fn new(x: Vec<f64>, y: Vec<f64>, period: Option<(f64, f64)>) -> Result<Self, MonotoneError> {
        let n = x.len().min(y.len());
        if n < 2 {
            return Err(MonotoneError::TooFew(n));
        }
        for k in 0..n {
            let finite = x[k].is_finite() && y[k].is_finite();
            if !finite || (k > 0 && (x[k] <= x[k - 1] || y[k] <= y[k - 1])) {
                return Err(MonotoneError::NotIncreasing(k));
            }
        }
        let h: Vec<f64> = (0..n - 1).map(|k| x[k + 1] - x[k]).collect();
        let d: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
        let mut m = vec![0.0; n];
        for k in 1..n - 1 {
            m[k] = harmonic(h[k - 1], d[k - 1], h[k], d[k]);
        }
        match period {
            Some(_) => {
                // the first and last knots are one point: their slope joins the last secant
                // to the first
                let s = harmonic(h[n - 2], d[n - 2], h[0], d[0]);
                m[0] = s;
                m[n - 1] = s;
            }
            None => {
                m[0] = d[0];
                m[n - 1] = d[n - 2];
            }
        }
        Ok(Monotone {
            x: x[..n].to_vec(),
            y: y[..n].to_vec(),
            m,
            period,
        })
    }

    /// Laps to subtract from `x` to bring it into the first period (0 when not periodic).
    fn laps(&self, x: f64) -> f64 {
        match self.period {
            Some((px, _)) => ((x - self.x[0]) / px).floor(),
            None => 0.0,
        }
    }

    /// The interval holding `x` (clamped to the ends when not periodic).
    fn interval(&self, x: f64) -> usize {
        let n = self.x.len();
        self.x.partition_point(|&k| k <= x).clamp(1, n - 1) - 1
    }

    /// `f(x)`.
    pub fn eval<S: Scalar>(&self, x: S) -> S {
        let laps = self.laps(x.val());
        let (px, py) = self.period.unwrap_or((0.0, 0.0));
        let xr = x - laps * px;
        let k = self.interval(xr.val());
        let h = self.x[k + 1] - self.x[k];
        let t = (xr - self.x[k]) / h;
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = t3 * 2.0 - t2 * 3.0 + 1.0;
        let h10 = t3 - t2 * 2.0 + t;
        let h01 = t2 * 3.0 - t3 * 2.0;
        let h11 = t3 - t2;
        h00 * self.y[k] + h10 * (h * self.m[k]) + h01 * self.y[k + 1] + h11 * (h * self.m[k + 1]) + laps * py
    }

    /// `f'(x)`.
    pub fn slope(&self, x: f64) -> f64 {
        let xr = x - self.laps(x) * self.period.map_or(0.0, |p| p.0);
        let k = self.interval(xr);
        let h = self.x[k + 1] - self.x[k];
        let t = (xr - self.x[k]) / h;
        let d = (self.y[k + 1] - self.y[k]) / h;
        let (a, b) = (self.m[k], self.m[k + 1]);
        (6.0 * t - 6.0 * t * t) * d + (3.0 * t * t - 4.0 * t + 1.0) * a + (3.0 * t * t - 2.0 * t) * b
    }

    /// The x with `f(x) = y`, over any scalar (its derivatives follow `1 / f'`): bracketed
    /// Newton on plain numbers to `tol` in x, then two Newton steps in `S`, which carry the
    /// derivatives to the same order as the value.
    pub fn inverse<S: Scalar>(&self, y: S, tol: f64) -> S {
        let yv = y.val();
        let (laps, (px, py)) = match self.period {
            Some((px, py)) => (((yv - self.y[0]) / py).floor(), (px, py)),
            None => (0.0, (0.0, 0.0)),
        };
        let yr = yv - laps * py;
        let n = self.y.len();
        let k = self.y.partition_point(|&v| v <= yr).clamp(1, n - 1) - 1;
        let (mut lo, mut hi) = (self.x[k], self.x[k + 1]);
        let mut x = lo + (hi - lo) * ((yr - self.y[k]) / (self.y[k + 1] - self.y[k])).clamp(0.0, 1.0);
        for _ in 0..60 {
            let f = self.eval(x) - yr;
            if f > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let d = self.slope(x);
            let mut next = if d > 0.0 { x - f / d } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - x).abs() <= tol || hi - lo <= tol;
            x = next;
            if done {
                break;
            }
        }
        let x = x + laps * px;
        let mut xs = S::cst(x);
        for _ in 0..2 {
            let d = self.slope(xs.val());
            if d > 0.0 {
                xs = xs - (self.eval(xs) - y) / d;
            }
        }
        xs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_interpolates_increases_and_inverts() {
        let x = vec![0.0, 1.0, 1.5, 4.0, 4.2];
        let y = vec![0.0, 0.1, 2.0, 2.1, 5.0];
        let f = Monotone::new(x.clone(), y.clone(), None).unwrap();
        for (a, b) in x.iter().zip(&y) {
            assert!((f.eval(*a) - b).abs() < 1e-12);
        }
        let mut last = f64::NEG_INFINITY;
        for k in 0..=420 {
            let t = k as f64 / 100.0;
            let v = f.eval(t);
            assert!(v >= last, "not monotone at {t}");
            last = v;
            let back = f.inverse(v, 1e-13);
            assert!((f.eval(back) - v).abs() < 1e-10, "inverse at {t}");
        }
    }

    #[test]
    fn a_periodic_map_wraps_by_its_period() {
        let f = Monotone::new(vec![-0.5, 1.0, 2.5], vec![0.0, 3.0, 6.0], Some((3.0, 6.0))).unwrap();
        for t in [-4.0, -0.5, 0.3, 2.9, 7.1] {
            assert!((f.eval(t + 3.0) - f.eval(t) - 6.0).abs() < 1e-12);
            let y = f.eval(t);
            assert!((f.inverse(y, 1e-13) - t).abs() < 1e-9);
        }
        // C1 across the period's seam
        let e = 1e-6;
        assert!((f.slope(-0.5 + e) - f.slope(2.5 - e)).abs() < 1e-4);
    }

    #[test]
    fn the_inverse_carries_derivatives() {
        use crate::geom::Dual;
        let f = Monotone::new(vec![0.0, 1.0, 3.0], vec![0.0, 2.0, 3.0], None).unwrap();
        let y = Dual::var_u(2.5);
        let x = f.inverse(y, 1e-14);
        assert!((x.u - 1.0 / f.slope(x.v)).abs() < 1e-9);
    }

    #[test]
    fn knots_that_do_not_increase_are_refused() {
        assert_eq!(
            Monotone::new(vec![0.0, 1.0, 1.0], vec![0.0, 1.0, 2.0], None),
            Err(MonotoneError::NotIncreasing(2))
        );
        assert_eq!(Monotone::new(vec![0.0], vec![0.0], None), Err(MonotoneError::TooFew(1)));
    }
}
