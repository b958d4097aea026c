//! One job from bytes to outputs: `process` runs every stage and returns the files to write.
//! It does no I/O: the caller supplies the bytes, the resolver for named files and a clock,
//! and writes the returned files.

use std::collections::{BTreeMap, BTreeSet};

use crate::contour::{self, ContourError, Includes, ReadOptions, Source};
use crate::export;
use crate::flatten::{self, FlattenError, FlattenOptions};
use crate::report::skin::{self as skin_report, Report};
use crate::skin::{self, SkinError, SkinOptions, tessellate};

/// A monotonic clock in milliseconds, supplied by the shell (the core reads no clock).
pub trait Clock {
    /// Milliseconds since some fixed start.
    fn now_ms(&mut self) -> f64;
    /// Stage `done` (one of [`STAGES`]) finished after `ms`: where a caller shows progress.
    fn stage(&mut self, _done: &str, _ms: f64) {}
}

/// The stages of a job, in the order they run and are timed in the report.
pub const STAGES: [&str; 7] = ["read", "skin", "tessellate", "flatten", "check", "refine", "outputs"];

/// A clock that always reads 0 (for tests and reproducible reports).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoClock;

impl Clock for NoClock {
    fn now_ms(&mut self) -> f64 {
        0.0
    }
}

/// Options of every stage.
#[derive(Clone, Debug, Default)]
#[non_exhaustive]
pub struct PipelineConfig {
    /// Reading.
    pub read: ReadOptions,
    /// Skinning.
    pub skin: SkinOptions,
    /// Flattening.
    pub flatten: FlattenOptions,
    /// Cutting files.
    pub export: export::ExportOptions,
}

/// What failed, and in which stage.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// Reading or validating the input.
    #[error("{0}")]
    Contour(#[from] ContourError),
    /// Skinning.
    #[error("{file}: skinning failed: {source}")]
    Skin {
        /// The input.
        file: String,
        /// Why.
        source: SkinError,
    },
    /// Flattening a strip.
    #[error("{file}: flattening {id} failed: {source}")]
    Flatten {
        /// The input.
        file: String,
        /// The piece.
        id: flatten::PieceId,
        /// Why.
        source: FlattenError,
    },
    /// Writing an output into memory.
    #[error("{file}: writing {output} failed: {message}")]
    Export {
        /// The input.
        file: String,
        /// The output.
        output: String,
        /// Why.
        message: String,
    },
}

impl JobError {
    /// The stage that failed: `read`, `skin` or `export`.
    pub fn stage(&self) -> &'static str {
        match self {
            JobError::Contour(_) => "read",
            JobError::Skin { .. } => "skin",
            JobError::Flatten { .. } => "flatten",
            JobError::Export { .. } => "export",
        }
    }
}

/// A finished job: its name, the files to write (relative names, in writing order; the
/// report last, as the commit marker) and the report.
#[derive(Debug)]
pub struct JobOutput {
    /// The job's name (already safe as a folder name).
    pub job: String,
    /// (file name, contents).
    pub files: Vec<(String, Vec<u8>)>,
    /// The report.
    pub report: Report,
}

/// A job name usable as one folder name: no separators, no leading dots, printable.
pub fn safe_name(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "-_.+".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    while s.starts_with('.') {
        s.remove(0);
    }
    s.truncate(s.char_indices().nth(120).map(|(i, _)| i).unwrap_or(s.len()));
    if s.is_empty() { "job".into() } else { s }
}

