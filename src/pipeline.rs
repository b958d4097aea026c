//! One job from bytes to outputs: `process` runs every stage and returns the files to write.
//! It does no I/O: the caller supplies the bytes, the resolver for named files and a clock,
//! and writes the returned files.

use std::collections::BTreeMap;

use crate::contour::{self, ContourError, Includes, ReadOptions, Source};
use crate::export;
use crate::flatten::{self, FlattenError, FlattenOptions};
use crate::report::skin::{self as skin_report, Report};
use crate::skin::{self, SkinError, SkinOptions, tessellate};

/// A monotonic clock in milliseconds, supplied by the shell (the core reads no clock).
pub trait Clock {
    /// Milliseconds since some fixed start.
    fn now_ms(&mut self) -> f64;
}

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
    #[error("{file}: flattening piece-{strip} failed: {source}")]
    Flatten {
        /// The input.
        file: String,
        /// The strip.
        strip: usize,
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
    let size = skinned.size;
    let steps = tessellate::choose_steps(
        &skinned.lattice,
        &skinned.chosen,
        cfg.skin.mesh_tolerance.at_size(size),
        cfg.skin.max_mesh_steps,
    );
    let mesh = tessellate::tessellate(&skinned.lattice, &skinned.chosen, steps);
    lap(clock, "tessellate", &mut timings);
    let pieces = flatten::strip::flatten_strips(&mesh, &cfg.flatten).map_err(|(strip, e)| JobError::Flatten {
        file: source.display.clone(),
        strip,
        source: e,
    })?;
    lap(clock, "flatten", &mut timings);
    let job = safe_name(&parsed.set.name);
    let export_err = |output: &str, e: std::io::Error| JobError::Export {
        file: source.display.clone(),
        output: output.into(),
        message: e.to_string(),
    };
    let mut obj = Vec::new();
    export::obj::write_surface(&mut obj, &mesh, parsed.set.unit, &job, &pieces)
        .map_err(|e| export_err("surface.obj", e))?;
    let svg = pattern_svg(&pieces, &cfg.export).map_err(|e| export_err("pattern.svg", e))?;
    lap(clock, "export", &mut timings);
    let figures = piece_figures(&pieces, &skinned, &mesh);
    lap(clock, "check", &mut timings);
    let report = skin_report::build(&source.display, &parsed, &skinned, &mesh, &pieces, &figures, timings);
    let json = serde_json::to_vec_pretty(&report).map_err(|e| export_err("report.json", e.into()))?;
    Ok(JobOutput {
        job,
        files: vec![
            ("surface.obj".into(), obj),
            ("pattern.svg".into(), svg),
            ("report.json".into(), json),
        ],
        report,
    })
}

/// What is measured on each piece beyond its own flattening (millimetres).
#[derive(Debug)]
pub struct PieceFigures {
    /// See [`flatten::strip::seam_mismatch`].
    pub seam_mismatch: f64,
    /// Curvature, width and tessellation deviation of the strip.
    pub geometry: skin::StripGeometry,
    /// Milnor's bound for a disk of half the width at the lowest patch curvature.
    pub milnor: f64,
    /// The K w²/16 estimate with the mean curvature.
    pub strip_estimate: f64,
    /// The independent CDT check (None when the remesh failed; logged).
    pub check: Option<flatten::cdt::CdtCheck>,
}

/// Measure every piece: seams, floors, and the independent CDT check (in parallel).
pub fn piece_figures(
    pieces: &[flatten::strip::StripPiece],
    skinned: &skin::Skin,
    mesh: &tessellate::Mesh,
) -> Vec<PieceFigures> {
    use rayon::prelude::*;
    (0..pieces.len())
        .into_par_iter()
        .map(|i| {
            let p = &pieces[i];
            let k = p.strip;
            let geometry = skinned.strip_geometry(mesh, k);
            let lift = |f: usize, b: [f64; 3]| skinned.lift(mesh, k, f, b);
            let check = flatten::cdt::check(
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
                milnor: flatten::floor::milnor(geometry.min_curvature, geometry.width / 2.0),
                strip_estimate: flatten::floor::strip_estimate(geometry.mean_curvature, geometry.width),
                geometry,
                check,
            }
        })
        .collect()
}

/// The pattern pieces laid out on a sheet, as SVG: outlines to cut, match marks on the seams
/// shared with neighbouring pieces, labels.
fn pattern_svg(pieces: &[flatten::strip::StripPiece], opts: &export::ExportOptions) -> std::io::Result<Vec<u8>> {
    let count = pieces.len();
    let svg_pieces: Vec<export::svg::SvgPiece> = pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let outline = p.flat.disk.boundary.iter().map(|&v| p.flat.uv[v as usize]).collect();
            let k = p.strip as u32;
            let shared = [(i > 0).then_some(k), (i + 1 < count).then_some(k + 1)];
            let marks = shared
                .into_iter()
                .flatten()
                .flat_map(|c| p.match_marks(c, opts.mark_spacing_mm, opts.mark_length_mm))
                .map(|m| m.to_vec())
                .collect();
            export::svg::SvgPiece {
                outline,
                marks,
                label: format!("piece-{}", p.strip),
            }
        })
        .collect();
    let outlines: Vec<Vec<[f64; 2]>> = svg_pieces.iter().map(|p| p.outline.clone()).collect();
    let (placed, height) = export::layout::layout(&outlines, opts.sheet_width_mm, opts.spacing_mm);
    let width = placed
        .iter()
        .map(|p| p.bbox[1][0] + opts.spacing_mm)
        .fold(opts.sheet_width_mm, f64::max);
    let mut out = Vec::new();
    export::svg::write(&mut out, &svg_pieces, &placed, width, height, &opts.svg)?;
    Ok(out)
}
