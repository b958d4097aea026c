//! Projected Newton on the ARAP energy: the second-order finish of a flattening.
//!
//! The local/global iteration ([`super::arap`]) removes the large, local misfit in a few
//! steps but converges only linearly, and slowly on the long, low-frequency bending modes of
//! a long strip (an annular duct piece needs over 1,000 steps). Newton's method converges
//! quadratically once near the optimum, so the flattening runs a few local/global steps and
//! then this.
//!
//! The energy is the same as the local/global one: `E = Σ_t W_t ‖F_t − R(F_t)‖²_F`, with
//! `F_t` the Jacobian of triangle t from its own plane to the sheet, `R(F)` its polar
//! rotation and `W_t = 2 w_t A_t` (weight × area; the factor 2 makes E equal to the
//! cotangent-weighted sum of [`super::arap::solve`]). Per triangle the Hessian with respect
//! to F is projected onto the positive semi-definite cone analytically (B. Smith, F. de Goes,
//! T. Kim, "Analytic eigensystems for isotropic distortion energies", ACM TOG 38(1), 2019):
//! in 2D it is `2 I − (4 / (σ1 + σ2)) t tᵀ` with `t = vec(R90 · R) / √2` the twist mode, and
//! the twist eigenvalue `2 − 4 / (σ1 + σ2)` is clamped at 0. The sparse system keeps one
//! symbolic Cholesky factorisation (faer) for all iterations. A backtracking line search
//! (Armijo) keeps every step descending, and from a layout without flipped triangles each
//! step stops short of the first triangle that would flip (the step bound of J. Smith and S.
//! Schaefer, "Bijective parameterization with free boundaries", SIGGRAPH 2015).

use faer::Side;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::prelude::*;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, Par};

use super::arap::{Solved, closest_rotation, local_frames, reduced};
use super::{FlattenError, TriMesh};
use crate::geom::{Point2, Vec2};

/// Relative Levenberg damping of the diagonal: the energy is invariant under rotations about
/// the pinned vertex, so the projected Hessian is only semi-definite.
const DAMPING: f64 = 1e-9;

/// The slot of the pinned vertex in per-face slot triples.
const PINNED: usize = usize::MAX;

/// Halvings of the line search before a step is given up (the layout is then optimal to
/// rounding).
const MAX_HALVINGS: usize = 40;

/// Newton steps over which the energy must fall by [`STALL_FRACTION`] to go on.
const STALL_WINDOW: usize = 10;

/// See [`STALL_WINDOW`].
const STALL_FRACTION: f64 = 1e-6;

/// Per triangle: `W`, and the gradients `g_v` of the barycentric coordinates in the
/// triangle's plane (`F = Σ_v u_v g_vᵀ`).
struct Element {
    w: f64,
    g: [[f64; 2]; 3],
}

fn elements(m: &TriMesh, weights: &[f64]) -> Vec<Element> {
    local_frames(m)
        .iter()
        .zip(weights)
        .map(|(x, &wt)| {
            // Dx = [x1 − x0, x2 − x0] with x0 = 0; its inverse's rows are g_1 and g_2
            let (a, b, c, d) = (x[1].x(), x[2].x(), x[1].y(), x[2].y());
            let det = a * d - b * c;
            if det.abs() <= f64::MIN_POSITIVE {
                return Element {
                    w: 0.0,
                    g: [[0.0; 2]; 3],
                };
            }
            let g1 = [d / det, -b / det];
            let g2 = [-c / det, a / det];
            let g0 = [-g1[0] - g2[0], -g1[1] - g2[1]];
            Element {
                w: wt * det.abs(), // 2 w A
                g: [g0, g1, g2],
            }
        })
        .collect()
}

/// `F = Σ_v u_v g_vᵀ` as `[[F00, F01], [F10, F11]]`.
fn jacobian(e: &Element, u: [Point2; 3]) -> [[f64; 2]; 2] {
    let mut f = [[0.0; 2]; 2];
    for (p, g) in u.iter().zip(&e.g) {
        let uv = p.to_array();
        for (i, row) in f.iter_mut().enumerate() {
            row[0] += uv[i] * g[0];
            row[1] += uv[i] * g[1];
        }
    }
    f
}