/// Run every stage on one input.
pub fn process(
    bytes: &[u8],
    source: &Source,
    includes: &mut dyn Includes,
    cfg: &PipelineConfig,
    clock: &mut dyn Clock,
) -> Result<JobOutput, JobError> {
    let mut timings = BTreeMap::new();
    let mut lap = {
        let mut last = clock.now_ms();
        move |clock: &mut dyn Clock, name: &str, t: &mut BTreeMap<String, f64>| {
            let now = clock.now_ms();
            t.insert(name.to_string(), now - last);
            clock.stage(name, now - last);
            last = now;
        }
    };
    let parsed = contour::read(bytes, source, &cfg.read, includes)?;
    lap(clock, "read", &mut timings);
    tracing::info!(curves = parsed.set.curves.len(), "read");
    let skinned = skin::skin(&parsed.set, &cfg.skin).map_err(|e| JobError::Skin {
        file: source.display.clone(),
        source: e,
    })?;
    lap(clock, "skin", &mut timings);
    tracing::info!(energy = skinned.chosen.energy, "skinned");
    for (i, o) in skinned.fairing.iter().enumerate() {
        let skin::fair::Outcome::Unfitted(u) = o else { continue };
        tracing::warn!(
            curve = i,
            roughness = u.roughness,
            tolerance_mm = u.tolerance,
            "a noisy contour could not be faired within the fairing tolerance; it runs through every point (see report.json warnings)"
        );
    }
    let faired: Vec<&skin::fair::Fairing> = skinned.fairing.iter().filter_map(skin::fair::Outcome::faired).collect();
    if !faired.is_empty() {
        tracing::info!(
            curves = faired.len(),
            max_deviation_mm = faired.iter().map(|f| f.max_deviation).fold(0.0, f64::max),
            "faired noisy contours (a B-spline within the fairing tolerance instead of the curve through every point)"
        );
    }
    if !skinned.inversions.is_empty() {
        tracing::warn!(
            patches = skinned.inversions.len(),
            "the skinned surface turns inside out in some patches (see report.json warnings)"
        );
    }
    let size = skinned.size;
    let steps = tessellate::choose_steps(
        &skinned.lattice,
        &skinned.chosen,
        cfg.skin.mesh_tolerance.at_size(size),
        cfg.skin.max_mesh_steps,
    );
    let grid = tessellate::grid(&skinned.lattice, &skinned.chosen, steps);
    lap(clock, "tessellate", &mut timings);
    let mut pieces =
        flatten::strip::flatten_strips(&grid.mesh, &cfg.flatten).map_err(|(strip, e)| JobError::Flatten {
            file: source.display.clone(),
            id: flatten::PieceId(strip),
            source: e,
        })?;
    lap(clock, "flatten", &mut timings);
    let job = safe_name(&parsed.set.name);
    let all: Vec<usize> = (0..pieces.len()).collect();
    let mut figures = piece_figures(&pieces, &skinned, &grid.mesh, &all);
    lap(clock, "check", &mut timings);
    let mesh = refine_disagreeing(&skinned, grid, cfg, &mut pieces, &mut figures);
    lap(clock, "refine", &mut timings);
    for (p, f) in pieces.iter().zip(&figures) {
        if let Some(c) = f.check.as_ref().filter(|c| !c.agrees(p.flat.distortion.max_abs)) {
            tracing::warn!(
                piece = p.strip,
                check = c.distortion.max_abs,
                solver = p.flat.distortion.max_abs,
                "the independent check does not confirm the piece's max strain (see report.json warnings)"
            );
        }
    }
    let export_err = |output: &str, message: String| JobError::Export {
        file: source.display.clone(),
        output: output.into(),
        message,
    };
    // the outputs are independent of each other: the surface, each profile's cutting file and
    // the strain map (with, when no SVG profile was chosen, the HTML's pattern drawn by the
    // built-in laser-svg profile) are written in parallel, and listed in this order
    let facts = part_facts(&job, &parsed.set, &pieces, &figures);
    let has_svg = cfg.export.profiles.iter().any(|p| p.format == export::Format::Svg);
    let surface = || {
        let mut obj = Vec::new();
        export::obj::write_surface(&mut obj, &mesh, parsed.set.unit, &job, &pieces)
            .map_err(|e| export_err("surface.obj", e.to_string()))
            .map(|()| obj)
    };
    let cutting_file = |profile: &export::Profile| {
        let sheet =
            export::sheet::build(&pieces, &facts, profile).map_err(|e| export_err(&profile.file, e.to_string()))?;
        let mut buf = Vec::new();
        let written = match profile.format {
            export::Format::DxfAstm => {
                let style = export::dxf::Style {
                    name: job.clone(),
                    author: format!("flatloft {}", env!("CARGO_PKG_VERSION")),
                    created: cfg.export.created.clone(),
                };
                export::dxf::write_astm(&mut buf, &sheet, &style)
            }
            export::Format::DxfPlate => export::dxf::write_plate(&mut buf, &sheet),
            export::Format::Svg => export::svg::write(&mut buf, &sheet, &profile.colors, &format!("flatloft {job}")),
            export::Format::Hpgl => export::hpgl::write(&mut buf, &sheet, &profile.pens),
        };
        written.map_err(|e| export_err(&profile.file, e.to_string()))?;
        let warnings: Vec<String> = too_wide(&sheet, profile)
            .into_iter()
            .chain(sheet.warnings.iter().map(ToString::to_string))
            .collect();
        Ok::<_, JobError>((buf, warnings))
    };
    let strain_map = || {
        let preview = export::Profile::built_in("laser-svg").expect("built in");
        let sheet =
            export::sheet::build_picture(&pieces, &preview).map_err(|e| export_err("strain.png", e.to_string()))?;
        let pattern = if has_svg {
            None
        } else {
            let mut buf = Vec::new();
            export::svg::write(&mut buf, &sheet, &preview.colors, &format!("flatloft {job}"))
                .map_err(|e| export_err("report.html", e.to_string()))?;
            Some((String::from_utf8_lossy(&buf).into_owned(), preview.name.clone()))
        };
        let (png, end) = export::heatmap::render(&pieces, &sheet).map_err(|e| export_err("strain.png", e))?;
        Ok::<_, JobError>((png, end, pattern))
    };
    let (obj, (cutting, strain)) = {
        use rayon::prelude::*;
        rayon::join(surface, || {
            rayon::join(
                || {
                    cfg.export
                        .profiles
                        .par_iter()
                        .map(cutting_file)
                        .collect::<Result<Vec<_>, _>>()
                },
                strain_map,
            )
        })
    };
    let (cutting, (png, strain_end, preview_pattern)) = (cutting?, strain?);
    let mut files: Vec<(String, Vec<u8>, Option<&str>, &str)> = vec![("surface.obj".into(), obj?, None, "obj")];
    // the first SVG written, for the HTML
    let mut pattern = preview_pattern;
    let mut export_warnings = Vec::new();
    for (profile, (buf, wide)) in cfg.export.profiles.iter().zip(cutting) {
        export_warnings.extend(wide);
        if profile.format == export::Format::Svg && pattern.is_none() {
            pattern = Some((String::from_utf8_lossy(&buf).into_owned(), profile.name.clone()));
        }
        files.push((profile.file.clone(), buf, Some(&profile.name), profile.format.name()));
    }
    files.push(("strain.png".into(), png, None, "png"));
    lap(clock, "outputs", &mut timings);
    let input = skin_report::JobInput {
        file: &source.display,
        bytes,
        flatten: &cfg.flatten,
    };
    let mut report = skin_report::build(input, &parsed, &skinned, &mesh, &pieces, &figures, timings);
    if !export_warnings.is_empty() {
        for w in &export_warnings {
            tracing::warn!("{w}");
        }
        report.warnings.extend(export_warnings);
    }
    report.outputs = files
        .iter()
        .map(|(name, b, profile, format)| skin_report::OutputFile {
            file: name.clone(),
            profile: profile.map(str::to_string),
            format: format.to_string(),
            bytes: b.len(),
        })
        .collect();
    let (svg, svg_profile) = pattern.unwrap_or_default();
    let (_, png, _, _) = files.last().expect("strain.png");
    let html = crate::report::html::render(
        &cfg.export.report_template,
        &report,
        &crate::report::html::Figures {
            pattern_svg: &svg,
            pattern_profile: &svg_profile,
            strain_png: png,
            strain_end,
        },
    )
    .map_err(|e| export_err("report.html", e.to_string()))?;
    let json = serde_json::to_vec_pretty(&report).map_err(|e| export_err("report.json", e.to_string()))?;
    let mut files: Vec<(String, Vec<u8>)> = files.into_iter().map(|(n, b, _, _)| (n, b)).collect();
    files.push(("report.html".into(), html.into_bytes()));
    files.push(("report.json".into(), json));
    Ok(JobOutput { job, files, report })
}

