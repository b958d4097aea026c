//! Physical lower bounds on the strain of any flattening (../shared/research/flattening.md §4).
//!
//! Let f map a geodesic disk D of radius r (centre c) injectively into the plane with local
//! stretches (Jacobian singular values) in [a, b]. With the best global scale the largest
//! principal strain of f is at least (q − 1)/(q + 1) whenever b/a ≥ q, and:
//!
//! - **K ≥ k > 0 on D — Milnor's bound** (J. Milnor, "A problem in cartography", Amer. Math.
//!   Monthly 76 (1969) 1101–1112). The image contains the disk of radius a·r about f(c) (a
//!   straight segment from f(c) to the image's boundary pulls back to a curve from c to the rim,
//!   of length ≥ r), so the image of the rim is at least 2π·a·r long; it is at most b times the
//!   rim's length, which by the Günther–Bishop comparison (Jacobi fields, J″ + K J = 0) is at
//!   most 2π sin(α)/√k, α = r√k. So q = α / sin α (≈ 1 + α²/6: a strain of ≈ K r²/12).
//! - **K ≤ −k < 0 on D — the area form of the same argument.** Every point of D is within r
//!   of c, so the image lies in the disk of radius b·r about f(c) and its area is at most
//!   π b² r²; it is at least a² times D's area, which by Günther's comparison is at least
//!   2π (cosh α − 1)/k. So q² = 2 (cosh α − 1)/α², q = sinh(α/2)/(α/2) (≈ 1 + α²/24: a strain
//!   of ≈ |K| r²/48).
//! - **The long-strip estimate** K w²/16 for a strip of width w (linear plane-stress theory; an
//!   estimate, not a bound).
//!
//! [`disk_floor`] applies the same two arguments to geodesic disks of a piece's own triangle
//! mesh, whose curvature is its angle defects: it needs no curvature bound of one sign, only
//! the defects inside the disk weighted by their depth. Every disk inside the piece gives a
//! bound, and the best one found is the piece's floor.

use super::TriMesh;

use crate::geom::{Point3, distance_to_segment};

/// Lower bound on the max strain of a geodesic disk of radius `r` whose Gaussian curvature is
/// everywhere at least `k` (when `k > 0`) or everywhere at most `k` (when `k < 0`); 0 for
/// `k = 0`.
pub fn disk_bound(k: f64, r: f64) -> f64 {
    if r <= 0.0 || k == 0.0 || !k.is_finite() {
        return 0.0;
    }
    let alpha = r * k.abs().sqrt();
    let q = if k > 0.0 {
        if alpha >= std::f64::consts::PI {
            return 1.0; // a whole sphere or more: no flattening at all
        }
        alpha / alpha.sin()
    } else {
        (alpha / 2.0).sinh() / (alpha / 2.0)
    };
    (q - 1.0) / (q + 1.0)
}

/// Milnor's bound alone: a disk of radius `r` at curvature `k > 0` (0 for `k ≤ 0`).
pub fn milnor(k: f64, r: f64) -> f64 {
    if k > 0.0 { disk_bound(k, r) } else { 0.0 }
}

/// The strip estimate |K| w² / 16.
pub fn strip_estimate(k: f64, w: f64) -> f64 {
    k.abs() * w * w / 16.0
}

/// How many disk centres [`disk_floor`] tries on a piece in the pipeline: enough to find the
/// curved places of a strip (the bound only grows with more).
pub const CENTRES: usize = 48;

/// The best disk found by [`disk_floor`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskFloor {
    /// The lower bound on the max principal strain.
    pub strain: f64,
    /// The disk's centre (a mesh vertex).
    pub centre: Point3,
    /// Its geodesic radius.
    pub radius: f64,
    /// The mean Gaussian curvature the bound implies inside the disk (for a disk of constant
    /// curvature K it is K): positive from the rim argument, negative from the area argument.
    pub curvature: f64,
}

impl DiskFloor {
    const NONE: DiskFloor = DiskFloor {
        strain: 0.0,
        centre: Point3::ORIGIN,
        radius: 0.0,
        curvature: 0.0,
    };
}

