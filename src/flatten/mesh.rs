//! Triangle meshes to flatten, and their topology: a pattern piece must be a disk (one
//! connected surface, every edge on one or two faces, one boundary loop, Euler
//! characteristic 1).

use std::collections::BTreeMap;

use crate::geom::{Point2, Point3};

use super::FlattenError;

/// A triangle mesh, positions in millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<Point3>,
    /// Faces, counter-clockwise.
    pub faces: Vec<[u32; 3]>,
}

/// Topology facts of a disk mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Disk {
    /// Unique edges (sorted vertex pairs, in order) with the one or two faces on them.
    pub edges: Vec<([u32; 2], [Option<u32>; 2])>,
    /// The boundary loop, in order.
    pub boundary: Vec<u32>,
}

impl TriMesh {
    /// The peer's `param_grid` (../shared/peers/flatten_peer.py): vertices `at(u_i, v_j)` on
    /// an `nu` × `nv` grid over [0, 1]², each cell split along alternating diagonals.
    pub fn grid(nu: usize, nv: usize, at: impl Fn(f64, f64) -> Point3) -> TriMesh {
        let mut positions = Vec::with_capacity(nu * nv);
        for i in 0..nu {
            for j in 0..nv {
                positions.push(at(i as f64 / (nu - 1) as f64, j as f64 / (nv - 1) as f64));
            }
        }
        let mut faces = Vec::with_capacity(2 * (nu - 1) * (nv - 1));
        for i in 0..nu - 1 {
            for j in 0..nv - 1 {
                let q = [i * nv + j, (i + 1) * nv + j, (i + 1) * nv + j + 1, i * nv + j + 1].map(|x| x as u32);
                if (i + j) % 2 == 0 {
                    faces.push([q[0], q[1], q[2]]);
                    faces.push([q[0], q[2], q[3]]);
                } else {
                    faces.push([q[0], q[1], q[3]]);
                    faces.push([q[1], q[2], q[3]]);
                }
            }
        }
        TriMesh { positions, faces }
    }

