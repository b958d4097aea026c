//! Stage 2: skinning — adaptive sampling, G1 curved triangular patches and their jointly
//! optimal assembly (../shared/paper/method.md).
//!
//! [`skin`] runs the whole stage: smooth curves through the contours (`curve`), adaptive
//! samples (`sampling`), tangent planes (`frames`), Nielson patches (`patch`), their
//! curvature (`curvature`), the assembly (`optimize`) and the measured quality of the
//! result (G1 jump, interpolation error, ∫∫|K|).

mod assembly;
mod curvature;
mod curve;
mod fair;
mod frames;
mod lift;
mod loft;
mod mesh;
mod optimize;
mod patch;
mod refine;
mod sampling;
mod surface;
mod tessellate;
#[cfg(test)]
mod tests;

pub use assembly::Crossings;
pub use curve::SmoothCurve;
pub use fair::{FairMode, FairOptions, Fairing, Outcome as FairOutcome, Unfitted};
pub use refine::{Frozen, Refinement};
pub use tessellate::{Grid, choose_steps, grid, tessellate};

use std::collections::BTreeSet;

use rayon::prelude::*;

use crate::contour::ContourSet;
use crate::geom::{Angle, Vec3, angle};

pub use assembly::{Lattice, Step, StripPath, Tri};
pub use loft::Surfaces;
pub use mesh::{Mesh, VertexId};
pub use optimize::Correspondence;
use patch::edge_uv;
pub use sampling::SamplingOptions;
pub use surface::SurfaceError;

/// Options of the skinning stage.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct SkinOptions {
    /// Fairing of noisy raw contours (`fair`).
    pub fair: fair::FairOptions,
    /// Adaptive sampling limits.
    pub sampling: SamplingOptions,
    /// Input nodes turning more than this are corners of the contour.
    pub corner_angle: Angle,
    /// Which assembly to build.
    pub correspondence: Correspondence,
    /// Which surface to build along it.
    pub surface: SurfaceKind,
    /// Most block-coordinate-descent sweeps of the joint optimisation.
    pub max_sweeps: usize,
    /// Gauss-image grid steps per patch for ∫∫|K| dA.
    pub gauss_image_steps: usize,
    /// Chord tolerance of the output mesh (relative to the model size, plus absolute mm).
    pub mesh_tolerance: crate::geom::Tolerance,
    /// Most subdivisions of a patch edge in the output mesh.
    pub max_mesh_steps: usize,
    /// Most vertices the refinement adds where the surface bends faster than the uniform
    /// grid follows (`refine`: faces halved until their edges' sagitta is within the mesh
    /// tolerance), as a multiple of each strip's vertices in the grid.
    pub mesh_max_growth: f64,
    /// Largest angle between a candidate triangle's plane and the geometric tangent plane at
    /// its corners before it counts as a fold.
    pub max_fold_angle: Angle,
    /// Longest bridge, as a multiple of the distance from its nearer end to the other curve,
    /// before it counts as a shear of the correspondence and is refused like a fold
    /// (`optimize::Admissible`).
    pub max_skew: f64,
    /// Half-width (in samples) of the banded DP used by the joint descent's local moves on
    /// open strips with more than `band_min_nodes` lattice nodes; `None` always runs the full DP.
    pub band: Option<usize>,
    /// Strips with fewer lattice nodes (m × n) use the full DP.
    pub band_min_nodes: usize,
    /// Most lattice nodes (m × n samples of a strip's two curves) of one strip: the
    /// assembly's time and memory grow with them, so a job over this is refused once its
    /// curves are sampled, before any strip is assembled.
    pub max_strip_nodes: usize,
    /// An interior curve whose neighbouring strips meet at more than this angle (the median
    /// along the curve) is a crease (a hard chine): joined G0, each side its own plane.
    pub crease_angle: Angle,
}