/// The best geodesic-disk bound on the max strain of any flattening of a triangle mesh of
/// disk topology (`boundary`: its boundary loop), searched over at most `centres` vertices
/// spread through the vertex order and every radius at which a vertex enters the disk.
///
/// On a triangle mesh the curvature sits at the interior vertices, as angle defects
/// δ_v = 2π − Σ(corner angles at v). For a geodesic disk D(r) about c the rim length L(r)
/// obeys L′(r) ≤ 2π − Σ_{d_v < r} δ_v (Fiala 1941, Hartman 1964: Gauss–Bonnet on D(r), whose
/// Euler characteristic is at most 1), so L(r) ≤ 2πr − Σ_v δ_v (r − d_v)₊ and Milnor's argument
/// gives b/a ≥ 2πr / L(r): the disk's whole curvature counts, weighted by depth, whatever the
/// signs. Where every vertex of the disk has δ_v ≤ 0 there is no cut locus, the rim length is
/// exactly 2πr + Σ|δ_v|(r − d_v)₊, the area is πr² + Σ|δ_v|(r − d_v)₊²/2, and the area argument
/// gives (b/a)² ≥ A(r)/(πr²). A single vertex gives b/a ≥ 2π/(2π − δ), the mesh-exact floor of a
/// cone point.
///
/// Geodesic distances are bracketed, never guessed: shortest paths along edges (Dijkstra) are
/// never shorter than d_v, straight lines never longer, and each term uses the side that keeps
/// the bound true — edge paths for δ_v > 0 in the rim form and for the area form, straight
/// lines for δ_v < 0 in the rim form and for deciding that a positive vertex may be inside. A
/// disk stays inside the piece while r is below the straight distance from c to the boundary.
/// The bound is on the principal strain (singular values − 1); an edge's strain lies between
/// its triangles' principal strains.
pub fn disk_floor(mesh: &TriMesh, boundary: &[u32], centres: usize) -> DiskFloor {
    let n = mesh.positions.len();
    if n == 0 || boundary.len() < 3 {
        return DiskFloor::NONE;
    }
    let p = &mesh.positions;
    let defect = angle_defects(mesh, boundary);
    if defect.iter().all(|d| *d == 0.0) {
        return DiskFloor::NONE; // developable: no disk has any curvature
    }
    let unique = unique_edges(&mesh.faces);
    let edges = Graph::new(
        n,
        unique
            .iter()
            .map(|&(a, b)| (a, b, p[a as usize].distance(p[b as usize]))),
    );
    let outline: Vec<Point3> = boundary.iter().map(|&v| p[v as usize]).collect();
    let mut interior_flag = vec![true; n];
    boundary.iter().for_each(|&v| interior_flag[v as usize] = false);
    let interior: Vec<usize> = (0..n).filter(|&v| interior_flag[v]).collect();
    if interior.is_empty() {
        return DiskFloor::NONE;
    }
    let search = Search {
        p,
        defect: &defect,
        outline: &outline,
    };
    // straight distance to the outline, and the best disk, of each vertex tried as a centre
    let mut inside = vec![f64::NAN; n];
    let mut tried: Vec<Option<DiskFloor>> = vec![None; n];
    let mut at_centre = |c: usize| -> DiskFloor {
        *tried[c].get_or_insert_with(|| {
            inside[c] = search.inside(c);
            search.at(c, inside[c], &shortest_paths(&edges, c, inside[c]))
        })
    };
    // centres spread through the vertex order
    let stride = interior.len().div_ceil(centres.max(1));
    let mut ranked: Vec<(usize, DiskFloor)> = interior
        .iter()
        .copied()
        .skip(stride / 2)
        .step_by(stride)
        .map(|c| (c, at_centre(c)))
        .collect();
    // climb from the best centres to better neighbours
    ranked.sort_by(|a, b| b.1.strain.total_cmp(&a.1.strain).then(a.0.cmp(&b.0)));
    for &(start, _) in ranked.iter().take(CLIMBS) {
        let mut at = (start, at_centre(start));
        for _ in 0..CLIMB_STEPS {
            let mut next = at;
            for &(w, _) in edges.neighbours(at.0) {
                let w = w as usize;
                if !interior_flag[w] {
                    continue; // a boundary vertex
                }
                let f = at_centre(w);
                if f.strain > next.1.strain {
                    next = (w, f);
                }
            }
            if next.0 == at.0 {
                break;
            }
            at = next;
        }
    }
    // the best few again with shorter (still never too short) paths through the faces
    let mut ranked: Vec<(usize, DiskFloor)> = tried
        .into_iter()
        .enumerate()
        .filter_map(|(c, f)| f.map(|f| (c, f)))
        .collect();
    ranked.sort_by(|a, b| b.1.strain.total_cmp(&a.1.strain).then(a.0.cmp(&b.0)));
    let mut best = DiskFloor::NONE;
    for &(c, coarse) in ranked.iter().take(REFINED) {
        // only the faces with a corner in the disk's ball: paths in fewer faces are still
        // paths on the surface, so their lengths stay upper bounds
        let r = inside[c];
        let near: Vec<[u32; 3]> = mesh
            .faces
            .iter()
            .filter(|f| f.iter().any(|&v| p[v as usize].distance(p[c]) < r))
            .copied()
            .collect();
        let steiner = SteinerGraph::new(p, &near, &unique_edges(&near), STEINER_POINTS);
        let fine = search.at(c, r, &steiner.shortest_paths(c, r));
        for f in [coarse, fine] {
            if f.strain > best.strain {
                best = f;
            }
        }
    }
    best
}

