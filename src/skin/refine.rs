//! Adaptive refinement of the tessellation where the surface bends faster than its faces.
//!
//! The uniform grid of [`super::tessellate`] is chosen by the patches' sagitta, a measure of
//! their average bending. Where a patch turns much faster than that (a stem, a bilge of small
//! radius, the apex of a fan), its faces cut across the surface: their edges are chords
//! shorter than the surface by (Lκ)²/24 and the face planes tilt against the tangent planes,
//! so a flattening of the mesh stretches less than the sheet will when it is bent to the
//! design surface — the independent check (`flatten::cdt`) measures that difference.
//!
//! Each face with an edge whose surface bows from its chord by more than the tolerance is
//! refined: the surface point at the edge's midpoint parameter (in the face's own patch; on a
//! patch edge, that edge's curve) is measured against the chord, and the edge that bows the
//! most is halved at that point, together with the face across it, so the mesh stays
//! conforming (every new vertex is shared by both faces of the halved edge). A wrinkle lower
//! than the tolerance (the inside of a fan's sliver) is not followed: a sheet is not bent to
//! it. Halving the edge that bows, rather than the longest (Rivara's bisection), keeps a
//! developable strip's faces long along its rulings, where the surface is straight; Rivara's
//! rule would halve those rulings first and spend the budget where the surface needs none.
//! The worst faces go first, so a budget that runs out is spent where it matters; each strip
//! has its own budget.
//!
//! A face is refined, too, where the strain its bow hides exceeds a limit
//! ([`Refinement::strain`]): a face a distance s off a surface that curves by κ measures lengths
//! that differ from the surface's by about s·κ in every direction. Thin faces that bow less
//! than the tolerance along a ridge of small radius hide several per cent that way (the torso
//! below the arm: 0.36 mm over 11 mm edges, across a 5 mm ridge); so does a face whose plane
//! tilts against the surface, by 1/cos(tilt) − 1 of area (a sliver of a fan's wedge, its three
//! corners nearly on one curved bridge, tilted 50° on the torso's hip). Such a face has its longest
//! edge halved, which shrinks its extent fastest and makes it rounder, by Rivara's
//! longest-edge propagation: the face across is first halved along its own longest edge, so no
//! face is cut across its short side into slivers, which a flattening stretches or which
//! make a piece that cannot be cut.
//!
//! A new vertex is evaluated on the G1 surface at the midpoint parameter: on a patch edge by
//! that edge's own curve (the same point from either side), inside a patch by the patch.

use std::collections::HashMap;

use crate::geom::{Point3, Vec3, distance_to_segment};

use super::mesh::{Mesh, VertexId};
use super::patch::Patch;

/// Limits of the adaptive refinement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refinement {
    /// A face with an edge whose surface bows from its chord by more than this (mm) is refined.
    pub tolerance: f64,
    /// A face is refined, too, where the strain its bow hides exceeds this (0: never). A face
    /// a distance s off a surface that curves by κ measures lengths that differ from the
    /// surface's by about s·κ (a curve offset by s from one of radius R is longer by s/R), in
    /// every direction, however small s is against the model: a face that bows 0.36 mm along
    /// its 11 mm edge, across a ridge of 5 mm radius, measures the surface 7 % short (the
    /// torso below the arm). κ is the fastest turn of the face's corner normals along its
    /// edges (angle / length), s its edges' largest bow. A face whose plane tilts by α
    /// against the mean of its corner normals counts 1/cos α − 1 too: the area it has beyond
    /// the surface under it (a sliver of a fan's wedge along a curved bridge, tilted 50°: 56 %).
    pub strain: f64,
    /// Edges shorter than twice this (mm) are not halved.
    pub min_edge: f64,
    /// Most vertices the refinement may add to a strip, as a multiple of the strip's vertices
    /// in the uniform mesh.
    pub max_growth: f64,
}

/// Patches (strip, triangle in the strip's path) whose faces are left as they are, and whose
/// edges are not halved from the other side either (the pipeline freezes every strip it does
/// not refine, so their pieces stand).
pub type Frozen = std::collections::BTreeSet<(u32, u32)>;

/// One face during refinement: its strip, its patch (index in the strip's path), its vertices
/// (counter-clockwise), their barycentric parameters in the patch and the patch's unit normals
/// there.
#[derive(Clone, Copy, Debug)]
pub(super) struct Face {
    pub strip: u32,
    pub tri: u32,
    pub v: [u32; 3],
    pub uv: [[f64; 2]; 3],
    pub n: [Vec3; 3],
}

