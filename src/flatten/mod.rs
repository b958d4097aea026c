//! Stage 3: flattening — each strip of the skinned surface (or any disk-topology mesh)
//! becomes one flat pattern piece, by ARAP local/global iterations from an exact or
//! flip-free start, finished by projected Newton on the same energy; the L2 fit or a minimax
//! reweighting of it.

mod arap;
mod cdt;
mod floor;
mod levels;
mod mesh;
mod metrics;
mod newton;
mod obj;
mod strip;
mod unroll;

use crate::geom::Point2;

pub use cdt::{AGREEMENT, CdtCheck, CdtOptions, check};
pub use floor::{CENTRES, DiskFloor, disk_bound, disk_floor, mean_curvature, milnor, strip_estimate};
pub use levels::LevelsError;
pub use mesh::signed_area_2d;
pub use metrics::crossings;
pub use obj::{ObjError, ObjProblem, read as read_obj};
pub use strip::{CutMade, StripPiece, flatten_strip, flatten_strips, seam_mismatch};

pub use mesh::{Disk, TriMesh};
pub use metrics::Distortion;
pub use strip::PieceId;

/// What to minimise.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The ARAP (L2) fit.
    L2,
    /// Lower the largest strain: ARAP reweighted towards the worst triangles.
    Minimax,
}

crate::geom::display_as_choice!(Objective);

/// Where an annular strip (between closed contours) is cut open: always along one of its
/// bridges, so the seam is a ruling — a straight line on a developable piece. Written
/// `auto` or as the fraction.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum CutChoice {
    /// Compare `cut_candidates` bridges evenly spaced around the strip, and the bridges
    /// through the most strained places of the best two (a cut there relieves the strain),
    /// and keep the one whose flattening has the lowest max strain (flipped triangles first).
    Auto,
    /// The bridge whose lower end is nearest this fraction (0 ≤ f < 1) of the lower contour's
    /// length from its first sample: 0 puts the seam where the contours start.
    At(f64),
}

/// A cut that is neither `auto` nor a fraction in [0, 1).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown cut '{0}'; accepted: auto, or a fraction of the contour's length from its start, 0 <= f < 1")]
pub struct BadCut(pub String);

impl std::str::FromStr for CutChoice {
    type Err = BadCut;
    fn from_str(s: &str) -> Result<Self, BadCut> {
        if s == "auto" {
            return Ok(CutChoice::Auto);
        }
        match s.parse::<f64>() {
            Ok(f) if (0.0..1.0).contains(&f) => Ok(CutChoice::At(f)),
            _ => Err(BadCut(s.to_string())),
        }
    }
}

impl TryFrom<String> for CutChoice {
    type Error = BadCut;
    fn try_from(s: String) -> Result<Self, BadCut> {
        s.parse()
    }
}

impl std::fmt::Display for CutChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CutChoice::Auto => f.write_str("auto"),
            CutChoice::At(x) => write!(f, "{x}"),
        }
    }
}

impl From<CutChoice> for String {
    fn from(c: CutChoice) -> String {
        c.to_string()
    }
}

/// Options of the flattening stage.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct FlattenOptions {
    /// L2 or minimax.
    pub objective: Objective,
    /// Most local/global iterations per solve.
    pub max_iterations: usize,
    /// Stop when the energy changes by less than this fraction.
    pub tolerance: f64,
    /// Reweighting rounds of the minimax objective.
    pub minimax_rounds: usize,
    /// ARAP weight of triangles on a seam shared with a neighbouring piece, relative to 1
    /// elsewhere: seams keep their 3D lengths on both pieces, the strain goes inside.
    pub seam_weight: f64,
    /// Where an annular strip is cut open.
    pub cut: CutChoice,
    /// With [`CutChoice::Auto`], how many evenly spaced bridges are compared (up to two
    /// more are added where those leave the most strain).
    pub cut_candidates: usize,
}

impl FlattenOptions {
    /// L2, at most 5000 iterations (slowly converging pieces such as the torso's hips need
    /// more than 2000 to bring their seams within 5e-4), relative tolerance 1e-12, 12 minimax
    /// rounds, seam weight 100 (300 and 1000 converge worse), the cut chosen among 4 bridges.
    pub const DEFAULT: FlattenOptions = FlattenOptions {
        objective: Objective::L2,
        max_iterations: 5000,
        tolerance: 1e-12,
        minimax_rounds: 12,
        seam_weight: 100.0,
        cut: CutChoice::Auto,
        cut_candidates: 4,
    };
}

impl Default for FlattenOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Errors of the flattening stage.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlattenError {
    /// The mesh is not a disk; the text says what was found.
    #[error("not a disk: {0}")]
    NotADisk(String),
    /// The sparse solver failed.
    #[error("solver: {0}")]
    Solver(String),
    /// The result cannot be cut: flipped triangles or a self-overlapping outline.
    #[error(
        "the flattened piece cannot be cut: {flipped} flipped triangle(s), {collapsed} collapsed triangle(s), {crossings} boundary self-intersection(s)"
    )]
    Uncuttable {
        /// Flipped triangles.
        flipped: usize,
        /// Triangles squeezed to (nearly) nothing.
        collapsed: usize,
        /// Crossing boundary segment pairs.
        crossings: usize,
    },
}

/// A flattened piece.
#[derive(Clone, Debug)]
pub struct Flat {
    /// 2D position per vertex, millimetres.
    pub uv: Vec<Point2>,
    /// The mesh's topology.
    pub disk: Disk,
    /// Its distortion.
    pub distortion: Distortion,
    /// Local/global and Newton iterations made in all.
    pub iterations: usize,
}