/// How many of the best centres [`disk_floor`] climbs from, and for at most how many steps.
const CLIMBS: usize = 3;
const CLIMB_STEPS: usize = 40;
/// How many of the best centres are measured again with paths through the faces.
const REFINED: usize = 3;
/// Points per edge for those paths.
const STEINER_POINTS: usize = 3;

/// What every centre of [`disk_floor`] is measured against.
struct Search<'a> {
    p: &'a [Point3],
    defect: &'a [f64],
    outline: &'a [Point3],
}

impl Search<'_> {
    /// Straight distance from vertex `c` to the outline: every disk about c of a smaller
    /// geodesic radius lies inside the piece.
    fn inside(&self, c: usize) -> f64 {
        distance_to_loop(self.p[c], self.outline)
    }

    /// The best bound of the disks about `c` of radius below `inside`, given upper bounds
    /// `path` on the geodesic distances from c.
    fn at(&self, c: usize, inside: f64, path: &[f64]) -> DiskFloor {
        let (p, tau) = (self.p, std::f64::consts::TAU);
        let mut events: Vec<Event> = Vec::new();
        for v in 0..p.len() {
            let (d, line) = (path[v], p[c].distance(p[v]));
            let delta = self.defect[v];
            if delta > 0.0 {
                events.push(Event {
                    at: d,
                    delta,
                    kind: Kind::Rim,
                });
                events.push(Event {
                    at: line,
                    delta,
                    kind: Kind::Positive,
                });
            } else if delta < 0.0 {
                events.push(Event {
                    at: line,
                    delta,
                    kind: Kind::Rim,
                });
                events.push(Event {
                    at: d,
                    delta,
                    kind: Kind::Area,
                });
            }
        }
        events.retain(|e| e.at < inside);
        events.sort_by(|x, y| x.at.total_cmp(&y.at));
        let candidate = |sums: &Sums, r: f64| -> Option<DiskFloor> {
            // the rim form: L(r) ≤ 2πr − (r·Σδ − Σδd)
            let s = r * sums.rim_delta - sums.rim_moment;
            let rim = (s > 0.0).then(|| {
                let q = tau * r / (tau * r - s).max(f64::MIN_POSITIVE);
                (q, 3.0 * s / (std::f64::consts::PI * r * r * r))
            });
            // the area form, while no positive vertex may be inside
            let area = (sums.positive_inside == 0 && sums.area_delta > 0.0).then(|| {
                let extra = (r * r * sums.area_delta - 2.0 * r * sums.area_moment + sums.area_square) / 2.0;
                let q = (1.0 + extra / (std::f64::consts::PI * r * r)).sqrt();
                (q, -12.0 * extra / (std::f64::consts::PI * r.powi(4)))
            });
            let (q, k) = match (rim, area) {
                (Some(a), Some(b)) => {
                    if a.0 >= b.0 {
                        a
                    } else {
                        b
                    }
                }
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => return None,
            };
            (q.is_finite() && q > 1.0).then(|| DiskFloor {
                strain: ((q - 1.0) / (q + 1.0)).min(1.0),
                centre: p[c],
                radius: r,
                curvature: k,
            })
        };
        let mut best = DiskFloor::NONE;
        let mut keep = |f: Option<DiskFloor>| {
            if let Some(f) = f.filter(|f| f.strain > best.strain) {
                best = f;
            }
        };
        let mut sums = Sums::default();
        for e in &events {
            // the disk of radius e.at, before the vertex on its rim counts
            keep(candidate(&sums, e.at));
            match e.kind {
                Kind::Rim => {
                    sums.rim_delta += e.delta;
                    sums.rim_moment += e.delta * e.at;
                }
                Kind::Positive => sums.positive_inside += 1,
                Kind::Area => {
                    let m = -e.delta;
                    sums.area_delta += m;
                    sums.area_moment += m * e.at;
                    sums.area_square += m * e.at * e.at;
                }
            }
        }
        keep(candidate(&sums, inside));
        best
    }
}

