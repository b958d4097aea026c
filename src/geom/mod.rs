//! Shared geometric vocabulary: points and vectors, units, tolerances, boxes and nearest points.
//!
//! Points and vectors are distinct types (after kurbo's `Point`/`Vec2`): a [`Point3`] is a
//! position, a [`Vec3`] (glam's `DVec3`) is a displacement. `Point3 - Point3 = Vec3`,
//! `Point3 + Vec3 = Point3`; there is no `Point3 + Point3`. The flat side (pattern pieces,
//! sheets) has the same pair in 2-D: [`Point2`] and [`Vec2`].

mod aabb;
mod angle;
mod bspline;
mod choice;
mod hull;
mod jet;
mod monotone;
mod nearest;
mod point;
mod rng;
mod tolerance;
mod units;

pub use aabb::Aabb3;
pub use angle::Angle;
pub use bspline::{BSpline, BSplineError, SplineCurve};
pub(crate) use bspline::{basis_functions, find_span};
pub(crate) use choice::display_as_choice;
pub use choice::{UnknownName, accepted, choice_name, parse_choice};
pub use hull::convex_hull;
pub use jet::{Dual, Jet, Scalar, V3, cubic_hermite, cubic_hermite_derivative};
pub use monotone::{Monotone, MonotoneError};
pub use nearest::{
    closest_on_polyline, closest_on_segment, cross_direction, distance_to_segment, distance_to_segment_2d,
};
pub use point::{Point2, Point3, Vec2, Vec3};
pub use rng::SplitMix64;
pub use tolerance::Tolerance;
pub use units::LengthUnit;

/// The angle between two vectors in [0, π], accurate near 0 and π (atan2 of |a×b| and a·b,
/// unlike acos of the normalised dot product, which loses half the digits near 0).
pub fn angle(a: Vec3, b: Vec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}