/// `‖F − R‖²` and the rotation `(cos, sin)`.
fn misfit(f: [[f64; 2]; 2]) -> (f64, (f64, f64)) {
    let (cs, sn) = closest_rotation(f[0][0], f[0][1], f[1][0], f[1][1]);
    let r = [[cs, -sn], [sn, cs]];
    let mut s = 0.0;
    for i in 0..2 {
        for j in 0..2 {
            s += (f[i][j] - r[i][j]).powi(2);
        }
    }
    (s, (cs, sn))
}

fn energy(m: &TriMesh, el: &[Element], uv: &[Point2]) -> f64 {
    m.faces
        .iter()
        .zip(el)
        .map(|(f, e)| e.w * misfit(jacobian(e, f.map(|v| uv[v as usize]))).0)
        .sum()
}

/// The largest step `α ≤ 1` along `d` that keeps every triangle's orientation, times 0.9
/// (1 when no triangle would flip).
fn flip_free_step(m: &TriMesh, uv: &[Point2], d: &[Vec2]) -> f64 {
    let mut alpha: f64 = 1.0;
    for f in &m.faces {
        let [p0, p1, p2] = f.map(|v| uv[v as usize]);
        let [q0, q1, q2] = f.map(|v| d[v as usize]);
        let (e1, e2, d1, d2) = (p1 - p0, p2 - p0, q1 - q0, q2 - q0);
        // signed area × 2 along the step: c0 + c1 α + c2 α², c0 > 0 (counter-clockwise)
        let (c0, c1, c2) = (e1.perp_dot(e2), e1.perp_dot(d2) + d1.perp_dot(e2), d1.perp_dot(d2));
        let sign = c0.signum();
        let (c0, c1, c2) = (c0 * sign, c1 * sign, c2 * sign);
        let root = if c2.abs() < 1e-30 * (c1.abs() + c0.abs()) {
            (c1 < 0.0).then(|| -c0 / c1)
        } else {
            let disc = c1 * c1 - 4.0 * c2 * c0;
            (disc >= 0.0)
                .then(|| {
                    let s = disc.sqrt();
                    // numerically stable roots
                    let q = -0.5 * (c1 + c1.signum() * s);
                    [q / c2, c0 / q]
                        .into_iter()
                        .filter(|r| r.is_finite() && *r > 0.0)
                        .fold(f64::INFINITY, f64::min)
                })
                .filter(|r| r.is_finite())
        };
        if let Some(r) = root {
            alpha = alpha.min(0.9 * r);
        }
    }
    alpha
}

/// The Newton system's lower triangle in compressed columns (two interleaved dofs per
/// unpinned vertex), built from the vertex graph, and where each face's entries go.
struct System {
    pattern: SymbolicSparseColMat<usize>,
    /// Per face, in the order of [`polish`]'s loops (corner a, corner b, dof i, dof j, lower
    /// entries only), the positions of its Hessian entries among the values.
    at: Vec<usize>,
    /// Position of each dof's diagonal entry.
    diag: Vec<usize>,
    /// The factorisation's structure: supernodal, with the fill-reducing order computed on
    /// the vertex graph and given to both dofs of each vertex (the same order as on the dof
    /// graph, found on a quarter of its entries).
    symbolic: SymbolicCholesky<usize>,
}

