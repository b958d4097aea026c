//! Pattern pieces from the skinned surface: each strip's faces become one piece; an annular
//! strip (closed contours) is first cut open along the shortest path between its two
//! boundary loops through interior vertices (on a developable strip, a ruling).

use std::collections::{BTreeMap, BTreeSet, BinaryHeap};

use crate::skin::tessellate::Mesh;

use rayon::prelude::*;

use super::{Flat, FlattenError, FlattenOptions, TriMesh, flatten_weighted};

/// One flattened strip.
#[derive(Clone, Debug)]
pub struct StripPiece {
    /// Strip index K (between curves K and K + 1).
    pub strip: usize,
    /// The piece's mesh (after the cut, if any).
    pub mesh: TriMesh,
    /// Global skin-mesh vertex of each piece vertex.
    pub global: Vec<u32>,
    /// The contour curve each piece vertex lies on.
    pub on_curve: Vec<Option<u32>>,
    /// The flattening.
    pub flat: Flat,
    /// 3D length of the cut, mm (0 for open strips).
    pub cut_length: f64,
    /// The rulings (bridges between the two contours' samples) as straight 2D segments: the
    /// bending or roll lines of a plate, the grain references of a panel.
    pub rulings: Vec<[[f64; 2]; 2]>,
}

impl StripPiece {
    /// Outline edges (piece vertex pairs) along contour `c`: the seam with the neighbour.
    fn seam_edges(&self, c: u32) -> impl Iterator<Item = (usize, usize)> + '_ {
        let b = &self.flat.disk.boundary;
        let n = b.len();
        (0..n)
            .map(move |w| (b[w] as usize, b[(w + 1) % n] as usize))
            .filter(move |&(a, z)| self.on_curve[a] == Some(c) && self.on_curve[z] == Some(c))
    }

    /// The seam along contour `c` as a polyline of piece vertices, running from the end whose
    /// skin-mesh vertex has the lower index (the same end on both pieces that share it).
    pub fn seam_polyline(&self, c: u32) -> Vec<usize> {
        let b = &self.flat.disk.boundary;
        let n = b.len();
        let on = |w: usize| self.on_curve[b[w % n] as usize] == Some(c);
        // start where the run along c begins in boundary order
        let Some(start) = (0..n).find(|&w| on(w) && on(w + 1) && !(on(w + n - 1) && on(w))) else {
            return Vec::new();
        };
        let mut run = vec![b[start] as usize];
        let mut w = start;
        while on(w + 1) && run.len() <= n {
            w += 1;
            run.push(b[w % n] as usize);
        }
        if self.global[run[0]] > self.global[*run.last().expect("non-empty")] {
            run.reverse();
        }
        run
    }

    /// Match marks on the seam along contour `c`: short ticks into the piece, `tick` long, at
    /// every `spacing` of arc length (3D) from the seam's start, as 2D segments.
    pub fn match_marks(&self, c: u32, spacing: f64, tick: f64) -> Vec<[[f64; 2]; 2]> {
        let run = self.seam_polyline(c);
        let mut out = Vec::new();
        if run.len() < 2 || spacing <= 0.0 {
            return out;
        }
        let mut next = spacing;
        let mut s = 0.0;
        for w in run.windows(2) {
            let (a, b) = (w[0], w[1]);
            let l3 = self.mesh.positions[a].distance(self.mesh.positions[b]);
            while next <= s + l3 && l3 > 0.0 {
                let t = (next - s) / l3;
                let (p, q) = (self.flat.uv[a], self.flat.uv[b]);
                let at = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
                let d = [q[0] - p[0], q[1] - p[1]];
                let len = (d[0] * d[0] + d[1] * d[1]).sqrt().max(f64::MIN_POSITIVE);
                // the outline runs counter-clockwise, so the inside is to the left of the
                // boundary direction; the seam may run either way along it
                let along_boundary = self.boundary_direction(a, b);
                let left = [-d[1] / len * along_boundary, d[0] / len * along_boundary];
                out.push([at, [at[0] + tick * left[0], at[1] + tick * left[1]]]);
                next += spacing;
            }
            s += l3;
        }
        out
    }

    /// +1 when a → b follows the counter-clockwise outline, −1 when it runs against it.
    fn boundary_direction(&self, a: usize, b: usize) -> f64 {
        let bd = &self.flat.disk.boundary;
        let n = bd.len();
        let fwd = (0..n).any(|w| bd[w] as usize == a && bd[(w + 1) % n] as usize == b);
        if fwd { 1.0 } else { -1.0 }
    }

    /// 2D length of the seam along contour `c`.
    pub fn seam_length_2d(&self, c: u32) -> f64 {
        self.seam_edges(c)
            .map(|(a, z)| {
                let (p, q) = (self.flat.uv[a], self.flat.uv[z]);
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
            })
            .sum()
    }
}