/// The mesh's vertices plus `k` points on every edge, each joined by straight segments to
/// every point on the other sides of its faces: a path in it runs on the surface, so its
/// length is never below the geodesic distance, and it is much closer to it than an edge path.
struct SteinerGraph {
    vertices: usize,
    graph: Graph,
}

impl SteinerGraph {
    /// The graph of `faces` on `p`; `unique`: their edges, each once as (lower, higher)
    /// vertex, sorted.
    fn new(p: &[Point3], faces: &[[u32; 3]], unique: &[(u32, u32)], k: usize) -> SteinerGraph {
        let n = p.len();
        let mut position: Vec<Point3> = p.to_vec();
        position.resize(n + unique.len() * k, Point3::ORIGIN);
        for (e, &(a, b)) in unique.iter().enumerate() {
            for i in 0..k {
                let t = (i + 1) as f64 / (k + 1) as f64;
                position[n + e * k + i] = p[a as usize].lerp(p[b as usize], t);
            }
        }
        let mut links: Vec<(u32, u32)> = Vec::with_capacity(unique.len() * (k + 1) + faces.len() * 3 * k * (k + 3));
        // the points of edge e from its lower end (t = 0) to its higher (t = k + 1)
        let node = |e: usize, t: usize| -> u32 {
            match t {
                0 => unique[e].0,
                t if t == k + 1 => unique[e].1,
                t => (n + e * k + t - 1) as u32,
            }
        };
        // along each edge, consecutive points
        for e in 0..unique.len() {
            links.extend((0..=k).map(|t| (node(e, t), node(e, t + 1))));
        }
        // across each face, every inner point of a side to every point of the next side and
        // to the corner opposite (each pair of sides once)
        let edge_of = |a: u32, b: u32| {
            unique
                .binary_search(&(a.min(b), a.max(b)))
                .expect("a face's side is a mesh edge")
        };
        for f in faces {
            let sides = [edge_of(f[0], f[1]), edge_of(f[1], f[2]), edge_of(f[2], f[0])];
            for j in 0..3 {
                let (this, next, far) = (sides[j], sides[(j + 1) % 3], f[(j + 2) % 3]);
                for x in 1..=k {
                    links.extend((0..=k + 1).map(|t| (node(this, x), node(next, t))));
                    links.push((node(this, x), far));
                }
            }
        }
        let graph = Graph::new(
            position.len(),
            links
                .into_iter()
                .map(|(a, b)| (a, b, position[a as usize].distance(position[b as usize]))),
        );
        SteinerGraph { vertices: n, graph }
    }

    /// Upper bounds on the geodesic distances from vertex `from` to every vertex.
    fn shortest_paths(&self, from: usize, limit: f64) -> Vec<f64> {
        let mut d = shortest_paths(&self.graph, from, limit);
        d.truncate(self.vertices);
        d
    }
}

/// Every edge of `faces` once, as (lower, higher) vertex, sorted.
fn unique_edges(faces: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let mut e: Vec<(u32, u32)> = faces
        .iter()
        .flat_map(|f| (0..3).map(move |j| (f[j].min(f[(j + 1) % 3]), f[j].max(f[(j + 1) % 3]))))
        .collect();
    e.sort_unstable();
    e.dedup();
    e
}

/// An undirected weighted graph in compressed rows.
struct Graph {
    start: Vec<usize>,
    to: Vec<(u32, f64)>,
}