impl SkinOptions {
    /// Defaults: corners above 45°, joint correspondence, 20 sweeps, 8 Gauss-image steps, mesh
    /// chord tolerance 0.05 % of the model size, at most 12 steps per patch edge.
    pub const DEFAULT: SkinOptions = SkinOptions {
        fair: fair::FairOptions::DEFAULT,
        sampling: SamplingOptions::DEFAULT,
        corner_angle: Angle::radians(std::f64::consts::FRAC_PI_4),
        correspondence: Correspondence::Joint,
        surface: SurfaceKind::Patches,
        max_sweeps: 20,
        gauss_image_steps: 8,
        mesh_tolerance: crate::geom::Tolerance { abs_mm: 0.0, rel: 5e-4 },
        max_mesh_steps: 12,
        mesh_max_growth: 1.0,
        max_fold_angle: Angle::radians(std::f64::consts::FRAC_PI_3),
        max_skew: 2.0,
        crease_angle: Angle::radians(std::f64::consts::FRAC_PI_6),
        band: Some(6),
        band_min_nodes: 2500,
        max_strip_nodes: 1_000_000,
    };

    /// Set the correspondence.
    pub fn with_correspondence(mut self, c: Correspondence) -> Self {
        self.correspondence = c;
        self
    }

    /// Set the surface.
    pub fn with_surface(mut self, s: SurfaceKind) -> Self {
        self.surface = s;
        self
    }

    /// Set the fairing.
    pub fn with_fair(mut self, f: fair::FairOptions) -> Self {
        self.fair = f;
        self
    }

    /// Set the sampling.
    pub fn with_sampling(mut self, s: SamplingOptions) -> Self {
        self.sampling = s;
        self
    }
}

impl Default for SkinOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The surface built along the chosen correspondence.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceKind {
    /// The scoring patches themselves: Nielson side-vertex interpolants (default).
    Patches,
    /// The Hermite loft along the continuous correspondence (`surface`), G1 by construction
    /// and ruled where the rulings are developable; its triangles map onto it far from
    /// affinely in long fans, and the independent check does not yet confirm it
    /// (docs/method.md).
    Loft,
}

crate::geom::display_as_choice!(SurfaceKind);

/// Energies of the three correspondences, each scored with its own tangent planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energies {
    /// Σ|∫∫K dA| of the joint result.
    pub joint: f64,
    /// Of the independent per-strip optimum.
    pub independent: f64,
    /// Of the equal arc-length pairing.
    pub arclength: f64,
}

/// The skinned surface and what was measured on it.
#[derive(Debug)]
pub struct Skin {
    /// Curves and samples.
    pub lattice: Lattice,
    /// The chosen correspondence.
    pub correspondence: Correspondence,
    /// The chosen assembly with its normals and energy.
    pub chosen: optimize::Scored,
    /// All three energies.
    pub energies: Energies,
    /// Sweeps of the joint descent (0 for the other correspondences).
    pub iterations: usize,
    /// Moves the joint descent accepted.
    pub accepted_moves: usize,
    /// ∫∫|K| dA of the chosen assembly (Gauss image).
    pub total_abs_curvature: f64,
    /// Σ ∫∫K dA (signed) of the chosen assembly.
    pub total_signed_curvature: f64,
    /// Per strip and patch (in path order): (∫∫K dA, ∫∫|K| dA) from the Gauss image.
    pub patch_curvature: Vec<Vec<(f64, f64)>>,
    /// The patches of the chosen assembly that turn inside out, by strip and path order.
    pub inversions: Vec<Inversion>,
    /// Samples removed because patches on their contour edges turned inside out.
    pub pruned_samples: usize,
    /// Per curve, what fairing did.
    pub fairing: Vec<fair::Outcome>,
    /// Largest angle between the two patches' normals across any shared edge, radians.
    pub g1_max_normal_jump: f64,
    /// Largest distance of the surface's contour edges from the input points and curves, mm.
    pub interpolation_max_error: f64,
    /// The model size (bounding-box diagonal, mm) used for relative tolerances.
    pub size: f64,
}

/// A patch of the chosen assembly that turns inside out (`curvature::GaussImage::inversion`):
/// the surface doubles back on itself there, so a flattening of the strip's mesh does not
/// describe the surface near it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inversion {
    /// Its strip.
    pub strip: usize,
    /// Its triangle, in the strip's path order.
    pub triangle: usize,
    /// Where it is turned the furthest.
    pub at: crate::geom::Point3,
    /// The cosine there between the surface normal and the corners' mean normal (below 0).
    pub cos: f64,
}

