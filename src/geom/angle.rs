//! Angles: radians inside, degrees where people write them (options, flags, reports).

/// An angle. Made from radians or degrees, read as either, so that an option never has to
/// say in its name which one it holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct Angle(f64);

impl Angle {
    /// `r` radians.
    pub const fn radians(r: f64) -> Angle {
        Angle(r)
    }

    /// `d` degrees.
    pub fn degrees(d: f64) -> Angle {
        Angle(d.to_radians())
    }

    /// In radians.
    pub const fn rad(self) -> f64 {
        self.0
    }

    /// In degrees.
    pub fn deg(self) -> f64 {
        self.0.to_degrees()
    }
}

impl std::ops::Mul<f64> for Angle {
    type Output = Angle;
    fn mul(self, f: f64) -> Angle {
        Angle(self.0 * f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_and_radians_are_one_angle() {
        assert_eq!(Angle::degrees(180.0).rad(), std::f64::consts::PI);
        assert!((Angle::radians(std::f64::consts::FRAC_PI_4).deg() - 45.0).abs() < 1e-12);
        assert_eq!((Angle::degrees(10.0) * 0.5).rad(), 5f64.to_radians());
        assert!(Angle::degrees(1.0) < Angle::degrees(2.0));
    }
}