/// A warning for a profile whose sheet is narrower than some pieces every way: they are laid
/// out on rows of their own, and the file's sheet is widened to hold them.
fn too_wide(sheet: &export::sheet::Sheet, profile: &export::Profile) -> Option<String> {
    let wide: Vec<String> = sheet
        .pieces
        .iter()
        .filter(|d| !d.placement.fits)
        .map(|d| {
            let b = d.placement.bbox;
            format!("{} {:.1} mm", d.id(), b[1][0] - b[0][0])
        })
        .collect();
    if wide.is_empty() {
        return None;
    }
    let (how, fix) = if profile.rotate_to_fit {
        ("at its narrowest", "split the piece, or raise `sheet_width_mm`")
    } else {
        (
            "across the sheet",
            "set `rotate_to_fit`, split the piece, or raise `sheet_width_mm`",
        )
    };
    Some(format!(
        "{}: {} piece(s) wider than the sheet ({:.1} mm less {:.1} mm spacing at each edge), each {how}: {}; they run past the sheet's width in {} ({fix})",
        profile.name,
        wide.len(),
        profile.sheet_width_mm,
        profile.spacing_mm,
        wide.join(", "),
        profile.file
    ))
}

/// The measured facts each part's plate data states.
fn part_facts(
    job: &str,
    set: &contour::ContourSet,
    pieces: &[flatten::strip::StripPiece],
    figures: &[PieceFigures],
) -> Vec<export::PartFacts> {
    pieces
        .iter()
        .zip(figures)
        .map(|(p, f)| {
            let k = p.strip;
            let d = &p.flat.distortion;
            let name = |i: usize| set.curves.get(i).map(|c| c.name.clone()).unwrap_or_default();
            let forming = if d.max_abs < 1e-3 {
                export::Forming::RollOnly
            } else if f.geometry.mean_curvature > 0.0 {
                export::Forming::ShrinkEdges
            } else {
                export::Forming::ShrinkMiddle
            };
            let y = |i: usize| set.curves.get(i).map(|c| c.bbox()).map(|b| [b.min.0.y, b.max.0.y]);
            let y_range = [y(k), y(k + 1)]
                .into_iter()
                .flatten()
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, b| {
                    [r[0].min(b[0]), r[1].max(b[1])]
                });
            export::PartFacts {
                job: job.to_string(),
                between: [name(k), name(k + 1)],
                y_range,
                area_mm2: d.area_2d,
                max_strain: d.max_abs,
                floor_strain: f.floor.strain,
                forming,
            }
        })
        .collect()
}

