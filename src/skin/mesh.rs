//! The triangle mesh of the skinned surface: what the skinning hands to the flattening, per
//! strip, with the map from every face back onto its patch.

use std::collections::{BTreeMap, HashMap};

use crate::geom::{Point3, Vec3};

/// A vertex of the skinned surface's [`Mesh`]: an index into its `positions`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct VertexId(pub u32);

impl VertexId {
    /// The index, for slicing.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A triangle mesh of the skinned surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Vertex positions, millimetres.
    pub positions: Vec<Point3>,
    /// Unit surface normal per vertex (the patch normal; the fence on edges; the sample
    /// normal at corners).
    pub normals: Vec<Vec3>,
    /// Faces per strip (counter-clockwise about the normals).
    pub strips: Vec<Vec<[VertexId; 3]>>,
    /// For each face of each strip: (triangle index in the strip's path, barycentric (u, v) of
    /// its three corners), so that any face point maps back onto its patch.
    pub face_params: Vec<Vec<(u32, [[f64; 2]; 3])>>,
    /// Grid subdivisions per patch edge of the uniform grid.
    pub steps: usize,
    /// Vertices added by the adaptive refinement ([`super::tessellate::Grid::refined`]) to the grid's.
    pub refined_vertices: usize,
    /// The contour curve each vertex lies on (corners and contour-edge points), if any.
    pub on_curve: Vec<Option<u32>>,
    /// The mesh vertex of each sample: (curve, sample index) → vertex.
    pub corners: BTreeMap<(u32, u32), VertexId>,
    /// The bridges (rulings) of each strip as (lower sample, upper sample), in path order.
    pub bridges: Vec<Vec<(u32, u32)>>,
    /// Each bridge's mesh vertices from its lower corner to its upper corner (parallel to
    /// `bridges`): the edge chain an annular strip can be cut open along.
    pub bridge_chains: Vec<Vec<Vec<VertexId>>>,
}

impl Mesh {
    /// Number of faces over all strips.
    pub fn face_count(&self) -> usize {
        self.strips.iter().map(Vec::len).sum()
    }

    /// Edges used by other than one or two faces (0 for a watertight, manifold mesh), and
    /// the number of boundary edges.
    pub fn edge_report(&self) -> (usize, usize) {
        let mut count: HashMap<(VertexId, VertexId), usize> = HashMap::new();
        for f in self.strips.iter().flatten() {
            for e in 0..3 {
                let (a, b) = (f[e], f[(e + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let bad = count.values().filter(|&&c| c > 2).count();
        let boundary = count.values().filter(|&&c| c == 1).count();
        (bad, boundary)
    }
}
