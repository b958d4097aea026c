//! Pattern pieces from the skinned surface: each strip's faces become one piece; an annular
//! strip (closed contours) is first cut open along one of its bridges (a ruling: straight on
//! a developable strip), chosen by [`CutChoice`].

use std::collections::{BTreeMap, BTreeSet};

use crate::geom::{Point2, Point3};
use crate::skin::{Mesh, VertexId};

use rayon::prelude::*;

use super::unroll::unrolled_start;
use super::{CutChoice, Flat, FlattenError, FlattenOptions, TriMesh, flatten_weighted};

/// A piece's identity: the strip it comes from, K (between curves K and K + 1). It is
/// written `P<K>` in every file a job writes (cutting files, reports, the strain map, the
/// surface's groups and the warnings), so that one name follows a part from the report to
/// the cutting table; uppercase letters and digits only, so it is a valid Gerber block name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PieceId(pub usize);

impl std::fmt::Display for PieceId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "P{}", self.0)
    }
}

/// One flattened strip.
#[derive(Clone, Debug)]
pub struct StripPiece {
    /// Strip index K (between curves K and K + 1).
    pub strip: usize,
    /// The piece's mesh (after the cut, if any).
    pub mesh: TriMesh,
    /// Global skin-mesh vertex of each piece vertex.
    pub global: Vec<VertexId>,
    /// The contour curve each piece vertex lies on.
    pub on_curve: Vec<Option<u32>>,
    /// The flattening.
    pub flat: Flat,
    /// Where an annular strip was cut open (None for open strips).
    pub cut: Option<CutMade>,
    /// The rulings (bridges between the two contours' samples) as straight 2D segments: the
    /// bending or roll lines of a plate, the grain references of a panel.
    pub rulings: Vec<[Point2; 2]>,
}

impl StripPiece {
    /// The piece's id.
    pub fn id(&self) -> PieceId {
        PieceId(self.strip)
    }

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

    /// Where the piece crosses the planes `axis = k · spacing` (model axes, mm): its station
    /// (axis 0, x) or waterline (axis 2, z) lines, on the flat piece (`super::levels`).
    pub fn sections(
        &self,
        axis: usize,
        spacing: f64,
    ) -> Result<Vec<super::levels::Section>, super::levels::LevelsError> {
        super::levels::sections(&self.mesh.positions, &self.mesh.faces, &self.flat.uv, axis, spacing)
    }

