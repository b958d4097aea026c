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

/// The affine algebra of a point type over its vector type: `P − P = V`, `P ± V = P`, and
/// the methods that follow from it.
macro_rules! affine_ops {
    ($p:ident, $v:ident) => {
        impl $p {
            /// The position vector from the origin.
            pub fn to_vec(self) -> $v {
                self.0
            }

            /// Euclidean distance to `other`.
            pub fn distance(self, other: $p) -> f64 {
                (self - other).length()
            }

            /// Linear interpolation: `self` at `t = 0`, `other` at `t = 1`.
            pub fn lerp(self, other: $p, t: f64) -> $p {
                $p(self.0.lerp(other.0, t))
            }

            /// The midpoint of `self` and `other`.
            pub fn midpoint(self, other: $p) -> $p {
                self.lerp(other, 0.5)
            }

            /// True when every coordinate is finite.
            pub fn is_finite(self) -> bool {
                self.0.is_finite()
            }
        }

        impl Sub for $p {
            type Output = $v;
            fn sub(self, rhs: $p) -> $v {
                self.0 - rhs.0
            }
        }

        impl Add<$v> for $p {
            type Output = $p;
            fn add(self, rhs: $v) -> $p {
                $p(self.0 + rhs)
            }
        }

        impl AddAssign<$v> for $p {
            fn add_assign(&mut self, rhs: $v) {
                self.0 += rhs;
            }
        }

        impl Sub<$v> for $p {
            type Output = $p;
            fn sub(self, rhs: $v) -> $p {
                $p(self.0 - rhs)
            }
        }

        impl SubAssign<$v> for $p {
            fn sub_assign(&mut self, rhs: $v) {
                self.0 -= rhs;
            }
        }
    };
}

affine_ops!(Point3, Vec3);

/// A displacement or direction on the flat side (millimetres when it is a length).
pub type Vec2 = glam::DVec2;

/// A position in a plane: on a pattern piece, a sheet or a section's own plane, in millimetres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point2(pub Vec2);

impl Point2 {
    /// The origin.
    pub const ORIGIN: Point2 = Point2(Vec2::ZERO);

    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Point2(Vec2::new(x, y))
    }

    /// The x coordinate.
    pub const fn x(self) -> f64 {
        self.0.x
    }

    /// The y coordinate.
    pub const fn y(self) -> f64 {
        self.0.y
    }

    /// The coordinates as an array.
    pub fn to_array(self) -> [f64; 2] {
        self.0.to_array()
    }

    /// The coordinate-wise minimum (a corner of a bounding box, not a vector operation).
    pub fn min(self, other: Point2) -> Point2 {
        Point2(self.0.min(other.0))
    }

    /// The coordinate-wise maximum.
    pub fn max(self, other: Point2) -> Point2 {
        Point2(self.0.max(other.0))
    }
}

impl From<[f64; 2]> for Point2 {
    fn from([x, y]: [f64; 2]) -> Self {
        Point2::new(x, y)
    }
}

affine_ops!(Point2, Vec2);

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

    #[test]
    fn flat_point_vector_algebra() {
        let a = Point2::new(1.0, 2.0);
        let b = Point2::new(4.0, 6.0);
        assert_eq!(b - a, Vec2::new(3.0, 4.0));
        assert_eq!(a + (b - a), b);
        assert_eq!(a.distance(b), 5.0);
        assert_eq!(a.midpoint(b), Point2::new(2.5, 4.0));
        assert_eq!(a.min(Point2::new(0.0, 9.0)), Point2::new(0.0, 2.0));
    }
}