/// Why a face is refined ([`Work::worst_edge`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Why {
    /// An edge bows from its chord by more than the tolerance.
    Bow,
    /// The strain the face's bow or tilt hides exceeds the limit.
    Strain,
}

/// No face on that side of an edge.
const NONE: u32 = u32::MAX;

struct Work<'p, 'a> {
    patches: &'p [Vec<Patch<'a>>],
    frozen: &'p Frozen,
    /// Strips refined by the tolerance alone ([`Refinement::strain`] does not apply).
    plain: &'p std::collections::BTreeSet<u32>,
    mesh: Mesh,
    faces: Vec<Face>,
    /// Each undirected edge (lower vertex, higher vertex) → its one or two faces.
    edges: HashMap<(u32, u32), [u32; 2]>,
    /// Each halved edge → its midpoint vertex.
    split: HashMap<(u32, u32), u32>,
    /// Each measured edge → the surface point and normal at its midpoint parameter.
    mids: HashMap<(u32, u32), (Point3, Vec3)>,
}

/// Refine `mesh` (whose faces are `faces`, in strip order) with the patches of each strip.
/// Returns the mesh with its strips, face parameters and bridge chains rebuilt.
pub(super) fn refine(
    mesh: Mesh,
    faces: Vec<Face>,
    patches: &[Vec<Patch<'_>>],
    frozen: &Frozen,
    plain: &std::collections::BTreeSet<u32>,
    opts: &Refinement,
) -> Mesh {
    let base = mesh.positions.len();
    // each strip's budget, from its own vertices (a strip that the hidden strain drives
    // towards a singular corner cannot spend another's)
    let strips = mesh.strips.len();
    let mut budget = vec![0usize; strips];
    for (k, faces) in mesh.strips.iter().enumerate() {
        let vertices: std::collections::BTreeSet<VertexId> = faces.iter().flatten().copied().collect();
        budget[k] = (vertices.len() as f64 * opts.max_growth.max(0.0)) as usize;
    }
    let mut added = vec![0usize; strips];
    let mut w = Work {
        patches,
        frozen,
        plain,
        mesh,
        faces,
        edges: HashMap::new(),
        split: HashMap::new(),
        mids: HashMap::new(),
    };
    for f in 0..w.faces.len() as u32 {
        w.link(f);
    }
    let min_len = 2.0 * opts.min_edge.max(0.0);
    // rounds: the worst faces first, so that a budget that runs out is spent where it matters
    for _ in 0..64 {
        let mut marked: Vec<(f64, u32)> = Vec::new();
        for f in 0..w.faces.len() as u32 {
            let k = w.faces[f as usize].strip as usize;
            if added[k] < budget[k]
                && let Some(d) = w.needs(f, opts, min_len)
            {
                marked.push((d, f));
            }
        }
        if marked.is_empty() {
            break;
        }
        marked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        for (_, f) in marked {
            let k = w.faces[f as usize].strip as usize;
            if added[k] < budget[k] && w.needs(f, opts, min_len).is_some() {
                let before = w.mesh.positions.len();
                w.refine(f, opts, budget[k] - added[k]);
                added[k] += w.mesh.positions.len() - before;
            }
        }
    }
    w.finish(base)
}

impl Work<'_, '_> {
    fn link(&mut self, f: u32) {
        let v = self.faces[f as usize].v;
        for e in 0..3 {
            let slot = self.edges.entry(key(v[e], v[(e + 1) % 3])).or_insert([NONE; 2]);
            if slot[0] == NONE {
                slot[0] = f;
            } else {
                slot[1] = f;
            }
        }
    }

    fn unlink(&mut self, f: u32) {
        let v = self.faces[f as usize].v;
        for e in 0..3 {
            let k = key(v[e], v[(e + 1) % 3]);
            if let Some(slot) = self.edges.get_mut(&k) {
                if slot[0] == f {
                    slot[0] = slot[1];
                }
                slot[1] = NONE;
                if slot[0] == NONE {
                    self.edges.remove(&k);
                }
            }
        }
    }

    /// How far the surface at the midpoint parameter of edge `e` of face `f` lies from the
    /// edge's chord (the point is kept: it becomes the vertex if the edge is halved).
    fn edge_sagitta(&mut self, f: u32, e: usize) -> f64 {
        let (a, b) = self.edge(f, e);
        let m = match self.mids.get(&key(a, b)) {
            Some(&(m, _)) => m,
            None => {
                let mid = self.midpoint(f, a, b);
                self.mids.insert(key(a, b), mid);
                mid.0
            }
        };
        distance_to_segment(m, self.mesh.positions[a as usize], self.mesh.positions[b as usize])
    }

    /// The edge of face `f` to halve and by how much the face exceeds the limits (above 1 it
    /// needs halving): the edge that bows furthest from its chord, by bow / tolerance; or,
    /// where bow · κ / strain is larger (on strips not in `plain`), the face's longest edge by
    /// that (halving it shrinks the face's extent, which the offset comes from, fastest, and
    /// makes a thin face rounder). Edges shared with a frozen face do not count (they cannot
    /// be halved).
    fn worst_edge(&mut self, f: u32, opts: &Refinement) -> (usize, f64, Why) {
        let mut bow = (0, f64::NEG_INFINITY);
        let mut long = (0, f64::NEG_INFINITY);
        for e in 0..3 {
            let (a, b) = self.edge(f, e);
            if self.across(f, a, b).is_some_and(|g| self.is_frozen(g)) {
                continue;
            }
            let s = self.edge_sagitta(f, e);
            if s > bow.1 {
                bow = (e, s);
            }
            let l = self.length(e, f);
            if l > long.1 {
                long = (e, l);
            }
        }
        let by_bow = bow.1 / opts.tolerance.max(f64::MIN_POSITIVE);
        let face = self.faces[f as usize];
        if opts.strain > 0.0 && bow.1 > 0.0 && !self.plain.contains(&face.strip) {
            let kappa = (0..3)
                .map(|e| {
                    let turn = face.n[e].angle_between(face.n[(e + 1) % 3]);
                    let len = self.length(e, f);
                    if len > 0.0 && turn.is_finite() { turn / len } else { 0.0 }
                })
                .fold(0.0, f64::max);
            // a face whose plane tilts against the surface (a sliver along a curved line: a
            // fan's wedge) has more area than the surface under it by 1/cos(tilt) − 1
            let q = face.v.map(|i| self.mesh.positions[i as usize]);
            let normal = (q[1] - q[0]).cross(q[2] - q[0]);
            let mean = face.n[0] + face.n[1] + face.n[2];
            let cos = normal.dot(mean) / (normal.length() * mean.length());
            let tilt = if cos.is_finite() && cos > 0.0 {
                1.0 / cos - 1.0
            } else {
                0.0
            };
            let by_strain = (bow.1 * kappa).max(tilt) / opts.strain;
            if by_strain > by_bow {
                return (long.0, by_strain, Why::Strain);
            }
        }
        (bow.0, by_bow, Why::Bow)
    }

    /// Does face `f` need halving, and by how much does it exceed the limits?
    fn needs(&mut self, f: u32, opts: &Refinement, min_len: f64) -> Option<f64> {
        if self.is_frozen(f) {
            return None;
        }
        let (_, excess, _) = self.worst_edge(f, opts);
        let long = (0..3).map(|e| self.length(e, f)).fold(0.0, f64::max);
        (excess > 1.0 && long > min_len).then_some(excess)
    }

    /// Edge `e` of face `f` as (vertex, next vertex).
    fn edge(&self, f: u32, e: usize) -> (u32, u32) {
        let v = self.faces[f as usize].v;
        (v[e], v[(e + 1) % 3])
    }

    fn length(&self, e: usize, f: u32) -> f64 {
        let (a, b) = self.edge(f, e);
        self.mesh.positions[a as usize].distance(self.mesh.positions[b as usize])
    }

    /// The face across edge (a, b) from face `f`.
    fn across(&self, f: u32, a: u32, b: u32) -> Option<u32> {
        let slot = self.edges.get(&key(a, b))?;
        [slot[0], slot[1]].into_iter().find(|&g| g != NONE && g != f)
    }

    fn is_frozen(&self, f: u32) -> bool {
        let face = &self.faces[f as usize];
        self.frozen.contains(&(face.strip, face.tri))
    }

    /// Halve the edge of `f` that [`Work::worst_edge`] picks, and with it the face across: by
    /// the bow, that edge and the face across it; by the hidden strain, `f`'s longest edge by
    /// Rivara's longest-edge propagation ([`Work::bisect_longest`]).
    /// Refine face `f` by its worst edge, adding at most `room` vertices (a longest-edge
    /// path may halve many faces before it reaches `f`'s edge).
    fn refine(&mut self, f: u32, opts: &Refinement, room: usize) {
        let (e, _, why) = self.worst_edge(f, opts);
        let (a, b) = self.edge(f, e);
        match why {
            Why::Bow => {
                let g = self.across(f, a, b);
                self.bisect(f, a, b, g);
            }
            Why::Strain => self.bisect_longest(f, room),
        }
    }

    /// The longest edge of face `f` that is not shared with a frozen face (ties broken by the
    /// vertex keys, so that lengths along a propagation path strictly increase).
    fn longest_free(&self, f: u32) -> Option<(u32, u32)> {
        (0..3)
            .map(|e| self.edge(f, e))
            .filter(|&(a, b)| !self.across(f, a, b).is_some_and(|g| self.is_frozen(g)))
            .max_by(|&(a, b), &(c, d)| {
                let l = |x: u32, y: u32| self.mesh.positions[x as usize].distance(self.mesh.positions[y as usize]);
                l(a, b).total_cmp(&l(c, d)).then(key(a, b).cmp(&key(c, d)))
            })
    }

    /// Halve face `f`'s longest edge conformingly by Rivara's longest-edge propagation path
    /// (LEPP; M.-C. Rivara, "New longest-edge algorithms for the refinement and/or improvement
    /// of unstructured triangulations", IJNME 40, 1997): the face across an edge that is not
    /// its own longest is halved along its longest first, and so on until two faces share
    /// their longest edge (or it lies on the boundary), which is halved. Repeated until `f`'s
    /// edge is halved. Halving a face's short edge from the other side would cut it into two
    /// slivers; longest-edge bisection keeps every angle above half the smallest angle of
    /// the mesh. Each halving leaves the mesh conforming, so the path may stop after any of
    /// them: it does once it has added `room` vertices, which bounds a strip's growth where
    /// slivers make a path long.
    fn bisect_longest(&mut self, f: u32, room: usize) {
        let Some((a0, b0)) = self.longest_free(f) else {
            return;
        };
        let start = self.mesh.positions.len();
        // a path's edges strictly lengthen, so it ends within the mesh's edge count; the cap
        // only guards against a defect
        for _ in 0..self.edges.len() + 1 {
            if self.split.contains_key(&key(a0, b0)) || self.mesh.positions.len() >= start + room {
                return;
            }
            let mut t = f;
            let Some(mut edge) = self.longest_free(t) else {
                return;
            };
            for _ in 0..self.edges.len() + 1 {
                match self.across(t, edge.0, edge.1) {
                    Some(g) if !self.is_frozen(g) => match self.longest_free(g) {
                        Some(next) if key(next.0, next.1) != key(edge.0, edge.1) => {
                            (t, edge) = (g, next);
                        }
                        _ => break,
                    },
                    _ => break,
                }
            }
            let g = self.across(t, edge.0, edge.1).filter(|&g| !self.is_frozen(g));
            self.bisect(t, edge.0, edge.1, g);
        }
    }

    /// Halve edge (a, b) of face `f` (and of `g`, the face across it).
    fn bisect(&mut self, f: u32, a: u32, b: u32, g: Option<u32>) {
        let (p, n) = match self.mids.remove(&key(a, b)) {
            Some(mid) => mid,
            None => self.midpoint(f, a, b),
        };
        let m = self.mesh.positions.len() as u32;
        self.mesh.positions.push(p);
        self.mesh.normals.push(n);
        let (ca, cb) = (self.mesh.on_curve[a as usize], self.mesh.on_curve[b as usize]);
        let along = self.on_patch_edge(f, a, b).is_some();
        self.mesh
            .on_curve
            .push(if along && ca.is_some() && ca == cb { ca } else { None });
        self.split.insert(key(a, b), m);
        for face in std::iter::once(f).chain(g) {
            self.halve(face, a, b, m);
        }
    }

    /// Replace face `f` by its two halves at midpoint `m` of its edge (a, b).
    fn halve(&mut self, f: u32, a: u32, b: u32, m: u32) {
        let face = self.faces[f as usize];
        let e = (0..3)
            .find(|&e| {
                let (x, y) = self.edge(f, e);
                key(x, y) == key(a, b)
            })
            .expect("the halved edge is the face's");
        let (i, j, k) = (e, (e + 1) % 3, (e + 2) % 3);
        let uv = [
            0.5 * (face.uv[i][0] + face.uv[j][0]),
            0.5 * (face.uv[i][1] + face.uv[j][1]),
        ];
        let n = self.normal_in(f, i, j, uv);
        self.unlink(f);
        let first = Face {
            v: [face.v[i], m, face.v[k]],
            uv: [face.uv[i], uv, face.uv[k]],
            n: [face.n[i], n, face.n[k]],
            ..face
        };
        let second = Face {
            v: [m, face.v[j], face.v[k]],
            uv: [uv, face.uv[j], face.uv[k]],
            n: [n, face.n[j], face.n[k]],
            ..face
        };
        self.faces[f as usize] = first;
        self.faces.push(second);
        self.link(f);
        self.link(self.faces.len() as u32 - 1);
    }

    /// The patch edge (E0, E1, E2) that face `f`'s edge (a, b) lies on, if any, with the
    /// edge parameter of its midpoint.
    fn on_patch_edge(&self, f: u32, a: u32, b: u32) -> Option<(usize, f64)> {
        let face = &self.faces[f as usize];
        let at = |x: u32| face.v.iter().position(|&y| y == x).expect("vertex of the face");
        let (p, q) = (face.uv[at(a)], face.uv[at(b)]);
        on_edge(p, q)
    }

    /// Surface point and normal at the midpoint of face `f`'s edge (a, b), in its patch.
    fn midpoint(&self, f: u32, a: u32, b: u32) -> (Point3, Vec3) {
        let face = &self.faces[f as usize];
        let at = |x: u32| face.v.iter().position(|&y| y == x).expect("vertex of the face");
        let (p, q) = (face.uv[at(a)], face.uv[at(b)]);
        let patch = &self.patches[face.strip as usize][face.tri as usize];
        match on_edge(p, q) {
            Some((e, t)) => patch.edge_point(e, t),
            None => patch.point_normal(0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])),
        }
    }

    /// The normal of face `f`'s patch at parameter `uv`, the midpoint of its corners `i`, `j`.
    fn normal_in(&self, f: u32, i: usize, j: usize, uv: [f64; 2]) -> Vec3 {
        let face = &self.faces[f as usize];
        let patch = &self.patches[face.strip as usize][face.tri as usize];
        match on_edge(face.uv[i], face.uv[j]) {
            Some((e, t)) => patch.edge_normal(e, t),
            None => patch.normal(uv[0], uv[1]),
        }
    }

    /// The refined mesh: faces in their slots' order per strip, bridge chains through the new
    /// midpoints.
    fn finish(self, base: usize) -> Mesh {
        let Work {
            mut mesh, faces, split, ..
        } = self;
        for s in mesh.strips.iter_mut() {
            s.clear();
        }
        for p in mesh.face_params.iter_mut() {
            p.clear();
        }
        for f in &faces {
            mesh.strips[f.strip as usize].push(f.v.map(VertexId));
            mesh.face_params[f.strip as usize].push((f.tri, f.uv));
        }
        for chains in mesh.bridge_chains.iter_mut() {
            for chain in chains.iter_mut() {
                let mut out = vec![chain[0].0];
                for w in chain.windows(2) {
                    expand(&split, w[0].0, w[1].0, &mut out);
                }
                *chain = out.into_iter().map(VertexId).collect();
            }
        }
        mesh.refined_vertices = mesh.positions.len() - base;
        mesh
    }
}