/// The largest relative difference of a seam's 2D length between piece `i` and the
/// neighbours it shares a contour with (curve K with piece i − 1, curve K + 1 with i + 1).
pub fn seam_mismatch(pieces: &[StripPiece], i: usize) -> f64 {
    let (p, k) = (&pieces[i], pieces[i].strip as u32);
    [(i.checked_sub(1), k), (Some(i + 1), k + 1)]
        .into_iter()
        .filter_map(|(other, curve)| {
            let o = pieces.get(other?)?;
            let (a, b) = (p.seam_length_2d(curve), o.seam_length_2d(curve));
            (a + b > 0.0).then(|| (a - b).abs() / (0.5 * (a + b)))
        })
        .fold(0.0, f64::max)
}

/// An annular strip cut open: its mesh, global vertex ids, curve labels, triangle weights and
/// the cut's 3D length.
type Cut = (TriMesh, Vec<u32>, Vec<Option<u32>>, Vec<f64>, f64);

/// A screened cut: flipped triangles and max strain after the short solve, and where it got.
type Screened = (usize, f64, Vec<[f64; 2]>);

/// Local/global steps of the short solve that ranks the candidate cuts of an annular strip.
const SCREEN_ITERATIONS: usize = 120;
/// Candidate cuts (the best after screening) solved fully; the lower max strain is kept.
const FULL_SOLVES: usize = 2;

/// Flatten every strip of the mesh into one piece (strips in parallel).
pub fn flatten_strips(mesh: &Mesh, opts: &FlattenOptions) -> Result<Vec<StripPiece>, (usize, FlattenError)> {
    let strips = mesh.strips.len();
    (0..strips)
        .into_par_iter()
        .map(|k| {
            // the curves this piece shares with a neighbouring piece
            let seams: Vec<u32> = [(k > 0).then_some(k as u32), (k + 1 < strips).then_some(k as u32 + 1)]
                .into_iter()
                .flatten()
                .collect();
            piece(mesh, k, &mesh.strips[k], &seams, opts).map_err(|e| (k, e))
        })
        .collect()
}

