//! As-rigid-as-possible flattening (L. Liu, L. Zhang, Y. Xu, C. Gotsman, S. J. Gortler, "A
//! local/global approach to mesh parameterization", SGP 2008): alternate a local step (the
//! closest rotation R_t of each triangle's Jacobian) and a global step (a sparse linear
//! system with the cotangent Laplacian, factored once with faer's sparse Cholesky), which
//! minimises `Σ_t Σ_{ij∈t} c_ij |(u_i − u_j) − R_t (x_i − x_j)|²`. Triangle weights scale each
//! triangle's terms; the minimax objective reweights them towards the worst triangles
//! (iteratively reweighted least squares) and refactors once per round.

use faer::Side;
use faer::prelude::*;
use faer::sparse::{SparseColMat, Triplet};

use super::{FlattenError, TriMesh};
use crate::geom::{Point2, Vec2};

/// Each triangle in its own plane: x0 = (0,0), x1 = (|e1|, 0), x2 = (e2·x̂, e2·ŷ).
pub(super) fn local_frames(m: &TriMesh) -> Vec<[Point2; 3]> {
    m.faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| m.positions[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let l1 = e1.length();
            let x = e1 / l1.max(f64::MIN_POSITIVE);
            let n = e1.cross(e2);
            let y = n.normalize_or_zero().cross(x);
            [Point2::ORIGIN, Point2::new(l1, 0.0), Point2::new(e2.dot(x), e2.dot(y))]
        })
        .collect()
}

/// Cotangent of the angle at corner k of a planar triangle (not clamped: clamping changes
/// the energy being minimised, and the pinned cotangent Laplacian of a valid mesh stays
/// positive definite in practice; a failed factorisation is reported).
fn cot_weights(x: &[Point2; 3]) -> [f64; 3] {
    let mut w = [0.0; 3];
    for (k, wk) in w.iter_mut().enumerate() {
        let (a, b, c) = (x[k], x[(k + 1) % 3], x[(k + 2) % 3]);
        let (u, v) = (b - a, c - a);
        *wk = u.dot(v) / u.perp_dot(v).abs().max(1e-300);
    }
    w
}

/// The closest rotation to a 2×2 matrix `[[a, b], [c, d]]` (its polar factor), as (cos, sin):
/// the angle θ maximising tr(Rᵀ M) satisfies (cos θ, sin θ) ∥ (a + d, c − b), so the pair is
/// that vector normalised (no trigonometry; the identity when M has no rotational part).
pub(super) fn closest_rotation(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let (x, y) = (a + d, c - b);
    // sqrt rather than hypot: the entries are bounded lengths², far from overflow
    let r = (x * x + y * y).sqrt();
    if r > 0.0 { (x / r, y / r) } else { (1.0, 0.0) }
}

/// Index of vertex `v` among the unknowns when vertex `pin` is held fixed (`None` for `pin`).
pub(super) fn reduced(pin: usize, v: usize) -> Option<usize> {
    match v.cmp(&pin) {
        std::cmp::Ordering::Less => Some(v),
        std::cmp::Ordering::Equal => None,
        std::cmp::Ordering::Greater => Some(v - 1),
    }
}

/// Result of a solve.
#[derive(Clone, Debug)]
pub(crate) struct Solved {
    /// 2D positions per vertex.
    pub uv: Vec<Point2>,
    /// Local/global iterations made.
    pub iterations: usize,
    /// Final ARAP energy (weighted).
    #[cfg_attr(
        not(test),
        expect(dead_code, reason = "the solvers' tests compare the energies they reach")
    )]
    pub energy: f64,
}

