//! Physical lower bounds on the strain of any flattening (../shared/research/flattening.md §4).
//!
//! - **Milnor's bound** (J. Milnor, "A problem in cartography", Amer. Math. Monthly 76 (1969)
//!   1101–1112): a geodesic disk of radius r on a surface of constant curvature K > 0 (a
//!   spherical cap of angular radius α = r√K) cannot be mapped to the plane with local stretches
//!   in [a, b] unless b/a ≥ q = α / sin α; with the best global scale the largest strain is at
//!   least (q − 1)/(q + 1) ≈ K r²/12. It does not apply to K ≤ 0 (reported as 0).
//! - **The long-strip estimate** K w²/16 for a strip of width w (linear plane-stress theory; an
//!   estimate, not a bound).

/// Milnor's lower bound on the max strain of a geodesic disk of radius `r` at curvature `k`.
pub fn milnor(k: f64, r: f64) -> f64 {
    if k <= 0.0 || r <= 0.0 {
        return 0.0;
    }
    let alpha = r * k.sqrt();
    if alpha >= std::f64::consts::PI {
        return 1.0; // a whole sphere or more: no flattening at all
    }
    let q = alpha / alpha.sin();
    (q - 1.0) / (q + 1.0)
}

/// The strip estimate |K| w² / 16.
pub fn strip_estimate(k: f64, w: f64) -> f64 {
    k.abs() * w * w / 16.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_degree_cap_floor_is_2_305_percent() {
        // unit sphere, cap of half-angle 30°: r = π/6
        let f = milnor(1.0, std::f64::consts::PI / 6.0);
        assert!((f - 0.02305).abs() < 5e-5, "{f}");
        assert_eq!(milnor(-1.0, 1.0), 0.0);
    }
}