    /// Match marks on the seam along contour `c`: short ticks into the piece, `tick` long, at
    /// every `spacing` of arc length (3D) from the seam's start, as 2D segments.
    pub fn match_marks(&self, c: u32, spacing: f64, tick: f64) -> Vec<[Point2; 2]> {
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
                let d = q - p;
                let at = p + t * d;
                let len = d.length().max(f64::MIN_POSITIVE);
                // the outline runs counter-clockwise, so the inside is to the left of the
                // boundary direction; the seam may run either way along it
                let along_boundary = self.boundary_direction(a, b);
                let left = d.perp() / len * along_boundary;
                out.push([at, at + tick * left]);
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

    /// 3D length of the seam along contour `c` (what match marks are spaced along).
    pub fn seam_length_3d(&self, c: u32) -> f64 {
        self.seam_edges(c)
            .map(|(a, z)| self.mesh.positions[a].distance(self.mesh.positions[z]))
            .sum()
    }

    /// 2D length of the seam along contour `c`.
    pub fn seam_length_2d(&self, c: u32) -> f64 {
        self.seam_edges(c)
            .map(|(a, z)| self.flat.uv[a].distance(self.flat.uv[z]))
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
/// the bridge it was cut along.
type Cut = (TriMesh, Vec<VertexId>, Vec<Option<u32>>, Vec<f64>, CutMade);

/// The bridge an annular strip was cut open along.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutMade {
    /// The bridge as (lower sample, upper sample).
    pub bridge: (u32, u32),
    /// Where its lower end lies: fraction of the lower contour's length from its first
    /// sample (by the samples' chords).
    pub at: f64,
    /// 3D length of the cut, mm.
    pub length: f64,
    /// How many cuts were compared to choose it (1 when the option fixed it).
    pub compared: usize,
    /// Chosen by comparison ([`CutChoice::Auto`]) rather than given.
    pub auto: bool,
}

/// A solved cut: its converged L2 fit and where that is most strained.
struct Fit {
    flat: Flat,
    /// The 3D centroid of the most strained triangle.
    worst: Point3,
}

/// The order of solved cuts (each one cuttable): lower max strain, then the lower candidate
/// index.
fn by_quality(a: (usize, &Fit), b: (usize, &Fit)) -> std::cmp::Ordering {
    (a.1.flat.distortion.max_abs.total_cmp(&b.1.flat.distortion.max_abs)).then(a.0.cmp(&b.0))
}

/// Candidate cuts whose worst places suggest more candidates.
const FINALISTS: usize = 2;

/// Flatten every strip of the mesh into one piece (strips in parallel).
pub fn flatten_strips(mesh: &Mesh, opts: &FlattenOptions) -> Result<Vec<StripPiece>, (usize, FlattenError)> {
    (0..mesh.strips.len())
        .into_par_iter()
        .map(|k| flatten_strip(mesh, k, opts).map_err(|e| (k, e)))
        .collect()
}

/// Flatten strip `k` of `mesh` into one piece (see [`flatten_strips`]).
pub fn flatten_strip(mesh: &Mesh, k: usize, opts: &FlattenOptions) -> Result<StripPiece, FlattenError> {
    let strips = mesh.strips.len();
    // the curves this piece shares with a neighbouring piece
    let seams: Vec<u32> = [(k > 0).then_some(k as u32), (k + 1 < strips).then_some(k as u32 + 1)]
        .into_iter()
        .flatten()
        .collect();
    piece(mesh, k, &mesh.strips[k], &seams, opts)
}

fn piece(
    mesh: &Mesh,
    k: usize,
    faces: &[[VertexId; 3]],
    seams: &[u32],
    opts: &FlattenOptions,
) -> Result<StripPiece, FlattenError> {
    // local indexing, in order of first use (deterministic)
    let mut local: BTreeMap<VertexId, u32> = BTreeMap::new();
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
        positions: global.iter().map(|&g| mesh.positions[g.index()]).collect(),
        faces: lf,
    };
    let on_curve0: Vec<Option<u32>> = global.iter().map(|&g| mesh.on_curve[g.index()]).collect();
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
    let params = &mesh.face_params[k];
    let (tm, global, on_curve, flat, cut) = if let Err(FlattenError::NotADisk(_)) = tm0.disk() {
        let strip = Annulus {
            mesh,
            k,
            params,
            tm: &tm0,
            global: &global,
            on_curve: &on_curve0,
            local: &local,
            weights_of: &weights_of,
        };
        let (c, f) = strip.open(opts)?;
        (c.0, c.1, c.2, f, Some(c.4))
    } else {
        let w = weights_of(&tm0, &on_curve0);
        let f = flatten_unrolled(&tm0, params, w, opts)?;
        (tm0, global, on_curve0, f, None)
    };
    // a vertex on the cut has two copies: take, for each ruling, the pair of copies that lie
    // on the same side (the pair whose flat length is nearest the 3D length)
    let mut copies: BTreeMap<VertexId, Vec<usize>> = BTreeMap::new();
    for (l, g) in global.iter().enumerate() {
        copies.entry(*g).or_default().push(l);
    }
    let corner = |c: usize, s: u32| mesh.corners.get(&(c as u32, s)).and_then(|g| copies.get(g));
    let rulings = mesh.bridges[k]
        .iter()
        .filter_map(|&(i, j)| {
            let (ca, cb) = (corner(k, i)?, corner(k + 1, j)?);
            let l3 = tm.positions[ca[0]].distance(tm.positions[cb[0]]);
            let mut best: Option<(f64, [Point2; 2])> = None;
            for &a in ca {
                for &b in cb {
                    let (p, q) = (flat.uv[a], flat.uv[b]);
                    let l2 = p.distance(q);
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
        cut,
        rulings,
    })
}

/// Flatten a piece from the unrolling of its ruling triangulation ([`unrolled_start`]); when
/// that start cannot be laid out or ends in a piece that cannot be cut, from Tutte's embedding.
fn flatten_unrolled(
    tm: &TriMesh,
    params: &[(u32, [[f64; 2]; 3])],
    weights: Vec<f64>,
    opts: &FlattenOptions,
) -> Result<Flat, FlattenError> {
    match unrolled_start(tm, params) {
        Some(start) => match flatten_weighted(tm, Some(start), weights.clone(), opts) {
            Err(FlattenError::Uncuttable { .. }) => flatten_weighted(tm, None, weights, opts),
            r => r,
        },
        None => flatten_weighted(tm, None, weights, opts),
    }
}

/// An annular strip of the skin mesh (strip `k`, in the piece's local indexing) to be cut
/// open along one of its bridges.
struct Annulus<'a> {
    mesh: &'a Mesh,
    k: usize,
    /// Each face's patch and barycentric parameters (`Mesh::face_params[k]`).
    params: &'a [(u32, [[f64; 2]; 3])],
    tm: &'a TriMesh,
    global: &'a [VertexId],
    on_curve: &'a [Option<u32>],
    /// Skin-mesh vertex → piece vertex.
    local: &'a BTreeMap<VertexId, u32>,
    weights_of: &'a WeightsOf<'a>,
}

/// Per-face ARAP weights of a (cut) piece mesh from its vertices' curves.
type WeightsOf<'a> = dyn Fn(&TriMesh, &[Option<u32>]) -> Vec<f64> + 'a;

impl Annulus<'_> {
    /// The strip opened along bridge `b` (index in `mesh.bridges[k]`).
    fn cut(&self, sites: &BridgeSites, b: usize, auto: bool) -> Option<Cut> {
        let path: Vec<u32> = self.mesh.bridge_chains[self.k][b]
            .iter()
            .map(|g| self.local.get(g).copied())
            .collect::<Option<_>>()?;
        let (mut tm, mut gl, mut oc) = (self.tm.clone(), self.global.to_vec(), self.on_curve.to_vec());
        cut_along(&mut tm, &mut gl, &mut oc, &path);
        let w = (self.weights_of)(&tm, &oc);
        let made = CutMade {
            bridge: self.mesh.bridges[self.k][b],
            at: sites.at[b],
            length: sites.length[b],
            compared: 1,
            auto,
        };
        Some((tm, gl, oc, w, made))
    }

    /// The bridge whose chain passes nearest point `p` (by its vertices), ties to the lower index.
    fn bridge_nearest(&self, p: Point3) -> Option<usize> {
        self.mesh.bridge_chains[self.k]
            .iter()
            .enumerate()
            .map(|(b, ch)| {
                let d = ch
                    .iter()
                    .map(|&v| self.mesh.positions[v.index()].distance(p))
                    .fold(f64::INFINITY, f64::min);
                (d, b)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))
            .map(|x| x.1)
    }

    /// Cut and flatten: along the bridge the option names, or ([`CutChoice::Auto`]) the best
    /// of the evenly spaced bridges and of the bridges nearest the worst strain the best
    /// [`FINALISTS`] of those left — a cut through the most strained place relieves it. Each
    /// candidate is flattened to convergence (the L2 fit, which Newton's finish makes cheap)
    /// and ranked by flipped triangles, then max strain; the best is then flattened with the
    /// options' objective from there (the next one if that cannot be cut).
    fn open(&self, opts: &FlattenOptions) -> Result<(Cut, Flat), FlattenError> {
        let sites = BridgeSites::of(self.mesh, self.k);
        let none = || FlattenError::NotADisk("an annular strip that no bridge cuts open into a disk".into());
        if let CutChoice::At(f) = opts.cut {
            let b = sites.nearest(f).ok_or_else(none)?;
            let c = self.cut(&sites, b, false).ok_or_else(none)?;
            let flat = flatten_unrolled(&c.0, self.params, c.3.clone(), opts)?;
            return Ok((c, flat));
        }
        // the converged L2 fit (from the unrolled start, else Tutte's), and its worst place
        let l2 = FlattenOptions {
            objective: super::Objective::L2,
            ..*opts
        };
        let solve = |c: &Cut| -> Result<Fit, FlattenError> {
            let flat = flatten_unrolled(&c.0, self.params, c.3.clone(), &l2)?;
            let d = &flat.distortion;
            let strain = |f: usize| d.principal[f][0].abs().max(d.principal[f][1].abs());
            let worst = (0..c.0.faces.len())
                .max_by(|&x, &y| strain(x).total_cmp(&strain(y)))
                .unwrap_or(0);
            let f = c.0.faces[worst];
            let worst = Point3::affine(&f.map(|v| c.0.positions[v as usize]), &[1.0 / 3.0; 3]);
            Ok(Fit { flat, worst })
        };
        let n = opts.cut_candidates.max(1);
        let mut tried: Vec<usize> = Vec::new();
        for t in 0..n {
            if let Some(b) = sites.nearest(t as f64 / n as f64)
                && !tried.contains(&b)
            {
                tried.push(b);
            }
        }
        let mut candidates: Vec<Cut> = tried.iter().filter_map(|&b| self.cut(&sites, b, true)).collect();
        let mut solved: Vec<Result<Fit, FlattenError>> = candidates.par_iter().map(solve).collect();
        // candidate indices from best to worst
        let rank = |solved: &[Result<Fit, FlattenError>]| -> Vec<usize> {
            let mut r: Vec<(usize, &Fit)> = solved
                .iter()
                .enumerate()
                .filter_map(|(i, s)| s.as_ref().ok().map(|s| (i, s)))
                .collect();
            r.sort_by(|a, b| by_quality(*a, *b));
            r.into_iter().map(|x| x.0).collect()
        };
        // the bridges through the worst places of the best
        let mut targeted = Vec::new();
        for i in rank(&solved).into_iter().take(FINALISTS) {
            if let Ok(s) = &solved[i]
                && let Some(b) = self.bridge_nearest(s.worst)
                && !tried.contains(&b)
            {
                tried.push(b);
                targeted.push(b);
            }
        }
        let more: Vec<Cut> = targeted.iter().filter_map(|&b| self.cut(&sites, b, true)).collect();
        solved.extend(more.par_iter().map(solve).collect::<Vec<_>>());
        candidates.extend(more);
        let ranked = rank(&solved);
        if ranked.is_empty() {
            // no candidate could be cut: say why (the first candidate's error)
            let why = solved.into_iter().find_map(Result::err);
            return Err(why.unwrap_or_else(none));
        }
        // the best fit is the piece for L2; minimax reweights from it (the next candidate if
        // that cannot be cut)
        let mut last_err = None;
        let mut best: Option<(usize, Flat)> = None;
        for i in ranked {
            let Ok(fit) = std::mem::replace(&mut solved[i], Err(none())) else {
                continue;
            };
            if opts.objective == super::Objective::L2 {
                best = Some((i, fit.flat));
                break;
            }
            let (c, steps) = (&candidates[i], fit.flat.iterations);
            match flatten_weighted(&c.0, Some(fit.flat.uv), c.3.clone(), opts) {
                Ok(mut f) => {
                    f.iterations += steps;
                    best = Some((i, f));
                    break;
                }
                Err(e) => last_err = Some(e),
            }
        }
        let (i, f) = best.ok_or_else(|| last_err.unwrap_or_else(none))?;
        let compared = candidates.len();
        let mut c = candidates.swap_remove(i);
        c.4.compared = compared;
        Ok((c, f))
    }
}

/// Where the bridges of one strip lie: the lower end's fraction of the lower contour's length
/// (by the samples' chords) and the 3D length of each bridge's chain.
struct BridgeSites {
    at: Vec<f64>,
    length: Vec<f64>,
}

impl BridgeSites {
    fn of(mesh: &Mesh, k: usize) -> BridgeSites {
        let c = k as u32;
        let samples: Vec<Point3> = (0u32..)
            .map_while(|i| mesh.corners.get(&(c, i)).map(|&v| mesh.positions[v.index()]))
            .collect();
        let mut frac = vec![0.0; samples.len()];
        let mut total = 0.0;
        for i in 0..samples.len() {
            frac[i] = total;
            total += samples[i].distance(samples[(i + 1) % samples.len()]);
        }
        let frac_of = |i: u32| {
            frac.get(i as usize)
                .map_or(0.0, |a| if total > 0.0 { a / total } else { 0.0 })
        };
        BridgeSites {
            at: mesh.bridges[k].iter().map(|&(i, _)| frac_of(i)).collect(),
            length: mesh.bridge_chains[k]
                .iter()
                .map(|ch| {
                    ch.windows(2)
                        .map(|w| mesh.positions[w[0].index()].distance(mesh.positions[w[1].index()]))
                        .sum()
                })
                .collect(),
        }
    }

    /// The bridge whose lower end is nearest fraction `target` (around the closed contour),
    /// ties to the shorter bridge and then the lower index.
    fn nearest(&self, target: f64) -> Option<usize> {
        (0..self.at.len())
            .map(|b| {
                let d = (self.at[b] - target).rem_euclid(1.0);
                (d.min(1.0 - d), self.length[b], b)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)).then(x.2.cmp(&y.2)))
            .map(|x| x.2)
    }
}

/// Duplicate the path's vertices for the faces on its left, so the annulus opens into a disk.
fn cut_along(m: &mut TriMesh, global: &mut Vec<VertexId>, on_curve: &mut Vec<Option<u32>>, path: &[u32]) {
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