/// The weighted cotangent Laplacian of `m` (cotangents `cw`, per-triangle `weights`) with
/// vertex `pin` held fixed, factored by sparse Cholesky: the global step's system, the same
/// for every iteration.
// corner k's loop indexes the per-triangle weights with cyclic offsets
#[allow(clippy::needless_range_loop)]
fn factored_laplacian(
    m: &TriMesh,
    cw: &[[f64; 3]],
    weights: &[f64],
    pin: usize,
) -> Result<faer::sparse::linalg::solvers::Llt<usize, f64>, FlattenError> {
    let n = m.positions.len();
    let idx = |v: usize| reduced(pin, v);
    let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(m.faces.len() * 12);
    let mut diag = vec![0.0; n];
    for (t, f) in m.faces.iter().enumerate() {
        for k in 0..3 {
            let (i, j) = (f[(k + 1) % 3] as usize, f[(k + 2) % 3] as usize);
            let w = cw[t][k] * weights[t];
            diag[i] += w;
            diag[j] += w;
            if let (Some(a), Some(b)) = (idx(i), idx(j)) {
                trip.push(Triplet::new(a, b, -w));
                trip.push(Triplet::new(b, a, -w));
            }
        }
    }
    for (v, d) in diag.iter().enumerate() {
        if let Some(a) = idx(v) {
            trip.push(Triplet::new(a, a, *d + 1e-14 * d.abs().max(1.0)));
        }
    }
    let nn = n - 1;
    let lap = SparseColMat::<usize, f64>::try_new_from_triplets(nn, nn, &trip)
        .map_err(|e| FlattenError::Solver(format!("building the Laplacian: {e:?}")))?;
    lap.sp_cholesky(Side::Lower)
        .map_err(|e| FlattenError::Solver(format!("factoring the Laplacian: {e:?}")))
}

/// What the local step needs per triangle, computed once per solve.
struct LocalStep {
    /// Cotangent weights per corner.
    cw: Vec<[f64; 3]>,
    /// The rest edge vector x_p − x_q opposite each corner.
    ex: Vec<[Vec2; 3]>,
    /// Cotangent weights times the triangle's weight.
    ww: Vec<[f64; 3]>,
    /// Each face's corners as right-hand-side slots: the reduced index, or the last slot
    /// (never read) for the pinned vertex, so the hot loop has no branch.
    slots: Vec<[usize; 3]>,
    /// The pinned vertex's constant part of the right-hand side: its Laplacian terms moved
    /// across (the pinned position never changes during a solve).
    pinned: Vec<Vec2>,
}

impl LocalStep {
    // corner k's loop indexes several per-triangle arrays with cyclic offsets
    #[allow(clippy::needless_range_loop)]
    fn new(m: &TriMesh, x: &[[Point2; 3]], cw: Vec<[f64; 3]>, weights: &[f64], init: &[Point2], pin: usize) -> Self {
        let nn = m.positions.len() - 1;
        let ex: Vec<[Vec2; 3]> = x
            .iter()
            .map(|xt| std::array::from_fn(|k| xt[(k + 1) % 3] - xt[(k + 2) % 3]))
            .collect();
        let ww: Vec<[f64; 3]> = cw
            .iter()
            .zip(weights)
            .map(|(c, w)| [c[0] * w, c[1] * w, c[2] * w])
            .collect();
        let slots: Vec<[usize; 3]> = m
            .faces
            .iter()
            .map(|f| f.map(|v| reduced(pin, v as usize).unwrap_or(nn)))
            .collect();
        let at = init[pin].to_vec();
        let mut pinned = vec![Vec2::ZERO; nn + 1];
        for (t, f) in m.faces.iter().enumerate() {
            for k in 0..3 {
                let (i, j) = (f[(k + 1) % 3] as usize, f[(k + 2) % 3] as usize);
                let (si, sj) = (slots[t][(k + 1) % 3], slots[t][(k + 2) % 3]);
                let w = ww[t][k];
                if j == pin {
                    pinned[si] += w * at;
                }
                if i == pin {
                    pinned[sj] += w * at;
                }
            }
        }
        LocalStep {
            cw,
            ex,
            ww,
            slots,
            pinned,
        }
    }