/// Append the vertices after `a` up to `b` along the (possibly halved) edge (a, b).
fn expand(split: &HashMap<(u32, u32), u32>, a: u32, b: u32, out: &mut Vec<u32>) {
    // an explicit stack: a chain halved many times is not a deep recursion
    let mut todo = vec![(a, b)];
    while let Some((x, y)) = todo.pop() {
        match split.get(&key(x, y)) {
            Some(&m) => {
                todo.push((m, y));
                todo.push((x, m));
            }
            None => out.push(y),
        }
    }
}

/// The patch edge that the parameter segment p–q lies on, and its midpoint's edge parameter
/// (E0 = V1→V2: u + v = 1, t = v; E1 = V2→V0: u = 0, t = 1 − v; E2 = V0→V1: v = 0, t = u).
fn on_edge(p: [f64; 2], q: [f64; 2]) -> Option<(usize, f64)> {
    let (u, v) = (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]));
    if p[1] == 0.0 && q[1] == 0.0 {
        Some((2, u))
    } else if p[0] == 0.0 && q[0] == 0.0 {
        Some((1, 1.0 - v))
    } else if (p[0] + p[1] - 1.0).abs() < 1e-12 && (q[0] + q[1] - 1.0).abs() < 1e-12 {
        Some((0, v))
    } else {
        None
    }
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}