/// Errors of the skinning stage.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkinError {
    /// The contour set does not satisfy the model's invariants.
    #[error("invalid contour set: {0}")]
    Invalid(crate::contour::Violation),
    /// Curves sampled so densely that assembling a strip would outgrow its limit.
    #[error(
        "strip {strip}: its curves take {lower} and {upper} samples ({nodes} lattice nodes), over the limit of {limit} a strip (--max-strip-nodes, jobs.max_strip_nodes); noisy points (a scan, a mesh cut) want fairing (--fair always, skin.fair = \"always\"), and a coarser sampling (--chord-tol, --max-turn-deg) takes fewer"
    )]
    TooManyNodes {
        /// The strip.
        strip: usize,
        /// Samples of its lower curve.
        lower: usize,
        /// Samples of its upper curve.
        upper: usize,
        /// Their product.
        nodes: usize,
        /// The limit.
        limit: usize,
    },
}

/// Rounds of sample pruning after the first assembly ([`prune_inverted`]).
const PRUNE_ROUNDS: usize = 2;

/// Skin a validated contour set.
///
/// Where the chosen assembly has patches that turn inside out, one end of each such patch's
/// contour edge is removed from the samples and the lattice assembled again, at most
/// `PRUNE_ROUNDS` (2) times, while that lowers their number (a clean skin is assembled once).
/// The descent of such a round starts from the previous assembly and solves the strips next to
/// a pruned curve again (`warm_start`), so a round costs a fraction of the first assembly.
pub fn skin(set: &ContourSet, opts: &SkinOptions) -> Result<Skin, SkinError> {
    set.check_invariants().map_err(SkinError::Invalid)?;
    let size = set.bbox().diagonal().max(1e-9);
    let (curves, fairing): (Vec<curve::SmoothCurve>, Vec<fair::Outcome>) = set
        .curves
        .iter()
        .map(|c| {
            let (faired, outcome) = match fair::fair(c, &opts.fair, size, opts.corner_angle.rad()) {
                Ok(Some((f, info))) => (Some(f), fair::Outcome::Faired(info)),
                Ok(None) => (None, fair::Outcome::Kept),
                Err(why) => (None, fair::Outcome::Unfitted(why)),
            };
            (
                curve::SmoothCurve::new(faired.as_ref().unwrap_or(c), opts.corner_angle.rad()),
                outcome,
            )
        })
        .unzip();
    let samples = sampling::sample_all(&curves, &opts.sampling, size);
    for (strip, w) in samples.windows(2).enumerate() {
        let (lower, upper) = (w[0].len(), w[1].len());
        let nodes = lower.saturating_mul(upper);
        if nodes > opts.max_strip_nodes {
            return Err(SkinError::TooManyNodes {
                strip,
                lower,
                upper,
                nodes,
                limit: opts.max_strip_nodes,
            });
        }
    }
    let mut best = assemble(curves.clone(), samples, opts, None);
    let mut pruned_samples = 0;
    for _ in 0..PRUNE_ROUNDS {
        if best.inversions.is_empty() {
            break;
        }
        let Some((pruned, dropped)) = prune_inverted(&best, opts) else {
            break;
        };
        let warm = warm_start(&best, &dropped).map(|(paths, dirty)| Warm {
            paths,
            dirty,
            before: &best,
        });
        let next = assemble(curves.clone(), pruned, opts, warm);
        if next.inversions.len() >= best.inversions.len() {
            break;
        }
        pruned_samples += dropped.iter().map(BTreeSet::len).sum::<usize>();
        best = next;
    }
    let mut skin = best.finish(size, opts);
    skin.pruned_samples = pruned_samples;
    skin.fairing = fairing;
    Ok(skin)
}