    /// One pass over the faces of `uv`: the best rotation of each Jacobian (the local step),
    /// the face's energy with it and its part of the global step's right-hand side, summed
    /// into `acc`. Returns the energy.
    // corner k's loops index several per-triangle arrays with cyclic offsets
    #[allow(clippy::needless_range_loop)]
    fn run(&self, m: &TriMesh, uv: &[Point2], acc: &mut [Vec2]) -> f64 {
        let mut energy = 0.0;
        acc.copy_from_slice(&self.pinned);
        for (t, f) in m.faces.iter().enumerate() {
            let u = f.map(|v| uv[v as usize]);
            let du: [Vec2; 3] = std::array::from_fn(|k| u[(k + 1) % 3] - u[(k + 2) % 3]);
            let (w, dx) = (self.cw[t], self.ex[t]);
            let (mut a, mut b, mut c, mut d) = (0.0, 0.0, 0.0, 0.0);
            for k in 0..3 {
                a += w[k] * du[k].x * dx[k].x;
                b += w[k] * du[k].x * dx[k].y;
                c += w[k] * du[k].y * dx[k].x;
                d += w[k] * du[k].y * dx[k].y;
            }
            let (cs, sn) = closest_rotation(a, b, c, d);
            let (wt, sl) = (self.ww[t], self.slots[t]);
            for k in 0..3 {
                let r = Vec2::new(cs * dx[k].x - sn * dx[k].y, sn * dx[k].x + cs * dx[k].y);
                energy += wt[k] * ((du[k].x - r.x).powi(2) + (du[k].y - r.y).powi(2));
                let wr = Vec2::new(wt[k] * r.x, wt[k] * r.y);
                acc[sl[(k + 1) % 3]] += wr;
                acc[sl[(k + 2) % 3]] -= wr;
            }
        }
        energy
    }
}

/// Run ARAP from `init` with per-triangle `weights`, until the relative energy change is
/// below `tol` or `max_iters` iterations. Vertex `pin` keeps its initial position.
// corner k's loops index several per-triangle arrays with cyclic offsets (k + 1, k + 2)
#[allow(clippy::needless_range_loop)]
pub(super) fn solve(
    m: &TriMesh,
    init: &[Point2],
    weights: &[f64],
    max_iters: usize,
    tol: f64,
) -> Result<Solved, FlattenError> {
    let n = m.positions.len();
    let x = local_frames(m);
    let cw: Vec<[f64; 3]> = x.iter().map(cot_weights).collect();
    // half-edge (i, j) of triangle t opposite corner k: weight cw[t][k]
    let pin = m.faces[0][0] as usize;
    let idx = |v: usize| reduced(pin, v);
    let nn = n - 1;
    let llt = factored_laplacian(m, &cw, weights, pin)?;
    let mut uv = init.to_vec();
    // ‖J − R‖² summed with cotangent weights is 2·Σ A‖J − R‖²: stop when it is negligible
    let area: f64 = (0..m.faces.len()).map(|f| m.face_area(f)).sum();
    let negligible = 1e-18 * area;
    let mut accepted = f64::INFINITY;
    let mut energy = f64::INFINITY;
    let mut iterations = 0;
    // Anderson acceleration of the local/global fixed-point map (Peng, Deng, Zhang, Liu,
    // "Anderson acceleration for geometry optimization and physics simulation", SIGGRAPH
    // 2018), with their safeguard: an accelerated point that raises the energy is replaced by
    // the plain step and the history is cleared.
    let mut hist = History::default();
    let mut last: Option<(Vec<f64>, Vec<f64>)> = None; // previous (g, f)
    let mut plain: Option<Vec<Point2>> = None;
    let local = LocalStep::new(m, &x, cw, weights, init, pin);
    let mut rhs = Mat::<f64>::zeros(nn, 2);
    let mut acc = vec![Vec2::ZERO; nn + 1];
    let mut window = f64::INFINITY;
    for it in 0..max_iters {
        iterations = it + 1;
        // one pass per face: the best rotation of its Jacobian (the local step), then its
        // energy with that rotation and its part of the global step's right-hand side
        energy = local.run(m, &uv, &mut acc);
        for (a, e) in acc.iter().take(nn).enumerate() {
            rhs[(a, 0)] = e.x;
            rhs[(a, 1)] = e.y;
        }
        if energy > accepted * (1.0 + 1e-12)
            && let Some(p) = plain.take()
        {
            uv = p;
            hist.clear();
            last = None;
            continue;
        }
        if (accepted.is_finite() && (accepted - energy).abs() <= tol * accepted) || energy <= negligible {
            break;
        }
        // stagnation: over the last STALL_WINDOW steps the energy fell by less than
        // STALL_FRACTION (Anderson's steps keep single-step changes above tol long after the
        // layout has stopped changing visibly)
        if it % STALL_WINDOW == 0 {
            if window.is_finite() && window - energy <= STALL_FRACTION * window {
                break;
            }
            window = energy;
        }
        accepted = energy;
        llt.solve_in_place(rhs.as_mut());
        let g: Vec<f64> = (0..n)
            .flat_map(|v| match idx(v) {
                Some(a) => [rhs[(a, 0)], rhs[(a, 1)]],
                None => uv[v].to_array(),
            })
            .collect();
        let xv: Vec<f64> = uv.iter().flat_map(|p| p.to_array()).collect();
        let f: Vec<f64> = g.iter().zip(&xv).map(|(a, b)| a - b).collect();
        if let Some((lg, lf)) = last.take() {
            let dg: Vec<f64> = g.iter().zip(&lg).map(|(a, b)| a - b).collect();
            let df: Vec<f64> = f.iter().zip(&lf).map(|(a, b)| a - b).collect();
            hist.push(dg, df, ANDERSON_DEPTH);
        }
        let next = hist.step(&g, &f);
        plain = Some(g.chunks(2).map(|c| Point2::new(c[0], c[1])).collect());
        uv = next.chunks(2).map(|c| Point2::new(c[0], c[1])).collect();
        last = Some((g, f));
    }
    Ok(Solved { uv, iterations, energy })
}

