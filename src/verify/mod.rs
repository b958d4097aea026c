//! The independent check of every piece, and the refinement where it disagrees: each
//! flattened piece is measured (seams, curvature, strain floors) and remeshed by a
//! constrained Delaunay triangulation of its own outline whose strain is compared with the
//! solver's (`flatten::cdt`); where the two part, the strip's mesh is refined where the
//! surface bends faster than the grid follows (`skin::refine`) and flattened again.

use std::collections::BTreeSet;

use crate::flatten::{self, FlattenOptions, StripPiece};
use crate::skin;

/// What [`refine`] needs beyond the surface and the pieces.
#[derive(Clone, Copy, Debug)]
pub struct Options<'a> {
    /// How far a face may bow from the surface (mm): the job's mesh tolerance at the
    /// surface's size.
    pub mesh_tolerance: f64,
    /// How many times its grid's vertex count a refined mesh may grow by
    /// ([`skin::Refinement::max_growth`]).
    pub max_growth: f64,
    /// How the refined strips are flattened again.
    pub flatten: &'a FlattenOptions,
}

/// Warns of every piece whose check does not confirm the solver's max strain.
pub fn warn_disagreements(pieces: &[StripPiece], figures: &[PieceFigures]) {
    for (p, f) in pieces.iter().zip(figures) {
        if let Some(c) = f.check.as_ref().filter(|c| !c.agrees(p.flat.distortion.max_abs)) {
            tracing::warn!(
                piece = p.strip,
                check = c.distortion.max_abs,
                solver = p.flat.distortion.max_abs,
                "the independent check does not confirm the piece's max strain (see report.json warnings)"
            );
        }
    }
}

/// What is measured on each piece beyond its own flattening (millimetres).
#[derive(Debug)]
pub struct PieceFigures {
    /// See [`flatten::seam_mismatch`].
    pub seam_mismatch: f64,
    /// Curvature, width and tessellation deviation of the strip.
    pub geometry: skin::StripGeometry,
    /// The best geodesic-disk bound found inside the piece ([`flatten::disk_floor`]).
    pub floor: flatten::DiskFloor,
    /// The K w²/16 estimate with the mean curvature.
    pub strip_estimate: f64,
    /// The independent CDT check (None when the remesh failed; logged).
    pub check: Option<flatten::CdtCheck>,
}

/// The strain a face's bow may hide before the pipeline refines it in a strip whose check
/// disagrees ([`skin::Refinement::strain`]): half the agreement tolerance, so that
/// what is left cannot by itself part the check from the solver.
const REFINE_STRAIN: f64 = 0.5 * flatten::AGREEMENT;

/// Refine the mesh of the strips whose independent check does not confirm the solver
/// (`flatten::AGREEMENT`) and whose patches do not turn inside out, where the surface
/// bends faster than the grid follows (`skin::refine`; other strips keep the grid), and flatten
/// and measure those strips again (`Round::run`). First by the bow tolerance alone; then the
/// strips that still disagree (and do not neighbour one refined first) by the strain their
/// faces' bow hides, too (`REFINE_STRAIN`). Returns the mesh the pieces now come from.
pub fn refine(
    skinned: &skin::Skin,
    grid: skin::Grid,
    opts: &Options<'_>,
    pieces: &mut [StripPiece],
    figures: &mut [PieceFigures],
) -> skin::Mesh {
    // a strip with patches that turn inside out disagrees through its fold (reported as such),
    // which no finer mesh of the same surface removes
    let folded: BTreeSet<usize> = skinned.inversions.iter().map(|i| i.strip).collect();
    let disagreeing = |pieces: &[StripPiece], figures: &[PieceFigures]| -> BTreeSet<usize> {
        pieces
            .iter()
            .zip(figures.iter())
            .filter(|(p, f)| f.check.as_ref().is_some_and(|c| !c.agrees(p.flat.distortion.max_abs)))
            .map(|(p, _)| p.strip)
            .filter(|k| !folded.contains(k))
            .collect()
    };
    let tol = opts.mesh_tolerance;
    let round = Round {
        skinned,
        grid: &grid,
        flatten: opts.flatten,
        opts: skin::Refinement {
            tolerance: tol,
            strain: REFINE_STRAIN,
            min_edge: 0.1 * tol,
            max_growth: opts.max_growth,
        },
    };
    // first by the bow tolerance alone
    let first = disagreeing(pieces, figures);
    let (mesh, refined) = match round.run(pieces, figures, first, BTreeSet::new(), &BTreeSet::new(), false) {
        Some((mesh, refined)) => (Some(mesh), refined),
        None => (None, BTreeSet::new()),
    };
    // then the strips that still disagree, by the strain their faces' bow hides as well. The
    // other strips refined first are refined by the bow again, with the contour edges that
    // their neighbours halve; a strip refined first falls back to that refinement if this one
    // fails
    let second: BTreeSet<usize> = disagreeing(pieces, figures);
    let keep: BTreeSet<usize> = refined.difference(&second).copied().collect();
    let fallback: BTreeSet<usize> = refined.intersection(&second).copied().collect();
    let strips: BTreeSet<usize> = refined.union(&second).copied().collect();
    let again = (!second.is_empty())
        .then(|| round.run(pieces, figures, strips, keep, &fallback, true))
        .flatten();
    match (again, mesh) {
        (Some((again, _)), _) => again,
        (None, Some(mesh)) => mesh,
        (None, None) => grid.mesh,
    }
}