/// One assembly of a lattice: the chosen correspondence, its baselines and its patches' Gauss
/// images.
struct Assembled {
    lat: Lattice,
    chosen: optimize::Scored,
    arc_energy: f64,
    ind_energy: f64,
    /// The independent baseline's paths (a pruning round reuses those of unchanged strips).
    ind_paths: Vec<StripPath>,
    /// Each strip's admissibility (likewise).
    ok: Vec<optimize::Admissible>,
    /// The directions from each sample to the neighbouring curves ([`frames::closest_dirs`]).
    closest: frames::Fans,
    joint_energy: f64,
    iterations: usize,
    accepted: usize,
    images: Vec<Vec<curvature::GaussImage>>,
    inversions: Vec<Inversion>,
}

/// Where a pruning round's descent starts: the previous assembly's paths without the pruned
/// samples, the strips next to a pruned curve, and that assembly (whose Gauss images are
/// kept for every strip that comes out the same).
struct Warm<'a> {
    paths: Vec<StripPath>,
    dirty: Vec<bool>,
    before: &'a Assembled,
}

/// Assemble the lattice of `curves` and `samples`: tangent planes, fold rule, baselines and
/// the chosen correspondence, and the Gauss image of every chosen patch.
fn assemble(
    curves: Vec<curve::SmoothCurve>,
    samples: Vec<Vec<sampling::Sample>>,
    opts: &SkinOptions,
    warm: Option<Warm<'_>>,
) -> Assembled {
    let mut lat = Lattice::reusing(curves, samples, warm.as_ref().map(|w| &w.before.lat));
    // the directions to the neighbouring curves, found once (a pruning round keeps those of
    // the curves whose samples it did not change)
    let closest = frames::closest_dirs_reusing(&lat, warm.as_ref().map(|w| (&w.before.lat, &w.before.closest)));
    let creases = frames::detect_creases(&lat, &closest, opts.crease_angle.rad());
    lat.set_creases(creases);
    let n1 = frames::geometric_from(&lat, &closest);
    let strips = lat.len() - 1;
    // a pruning round keeps what depends only on a strip it did not change: its samples,
    // corner planes and crease bridges are as before, and so are its N1 normals (from the
    // curves, not their samples), its admissibility and its per-strip optimum
    let unchanged: Vec<bool> = match warm.as_ref() {
        Some(w) => {
            let b = &w.before.lat;
            let curve_same = |c: usize| lat.samples[c] == b.samples[c] && lat.planes[c] == b.planes[c];
            (0..strips)
                .map(|k| curve_same(k) && curve_same(k + 1) && lat.crossings[k] == b.crossings[k])
                .collect()
        }
        None => vec![false; strips],
    };
    let ok: Vec<optimize::Admissible> = (0..strips)
        .map(|k| match warm.as_ref().filter(|_| unchanged[k]) {
            Some(w) => w.before.ok[k].clone(),
            None => optimize::Admissible::limited(&lat, k, &n1, opts.max_fold_angle.rad(), opts.max_skew),
        })
        .collect();
    let nodes = (0..strips).map(|k| lat.count(k) * lat.count(k + 1)).max().unwrap_or(0);
    let band = opts.band.filter(|_| nodes > opts.band_min_nodes);
    let known: Vec<Option<StripPath>> = match warm.as_ref() {
        Some(w) => (0..strips)
            .map(|k| unchanged[k].then(|| w.before.ind_paths[k].clone()))
            .collect(),
        None => Vec::new(),
    };
    let baselines = || {
        let arc_paths = (0..strips).map(|k| optimize::arclength_path(&lat, k)).collect();
        rayon::join(
            || optimize::score(&lat, arc_paths, &n1, &ok),
            || optimize::score(&lat, optimize::independent_reusing(&lat, &n1, &ok, &known), &n1, &ok),
        )
    };
    let descend = |start: optimize::Scored, dirty: Option<&[bool]>| {
        optimize::joint(&lat, start, &n1, &ok, opts.max_sweeps, band, dirty)
    };
    let before = warm.as_ref().map(|w| w.before);
    let ((arc, ind), run) = match warm {
        // a pruning round of the joint assembly: the descent goes on from the previous
        // assembly without the pruned samples, on the strips next to a pruned curve, while
        // the baselines of the new lattice are scored; it starts again from the better
        // baseline in the rare case that one beats it
        Some(Warm { paths, dirty, .. }) if opts.correspondence == Correspondence::Joint => {
            let (base, warm_run) = rayon::join(baselines, || {
                descend(optimize::score(&lat, paths, &n1, &ok), Some(&dirty))
            });
            let better = if base.0.better_than(&base.1) { &base.0 } else { &base.1 };
            let run = if better.better_than(&warm_run.best) {
                descend(better.clone(), None)
            } else {
                warm_run
            };
            (base, Some(run))
        }
        _ => (baselines(), None),
    };
    let start = if arc.better_than(&ind) {
        arc.clone()
    } else {
        ind.clone()
    };
    // the joint descent runs for every correspondence: its energy is reported beside the others
    let r = run.unwrap_or_else(|| descend(start, None));
    let (arc_energy, ind_energy, joint_energy) = (arc.energy, ind.energy, r.best.energy);
    let ind_paths = ind.paths.clone();
    let (chosen, iterations, accepted) = match opts.correspondence {
        Correspondence::Arclength => (arc, 0, 0),
        Correspondence::Independent => (ind, 0, 0),
        Correspondence::Joint => (r.best, r.sweeps, r.accepted),
    };
    let mut chosen = chosen;
    if opts.surface == SurfaceKind::Loft {
        // positions from a monotone path always increase; a failure would be a bug, and the
        // scoring patches are still a surface
        let built = Surfaces::new(&lat, &chosen.paths);
        debug_assert!(built.is_ok(), "{built:?}");
        if let Ok(surfaces) = built {
            let mesh = surfaces.mesh_paths(&chosen.paths);
            chosen.assembly = Some(std::mem::replace(&mut chosen.paths, mesh));
            chosen.surfaces = Some(std::sync::Arc::new(surfaces));
        }
    }
    let (images, inversions) = gauss_images(&lat, &chosen, before, opts.gauss_image_steps);
    Assembled {
        lat,
        chosen,
        arc_energy,
        ind_energy,
        ind_paths,
        ok,
        closest,
        joint_energy,
        iterations,
        accepted,
        images,
        inversions,
    }
}

