use std::ops::{Add, AddAssign, Sub, SubAssign};

/// A displacement or direction in 3D (millimetres when it is a length).
pub type Vec3 = glam::DVec3;

/// A position in 3D model space, in millimetres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point3(pub Vec3);

impl Point3 {
    /// The origin.
    pub const ORIGIN: Point3 = Point3(Vec3::ZERO);

    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Point3(Vec3::new(x, y, z))
    }

    /// The position vector from the origin.
    pub fn to_vec(self) -> Vec3 {
        self.0
    }

    /// Euclidean distance to `other`.
    pub fn distance(self, other: Point3) -> f64 {
        (self - other).length()
    }

    /// Linear interpolation: `self` at `t = 0`, `other` at `t = 1`.
    pub fn lerp(self, other: Point3, t: f64) -> Point3 {
        Point3(self.0.lerp(other.0, t))
    }

    /// The midpoint of `self` and `other`.
    pub fn midpoint(self, other: Point3) -> Point3 {
        self.lerp(other, 0.5)
    }

    /// True when every coordinate is finite.
    pub fn is_finite(self) -> bool {
        self.0.is_finite()
    }

    /// The coordinates as an array.
    pub fn to_array(self) -> [f64; 3] {
        self.0.to_array()
    }

    /// Coordinate `axis` (0 = x, 1 = y, 2 = z).
    pub fn coord(self, axis: usize) -> f64 {
        self.0[axis]
    }

    /// The affine combination `Σ wᵢ pᵢ` (the weights should sum to 1).
    pub fn affine(points: &[Point3], weights: &[f64]) -> Point3 {
        debug_assert_eq!(points.len(), weights.len());
        Point3(
            points
                .iter()
                .zip(weights)
                .fold(Vec3::ZERO, |acc, (p, w)| acc + p.0 * *w),
        )
    }

    /// Multiply every coordinate by `s` (a change of unit, not a vector operation).
    pub fn scaled(self, s: f64) -> Point3 {
        Point3(self.0 * s)
    }
}

impl Sub for Point3 {
    type Output = Vec3;
    fn sub(self, rhs: Point3) -> Vec3 {
        self.0 - rhs.0
    }
}

impl Add<Vec3> for Point3 {
    type Output = Point3;
    fn add(self, rhs: Vec3) -> Point3 {
        Point3(self.0 + rhs)
    }
}

impl AddAssign<Vec3> for Point3 {
    fn add_assign(&mut self, rhs: Vec3) {
        self.0 += rhs;
    }
}

impl Sub<Vec3> for Point3 {
    type Output = Point3;
    fn sub(self, rhs: Vec3) -> Point3 {
        Point3(self.0 - rhs)
    }
}

impl SubAssign<Vec3> for Point3 {
    fn sub_assign(&mut self, rhs: Vec3) {
        self.0 -= rhs;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_vector_algebra() {
        let a = Point3::new(1.0, 2.0, 3.0);
        let b = Point3::new(4.0, 6.0, 3.0);
        assert_eq!(b - a, Vec3::new(3.0, 4.0, 0.0));
        assert_eq!(a + (b - a), b);
        assert_eq!(a.distance(b), 5.0);
        assert_eq!(a.midpoint(b), Point3::new(2.5, 4.0, 3.0));
    }
}
