//! The validated contour model: what every later stage reads.

use crate::geom::{Aabb3, LengthUnit, Point3};

use super::Location;
use crate::geom::SplineCurve;

/// One contour curve: a polyline of 3D points in millimetres, open or closed.
///
/// **Invariant** (checked by [`ContourSet::check_invariants`]): every point is finite; no two
/// consecutive points coincide; an open curve has at least 2 points, a closed one at least 3
/// and does not repeat its first point at the end.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The curve's name (from the file, or generated: `C0`, `C1`, …).
    pub name: String,
    /// Closed curves join their last point back to their first.
    pub closed: bool,
    /// The points, millimetres, in order along the curve.
    pub points: Vec<Point3>,
    /// The exact curve definition when the file carried one (a DXF SPLINE with control points),
    /// in millimetres; `points` then holds its samples, including the knot points, and the
    /// definition the parameter of each.
    pub spline: Option<SplineCurve>,
    /// Where in the file the curve came from.
    pub origin: Location,
    /// What its points are, as far as the file says.
    pub provenance: Provenance,
}

/// What a curve's points are, as far as its file says.
///
/// A designed section (an airfoil's coordinates, a designer's offsets) is interpolated through
/// every point: its points cluster where the designer put them on purpose (an airfoil's nose
/// and trailing edge), and its curvature may change fast where the shape does. Points from
/// a file that does not say may be cuts of a mesh, whose facet noise fairing removes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Provenance {
    /// From a format that holds designed sections (airfoil `.dat` files and wing files,
    /// offsets tables): never faired unless asked, and only exact duplicates merged.
    Design,
    /// The format does not say: fairing's `auto` rule decides from the points.
    #[default]
    Unstated,
}

impl Curve {
    /// Number of segments (closed curves count the closing segment).
    pub fn segment_count(&self) -> usize {
        match (self.closed, self.points.len()) {
            (_, 0) => 0,
            (true, n) => n,
            (false, n) => n - 1,
        }
    }

    /// Segment `i` as its two end points.
    pub fn segment(&self, i: usize) -> (Point3, Point3) {
        let n = self.points.len();
        (self.points[i], self.points[(i + 1) % n])
    }

    /// Polyline length in millimetres.
    pub fn length(&self) -> f64 {
        (0..self.segment_count())
            .map(|i| {
                let (a, b) = self.segment(i);
                a.distance(b)
            })
            .sum()
    }

    /// Bounding box of the points.
    pub fn bbox(&self) -> Aabb3 {
        Aabb3::from_points(&self.points)
    }
}

/// An ordered set of contour curves: the order is the skinning order.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourSet {
    /// The job's name (from the file, or the file's stem).
    pub name: String,
    /// The unit the file was written in; every coordinate here is already in millimetres.
    pub unit: LengthUnit,
    /// The curves, in skinning order.
    pub curves: Vec<Curve>,
}

impl ContourSet {
    /// Bounding box of all curves.
    pub fn bbox(&self) -> Aabb3 {
        let mut b = Aabb3::EMPTY;
        for c in &self.curves {
            b.union(&c.bbox());
        }
        b
    }

    /// Total number of points.
    pub fn point_count(&self) -> usize {
        self.curves.iter().map(|c| c.points.len()).sum()
    }

    /// True when the curves are closed (all curves agree, by the model's invariant).
    pub fn closed(&self) -> bool {
        self.curves.first().is_some_and(|c| c.closed)
    }

    /// Check the model's invariants; returns the first violation.
    pub fn check_invariants(&self) -> Result<(), Violation> {
        if self.curves.len() < 2 {
            return Err(Violation::TooFewCurves(self.curves.len()));
        }
        let closed = self.curves[0].closed;
        for (i, c) in self.curves.iter().enumerate() {
            let at = |what| Violation::Curve {
                index: i,
                name: c.name.clone(),
                what,
            };
            if c.closed != closed {
                return Err(at(CurveViolation::MixesOpenAndClosed));
            }
            let need = if c.closed { 3 } else { 2 };
            if c.points.len() < need {
                return Err(at(CurveViolation::TooFewPoints(c.points.len())));
            }
            if let Some(p) = c.points.iter().position(|p| !p.is_finite()) {
                return Err(at(CurveViolation::NotFinite(p)));
            }
            for s in 0..c.segment_count() {
                let (a, b) = c.segment(s);
                if a == b {
                    return Err(at(CurveViolation::ZeroSegment(s)));
                }
            }
        }
        Ok(())
    }
}

/// A contour set that breaks the model's invariant ([`ContourSet::check_invariants`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Violation {
    /// Fewer than two curves.
    #[error("{0} curves, need at least 2")]
    TooFewCurves(usize),
    /// One curve breaks it.
    #[error("curve {index} '{name}' {what}")]
    Curve {
        /// The curve's index.
        index: usize,
        /// Its name.
        name: String,
        /// How.
        what: CurveViolation,
    },
}

/// How one curve breaks the model's invariant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CurveViolation {
    /// Open while others are closed, or the other way round.
    #[error("mixes open and closed")]
    MixesOpenAndClosed,
    /// Fewer points than an open (2) or closed (3) curve needs.
    #[error("has {0} points")]
    TooFewPoints(usize),
    /// The point with this index is not finite.
    #[error("point {0} is not finite")]
    NotFinite(usize),
    /// The segment with this index has zero length.
    #[error("segment {0} has zero length")]
    ZeroSegment(usize),
}
