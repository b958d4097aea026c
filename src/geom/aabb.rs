use super::{Point3, Vec3};

/// An axis-aligned bounding box in 3D. Empty until a point is added.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb3 {
    /// Smallest corner.
    pub min: Point3,
    /// Largest corner.
    pub max: Point3,
}

impl Aabb3 {
    /// The empty box (min = +inf, max = -inf).
    pub const EMPTY: Aabb3 = Aabb3 {
        min: Point3(Vec3::splat(f64::INFINITY)),
        max: Point3(Vec3::splat(f64::NEG_INFINITY)),
    };

    /// The box of a set of points.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3>) -> Aabb3 {
        let mut b = Aabb3::EMPTY;
        for p in points {
            b.add(*p);
        }
        b
    }

    /// Grow to contain `p`.
    pub fn add(&mut self, p: Point3) {
        self.min = Point3(self.min.0.min(p.0));
        self.max = Point3(self.max.0.max(p.0));
    }

    /// Grow to contain `other`.
    pub fn union(&mut self, other: &Aabb3) {
        if !other.is_empty() {
            self.add(other.min);
            self.add(other.max);
        }
    }

    /// True when no point was added.
    pub fn is_empty(&self) -> bool {
        self.min.0.x > self.max.0.x
    }

    /// Edge lengths (zero for an empty box).
    pub fn size(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// Length of the diagonal (zero for an empty box).
    pub fn diagonal(&self) -> f64 {
        self.size().length()
    }

    /// Index of the axis with the greatest extent (0 = x, 1 = y, 2 = z; ties go to the lower index).
    pub fn longest_axis(&self) -> usize {
        let s = self.size();
        if s.x >= s.y && s.x >= s.z {
            0
        } else if s.y >= s.z {
            1
        } else {
            2
        }
    }
}