impl System {
    fn new(m: &TriMesh, slot: &dyn Fn(usize) -> Option<usize>, slots: usize) -> Result<System, FlattenError> {
        let err =
            |what: &str, e: &dyn std::fmt::Debug| FlattenError::Solver(format!("{what} the Newton system: {e:?}"));
        // vertex graph, lower triangle with the diagonal: per column b the rows a ≥ b
        let mut below: Vec<Vec<usize>> = (0..slots).map(|b| vec![b]).collect();
        for f in &m.faces {
            for a in 0..3 {
                for b in 0..3 {
                    if let (Some(sa), Some(sb)) = (slot(f[a] as usize), slot(f[b] as usize))
                        && sa > sb
                    {
                        below[sb].push(sa);
                    }
                }
            }
        }
        for rows in &mut below {
            rows.sort_unstable();
            rows.dedup();
        }
        let mut vcol = vec![0usize];
        let mut vrow = Vec::new();
        for rows in &below {
            vrow.extend_from_slice(rows);
            vcol.push(vrow.len());
        }
        let graph = SymbolicSparseColMatRef::new_checked(slots, slots, &vcol, None, &vrow);
        let vertex = factorize_symbolic_cholesky(graph, Side::Lower, SymmetricOrdering::Amd, Default::default())
            .map_err(|e| err("ordering", &e))?;
        let (fwd, inv): (Vec<usize>, Vec<usize>) = match vertex.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (
                    f.iter().flat_map(|&v| [2 * v, 2 * v + 1]).collect(),
                    i.iter().flat_map(|&v| [2 * v, 2 * v + 1]).collect(),
                )
            }
            None => ((0..2 * slots).collect(), (0..2 * slots).collect()),
        };
        // dof columns 2b + j: rows 2a + i ≥ 2b + j for the vertex rows a ≥ b
        let mut col_ptr = vec![0usize];
        let mut row_idx = Vec::new();
        for (b, rows) in below.iter().enumerate() {
            for j in 0..2 {
                for &a in rows {
                    for i in 0..2 {
                        if 2 * a + i >= 2 * b + j {
                            row_idx.push(2 * a + i);
                        }
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let position = |r: usize, c: usize| -> usize {
            let (lo, hi) = (col_ptr[c], col_ptr[c + 1]);
            lo + row_idx[lo..hi].binary_search(&r).unwrap_or(0)
        };
        let mut at = Vec::with_capacity(m.faces.len() * 21);
        for f in &m.faces {
            for &va in f {
                let Some(sa) = slot(va as usize) else { continue };
                for &vb in f {
                    let Some(sb) = slot(vb as usize) else { continue };
                    for i in 0..2 {
                        for j in 0..2 {
                            let (r, c) = (2 * sa + i, 2 * sb + j);
                            if r >= c {
                                at.push(position(r, c));
                            }
                        }
                    }
                }
            }
        }
        let diag = (0..2 * slots).map(|d| position(d, d)).collect();
        let pattern = SymbolicSparseColMat::new_checked(2 * slots, 2 * slots, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let order = SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, 2 * slots));
        let symbolic = factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, order, params)
            .map_err(|e| err("factoring", &e))?;
        Ok(System {
            pattern,
            at,
            diag,
            symbolic,
        })
    }

    fn matrix<'a>(&'a self, values: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.pattern.as_ref(), values)
    }
}

/// Every triangle has the same, nonzero orientation in the sheet.
pub(super) fn consistently_oriented(m: &TriMesh, uv: &[Point2]) -> bool {
    let area = |f: &[u32; 3]| super::mesh::signed_area_2d(uv, f);
    let Some(first) = m.faces.first().map(|f| area(f).signum()) else {
        return true;
    };
    // a zero area has the sign of +0.0 or −0.0, so it is refused explicitly
    m.faces.iter().all(|f| {
        let a = area(f);
        a != 0.0 && a.signum() == first
    })
}