/// The Gauss image of every patch of the `chosen` assembly (with `steps` per edge), and the
/// patches that turn inside out; a strip whose samples, path and tangent planes came out as
/// in `before` (the round before a pruning) keeps its images.
fn gauss_images(
    lat: &Lattice,
    chosen: &optimize::Scored,
    before: Option<&Assembled>,
    steps: usize,
) -> (Vec<Vec<curvature::GaussImage>>, Vec<Inversion>) {
    let strips = lat.len() - 1;
    // a strip whose samples, path and tangent planes came out as before has the same patches
    // a loft strip's surface also depends on its neighbours' correspondences (the cross
    // directions on its curves)
    let reach = if chosen.surfaces.is_some() { 1 } else { 0 };
    let same = |k: usize| {
        before.filter(|b| {
            let (l, u) = (&lat.samples, &b.lat.samples);
            let lo = k.saturating_sub(reach);
            let hi = (k + 1 + reach).min(lat.len() - 1);
            let curves_same =
                (lo..=hi).all(|c| l[c].len() == u[c].len() && l[c].iter().zip(&u[c]).all(|(x, y)| x.u == y.u));
            let paths_same = (lo..hi).all(|s| b.chosen.paths[s] == chosen.paths[s]);
            curves_same
                && paths_same
                && b.chosen.surfaces.is_some() == chosen.surfaces.is_some()
                && b.chosen.normals.above[k] == chosen.normals.above[k]
                && b.chosen.normals.below[k + 1] == chosen.normals.below[k + 1]
        })
    };
    let images: Vec<Vec<curvature::GaussImage>> = (0..strips)
        .into_par_iter()
        .map(|k| {
            if let Some(b) = same(k) {
                return b.images[k].clone();
            }
            chosen.paths[k]
                .triangles()
                .into_iter()
                .map(|t| curvature::gauss_image(&chosen.patch(lat, k, t), steps))
                .collect()
        })
        .collect();
    let inversions: Vec<Inversion> = images
        .iter()
        .enumerate()
        .flat_map(|(strip, s)| {
            s.iter().enumerate().filter_map(move |(triangle, g)| {
                g.inversion.map(|(at, cos)| Inversion {
                    strip,
                    triangle,
                    at,
                    cos,
                })
            })
        })
        .collect();
    (images, inversions)
}