fn piece(
    mesh: &Mesh,
    k: usize,
    faces: &[[u32; 3]],
    seams: &[u32],
    opts: &FlattenOptions,
) -> Result<StripPiece, FlattenError> {
    // local indexing, in order of first use (deterministic)
    let mut local: BTreeMap<u32, u32> = BTreeMap::new();
    let mut global = Vec::new();
    let mut lf = Vec::with_capacity(faces.len());
    for f in faces {
        lf.push(f.map(|g| {
            *local.entry(g).or_insert_with(|| {
                global.push(g);
                (global.len() - 1) as u32
            })
        }));
    }
    let tm0 = TriMesh {
        positions: global.iter().map(|&g| mesh.positions[g as usize]).collect(),
        faces: lf,
    };
    let on_curve0: Vec<Option<u32>> = global.iter().map(|&g| mesh.on_curve[g as usize]).collect();
    let weights_of = |tm: &TriMesh, on_curve: &[Option<u32>]| -> Vec<f64> {
        // triangles with an edge on a seam weigh more
        tm.faces
            .iter()
            .map(|f| {
                let on_seam = (0..3).any(|e| {
                    let (a, b) = (on_curve[f[e] as usize], on_curve[f[(e + 1) % 3] as usize]);
                    a.is_some() && a == b && seams.contains(&a.unwrap_or(u32::MAX))
                });
                if on_seam { opts.seam_weight } else { 1.0 }
            })
            .collect()
    };
    let (tm, global, on_curve, flat, cut_length) = if let Err(FlattenError::NotADisk(_)) = tm0.disk() {
        // an annulus: try the shortest cut overall and cuts starting at evenly spaced samples
        // of the lower contour; keep the flattening with the lowest max strain
        let lower: Vec<u32> = (0..tm0.positions.len() as u32)
            .filter(|&v| on_curve0[v as usize] == Some(k as u32))
            .collect();
        let mut starts: Vec<Option<u32>> = vec![None];
        for c in 0..opts.cut_candidates {
            if let Some(&v) = lower.get(c * lower.len() / opts.cut_candidates.max(1)) {
                starts.push(Some(v));
            }
        }
        // screen every cut with a short solve (SCREEN_ITERATIONS local/global steps), rank by
        // (flipped triangles, max strain), then solve the best one fully from where it got
        let candidates: Vec<Cut> = starts
            .into_iter()
            .filter_map(|start| {
                let (path, len) = cut_path(&tm0, start)?;
                let (mut tm, mut gl, mut oc) = (tm0.clone(), global.clone(), on_curve0.clone());
                cut_along(&mut tm, &mut gl, &mut oc, &path);
                let w = weights_of(&tm, &oc);
                Some((tm, gl, oc, w, len))
            })
            .collect();
        let screened: Vec<Option<Screened>> = candidates
            .par_iter()
            .map(|(tm, _, _, w, _)| {
                let disk = tm.disk().ok()?;
                let start = super::arap::tutte(tm, &disk.boundary).ok()?;
                let s = super::arap::solve(tm, &start, w, SCREEN_ITERATIONS, opts.tolerance).ok()?;
                let d = super::metrics::distortion(tm, &disk, &s.uv);
                Some((d.flipped_triangles, d.max_abs, s.uv))
            })
            .collect();
        let mut ranked: Vec<(usize, usize, f64)> = screened
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.as_ref().map(|s| (i, s.0, s.1)))
            .collect();
        ranked.sort_by(|a, b| a.1.cmp(&b.1).then(a.2.total_cmp(&b.2)).then(a.0.cmp(&b.0)));
        ranked.truncate(FULL_SOLVES);
        if ranked.is_empty() {
            return Err(FlattenError::NotADisk(
                "an annular strip with no interior path between its two boundaries to cut along".into(),
            ));
        }
        let solved: Vec<(usize, Result<Flat, FlattenError>)> = ranked
            .par_iter()
            .map(|&(i, _, _)| {
                let (tm, _, _, w, _) = &candidates[i];
                let init = screened[i].as_ref().map(|s| s.2.clone());
                (i, flatten_weighted(tm, init, w.clone(), opts))
            })
            .collect();
        let mut best: Option<(usize, Flat)> = None;
        let mut last_err = None;
        for (i, r) in solved {
            match r {
                Ok(f)
                    if best
                        .as_ref()
                        .is_none_or(|b| f.distortion.max_abs < b.1.distortion.max_abs) =>
                {
                    best = Some((i, f))
                }
                Ok(_) => {}
                Err(e) => last_err = Some(e),
            }
        }
        let Some((i, f)) = best else {
            return Err(last_err.expect("a solve failed"));
        };
        let (tm, gl, oc, _, len) = candidates.into_iter().nth(i).expect("picked");
        (tm, gl, oc, f, len)
    } else {
        let w = weights_of(&tm0, &on_curve0);
        let f = flatten_weighted(&tm0, None, w, opts)?;
        (tm0, global, on_curve0, f, 0.0)
    };
    // a vertex on the cut has two copies: take, for each ruling, the pair of copies that lie
    // on the same side (the pair whose flat length is nearest the 3D length)
    let mut copies: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (l, g) in global.iter().enumerate() {
        copies.entry(*g).or_default().push(l);
    }
    let corner = |c: usize, s: u32| mesh.corners.get(&(c as u32, s)).and_then(|g| copies.get(g));
    let rulings = mesh.bridges[k]
        .iter()
        .filter_map(|&(i, j)| {
            let (ca, cb) = (corner(k, i)?, corner(k + 1, j)?);
            let l3 = tm.positions[ca[0]].distance(tm.positions[cb[0]]);
            let mut best: Option<(f64, [[f64; 2]; 2])> = None;
            for &a in ca {
                for &b in cb {
                    let (p, q) = (flat.uv[a], flat.uv[b]);
                    let l2 = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                    if best.is_none_or(|x| (l2 - l3).abs() < x.0) {
                        best = Some(((l2 - l3).abs(), [p, q]));
                    }
                }
            }
            best.map(|b| b.1)
        })
        .collect();
    Ok(StripPiece {
        strip: k,
        mesh: tm,
        global,
        on_curve,
        flat,
        cut_length,
        rulings,
    })
}

