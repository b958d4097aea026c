//! One job from bytes to outputs: `process` runs every stage and returns the files to write.
//! It does no I/O: the caller supplies the bytes, the resolver for named files and a clock,
//! and writes the returned files.

use std::collections::BTreeMap;

use crate::contour::{self, ContourError, Includes, ReadOptions, Source};
use crate::export;
use crate::flatten::{self, FlattenError, FlattenOptions};
use crate::report::{self, Report};
use crate::skin::{self, SkinError, SkinOptions};
use crate::verify;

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
    #[error("{file}: {source}")]
    Export {
        /// The input.
        file: String,
        /// Which output, and why.
        source: export::ExportError,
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

/// Run every stage on one input: read, skin, tessellate, flatten, check and refine, write
/// the outputs, report.
pub fn process(
    bytes: &[u8],
    source: &Source,
    includes: &mut dyn Includes,
    cfg: &PipelineConfig,
    clock: &mut dyn Clock,
) -> Result<JobOutput, JobError> {
    let file = || source.display.clone();
    let mut laps = Laps::start(clock);
    let parsed = contour::read(bytes, source, &cfg.read, includes)?;
    laps.lap(clock, "read");
    let skinned = skin::skin(&parsed.set, &cfg.skin).map_err(|source| JobError::Skin { file: file(), source })?;
    log_skin(&skinned);
    laps.lap(clock, "skin");
    let tolerance = cfg.skin.mesh_tolerance.at_size(skinned.size);
    let steps = skin::choose_steps(&skinned.lattice, &skinned.chosen, tolerance, cfg.skin.max_mesh_steps);
    let grid = skin::grid(&skinned.lattice, &skinned.chosen, steps);
    laps.lap(clock, "tessellate");
    let mut pieces =
        flatten::flatten_strips(&grid.mesh, &cfg.flatten).map_err(|(strip, source)| JobError::Flatten {
            file: file(),
            id: flatten::PieceId(strip),
            source,
        })?;
    laps.lap(clock, "flatten");
    let all: Vec<usize> = (0..pieces.len()).collect();
    let mut figures = verify::measure(&pieces, &skinned, &grid.mesh, &all);
    laps.lap(clock, "check");
    let opts = verify::Options {
        mesh_tolerance: tolerance,
        max_growth: cfg.skin.mesh_max_growth,
        flatten: &cfg.flatten,
    };
    let mesh = verify::refine(&skinned, grid, &opts, &mut pieces, &mut figures);
    verify::warn_disagreements(&pieces, &figures);
    laps.lap(clock, "refine");
    let job = safe_name(&parsed.set.name);
    let parts = export::JobParts {
        job: &job,
        set: &parsed.set,
        mesh: &mesh,
        pieces: &pieces,
        figures: &figures,
    };
    let outputs = export::write_outputs(parts, &cfg.export).map_err(|e| JobError::Export {
        file: file(),
        source: e,
    })?;
    laps.lap(clock, "outputs");
    let input = report::JobInput {
        file: &source.display,
        bytes,
        flatten: &cfg.flatten,
    };
    let mut report = report::build_report(input, &parsed, &skinned, &mesh, &pieces, &figures, laps.timings);
    for w in &outputs.warnings {
        tracing::warn!("{w}");
    }
    report.warnings.extend(outputs.warnings.iter().cloned());
    report.outputs = outputs.files.iter().map(report::OutputFile::of).collect();
    report.sheets = outputs.sheets.iter().map(report::SheetReport::of).collect();
    let [html, json] =
        report::render(&report, &outputs, &cfg.export.report_template).map_err(|e| JobError::Export {
            file: file(),
            source: e,
        })?;
    let mut files: Vec<(String, Vec<u8>)> = outputs.files.into_iter().map(|f| (f.name, f.bytes)).collect();
    files.extend([html, json]);
    Ok(JobOutput { job, files, report })
}

/// The stages' durations, lap by lap.
struct Laps {
    last: f64,
    timings: BTreeMap<String, f64>,
}

impl Laps {
    fn start(clock: &mut dyn Clock) -> Laps {
        Laps {
            last: clock.now_ms(),
            timings: BTreeMap::new(),
        }
    }

    /// Stage `name` ended now.
    fn lap(&mut self, clock: &mut dyn Clock, name: &str) {
        let now = clock.now_ms();
        self.timings.insert(name.to_string(), now - self.last);
        clock.stage(name, now - self.last);
        self.last = now;
    }
}

/// Logs what the skinning did to the input: contours it faired, or could not, and patches
/// that turn inside out.
fn log_skin(skinned: &skin::Skin) {
    tracing::info!(energy = skinned.chosen.energy, "skinned");
    for (i, o) in skinned.fairing.iter().enumerate() {
        let skin::FairOutcome::Unfitted(u) = o else { continue };
        tracing::warn!(
            curve = i,
            roughness = u.roughness,
            tolerance_mm = u.tolerance,
            "a noisy contour could not be faired within the fairing tolerance; it runs through every point (see report.json warnings)"
        );
    }
    let faired: Vec<&skin::Fairing> = skinned.fairing.iter().filter_map(skin::FairOutcome::faired).collect();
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
}