impl Assembled {
    /// The skin, with its measurements.
    fn finish(self, size: f64, opts: &SkinOptions) -> Skin {
        let patch_curvature: Vec<Vec<(f64, f64)>> = self
            .images
            .iter()
            .map(|s| s.iter().map(|g| (g.signed, g.abs)).collect())
            .collect();
        let signed: f64 = patch_curvature.iter().flatten().map(|x| x.0).sum();
        let abs: f64 = patch_curvature.iter().flatten().map(|x| x.1).sum();
        let (lat, chosen) = (self.lat, self.chosen);
        let (g1, interp) = rayon::join(|| g1_jump(&lat, &chosen), || interpolation_error(&lat, &chosen));
        Skin {
            energies: Energies {
                joint: self.joint_energy,
                independent: self.ind_energy,
                arclength: self.arc_energy,
            },
            correspondence: opts.correspondence,
            iterations: self.iterations,
            accepted_moves: self.accepted,
            total_abs_curvature: abs,
            total_signed_curvature: signed,
            patch_curvature,
            inversions: self.inversions,
            pruned_samples: 0,
            fairing: Vec::new(),
            g1_max_normal_jump: g1,
            interpolation_max_error: interp,
            size,
            chosen,
            lattice: lat,
        }
    }
}

/// Per curve, the indices of the samples a pruning round removes.
type Dropped = Vec<BTreeSet<usize>>;

/// The samples of `a` without one end of each inverted patch's contour edge: the end whose
/// other edge is the shorter (so the merged edge stays as short as it can), never a corner,
/// an open curve's end or a closed curve's first sample, and never below the sampling's
/// fewest intervals; and which were removed. None when nothing can be removed.
fn prune_inverted(a: &Assembled, opts: &SkinOptions) -> Option<(Vec<Vec<sampling::Sample>>, Dropped)> {
    let lat = &a.lat;
    let closed = lat.closed();
    let mut drop: Dropped = vec![BTreeSet::new(); lat.len()];
    for inv in &a.inversions {
        let t = a.chosen.paths[inv.strip].triangles()[inv.triangle];
        let (c, i) = match t.step {
            Step::A => (inv.strip, t.i),
            Step::B => (inv.strip + 1, t.j),
        };
        let n = lat.count(c);
        let (i0, i1) = (i % n, (i + 1) % n);
        let removable = |x: usize| {
            let s = lat.samples[c][x];
            !s.corner && if closed { x != 0 } else { x != 0 && x + 1 != n }
        };
        let gap = |x: usize, y: usize| lat.samples[c][x].p.distance(lat.samples[c][y].p);
        // the other edge at each end
        let before = (closed || i0 > 0).then(|| gap((i0 + n - 1) % n, i0));
        let after = (closed || i1 + 1 < n).then(|| gap(i1, (i1 + 1) % n));
        let mut order = match (before, after) {
            (Some(b), Some(f)) if f < b => [i1, i0],
            _ => [i0, i1],
        };
        if before.is_none() {
            order = [i1, i0];
        }
        if let Some(&x) = order.iter().find(|&&x| removable(x)) {
            drop[c].insert(x);
        }
    }
    let min_int = opts.sampling.min_intervals.max(if closed { 3 } else { 1 });
    let mut changed = false;
    for (c, d) in drop.iter_mut().enumerate() {
        let keep = lat.count(c) - d.len();
        let intervals = if closed { keep } else { keep.saturating_sub(1) };
        if intervals < min_int {
            d.clear();
        }
    }
    let samples: Vec<Vec<sampling::Sample>> = (0..lat.len())
        .map(|c| {
            if drop[c].is_empty() {
                return lat.samples[c].clone();
            }
            changed = true;
            lat.samples[c]
                .iter()
                .enumerate()
                .filter(|(x, _)| !drop[c].contains(x))
                .map(|(_, s)| *s)
                .collect()
        })
        .collect();
    changed.then_some((samples, drop))
}

