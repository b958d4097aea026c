//! Tessellation of the patches into one watertight triangle mesh with per-strip groups.
//!
//! Every patch is sampled on the same barycentric grid of `steps` subdivisions per edge,
//! chosen so that the sagitta of every patch edge and centre (≈ s/steps²) is within the mesh
//! tolerance. Points on a patch edge are evaluated once from the edge's own curve and shared
//! by the two patches on either side (keyed by the edge and the step), so the mesh is
//! watertight; corners are the samples themselves. [`Grid::refined`] then refines the grid
//! where the surface bows from its faces (`super::refine`).

use std::collections::HashMap;

use crate::geom::{Point3, Vec3, distance_to_segment};

use super::assembly::{Lattice, Step, Tri};
use super::mesh::{Mesh, VertexId};
use super::optimize::Scored;
use super::patch::Patch;
use super::refine::{Face, Frozen, Refinement, refine};

#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Key {
    Corner(u32, u32),
    Contour(u32, u32, u32),
    Bridge(u32, u32, u32, u32),
    Interior(u32, u32, u32, u32),
}

/// Choose the grid so that every patch's edge and centre sagitta is within `tol` (mm).
pub fn choose_steps(lat: &Lattice, s: &Scored, tol: f64, max_steps: usize) -> usize {
    let mut worst: f64 = 0.0;
    for (k, path) in s.paths.iter().enumerate() {
        for t in path.triangles() {
            let p = s.patch(lat, k, t);
            let c = p.corners;
            for (e, (a, b)) in [(2usize, (0usize, 1usize)), (0, (1, 2)), (1, (2, 0))] {
                let (u, v) = super::patch::edge_uv(e, 0.5);
                worst = worst.max(distance_to_segment(p.point(u, v), c[a].p, c[b].p));
            }
            let centre = p.point(1.0 / 3.0, 1.0 / 3.0);
            let flat = Point3::affine(&[c[0].p, c[1].p, c[2].p], &[1.0 / 3.0; 3]);
            worst = worst.max(centre.distance(flat));
        }
    }
    let steps = (worst / tol.max(1e-12)).sqrt().ceil() as usize;
    steps.clamp(1, max_steps.max(1))
}

/// Tessellate the chosen assembly with `steps` subdivisions per patch edge.
pub fn tessellate(lat: &Lattice, s: &Scored, steps: usize) -> Mesh {
    grid(lat, s, steps).mesh
}

/// The uniform grid: its mesh, and every face with its corners' normals in its own patch (a
/// crease's two sides differ), from which [`Grid::refined`] starts.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The grid's mesh.
    pub mesh: Mesh,
    faces: Vec<Face>,
}

impl Grid {
    /// The grid refined where the surface bows from its faces (`super::refine`); patches in
    /// `frozen` keep the grid, strips in `plain` are refined by the bow tolerance alone.
    pub fn refined(
        &self,
        lat: &Lattice,
        s: &Scored,
        frozen: &Frozen,
        plain: &std::collections::BTreeSet<u32>,
        opts: &Refinement,
    ) -> Mesh {
        let patches: Vec<Vec<Patch>> = s
            .paths
            .iter()
            .enumerate()
            .map(|(k, path)| path.triangles().into_iter().map(|t| s.patch(lat, k, t)).collect())
            .collect();
        refine(self.mesh.clone(), self.faces.clone(), &patches, frozen, plain, opts)
    }
}

/// The uniform grid of the chosen assembly with `steps` subdivisions per patch edge.
pub fn grid(lat: &Lattice, s: &Scored, steps: usize) -> Grid {
    let mut faces = Vec::new();
    let mesh = build_grid(lat, s, steps, &mut faces);
    Grid { mesh, faces }
}