    /// The peer's test cap (../shared/peers/flatten_peer.py `test_meshes`): a unit-sphere cap of
    /// half-angle `half_angle` (radians) from `rings` hexagonal rings of vertices (ring k has 6k,
    /// at geodesic radius k/rings · half_angle, the inverse azimuthal-equidistant map), each
    /// ring joined to the next by merging their angles.
    pub fn spherical_cap(half_angle: f64, rings: usize) -> TriMesh {
        let mut positions = vec![Point3::new(0.0, 0.0, 1.0)];
        let (mut faces, mut start) = (Vec::new(), vec![0usize]);
        for i in 1..=rings {
            let theta = half_angle * i as f64 / rings as f64;
            start.push(positions.len());
            for j in 0..6 * i {
                let phi = std::f64::consts::TAU * j as f64 / (6 * i) as f64;
                positions.push(Point3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ));
            }
        }
        for i in 1..=rings {
            let (inner, outer) = (if i == 1 { 1 } else { 6 * (i - 1) }, 6 * i);
            let at = |ring: usize, k: usize, m: usize| (if ring == 0 { 0 } else { start[ring] + k % m }) as u32;
            // the pole has no angle steps to take
            let (mut a, mut b) = (if i == 1 { inner } else { 0 }, 0);
            while a < inner || b < outer {
                let ta = (a as f64 + 0.5) / inner as f64;
                let tb = (b as f64 + 0.5) / outer as f64;
                if b < outer && (a >= inner || tb <= ta) {
                    faces.push([at(i - 1, a, inner), at(i, b, outer), at(i, b + 1, outer)]);
                    b += 1;
                } else {
                    faces.push([at(i - 1, a, inner), at(i, b, outer), at(i - 1, a + 1, inner)]);
                    a += 1;
                }
            }
        }
        TriMesh { positions, faces }
    }

    /// Check that the mesh is a disk; say what was found otherwise.
    pub fn disk(&self) -> Result<Disk, FlattenError> {
        let nv = self.positions.len();
        if self.faces.is_empty() {
            return Err(FlattenError::NotADisk("the mesh has no faces".into()));
        }
        for (fi, f) in self.faces.iter().enumerate() {
            if f.iter().any(|&v| v as usize >= nv) {
                return Err(FlattenError::NotADisk(format!(
                    "face {fi} uses a vertex index beyond the {nv} vertices"
                )));
            }
            if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
                return Err(FlattenError::NotADisk(format!("face {fi} repeats a vertex")));
            }
        }
        // unique edges with their faces: the (edge, face) pairs sorted (the edge's two vertex
        // indices packed into one key, low index first), then grouped
        let mut pairs: Vec<(u64, u32)> = Vec::with_capacity(3 * self.faces.len());
        for (fi, f) in self.faces.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (f[e], f[(e + 1) % 3]);
                pairs.push((((a.min(b) as u64) << 32) | a.max(b) as u64, fi as u32));
            }
        }
        pairs.sort_unstable();
        let mut map: Vec<([u32; 2], [Option<u32>; 2])> = Vec::with_capacity(pairs.len() / 2 + 1);
        let mut run = 0;
        for (i, &(key, fi)) in pairs.iter().enumerate() {
            let e = [(key >> 32) as u32, key as u32];
            match map.last_mut() {
                Some((last, fs)) if *last == e => {
                    run += 1;
                    if run > 2 {
                        let shared = pairs[i..].iter().take_while(|p| p.0 == key).count() + 2;
                        return Err(FlattenError::NotADisk(format!(
                            "non-manifold: edge {}-{} is shared by {shared} faces",
                            e[0], e[1]
                        )));
                    }
                    fs[1] = Some(fi);
                }
                _ => {
                    run = 1;
                    map.push((e, [Some(fi), None]));
                }
            }
        }
        // boundary loops
        let mut next: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
        for (e, fs) in &map {
            if fs[1].is_none() {
                next.entry(e[0]).or_default().push(e[1]);
                next.entry(e[1]).or_default().push(e[0]);
            }
        }
        if next.is_empty() {
            return Err(FlattenError::NotADisk(
                "the mesh is closed (no boundary); cut it open first".into(),
            ));
        }
        if let Some((v, n)) = next.iter().find(|(_, n)| n.len() != 2) {
            return Err(FlattenError::NotADisk(format!(
                "non-manifold boundary: vertex {v} has {} boundary edges",
                n.len()
            )));
        }
        let mut seen = std::collections::BTreeSet::new();
        let mut loops: Vec<Vec<u32>> = Vec::new();
        for &start in next.keys() {
            if seen.contains(&start) {
                continue;
            }
            let mut lp = vec![start];
            seen.insert(start);
            let (mut prev, mut cur) = (start, next[&start][0]);
            while cur != start {
                lp.push(cur);
                seen.insert(cur);
                let n = &next[&cur];
                let nxt = if n[0] == prev { n[1] } else { n[0] };
                prev = cur;
                cur = nxt;
            }
            loops.push(lp);
        }
        if loops.len() != 1 {
            return Err(FlattenError::NotADisk(format!(
                "{} boundary loops (an annulus or a surface with holes); a piece needs exactly one",
                loops.len()
            )));
        }
        // connectivity and Euler characteristic
        let mut used = vec![false; nv];
        self.faces.iter().flatten().for_each(|&v| used[v as usize] = true);
        let used = used.iter().filter(|u| **u).count();
        let chi = used as i64 - map.len() as i64 + self.faces.len() as i64;
        if chi != 1 {
            return Err(FlattenError::NotADisk(format!(
                "Euler characteristic {chi} (a disk has 1): the mesh has handles or several parts"
            )));
        }
        let mut boundary = loops.pop().expect("one loop");
        // orient the boundary with the faces (counter-clockwise about the surface normal)
        let (a, b) = (boundary[0], boundary[1]);
        let fwd = self
            .faces
            .iter()
            .any(|f| (0..3).any(|e| f[e] == a && f[(e + 1) % 3] == b));
        if !fwd {
            boundary.reverse();
        }
        Ok(Disk { edges: map, boundary })
    }

    /// Area of face `f` in 3D.
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.faces[f].map(|i| self.positions[i as usize]);
        0.5 * (b - a).cross(c - a).length()
    }
}

/// Signed area of the flat triangle `f` of the layout `uv` (positive counter-clockwise).
pub fn signed_area_2d(uv: &[Point2], f: &[u32; 3]) -> f64 {
    let [p, q, r] = f.map(|i| uv[i as usize]);
    0.5 * (q - p).perp_dot(r - p)
}