/// Steps over which progress is checked for stagnation.
const STALL_WINDOW: usize = 100;

/// Stagnation: the energy fell by less than this fraction over the last [`STALL_WINDOW`]
/// steps. Strain goes with the square root of the energy, so 1e-6 of energy is about 5e-7 of
/// the strain figures: far below anything a cutter or the report's decimals can see.
const STALL_FRACTION: f64 = 1e-6;

/// Residual pairs kept by the Anderson acceleration.
const ANDERSON_DEPTH: usize = 5;

/// The Anderson history: the last few (Δg, Δf) pairs and the Gram matrix of the Δf, kept up
/// to date as pairs come and go (each step costs one new row of dot products, not all).
#[derive(Default)]
struct History {
    pairs: std::collections::VecDeque<(Vec<f64>, Vec<f64>)>,
    gram: std::collections::VecDeque<std::collections::VecDeque<f64>>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
}

impl History {
    fn clear(&mut self) {
        self.pairs.clear();
        self.gram.clear();
    }

    fn push(&mut self, dg: Vec<f64>, df: Vec<f64>, depth: usize) {
        if self.pairs.len() == depth {
            self.pairs.pop_front();
            self.gram.pop_front();
            for row in &mut self.gram {
                row.pop_front();
            }
        }
        let row: std::collections::VecDeque<f64> = self
            .pairs
            .iter()
            .map(|(_, f)| dot(f, &df))
            .chain(std::iter::once(dot(&df, &df)))
            .collect();
        for (r, v) in self.gram.iter_mut().zip(&row) {
            r.push_back(*v);
        }
        self.gram.push_back(row);
        self.pairs.push_back((dg, df));
    }