/// The energy's gradient and projected Hessian at `uv` (faces' elements `el` and unknown
/// slots `fslots`, [`PINNED`] for the fixed vertex), the Hessian's entries scattered into
/// `values` in the order `at` gives (the pattern's).
// the element loops index the gradients and slots by corner and coordinate
#[allow(clippy::needless_range_loop)]
fn gradient_and_hessian(
    m: &TriMesh,
    el: &[Element],
    fslots: &[[usize; 3]],
    uv: &[Point2],
    at: &[usize],
    grad: &mut [f64],
    values: &mut [f64],
) {
    grad.iter_mut().for_each(|g| *g = 0.0);
    values.iter_mut().for_each(|v| *v = 0.0);
    let mut k = 0;
    for ((f, e), sl) in m.faces.iter().zip(el).zip(fslots) {
        let u = f.map(|v| uv[v as usize]);
        let fj = jacobian(e, u);
        let (_, (cs, sn)) = misfit(fj);
        // P = ∂Ψ/∂F = 2 (F − R)
        let p = [
            [2.0 * (fj[0][0] - cs), 2.0 * (fj[0][1] + sn)],
            [2.0 * (fj[1][0] - sn), 2.0 * (fj[1][1] - cs)],
        ];
        // σ1 + σ2 = tr(Rᵀ F); the twist mode T = R90 · R / √2
        let s = cs * (fj[0][0] + fj[1][1]) + sn * (fj[1][0] - fj[0][1]);
        let lambda = if s > 0.0 { (2.0 - 4.0 / s).max(0.0) } else { 0.0 };
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let t = [[-sn * h, -cs * h], [cs * h, -sn * h]];
        // a_v = T g_v, scaled so that the twist term is c · a_v a_wᵀ
        let c = e.w * (lambda - 2.0);
        let av: [[f64; 2]; 3] =
            std::array::from_fn(|v| std::array::from_fn(|i| t[i][0] * e.g[v][0] + t[i][1] * e.g[v][1]));
        for a in 0..3 {
            let sa = sl[a];
            if sa == PINNED {
                continue;
            }
            for i in 0..2 {
                grad[2 * sa + i] += e.w * (p[i][0] * e.g[a][0] + p[i][1] * e.g[a][1]);
            }
            for b in 0..3 {
                let sb = sl[b];
                if sb == PINNED {
                    continue;
                }
                let gg = 2.0 * e.w * (e.g[a][0] * e.g[b][0] + e.g[a][1] * e.g[b][1]);
                for i in 0..2 {
                    for j in 0..2 {
                        if 2 * sa + i >= 2 * sb + j {
                            let v = c * av[a][i] * av[b][j] + if i == j { gg } else { 0.0 };
                            values[at[k]] += v;
                            k += 1;
                        }
                    }
                }
            }
        }
    }
}