/// One refinement of the grid ([`refine`]).
struct Round<'a> {
    skinned: &'a skin::Skin,
    grid: &'a skin::Grid,
    flatten: &'a FlattenOptions,
    opts: skin::Refinement,
}

impl Round<'_> {
    /// Refine `strips`, the others frozen, and flatten and measure them again: by the bow
    /// tolerance alone, or (`by_strain`) the strips not in `keep` by the strain their faces'
    /// bow hides too. A strip that cannot be flattened into a piece that can be cut, whose
    /// check does not come closer to the solver than in `pieces`, or next to a strip in `keep`
    /// whose check agreed and no longer does, is left out and the refinement redone without it
    /// (neighbouring strips share halved contour edges) — or, if in `fallback`, refined by the
    /// bow alone and kept; a strip in `keep` is never left out, and none is kept if it fails.
    /// On success `pieces` and `figures` are updated, and the mesh and the strips refined
    /// returned.
    fn run(
        &self,
        pieces: &mut [StripPiece],
        figures: &mut [PieceFigures],
        mut strips: BTreeSet<usize>,
        mut keep: BTreeSet<usize>,
        fallback: &BTreeSet<usize>,
        by_strain: bool,
    ) -> Option<(skin::Mesh, BTreeSet<usize>)> {
        use rayon::prelude::*;
        let skinned = self.skinned;
        let opts = skin::Refinement {
            strain: if by_strain { self.opts.strain } else { 0.0 },
            ..self.opts
        };
        // a strip that fails: a fallback one is refined by the bow alone and kept, any other
        // is left out
        let leave = |k: usize, strips: &mut BTreeSet<usize>, keep: &mut BTreeSet<usize>| {
            if fallback.contains(&k) {
                keep.insert(k);
            } else {
                strips.remove(&k);
            }
        };
        while strips.iter().any(|k| !keep.contains(k)) {
            let mut frozen = skin::Frozen::new();
            for (k, path) in skinned.chosen.paths.iter().enumerate() {
                if !strips.contains(&k) {
                    frozen.extend((0..path.steps.len() as u32).map(|t| (k as u32, t)));
                }
            }
            let plain: BTreeSet<u32> = keep.iter().map(|&k| k as u32).collect();
            let mesh = self
                .grid
                .refined(&skinned.lattice, &skinned.chosen, &frozen, &plain, &opts);
            let list: Vec<usize> = strips.iter().copied().collect();
            tracing::debug!(strips = ?list, added = mesh.refined_vertices, "flattening the refined strips");
            let flat: Vec<_> = list
                .par_iter()
                .map(|&k| flatten::flatten_strip(&mesh, k, self.flatten))
                .collect();
            let failed: Vec<usize> = list
                .iter()
                .zip(&flat)
                .filter_map(|(&k, r)| {
                    let e = r.as_ref().err()?;
                    tracing::info!(piece = k, error = %e, "the refined strip could not be flattened; it keeps its mesh");
                    Some(k)
                })
                .collect();
            if !failed.is_empty() {
                if failed.iter().any(|k| keep.contains(k)) {
                    return None;
                }
                for k in failed {
                    leave(k, &mut strips, &mut keep);
                }
                continue;
            }
            // every other strip's faces and vertices are as before, so its piece stands
            let mut trial = pieces.to_vec();
            for (k, piece) in list.iter().zip(flat) {
                trial[*k] = piece.expect("none failed");
            }
            let again = measure(&trial, skinned, &mesh, &list);
            let worse = rejected(pieces, figures, &trial, &again, &list, &strips, &keep);
            if !worse.is_empty() {
                for k in worse {
                    tracing::info!(
                        piece = k,
                        "refining did not bring the check closer, or it parted a kept neighbour's; the strip keeps its mesh"
                    );
                    leave(k, &mut strips, &mut keep);
                }
                continue;
            }
            pieces.clone_from_slice(&trial);
            for (&k, f) in list.iter().zip(again) {
                figures[k] = f;
            }
            // the neighbours' seams changed with them
            for k in list
                .iter()
                .flat_map(|&k| [k.wrapping_sub(1), k + 1])
                .filter(|k| *k < pieces.len())
            {
                figures[k].seam_mismatch = flatten::seam_mismatch(pieces, k);
            }
            tracing::info!(
                strips = list.len(),
                vertices = mesh.refined_vertices,
                "refined where the check disagreed"
            );
            return Some((mesh, strips));
        }
        None
    }
}