/// Local/global steps before the Newton finish: enough to settle the start's large local
/// misfit, which the local/global step removes cheaply and robustly; more steps give the
/// same pieces and only cost time.
const LOCAL_GLOBAL_STEPS: usize = 10;

/// Newton steps at most (from a settled layout it needs 5–30).
const NEWTON_STEPS: usize = 100;

/// Newton steps at most from an unsettled (but flip-free) start.
const NEWTON_FROM_START_STEPS: usize = 300;

/// Pieces with more vertices run local/global steps only: Newton's factorisation grows
/// faster with the size than the local/global step, which with Anderson's acceleration does
/// well on a compact piece; below this size the Newton finish saves the many steps a long
/// piece's bending modes need (`cargo bench --bench flatten` prints both).
const NEWTON_MAX_VERTICES: usize = 6000;

/// Minimise the ARAP energy from `start` within `max_iterations` steps in all: local/global
/// steps ([`arap::solve`]) until they converge or [`LOCAL_GLOBAL_STEPS`] have run, then
/// projected Newton ([`newton::polish`]); if Newton's system cannot be factored, or the piece
/// has more than [`NEWTON_MAX_VERTICES`], local/global steps go on instead.
pub(crate) fn minimise(
    m: &TriMesh,
    start: &[Point2],
    weights: &[f64],
    max_iterations: usize,
    tol: f64,
) -> Result<arap::Solved, FlattenError> {
    if m.positions.len() > NEWTON_MAX_VERTICES {
        return arap::solve(m, start, weights, max_iterations, tol);
    }
    let first = arap::solve(m, start, weights, max_iterations.min(LOCAL_GLOBAL_STEPS), tol)?;
    let left = max_iterations.saturating_sub(first.iterations);
    if first.iterations < LOCAL_GLOBAL_STEPS || left == 0 {
        return Ok(first); // converged (or out of steps)
    }
    // Newton keeps a flip-free layout flip-free but does not unfold one. When the local/global
    // steps folded a flip-free start, Newton goes on from the start itself (more steps, but no
    // fold); a layout folded from the start goes on with local/global steps, as does one whose
    // Newton system cannot be factored
    let polish = |from: &[Point2], steps: usize| {
        newton::consistently_oriented(m, from)
            .then(|| newton::polish(m, from, weights, left.min(steps), tol).ok())
            .flatten()
    };
    let newton = match polish(&first.uv, NEWTON_STEPS) {
        Some(p) => Some(p),
        None => polish(start, NEWTON_FROM_START_STEPS),
    };
    let rest = match newton {
        Some(p) => p,
        None => arap::solve(m, &first.uv, weights, left, tol)?,
    };
    Ok(arap::Solved {
        iterations: first.iterations + rest.iterations,
        ..rest
    })
}

/// Flatten a disk mesh, from `init` when given (else Tutte's embedding).
pub fn flatten(m: &TriMesh, init: Option<Vec<Point2>>, opts: &FlattenOptions) -> Result<Flat, FlattenError> {
    flatten_weighted(m, init, vec![1.0; m.faces.len()], opts)
}

/// Flatten with per-triangle weights on the ARAP energy (heavier triangles stay closer to
/// rigid; seams use this to keep their lengths).
pub fn flatten_weighted(
    m: &TriMesh,
    init: Option<Vec<Point2>>,
    mut weights: Vec<f64>,
    opts: &FlattenOptions,
) -> Result<Flat, FlattenError> {
    let disk = m.disk()?;
    let start = match init {
        Some(u) => u,
        None => arap::tutte(m, &disk.boundary)?,
    };
    let mut s = minimise(m, &start, &weights, opts.max_iterations, opts.tolerance)?;
    let mut iterations = s.iterations;
    let mut dist = metrics::distortion(m, &disk, &s.uv);
    if opts.objective == Objective::Minimax {
        // iteratively reweighted: triangles strained above the current RMS weigh more; keep
        // the round with the lowest max strain
        let mut best = (dist.max_abs, s.uv.clone(), dist.clone());
        for _ in 0..opts.minimax_rounds {
            let scale = dist
                .principal
                .iter()
                .map(|p| p[0].abs().max(p[1].abs()))
                .fold(0.0, f64::max)
                .max(1e-300);
            for (w, p) in weights.iter_mut().zip(&dist.principal) {
                let e = p[0].abs().max(p[1].abs()) / scale;
                *w *= 1.0 + 4.0 * e * e;
            }
            let mean = weights.iter().sum::<f64>() / weights.len() as f64;
            weights.iter_mut().for_each(|w| *w /= mean);
            s = minimise(m, &s.uv, &weights, opts.max_iterations / 4, opts.tolerance)?;
            iterations += s.iterations;
            dist = metrics::distortion(m, &disk, &s.uv);
            if dist.max_abs < best.0 {
                best = (dist.max_abs, s.uv.clone(), dist.clone());
            }
        }
        s.uv = best.1;
        dist = best.2;
    }
    if dist.flipped_triangles > 0 || dist.collapsed_triangles > 0 || dist.boundary_self_intersections > 0 {
        return Err(FlattenError::Uncuttable {
            flipped: dist.flipped_triangles,
            collapsed: dist.collapsed_triangles,
            crossings: dist.boundary_self_intersections,
        });
    }
    Ok(Flat {
        uv: s.uv,
        disk,
        distortion: dist,
        iterations,
    })
}