/// Minimise the ARAP energy from `uv` by projected Newton, for at most `max_iters` steps or
/// until the predicted decrease (the Newton decrement) is below `tol` of the energy, or a full
/// step gained less than `√tol` of it (the next would gain about `tol`). Vertex `faces[0][0]` stays where
/// it is. Each iteration is counted in `iterations`.
pub(super) fn polish(
    m: &TriMesh,
    uv: &[Point2],
    weights: &[f64],
    max_iters: usize,
    tol: f64,
) -> Result<Solved, FlattenError> {
    let n = m.positions.len();
    let el = elements(m, weights);
    let pin = m.faces[0][0] as usize;
    let slot = |v: usize| reduced(pin, v);
    let dofs = 2 * (n - 1);
    let system = System::new(m, &slot, n - 1)?;
    let symbolic = &system.symbolic;
    let mut factor = vec![0.0f64; symbolic.len_val()];
    let mut scratch = MemBuffer::new(
        symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)),
    );
    let mut uv = uv.to_vec();
    let mut e_now = energy(m, &el, &uv);
    let area: f64 = el.iter().map(|e| e.w).sum();
    let negligible = 1e-18 * area;
    let flip_free = consistently_oriented(m, &uv);
    let mut values = vec![0.0; system.pattern.row_idx().len()];
    let fslots: Vec<[usize; 3]> = m
        .faces
        .iter()
        .map(|f| f.map(|v| slot(v as usize).unwrap_or(PINNED)))
        .collect();
    let mut grad = vec![0.0; dofs];
    let mut iterations = 0;
    let mut window = f64::INFINITY;
    while iterations < max_iters && e_now > negligible {
        // stagnation: steps cut short by the flip-free bound (a sliver about to collapse) that
        // together gained less than STALL_FRACTION over STALL_WINDOW steps; Newton converging
        // gains orders of magnitude more per step
        if iterations % STALL_WINDOW == 0 {
            if window.is_finite() && window - e_now <= STALL_FRACTION * window {
                break;
            }
            window = e_now;
        }
        iterations += 1;
        gradient_and_hessian(m, &el, &fslots, &uv, &system.at, &mut grad, &mut values);
        let scale = system
            .diag
            .iter()
            .map(|&x| values[x])
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        for &x in &system.diag {
            values[x] += DAMPING * values[x].max(scale * 1e-6);
        }
        let h = system.matrix(&values);
        let llt = symbolic
            .factorize_numeric_llt(
                &mut factor,
                h,
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|e| FlattenError::Solver(format!("factoring the Newton system: {e:?}")))?;
        let mut rhs = Mat::<f64>::from_fn(dofs, 1, |r, _| -grad[r]);
        llt.solve_in_place_with_conj(Conj::No, rhs.as_mut(), Par::Seq, MemStack::new(&mut scratch));
        let step: Vec<Vec2> = (0..n)
            .map(|v| match slot(v) {
                Some(s) => Vec2::new(rhs[(2 * s, 0)], rhs[(2 * s + 1, 0)]),
                None => Vec2::ZERO,
            })
            .collect();
        let slope: f64 = (0..dofs).map(|r| grad[r] * rhs[(r, 0)]).sum();
        if slope >= 0.0 {
            break; // no descent direction left: optimal to rounding
        }
        // the Newton decrement: the predicted decrease is −slope / 2
        if -0.5 * slope <= tol * e_now {
            break;
        }
        let mut alpha = if flip_free { flip_free_step(m, &uv, &step) } else { 1.0 };
        let full = alpha == 1.0;
        let before = e_now;
        let mut accepted = false;
        for _ in 0..MAX_HALVINGS {
            let trial: Vec<Point2> = uv.iter().zip(&step).map(|(&p, &d)| p + alpha * d).collect();
            // the bound keeps every triangle's orientation in exact arithmetic; a triangle
            // squeezed to a sliver can still flip by rounding, so the trial is checked too
            if flip_free && !consistently_oriented(m, &trial) {
                alpha *= 0.5;
                continue;
            }
            let e_trial = energy(m, &el, &trial);
            if e_trial <= e_now + 1e-4 * alpha * slope {
                uv = trial;
                e_now = e_trial;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
        // a full step that gained less than √tol of the energy: Newton converges
        // quadratically here, so the next step would gain less than about tol — not taken
        if full && alpha == 1.0 && before - e_now <= tol.sqrt() * before {
            break;
        }
    }
    Ok(Solved {
        uv,
        iterations,
        energy: e_now,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point3;

    /// A bent strip: a quarter of a cylinder's band, tessellated, whose exact unrolling is known
    /// (zero energy); Newton from a distorted layout gets there.
    #[test]
    fn newton_recovers_the_unrolling_of_a_cylinder_band() {
        let (cols, rows, r) = (12usize, 3usize, 2.0f64);
        let mut positions = Vec::new();
        for j in 0..=rows {
            for i in 0..=cols {
                let th = std::f64::consts::FRAC_PI_2 * i as f64 / cols as f64;
                positions.push(Point3::new(r * th.cos(), r * th.sin(), j as f64 * 0.3));
            }
        }
        let id = |i: usize, j: usize| (j * (cols + 1) + i) as u32;
        let mut faces = Vec::new();
        for j in 0..rows {
            for i in 0..cols {
                faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let m = TriMesh { positions, faces };
        // start: the unrolling squeezed by 20 % along the arc and sheared
        let start: Vec<Point2> = (0..=rows)
            .flat_map(|j| {
                (0..=cols).map(move |i| {
                    let s = r * std::f64::consts::FRAC_PI_2 * i as f64 / cols as f64;
                    let y = j as f64 * 0.3;
                    Point2::new(0.8 * s + 0.1 * y, y)
                })
            })
            .collect();
        let w = vec![1.0; m.faces.len()];
        let e0 = energy(&m, &elements(&m, &w), &start);
        let s = polish(&m, &start, &w, 50, 1e-14).expect("solves");
        assert!(e0 > 1e-2, "{e0}");
        assert!(
            s.energy < 1e-12 * e0,
            "{} from {e0} in {} steps",
            s.energy,
            s.iterations
        );
        assert!(s.iterations < 20, "{}", s.iterations);
        // the energy is the local/global solver's (its one step reports the start's energy)
        let a = super::super::arap::solve(&m, &start, &w, 1, 0.0).expect("solves");
        assert!((a.energy - e0).abs() < 1e-9 * e0, "{} {e0}", a.energy);
    }
}