/// The strips of `list` (remeshed and measured again as `trial` and `again`) whose refinement
/// is not kept: kept only where the check and the solver come closer, and the solver does
/// not now see more strain than the surface has (a mesh defect of its own). A strip in
/// `keep` changes only by the contour edges its neighbours halve: if its check agreed and now
/// does not, the neighbours refined for their own sake go.
fn rejected(
    pieces: &[StripPiece],
    figures: &[PieceFigures],
    trial: &[StripPiece],
    again: &[PieceFigures],
    list: &[usize],
    strips: &BTreeSet<usize>,
    keep: &BTreeSet<usize>,
) -> Vec<usize> {
    let worse = list.iter().zip(again).filter(|&(&k, f)| {
        let over = f
            .check
            .as_ref()
            .is_none_or(|c| trial[k].flat.distortion.max_abs > c.distortion.max_abs + flatten::AGREEMENT);
        !keep.contains(&k) && (over || difference(&trial[k], f) >= difference(&pieces[k], &figures[k]))
    });
    let agrees =
        |p: &StripPiece, f: &PieceFigures| f.check.as_ref().is_some_and(|c| c.agrees(p.flat.distortion.max_abs));
    let spoilt = list
        .iter()
        .zip(again)
        .filter(|&(&k, f)| keep.contains(&k) && agrees(&pieces[k], &figures[k]) && !agrees(&trial[k], f))
        .flat_map(|(&k, _)| [k.wrapping_sub(1), k + 1])
        .filter(|k| strips.contains(k) && !keep.contains(k));
    worse
        .map(|(&k, _)| k)
        .chain(spoilt)
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect()
}

/// |check max strain − solver max strain| of a piece (infinite without a check).
fn difference(p: &StripPiece, f: &PieceFigures) -> f64 {
    f.check
        .as_ref()
        .map_or(f64::INFINITY, |c| c.difference(p.flat.distortion.max_abs))
}

/// Measure pieces `which` (indices into `pieces`): seams, floors, and the independent CDT
/// check (in parallel).
pub fn measure(pieces: &[StripPiece], skinned: &skin::Skin, mesh: &skin::Mesh, which: &[usize]) -> Vec<PieceFigures> {
    use rayon::prelude::*;
    which
        .par_iter()
        .map(|&i| {
            let p = &pieces[i];
            let k = p.strip;
            let geometry = skinned.strip_geometry(mesh, k);
            let triangles = skinned.chosen.paths[k].triangles();
            let lift = |f: usize, b: [f64; 3]| skinned.lift(mesh, k, &triangles, f, b);
            let check = flatten::check(
                &p.mesh.positions,
                &p.flat.uv,
                &p.mesh.faces,
                &p.flat.disk.boundary,
                lift,
                &Default::default(),
            )
            .map_err(|e| tracing::warn!(piece = k, error = %e, "the CDT check could not remesh the piece"))
            .ok();
            PieceFigures {
                seam_mismatch: flatten::seam_mismatch(pieces, i),
                floor: flatten::disk_floor(&p.mesh, &p.flat.disk.boundary, flatten::CENTRES),
                strip_estimate: flatten::strip_estimate(geometry.mean_curvature, geometry.width),
                geometry,
                check,
            }
        })
        .collect()
}