/// The uniform grid; `faces` receives every face with its corners' normals in its own patch.
fn build_grid(lat: &Lattice, s: &Scored, steps: usize, out: &mut Vec<Face>) -> Mesh {
    let r = steps.max(1);
    let mut index: HashMap<Key, u32> = HashMap::new();
    let mut mesh = Mesh {
        positions: Vec::new(),
        normals: Vec::new(),
        strips: Vec::new(),
        face_params: Vec::new(),
        steps: r,
        refined_vertices: 0,
        on_curve: Vec::new(),
        corners: std::collections::BTreeMap::new(),
        bridges: Vec::new(),
        bridge_chains: Vec::new(),
    };
    for (k, path) in s.paths.iter().enumerate() {
        let (m, n) = (lat.count(k), lat.count(k + 1));
        let mut faces = Vec::new();
        let mut params = Vec::new();
        for (ti, t) in path.triangles().into_iter().enumerate() {
            let patch = s.patch(lat, k, t);
            let mut grid: HashMap<(usize, usize), u32> = HashMap::new();
            let mut side: HashMap<(usize, usize), Vec3> = HashMap::new();
            for a in 0..=r {
                for b in 0..=r - a {
                    let key = grid_key(k, ti, t, a, b, r, m, n);
                    // every node's normal in this patch (a crease's two sides differ), so a
                    // node on a patch edge is evaluated in both its patches; its point is
                    // stored once
                    let (p, nrm) = grid_point(&patch, a, b, r);
                    side.insert((a, b), nrm);
                    let id = *index.entry(key).or_insert_with(|| {
                        mesh.positions.push(p);
                        mesh.normals.push(nrm);
                        mesh.on_curve.push(match key {
                            Key::Corner(c, _) | Key::Contour(c, _, _) => Some(c),
                            _ => None,
                        });
                        let id = (mesh.positions.len() - 1) as u32;
                        if let Key::Corner(c, i) = key {
                            mesh.corners.insert((c, i), VertexId(id));
                        }
                        id
                    });
                    grid.insert((a, b), id);
                }
            }
            let uv = |a: usize, b: usize| [a as f64 / r as f64, b as f64 / r as f64];
            let mut push = |nodes: [(usize, usize); 3]| {
                let v = nodes.map(|x| grid[&x]);
                let uv = nodes.map(|(a, b)| uv(a, b));
                faces.push(v);
                params.push((ti as u32, uv));
                out.push(Face {
                    strip: k as u32,
                    tri: ti as u32,
                    v,
                    uv,
                    n: nodes.map(|x| side[&x]),
                });
            };
            for a in 0..r {
                for b in 0..r - a {
                    push([(a, b), (a + 1, b), (a, b + 1)]);
                    if a + b + 1 < r {
                        push([(a + 1, b), (a + 1, b + 1), (a, b + 1)]);
                    }
                }
            }
        }
        mesh.strips.push(faces.into_iter().map(|f| f.map(VertexId)).collect());
        let mut bridges: Vec<(u32, u32)> = path
            .bridges()
            .into_iter()
            .map(|(i, j)| ((i % m) as u32, (j % n) as u32))
            .collect();
        if lat.closed() {
            bridges.pop(); // a closed path ends on the bridge it started from
        }
        let chains = bridges
            .iter()
            .map(|&(i, j)| {
                let inner = (1..r).map(|s| VertexId(index[&Key::Bridge(k as u32, i, j, s as u32)]));
                std::iter::once(mesh.corners[&(k as u32, i)])
                    .chain(inner)
                    .chain(std::iter::once(mesh.corners[&(k as u32 + 1, j)]))
                    .collect()
            })
            .collect();
        mesh.bridges.push(bridges);
        mesh.bridge_chains.push(chains);
        mesh.face_params.push(params);
    }
    mesh
}

/// Point and normal of grid node (a, b): corners are exact, edge points come from the edge.
fn grid_point(p: &Patch, a: usize, b: usize, r: usize) -> (Point3, Vec3) {
    let (u, v) = (a as f64 / r as f64, b as f64 / r as f64);
    let on_edge = |e: usize, t: f64| -> (Point3, Vec3) { p.edge_point(e, t) };
    match (a, b) {
        (0, 0) => (p.corners[0].p, p.corners[0].n),
        _ if a == r => (p.corners[1].p, p.corners[1].n),
        _ if b == r => (p.corners[2].p, p.corners[2].n),
        (_, 0) => on_edge(2, u),
        (0, _) => on_edge(1, 1.0 - v),
        _ if a + b == r => on_edge(0, v),
        _ => {
            let (pt, nrm, _) = p.frame(u, v);
            (pt, nrm)
        }
    }
}

/// The shared identity of grid node (a, b) of triangle `t` (index `ti` in strip `k`).
#[allow(clippy::too_many_arguments)]
fn grid_key(k: usize, ti: usize, t: Tri, a: usize, b: usize, r: usize, m: usize, n: usize) -> Key {
    let (lo, up) = (k as u32, k as u32 + 1);
    let (i, j) = (t.i, t.j);
    let corner_lo = |x: usize| Key::Corner(lo, (x % m) as u32);
    let corner_up = |x: usize| Key::Corner(up, (x % n) as u32);
    let bridge = |x: usize, y: usize, step: usize| Key::Bridge(k as u32, (x % m) as u32, (y % n) as u32, step as u32);
    match t.step {
        Step::A => match (a, b) {
            (0, 0) => corner_lo(i),
            _ if a == r => corner_lo(i + 1),
            _ if b == r => corner_up(j),
            (_, 0) => Key::Contour(lo, (i % m) as u32, a as u32), // E2: p_i → p_{i+1}
            (0, _) => bridge(i, j, b),                            // E1: q_j → p_i
            _ if a + b == r => bridge(i + 1, j, b),               // E0: p_{i+1} → q_j
            _ => Key::Interior(k as u32, ti as u32, a as u32, b as u32),
        },
        Step::B => match (a, b) {
            (0, 0) => corner_lo(i),
            _ if a == r => corner_up(j + 1),
            _ if b == r => corner_up(j),
            (_, 0) => bridge(i, j + 1, a), // E2: p_i → q_{j+1}
            (0, _) => bridge(i, j, b),     // E1: q_j → p_i
            _ if a + b == r => Key::Contour(up, (j % n) as u32, (r - b) as u32), // E0: q_{j+1} → q_j
            _ => Key::Interior(k as u32, ti as u32, a as u32, b as u32),
        },
    }
}