/// The chosen paths of `a` with the `dropped` samples of each curve taken out (the step onto a
/// dropped sample merged into the next), and which strips touch a curve that lost samples:
/// the start of the next descent. Open strips only (a closed path's start would move).
fn warm_start(a: &Assembled, dropped: &Dropped) -> Option<(Vec<StripPath>, Vec<bool>)> {
    if a.lat.closed() {
        return None;
    }
    let paths = a
        .chosen
        .assembly
        .as_ref()
        .unwrap_or(&a.chosen.paths)
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (lower, upper) = (&dropped[k], &dropped[k + 1]);
            let (mut i, mut j) = p.start;
            let mut steps = Vec::with_capacity(p.steps.len());
            for &s in &p.steps {
                let keep = match s {
                    Step::A => {
                        i += 1;
                        !lower.contains(&i)
                    }
                    Step::B => {
                        j += 1;
                        !upper.contains(&j)
                    }
                };
                if keep {
                    steps.push(s);
                }
            }
            StripPath { start: (0, 0), steps }
        })
        .collect();
    let dirty = (0..a.chosen.paths.len())
        .map(|k| !dropped[k].is_empty() || !dropped[k + 1].is_empty())
        .collect();
    Some((paths, dirty))
}

/// Interior quadrature points along an edge for G1 measurement.
const G1_POINTS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// Angle between the tangent planes with normals `a` and `b` (unsigned: a patch whose
/// parametrisation folds over still has its tangent plane).
fn plane_angle(a: Vec3, b: Vec3) -> f64 {
    let t = angle(a, b);
    t.min(std::f64::consts::PI - t)
}

/// Largest normal jump across shared edges: bridges between consecutive triangles of a strip
/// and contour edges of interior curves shared by two strips.
fn g1_jump(lat: &Lattice, s: &optimize::Scored) -> f64 {
    let strips = s.paths.len();
    let tris: Vec<Vec<Tri>> = s.paths.iter().map(StripPath::triangles).collect();
    let mut worst: f64 = 0.0;
    let normal_on = |k: usize, t: Tri, e: usize, tt: f64| -> Vec3 {
        let p = s.patch(lat, k, t);
        let (u, v) = edge_uv(e, tt);
        p.normal(u, v)
    };
    for (k, tk) in tris.iter().enumerate() {
        let count = tk.len();
        let pairs = if lat.closed() { count } else { count - 1 };
        for x in 0..pairs {
            let (a, b) = (tk[x], tk[(x + 1) % count]);
            // the bridge between consecutive triangles: a's trailing bridge is E0 (A) or E2 (B)
            // traversed one way; b's leading bridge is E1, the other way
            let ea = match a.step {
                Step::A => 0,
                Step::B => 2,
            };
            let (bi, bj) = match a.step {
                Step::A => (a.i + 1, a.j),
                Step::B => (a.i, a.j + 1),
            };
            if lat.is_crease_bridge(k, bi, bj) {
                continue; // joined G0 by design: a contour's corner continues across the strip
            }
            for &t in &G1_POINTS {
                let na = normal_on(k, a, ea, t);
                let nb = normal_on(k, b, 1, 1.0 - t);
                worst = worst.max(plane_angle(na, nb));
            }
        }
    }
    // contour edges of interior curves: A-triangles of strip k (lower curve k) and
    // B-triangles of strip k − 1 (upper curve k) share them
    for k in 1..strips {
        if lat.creases[k] {
            continue; // joined G0 by design
        }
        let lower: Vec<Tri> = tris[k].iter().copied().filter(|t| t.step == Step::A).collect();
        let upper: Vec<Tri> = tris[k - 1].iter().copied().filter(|t| t.step == Step::B).collect();
        let m = lat.count(k);
        for a in &lower {
            let Some(b) = upper.iter().find(|b| b.j % m == a.i % m) else {
                continue;
            };
            for &t in &G1_POINTS {
                let na = normal_on(k, *a, 2, t); // E2: p_i → p_{i+1}
                let nb = normal_on(k - 1, *b, 0, 1.0 - t); // E0: q_{j+1} → q_j
                worst = worst.max(plane_angle(na, nb));
            }
        }
    }
    worst
}