    /// The Anderson step `g − ΔG γ` with `γ = argmin ‖f − ΔF γ‖` (normal equations, regularised).
    fn step(&self, g: &[f64], f: &[f64]) -> Vec<f64> {
        let k = self.pairs.len();
        if k == 0 {
            return g.to_vec();
        }
        let mut a: Vec<Vec<f64>> = self
            .gram
            .iter()
            .zip(&self.pairs)
            .enumerate()
            .map(|(i, (row, (_, df)))| {
                let mut r: Vec<f64> = row.iter().copied().collect();
                r[i] += 1e-12 * r[i].max(1e-300);
                r.push(dot(df, f));
                r
            })
            .collect();
        // Gaussian elimination with partial pivoting on the k × k system
        for c in 0..k {
            let piv = (c..k)
                .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
                .unwrap_or(c);
            a.swap(c, piv);
            if a[c][c].abs() < 1e-300 {
                return g.to_vec();
            }
            let pivot_row = a[c].clone();
            for row in a.iter_mut().take(k).skip(c + 1) {
                let fct = row[c] / pivot_row[c];
                for (x, p) in row.iter_mut().zip(&pivot_row).skip(c) {
                    *x -= fct * p;
                }
            }
        }
        let mut gamma = vec![0.0; k];
        for r in (0..k).rev() {
            let s: f64 = (r + 1..k).map(|x| a[r][x] * gamma[x]).sum();
            gamma[r] = (a[r][k] - s) / a[r][r];
        }
        let mut out = g.to_vec();
        for (i, (dg, _)) in self.pairs.iter().enumerate() {
            for (o, d) in out.iter_mut().zip(dg) {
                *o -= gamma[i] * d;
            }
        }
        out
    }
}

/// Tutte's embedding (uniform weights, boundary on a circle by arc length), a flip-free start
/// for meshes that come without one.
pub(super) fn tutte(m: &TriMesh, boundary: &[u32]) -> Result<Vec<Point2>, FlattenError> {
    let n = m.positions.len();
    let mut on_b = vec![usize::MAX; n];
    let mut cum = vec![0.0];
    for w in 0..boundary.len() {
        let (a, b) = (boundary[w] as usize, boundary[(w + 1) % boundary.len()] as usize);
        cum.push(cum[w] + m.positions[a].distance(m.positions[b]));
    }
    let total = *cum.last().expect("non-empty");
    let radius = total / std::f64::consts::TAU;
    let mut uv = vec![Point2::ORIGIN; n];
    for (w, &v) in boundary.iter().enumerate() {
        let th = std::f64::consts::TAU * cum[w] / total;
        uv[v as usize] = Point2::new(radius * th.cos(), radius * th.sin());
        on_b[v as usize] = w;
    }
    let interior: Vec<usize> = (0..n).filter(|&v| on_b[v] == usize::MAX).collect();
    if interior.is_empty() {
        return Ok(uv);
    }
    let mut pos = vec![usize::MAX; n];
    for (k, &v) in interior.iter().enumerate() {
        pos[v] = k;
    }
    let mut nb: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); n];
    for f in &m.faces {
        for e in 0..3 {
            let (a, b) = (f[e] as usize, f[(e + 1) % 3] as usize);
            nb[a].insert(b);
            nb[b].insert(a);
        }
    }
    let ni = interior.len();
    let mut trip = Vec::new();
    let mut rhs = Mat::<f64>::zeros(ni, 2);
    for (k, &v) in interior.iter().enumerate() {
        trip.push(Triplet::new(k, k, nb[v].len() as f64));
        for &u in &nb[v] {
            if pos[u] != usize::MAX {
                trip.push(Triplet::new(k, pos[u], -1.0));
            } else {
                rhs[(k, 0)] += uv[u].x();
                rhs[(k, 1)] += uv[u].y();
            }
        }
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(ni, ni, &trip)
        .map_err(|e| FlattenError::Solver(format!("{e:?}")))?;
    let lu = a
        .sp_lu()
        .map_err(|e| FlattenError::Solver(format!("Tutte system: {e:?}")))?;
    let sol = lu.solve(&rhs);
    for (k, &v) in interior.iter().enumerate() {
        uv[v] = Point2::new(sol[(k, 0)], sol[(k, 1)]);
    }
    Ok(uv)
}