/// Boundary loops' vertex sets of a mesh (edges on one face).
fn boundary_edges(m: &TriMesh) -> BTreeMap<[u32; 2], usize> {
    let mut count: BTreeMap<[u32; 2], usize> = BTreeMap::new();
    for f in &m.faces {
        for e in 0..3 {
            let (a, b) = (f[e], f[(e + 1) % 3]);
            *count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    count
}

/// The shortest edge path from one boundary loop (from vertex `start` on it, or from anywhere
/// on it) to the other through interior vertices.
fn cut_path(m: &TriMesh, start: Option<u32>) -> Option<(Vec<u32>, f64)> {
    let counts = boundary_edges(m);
    let n = m.positions.len();
    let mut adj: Vec<BTreeSet<u32>> = vec![BTreeSet::new(); n];
    let mut on_b = vec![false; n];
    for (e, c) in &counts {
        adj[e[0] as usize].insert(e[1]);
        adj[e[1] as usize].insert(e[0]);
        if *c == 1 {
            on_b[e[0] as usize] = true;
            on_b[e[1] as usize] = true;
        }
    }
    // label the boundary loops by flood fill along boundary edges
    let mut label = vec![usize::MAX; n];
    let mut loops = 0;
    for s in 0..n {
        if !on_b[s] || label[s] != usize::MAX {
            continue;
        }
        let mut stack = vec![s];
        label[s] = loops;
        while let Some(v) = stack.pop() {
            for &w in &adj[v] {
                let e = [(v as u32).min(w), (v as u32).max(w)];
                if counts.get(&e) == Some(&1) && label[w as usize] == usize::MAX {
                    label[w as usize] = loops;
                    stack.push(w as usize);
                }
            }
        }
        loops += 1;
    }
    if loops != 2 {
        return None;
    }
    // Dijkstra from loop 0; intermediate vertices must be interior
    #[derive(PartialEq)]
    struct Item(f64, usize);
    impl Eq for Item {}
    impl PartialOrd for Item {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Item {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
        }
    }
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut heap = BinaryHeap::new();
    // the loop the start vertex is on becomes loop 0
    if let Some(s0) = start
        && label[s0 as usize] == 1
    {
        for l in label.iter_mut() {
            *l = match *l {
                0 => 1,
                1 => 0,
                o => o,
            };
        }
    }
    for v in 0..n {
        if label[v] == 0 && start.is_none_or(|s0| s0 as usize == v) {
            dist[v] = 0.0;
            heap.push(Item(0.0, v));
        }
    }
    let mut best: Option<(f64, usize)> = None;
    while let Some(Item(d, v)) = heap.pop() {
        if d > dist[v] {
            continue;
        }
        if label[v] == 1 {
            best = Some((d, v));
            break;
        }
        if label[v] == 0 && d > 0.0 {
            continue;
        }
        for &w in &adj[v] {
            let w = w as usize;
            let e = [(v as u32).min(w as u32), (v as u32).max(w as u32)];
            if counts[&e] == 1 || label[w] == 0 {
                continue; // along a boundary, or back to the start loop
            }
            let nd = d + m.positions[v].distance(m.positions[w]);
            if nd < dist[w] {
                dist[w] = nd;
                prev[w] = v;
                heap.push(Item(nd, w));
            }
        }
    }
    let (len, end) = best?;
    let mut path = vec![end as u32];
    let mut v = end;
    while prev[v] != usize::MAX {
        v = prev[v];
        path.push(v as u32);
    }
    path.reverse();
    Some((path, len))
}

/// Duplicate the path's vertices for the faces on its left, so the annulus opens into a disk.
fn cut_along(m: &mut TriMesh, global: &mut Vec<u32>, on_curve: &mut Vec<Option<u32>>, path: &[u32]) {
    let on_path: BTreeSet<[u32; 2]> = path.windows(2).map(|w| [w[0].min(w[1]), w[0].max(w[1])]).collect();
    let faces = m.faces.clone();
    // left face of each directed path edge a → b: the face with a → b in its CCW order
    let left_of = |a: u32, b: u32| {
        faces
            .iter()
            .position(|f| (0..3).any(|e| f[e] == a && f[(e + 1) % 3] == b))
    };
    let mut sectors: Vec<(u32, BTreeSet<usize>)> = Vec::new();
    for (idx, &v) in path.iter().enumerate() {
        // the sector of faces around v reachable from a left face without crossing the path
        let seed = if idx + 1 < path.len() {
            left_of(v, path[idx + 1])
        } else {
            left_of(path[idx - 1], v)
        };
        let Some(seed) = seed else {
            continue;
        };
        let around: Vec<usize> = (0..faces.len()).filter(|&f| faces[f].contains(&v)).collect();
        let mut sector = BTreeSet::from([seed]);
        let mut stack = vec![seed];
        while let Some(f) = stack.pop() {
            for &g in &around {
                if sector.contains(&g) {
                    continue;
                }
                // faces sharing an edge (v, x) that is not on the path
                let shared = faces[f].iter().find(|&&x| x != v && faces[g].contains(&x));
                if let Some(&x) = shared
                    && !on_path.contains(&[v.min(x), v.max(x)])
                {
                    sector.insert(g);
                    stack.push(g);
                }
            }
        }
        sectors.push((v, sector));
    }
    for (v, sector) in sectors {
        let dup = m.positions.len() as u32;
        m.positions.push(m.positions[v as usize]);
        global.push(global[v as usize]);
        on_curve.push(on_curve[v as usize]);
        for f in sector {
            for c in m.faces[f].iter_mut() {
                if *c == v {
                    *c = dup;
                }
            }
        }
    }
}