impl Graph {
    fn new(nodes: usize, links: impl Iterator<Item = (u32, u32, f64)> + Clone) -> Graph {
        let mut start = vec![0usize; nodes + 1];
        for (a, b, _) in links.clone() {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for i in 0..nodes {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut to = vec![(0u32, 0.0); start[nodes]];
        for (a, b, l) in links {
            to[fill[a as usize]] = (b, l);
            fill[a as usize] += 1;
            to[fill[b as usize]] = (a, l);
            fill[b as usize] += 1;
        }
        Graph { start, to }
    }

    fn neighbours(&self, v: usize) -> &[(u32, f64)] {
        &self.to[self.start[v]..self.start[v + 1]]
    }

    fn len(&self) -> usize {
        self.start.len() - 1
    }
}

/// The angle defect 2π − Σ(corner angles) of every interior vertex (0 on `boundary`, and for
/// a flat vertex up to rounding): the discrete Gaussian curvature, ∫∫K dA over the vertex's
/// share of the surface (Descartes; Gauss–Bonnet on a polyhedral surface).
pub(super) fn angle_defects(mesh: &TriMesh, boundary: &[u32]) -> Vec<f64> {
    let p = &mesh.positions;
    let mut defect = vec![std::f64::consts::TAU; p.len()];
    for f in &mesh.faces {
        for j in 0..3 {
            let (a, b, c) = (f[j] as usize, f[(j + 1) % 3] as usize, f[(j + 2) % 3] as usize);
            defect[a] -= (p[b] - p[a]).angle_between(p[c] - p[a]);
        }
    }
    for &b in boundary {
        defect[b as usize] = 0.0; // turning of the outline, not curvature
    }
    for d in &mut defect {
        if d.abs() < DEFECT_ROUND_OFF {
            *d = 0.0;
        }
    }
    defect
}

/// The mean Gaussian curvature of a mesh: Σ angle defects / area (0 for no area).
pub fn mean_curvature(mesh: &TriMesh, boundary: &[u32]) -> f64 {
    let area: f64 = (0..mesh.faces.len()).map(|f| mesh.face_area(f)).sum();
    let defect: f64 = angle_defects(mesh, boundary).iter().sum();
    if area > 0.0 { defect / area } else { 0.0 }
}

/// Angle defects below this (radians) are rounding of a flat vertex's angle sum.
const DEFECT_ROUND_OFF: f64 = 1e-12;

#[derive(Clone, Copy, Debug)]
enum Kind {
    /// The vertex enters the rim sum (at its edge-path distance if δ > 0, straight if δ < 0).
    Rim,
    /// A positive vertex may be inside from here on (straight distance): the area form stops.
    Positive,
    /// A negative vertex enters the area sum (edge-path distance).
    Area,
}

#[derive(Clone, Copy, Debug)]
struct Event {
    at: f64,
    delta: f64,
    kind: Kind,
}

/// Running sums of a sweep over the disk's radius.
#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    rim_delta: f64,
    rim_moment: f64,
    positive_inside: usize,
    area_delta: f64,
    area_moment: f64,
    area_square: f64,
}

/// Euclidean distance from `p` to the closed polyline `ring`.
fn distance_to_loop(p: Point3, ring: &[Point3]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| distance_to_segment(p, ring[i], ring[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// Shortest path lengths in a graph from `from`, explored up to `limit` (farther nodes: ∞).
fn shortest_paths(graph: &Graph, from: usize, limit: f64) -> Vec<f64> {
    use std::cmp::Reverse;
    let mut d = vec![f64::INFINITY; graph.len()];
    let mut heap = std::collections::BinaryHeap::new();
    d[from] = 0.0;
    // non-negative f64 order as their bit patterns
    heap.push(Reverse((0u64, from as u32)));
    while let Some(Reverse((bits, v))) = heap.pop() {
        let dv = f64::from_bits(bits);
        if dv > d[v as usize] || dv > limit {
            continue;
        }
        for &(w, l) in graph.neighbours(v as usize) {
            let dw = dv + l;
            if dw < d[w as usize] {
                d[w as usize] = dw;
                heap.push(Reverse((dw.to_bits(), w)));
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_degree_cap_floor_is_2_305_percent() {
        // unit sphere, cap of half-angle 30°: r = π/6
        let f = milnor(1.0, std::f64::consts::PI / 6.0);
        assert!((f - 0.02305).abs() < 5e-5, "{f}");
        assert_eq!(milnor(-1.0, 1.0), 0.0);
    }

    #[test]
    fn the_negative_bound_is_the_area_comparison() {
        // q² = 2(cosh α − 1)/α², and for small α the strain is ≈ α²/48
        let (k, r) = (-4.0, 0.3);
        let a: f64 = 0.6;
        let q = (2.0 * (a.cosh() - 1.0) / (a * a)).sqrt();
        assert!((disk_bound(k, r) - (q - 1.0) / (q + 1.0)).abs() < 1e-15);
        assert!((disk_bound(-1.0, 0.01) / (1e-4 / 48.0) - 1.0).abs() < 1e-3);
        assert!((disk_bound(1.0, 0.01) / (1e-4 / 12.0) - 1.0).abs() < 1e-3);
        assert_eq!(disk_bound(0.0, 1.0), 0.0);
    }

    /// The floor of a triangulated 30° cap approaches Milnor's 2.305 %, from below: the disk
    /// about the pole reaches the straight distance to the rim, and edge paths overestimate
    /// distances.
    #[test]
    fn a_triangulated_cap_gets_nearly_milnors_floor() {
        let mesh = TriMesh::spherical_cap(30f64.to_radians(), 24);
        let boundary = mesh.disk().expect("the cap is a disk").boundary;
        let f = disk_floor(&mesh, &boundary, usize::MAX);
        assert!(f.centre.distance(Point3::new(0.0, 0.0, 1.0)) < 1e-12, "{f:?}");
        let milnor = milnor(1.0, 30f64.to_radians());
        assert!(
            f.strain < milnor && f.strain > 0.95 * milnor,
            "{} vs {milnor}",
            f.strain
        );
        assert!(f.curvature > 0.95 && f.curvature < 1.0, "{f:?}");
    }

    /// One cone point: the disk about it gives b/a = 2π/(2π − δ) exactly.
    #[test]
    fn a_cone_point_gives_the_mesh_exact_floor() {
        let (h, m) = (0.3, 7);
        let mut positions = vec![Point3::new(0.0, 0.0, h)];
        positions.extend((0..m).map(|j| {
            let phi = std::f64::consts::TAU * j as f64 / m as f64;
            Point3::new(phi.cos(), phi.sin(), 0.0)
        }));
        let faces = (0..m as u32).map(|j| [0, 1 + j, 1 + (j + 1) % m as u32]).collect();
        let mesh = TriMesh { positions, faces };
        let boundary: Vec<u32> = (1..=m as u32).collect();
        let corner = (mesh.positions[1] - mesh.positions[0]).angle_between(mesh.positions[2] - mesh.positions[0]);
        let delta = std::f64::consts::TAU - m as f64 * corner;
        let q = std::f64::consts::TAU / (std::f64::consts::TAU - delta);
        let f = disk_floor(&mesh, &boundary, 1);
        assert!((f.strain - (q - 1.0) / (q + 1.0)).abs() < 1e-12, "{f:?} vs q {q}");
    }

    /// A developable mesh (a cylinder patch) has no floor; a saddle gets one from the area form.
    #[test]
    fn a_cylinder_has_no_floor_and_a_saddle_has_one() {
        let grid = |z: &dyn Fn(f64, f64) -> Point3| {
            let mesh = TriMesh::grid(13, 13, |u, v| z(u - 0.5, v - 0.5));
            let boundary = mesh.disk().expect("a grid is a disk").boundary;
            disk_floor(&mesh, &boundary, 200)
        };
        let cylinder = grid(&|x, y| Point3::new(x.sin(), y, 1.0 - x.cos()));
        assert_eq!(cylinder.strain, 0.0, "{cylinder:?}");
        let saddle = grid(&|x, y| Point3::new(x, y, 0.5 * (x * x - y * y)));
        assert!(saddle.strain > 0.0 && saddle.curvature < 0.0, "{saddle:?}");
        // K = −1 at the centre: the bound is below that of a disk of constant K = −1
        assert!(saddle.strain < disk_bound(-1.0, saddle.radius), "{saddle:?}");
    }
}