/// Distance of the surface's contour edges from the input points and from the smooth curves.
fn interpolation_error(lat: &Lattice, s: &optimize::Scored) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, path) in s.paths.iter().enumerate() {
        for t in path.triangles() {
            let p = s.patch(lat, k, t);
            let (curve, e, u0, u1) = match t.step {
                Step::A => (k, 2usize, lat.u(k, t.i), lat.u(k, t.i + 1)),
                Step::B => (k + 1, 0usize, lat.u(k + 1, t.j + 1), lat.u(k + 1, t.j)),
            };
            let c = &lat.curves[curve];
            let segs = c.segments() as f64;
            let (lo, hi) = (u0.min(u1), u0.max(u1));
            // input points inside the edge (integer parameters), and a few interior points
            let mut us: Vec<f64> = ((lo.ceil() as i64)..=(hi.floor() as i64)).map(|x| x as f64).collect();
            us.extend([0.25, 0.5, 0.75].iter().map(|f| lo + f * (hi - lo)));
            for u in us {
                let tt = (u - u0) / (u1 - u0);
                let (a, b) = edge_uv(e, tt);
                let on_patch = p.point(a, b);
                let uw = if c.is_closed() { u.rem_euclid(segs) } else { u };
                let mut err = on_patch.distance(c.point(uw));
                if uw.fract() == 0.0 {
                    let idx = (uw as usize) % c.points().len();
                    err = err.max(on_patch.distance(c.points()[idx]));
                }
                worst = worst.max(err);
            }
        }
    }
    worst
}

/// Geometry of one strip that the flattening report needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StripGeometry {
    /// Area-weighted mean Gaussian curvature (Gauss image / area), 1/mm².
    pub mean_curvature: f64,
    /// Median distance from the lower contour's mesh vertices to the upper contour's, mm.
    pub width: f64,
    /// Largest distance of a mesh face centroid from the G1 surface, mm.
    pub surface_deviation: f64,
}

impl Skin {
    /// Curvature, width and tessellation deviation of strip `k` of `mesh`.
    pub fn strip_geometry(&self, mesh: &Mesh, k: usize) -> StripGeometry {
        let faces = &mesh.strips[k];
        let params = &mesh.face_params[k];
        let tris = self.chosen.paths[k].triangles();
        let mut area = vec![0.0; tris.len()];
        let mut deviation: f64 = 0.0;
        for (f, (ti, uv)) in faces.iter().zip(params) {
            let [a, b, c] = f.map(|i| mesh.positions[i.index()]);
            area[*ti as usize] += 0.5 * (b - a).cross(c - a).length();
            let patch = self.chosen.patch(&self.lattice, k, tris[*ti as usize]);
            let (u, v) = (
                (uv[0][0] + uv[1][0] + uv[2][0]) / 3.0,
                (uv[0][1] + uv[1][1] + uv[2][1]) / 3.0,
            );
            let centroid = crate::geom::Point3::affine(&[a, b, c], &[1.0 / 3.0; 3]);
            deviation = deviation.max(centroid.distance(patch.point(u, v)));
        }
        let total: f64 = area.iter().sum();
        let signed: f64 = self.patch_curvature[k].iter().map(|x| x.0).sum();
        let used: std::collections::BTreeSet<VertexId> = faces.iter().flatten().copied().collect();
        let on = |c: usize| -> Vec<crate::geom::Point3> {
            used.iter()
                .filter(|&&v| mesh.on_curve[v.index()] == Some(c as u32))
                .map(|&v| mesh.positions[v.index()])
                .collect()
        };
        let (lower, upper) = (on(k), on(k + 1));
        let mut widths: Vec<f64> = lower
            .iter()
            .map(|p| upper.iter().map(|q| p.distance(*q)).fold(f64::INFINITY, f64::min))
            .filter(|w| w.is_finite())
            .collect();
        widths.sort_by(f64::total_cmp);
        StripGeometry {
            mean_curvature: if total > 0.0 { signed / total } else { 0.0 },
            width: widths.get(widths.len() / 2).copied().unwrap_or(0.0),
            surface_deviation: deviation,
        }
    }
}