/// What is measured on each piece beyond its own flattening (millimetres).
#[derive(Debug)]
pub struct PieceFigures {
    /// See [`flatten::strip::seam_mismatch`].
    pub seam_mismatch: f64,
    /// Curvature, width and tessellation deviation of the strip.
    pub geometry: skin::StripGeometry,
    /// The best geodesic-disk bound found inside the piece ([`flatten::floor::disk_floor`]).
    pub floor: flatten::floor::DiskFloor,
    /// The K w²/16 estimate with the mean curvature.
    pub strip_estimate: f64,
    /// The independent CDT check (None when the remesh failed; logged).
    pub check: Option<flatten::cdt::CdtCheck>,
}

/// The strain a face's bow may hide before the pipeline refines it in a strip whose check
/// disagrees ([`skin::refine::Refinement::strain`]): half the agreement tolerance, so that
/// what is left cannot by itself part the check from the solver.
const REFINE_STRAIN: f64 = 0.5 * flatten::cdt::AGREEMENT;

/// Refine the mesh of the strips whose independent check does not confirm the solver
/// (`flatten::cdt::AGREEMENT`) and whose patches do not turn inside out, where the surface
/// bends faster than the grid follows (`skin::refine`; other strips keep the grid), and flatten
/// and measure those strips again ([`Round::run`]). First by the bow tolerance alone; then the
/// strips that still disagree (and do not neighbour one refined first) by the strain their
/// faces' bow hides, too ([`REFINE_STRAIN`]). Returns the mesh the pieces now come from.
fn refine_disagreeing(
    skinned: &skin::Skin,
    grid: tessellate::Grid,
    cfg: &PipelineConfig,
    pieces: &mut [flatten::strip::StripPiece],
    figures: &mut [PieceFigures],
) -> tessellate::Mesh {
    // a strip with patches that turn inside out disagrees through its fold (reported as such),
    // which no finer mesh of the same surface removes
    let folded: BTreeSet<usize> = skinned.inversions.iter().map(|i| i.strip).collect();
    let disagreeing = |pieces: &[flatten::strip::StripPiece], figures: &[PieceFigures]| -> BTreeSet<usize> {
        pieces
            .iter()
            .zip(figures.iter())
            .filter(|(p, f)| f.check.as_ref().is_some_and(|c| !c.agrees(p.flat.distortion.max_abs)))
            .map(|(p, _)| p.strip)
            .filter(|k| !folded.contains(k))
            .collect()
    };
    let tol = cfg.skin.mesh_tolerance.at_size(skinned.size);
    let opts = skin::refine::Refinement {
        tolerance: tol,
        strain: REFINE_STRAIN,
        min_edge: 0.1 * tol,
        max_growth: cfg.skin.mesh_max_growth,
    };
    let round = Round {
        skinned,
        grid: &grid,
        cfg,
        opts,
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

/// One refinement of the grid ([`refine_disagreeing`]).
struct Round<'a> {
    skinned: &'a skin::Skin,
    grid: &'a tessellate::Grid,
    cfg: &'a PipelineConfig,
    opts: skin::refine::Refinement,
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
        pieces: &mut [flatten::strip::StripPiece],
        figures: &mut [PieceFigures],
        mut strips: BTreeSet<usize>,
        mut keep: BTreeSet<usize>,
        fallback: &BTreeSet<usize>,
        by_strain: bool,
    ) -> Option<(tessellate::Mesh, BTreeSet<usize>)> {
        use rayon::prelude::*;
        let (skinned, cfg) = (self.skinned, self.cfg);
        let opts = skin::refine::Refinement {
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
            let mut frozen = skin::refine::Frozen::new();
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
            let flat: Vec<_> = list
                .par_iter()
                .map(|&k| flatten::strip::flatten_strip(&mesh, k, &cfg.flatten))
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
            let again = piece_figures(&trial, skinned, &mesh, &list);
            // kept only where the check and the solver come closer, and the solver does not
            // now see more strain than the surface has (a mesh defect of its own)
            let worse: Vec<usize> = list
                .iter()
                .zip(&again)
                .filter(|&(&k, f)| {
                    let over = f.check.as_ref().is_none_or(|c| {
                        trial[k].flat.distortion.max_abs > c.distortion.max_abs + flatten::cdt::AGREEMENT
                    });
                    !keep.contains(&k) && (over || difference(&trial[k], f) >= difference(&pieces[k], &figures[k]))
                })
                .map(|(&k, _)| k)
                .collect();
            // a kept strip changes only by the contour edges its neighbours halve: if its
            // check agreed and now does not, the neighbours refined for their own sake go
            let agrees = |p: &flatten::strip::StripPiece, f: &PieceFigures| {
                f.check.as_ref().is_some_and(|c| c.agrees(p.flat.distortion.max_abs))
            };
            let spoilt: Vec<usize> = list
                .iter()
                .zip(&again)
                .filter(|&(&k, f)| keep.contains(&k) && agrees(&pieces[k], &figures[k]) && !agrees(&trial[k], f))
                .flat_map(|(&k, _)| [k.wrapping_sub(1), k + 1])
                .filter(|k| strips.contains(k) && !keep.contains(k))
                .collect();
            let worse: Vec<usize> = worse
                .into_iter()
                .chain(spoilt)
                .collect::<BTreeSet<_>>()
                .into_iter()
                .collect();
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
                figures[k].seam_mismatch = flatten::strip::seam_mismatch(pieces, k);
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

/// |check max strain − solver max strain| of a piece (infinite without a check).
fn difference(p: &flatten::strip::StripPiece, f: &PieceFigures) -> f64 {
    f.check
        .as_ref()
        .map_or(f64::INFINITY, |c| c.difference(p.flat.distortion.max_abs))
}

/// Measure pieces `which` (indices into `pieces`): seams, floors, and the independent CDT
/// check (in parallel).
pub fn piece_figures(
    pieces: &[flatten::strip::StripPiece],
    skinned: &skin::Skin,
    mesh: &tessellate::Mesh,
    which: &[usize],
) -> Vec<PieceFigures> {
    use rayon::prelude::*;
    which
        .par_iter()
        .map(|&i| {
            let p = &pieces[i];
            let k = p.strip;
            let geometry = skinned.strip_geometry(mesh, k);
            let triangles = skinned.chosen.paths[k].triangles();
            let lift = |f: usize, b: [f64; 3]| skinned.lift(mesh, k, &triangles, f, b);
            let check = flatten::cdt::check(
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
                seam_mismatch: flatten::strip::seam_mismatch(pieces, i),
                floor: flatten::floor::disk_floor(&p.mesh, &p.flat.disk.boundary, flatten::floor::CENTRES),
                strip_estimate: flatten::floor::strip_estimate(geometry.mean_curvature, geometry.width),
                geometry,
                check,
            }
        })
        .collect()
}
