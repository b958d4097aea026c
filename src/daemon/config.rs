//! The service's configuration: one TOML file (a commented sample is deploy/flatloft.toml),
//! overridden by command-line flags, checked at start with errors that name the key. Unknown
//! keys are refused (a typo must not silently fall back to a default on a shop floor).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::contour::{Limits, ReadOptions};
use crate::export::{self, Profile};
use crate::flatten::{CutChoice, Objective};
use crate::pipeline::PipelineConfig;
use crate::skin::{Correspondence, SkinOptions, SurfaceKind};
use crate::skin::{FairMode, FairOptions};

/// How the inbox is watched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum WatchMode {
    /// Native events, unless the folder is on a network file system (then polling); a rescan
    /// every `poll_ms` catches what events miss either way.
    Auto,
    /// Native (inotify) events only, plus a rescan after an event-queue overflow.
    Native,
    /// Rescan the inbox every `poll_ms` (NFS, SMB, where inotify is silent).
    Poll,
}

/// `[watch]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Watch {
    /// The hot folder's root (inbox/, processing/, out/, done/, failed/).
    pub dir: PathBuf,
    /// auto, native or poll.
    pub mode: WatchMode,
    /// Rescan interval, ms.
    pub poll_ms: u64,
    /// A file not closed by its writer is taken once its size and time have not changed for
    /// this long, ms.
    pub quiet_ms: u64,
    /// Skip an input whose content was processed before (its outputs are in out/).
    pub skip_duplicates: bool,
    /// Claim folders of daemons on other hosts untouched this long are put back, s.
    pub stale_claim_s: u64,
}

impl Default for Watch {
    fn default() -> Self {
        Watch {
            dir: PathBuf::from("watch"),
            mode: WatchMode::Auto,
            poll_ms: 1000,
            quiet_ms: 1000,
            skip_duplicates: true,
            stale_claim_s: 3600,
        }
    }
}

/// `[jobs]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Jobs {
    /// Jobs run at once (0: one per core).
    pub workers: usize,
    /// Most inbox files tracked at once; the rest wait in the inbox (never lost).
    pub queue: usize,
    /// A job running longer is stopped and its input moved to failed/, s (fractions allowed).
    pub timeout_s: f64,
    /// A job using more memory is stopped and its input moved to failed/, MiB.
    pub max_memory_mb: u64,
    /// Largest input file, bytes.
    pub max_file_bytes: usize,
    /// Most points in one input.
    pub max_points: usize,
    /// Most lattice nodes (the product of two neighbouring curves' sample counts) of a strip.
    pub max_strip_nodes: usize,
    /// On SIGTERM, running jobs get this long to finish before they are put back, s
    /// (fractions allowed).
    pub stop_timeout_s: f64,
    /// An input found in processing/ after this many deaths of the service (it was being
    /// processed each time) goes to failed/ instead of back to the inbox.
    pub max_crashes: u32,
}

impl Default for Jobs {
    fn default() -> Self {
        Jobs {
            workers: 0,
            queue: 1000,
            timeout_s: 300.0,
            max_memory_mb: 4096,
            max_file_bytes: Limits::DEFAULT.max_file_bytes,
            max_points: Limits::DEFAULT.max_points,
            max_strip_nodes: SkinOptions::DEFAULT.max_strip_nodes,
            stop_timeout_s: 20.0,
            max_crashes: 2,
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Profiles to write: built-in names, names of files in `profiles_dir`, or paths to TOML files.
    pub profiles: Vec<String>,
    /// Folder of user profiles (`NAME.toml`), looked in before the built-in ones.
    pub profiles_dir: Option<PathBuf>,
    /// HTML report template (empty: the built-in templates/report.html).
    pub report_template: Option<PathBuf>,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            profiles: export::BUILT_IN.iter().map(|(n, _)| n.to_string()).collect(),
            profiles_dir: None,
            report_template: None,
        }
    }
}

/// `[skin]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Skin {
    /// joint, independent or arclength.
    pub correspondence: Correspondence,
    /// patches or loft (the surface along the correspondence).
    pub surface: SurfaceKind,
    /// Fairing of noisy raw contours: auto, always or off.
    pub fair: FairMode,
    /// Fairing tolerance, as a fraction of the model size.
    pub fair_tolerance: f64,
}

impl Default for Skin {
    fn default() -> Self {
        Skin {
            correspondence: Correspondence::Joint,
            surface: SurfaceKind::Patches,
            fair: FairMode::Auto,
            fair_tolerance: FairOptions::DEFAULT.tolerance.rel,
        }
    }
}

/// `[flatten]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Flatten {
    /// l2 (the ARAP fit) or minimax (lower the largest strain).
    pub objective: Objective,
    /// Where annular strips are cut open: auto, or a fraction of the lower contour's length
    /// from its first point (0 ≤ f < 1).
    pub cut: CutChoice,
}

impl Default for Flatten {
    fn default() -> Self {
        Flatten {
            objective: Objective::L2,
            cut: CutChoice::Auto,
        }
    }
}

/// Log line format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per line.
    Json,
}

/// `[log]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Log {
    /// text or json (on stderr; under systemd, journald is used when its socket is there).
    pub format: LogFormat,
    /// A tracing filter: error, warn, info, debug, or per module (`flatloft=debug`).
    pub level: String,
}

impl Default for Log {
    fn default() -> Self {
        Log {
            format: LogFormat::Text,
            level: "info".into(),
        }
    }
}

/// The whole configuration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// The hot folder.
    pub watch: Watch,
    /// Workers and limits.
    pub jobs: Jobs,
    /// What is written.
    pub output: Output,
    /// Skinning.
    pub skin: Skin,
    /// Flattening.
    pub flatten: Flatten,
    /// Logging.
    pub log: Log,
}

/// A configuration that cannot be used; the message names the key.
#[derive(Debug, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct ConfigError {
    /// The file (or `command line`).
    pub origin: String,
    /// What is wrong.
    pub message: String,
}

impl Config {
    /// Parse and check TOML text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Config, ConfigError> {
        let c: Config = toml::from_str(text).map_err(|e| {
            let key = e.span().and_then(|s| key_at(text, s.start));
            ConfigError {
                origin: origin.into(),
                message: match key {
                    Some(k) => format!("key `{k}`: {}", e.to_string().trim_end()),
                    None => e.to_string().trim_end().to_string(),
                },
            }
        })?;
        c.check(origin)?;
        Ok(c)
    }

    /// Read and check a config file.
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            origin: origin.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Config::parse(&text, &origin)
    }

    /// Check values that TOML types cannot.
    pub fn check(&self, origin: &str) -> Result<(), ConfigError> {
        let err = |key: &str, what: String| ConfigError {
            origin: origin.into(),
            message: format!("key `{key}` {what}"),
        };
        // every number has a range: a value outside it would overflow a duration or a byte
        // count later (a panic or a limit of 0), so it is refused here, naming the key
        let ints: [(&str, u64, u64, u64); 10] = [
            ("watch.poll_ms", self.watch.poll_ms, 10, 3_600_000),
            ("watch.quiet_ms", self.watch.quiet_ms, 0, 3_600_000),
            ("watch.stale_claim_s", self.watch.stale_claim_s, 1, 30 * 86_400),
            ("jobs.workers", self.jobs.workers as u64, 0, 256),
            ("jobs.queue", self.jobs.queue as u64, 1, 1_000_000),
            ("jobs.max_memory_mb", self.jobs.max_memory_mb, 1, 1 << 20),
            ("jobs.max_file_bytes", self.jobs.max_file_bytes as u64, 1, 1 << 32),
            ("jobs.max_points", self.jobs.max_points as u64, 1, 100_000_000),
            ("jobs.max_crashes", u64::from(self.jobs.max_crashes), 1, 100),
            ("jobs.max_strip_nodes", self.jobs.max_strip_nodes as u64, 16, 1 << 30),
        ];
        for (key, v, lo, hi) in ints {
            if !(lo..=hi).contains(&v) {
                return Err(err(key, format!("must be from {lo} to {hi}, found {v}")));
            }
        }
        let secs = [
            ("jobs.timeout_s", self.jobs.timeout_s, false, 7.0 * 86_400.0),
            ("jobs.stop_timeout_s", self.jobs.stop_timeout_s, true, 3600.0),
        ];
        for (key, v, zero, hi) in secs {
            let low_ok = if zero { v >= 0.0 } else { v > 0.0 };
            if !(v.is_finite() && low_ok && v <= hi) {
                let lo = if zero { "from 0" } else { "more than 0 and at most" };
                let range = if zero {
                    format!("{lo} to {hi} seconds")
                } else {
                    format!("{lo} {hi} seconds")
                };
                return Err(err(key, format!("must be {range}, found {v}")));
            }
        }
        if self.watch.dir.as_os_str().is_empty() {
            return Err(err("watch.dir", "must name a folder".into()));
        }
        FairOptions::with(self.skin.fair, self.skin.fair_tolerance)
            .map_err(|e| err("skin.fair_tolerance", e.to_string()))?;
        tracing_subscriber::EnvFilter::try_new(&self.log.level).map_err(|e| {
            err(
                "log.level",
                format!("is not a log filter ({e}); use error, warn, info or debug"),
            )
        })?;
        if self.output.profiles.is_empty() {
            return Err(err("output.profiles", "must list at least one profile".into()));
        }
        Ok(())
    }

    /// Workers to run: `jobs.workers`, or one per core.
    pub fn workers(&self) -> usize {
        if self.jobs.workers > 0 {
            self.jobs.workers
        } else {
            std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
        }
    }

    /// The pipeline's options: reads the profile files and the report template.
    pub fn pipeline(&self) -> Result<PipelineConfig, ConfigError> {
        let mut cfg = PipelineConfig {
            read: ReadOptions::default().with_limits(Limits {
                max_file_bytes: self.jobs.max_file_bytes,
                max_points: self.jobs.max_points,
            }),
            ..Default::default()
        };
        let fair = FairOptions::with(self.skin.fair, self.skin.fair_tolerance).map_err(|e| ConfigError {
            origin: "skin.fair_tolerance".into(),
            message: e.to_string(),
        })?;
        cfg.skin = SkinOptions::default()
            .with_correspondence(self.skin.correspondence)
            .with_surface(self.skin.surface)
            .with_fair(fair);
        cfg.skin.max_strip_nodes = self.jobs.max_strip_nodes;
        cfg.flatten.objective = self.flatten.objective;
        cfg.flatten.cut = self.flatten.cut;
        cfg.export.profiles = resolve_profiles(&self.output.profiles, self.output.profiles_dir.as_deref())?;
        if let Some(t) = &self.output.report_template {
            cfg.export.report_template = std::fs::read_to_string(t).map_err(|e| ConfigError {
                origin: "output.report_template".into(),
                message: format!("{}: cannot read: {e}", t.display()),
            })?;
            crate::report::check_template(&cfg.export.report_template).map_err(|e| ConfigError {
                origin: "output.report_template".into(),
                message: format!("{}: {e}", t.display()),
            })?;
        }
        Ok(cfg)
    }
}

/// The dotted key (`table.key`) whose line holds byte `offset` of the TOML `text`, when
/// that line is a `key = value` line.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let head = text.get(..offset)?;
    let start = head.rfind('\n').map_or(0, |i| i + 1);
    let (key, _) = text[start..].split_once('=')?;
    let key = key.trim().trim_matches('"');
    if key.is_empty() || key.starts_with('[') || key.contains('\n') {
        return None;
    }
    let table = head[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && l.ends_with(']'))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim());
    Some(match table {
        Some(t) => format!("{t}.{key}"),
        None => key.to_string(),
    })
}

/// Profiles by name or path: a path (contains `/` or ends in `.toml`) is read; a name is looked
/// up in `dir` (`NAME.toml`) and then among the built-in profiles.
pub fn resolve_profiles(specs: &[String], dir: Option<&Path>) -> Result<Vec<Profile>, ConfigError> {
    let mut out = Vec::with_capacity(specs.len());
    for spec in specs {
        let file = if spec.contains('/') || spec.ends_with(".toml") {
            Some(PathBuf::from(spec))
        } else {
            dir.map(|d| d.join(format!("{spec}.toml"))).filter(|p| p.is_file())
        };
        let p = match file {
            Some(path) => {
                let origin = path.display().to_string();
                let text = std::fs::read_to_string(&path).map_err(|e| ConfigError {
                    origin: origin.clone(),
                    message: format!("cannot read profile: {e}"),
                })?;
                Profile::parse(&text, &origin).map_err(|e| ConfigError {
                    origin: e.origin,
                    message: e.message,
                })?
            }
            None => Profile::built_in(spec).ok_or_else(|| ConfigError {
                origin: "output.profiles".into(),
                message: format!(
                    "no profile `{spec}`; built in: {}{}",
                    export::BUILT_IN.map(|(n, _)| n).join(", "),
                    dir.map(|d| format!(", or a NAME.toml in {}", d.display()))
                        .unwrap_or_default()
                ),
            })?,
        };
        out.push(p);
    }
    export::check_distinct(&out).map_err(|e| ConfigError {
        origin: e.origin,
        message: e.message,
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_config_parses_to_the_defaults_it_documents() {
        let sample = include_str!("../../deploy/flatloft.toml");
        let c = Config::parse(sample, "deploy/flatloft.toml").unwrap();
        let mut d = Config::default();
        d.watch.dir = "/srv/flatloft".into();
        d.output.profiles_dir = Some("/etc/flatloft/profiles".into());
        assert_eq!(c, d);
    }

    #[test]
    fn seconds_may_be_integers_or_fractions() {
        let c = Config::parse("[jobs]\ntimeout_s = 300\nstop_timeout_s = 0.5\n", "f.toml").unwrap();
        assert_eq!((c.jobs.timeout_s, c.jobs.stop_timeout_s), (300.0, 0.5));
    }

    #[test]
    fn fairing_is_configured_and_checked() {
        let c = Config::parse("[skin]\nfair = \"off\"\nfair_tolerance = 0.001\n", "f.toml").unwrap();
        let p = c.pipeline().unwrap();
        assert_eq!(p.skin.fair.mode, FairMode::Off);
        assert_eq!(p.skin.fair.tolerance.rel, 0.001);
        let e = Config::parse("[skin]\nfair = \"smooth\"\n", "f.toml").unwrap_err();
        assert!(
            e.to_string().contains("`skin.fair`") && e.to_string().contains("`auto`, `always`, `off`"),
            "{e}"
        );
        let e = Config::parse("[skin]\nfair_tolerance = 0.5\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("skin.fair_tolerance"), "{e}");
    }

    #[test]
    fn errors_name_the_key() {
        let e = Config::parse("[watch]\nquiet_ms = \"soon\"\n", "f.toml").unwrap_err();
        assert!(
            e.to_string().contains("quiet_ms") && e.to_string().contains("f.toml"),
            "{e}"
        );
        let e = Config::parse("[jobs]\nworkrs = 2\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("workrs"), "{e}");
        let e = Config::parse("[jobs]\ntimeout_s = 0\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("`jobs.timeout_s`"), "{e}");
        let e = Config::parse("[skin]\ncorrespondence = \"best\"\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("`skin.correspondence`"), "{e}");
        let e = Config::parse("[flatten]\ncut = \"1.2\"\n", "f.toml").unwrap_err();
        assert!(
            e.to_string().contains("`flatten.cut`") && e.to_string().contains("0 <= f < 1"),
            "{e}"
        );
        let e = Config::parse("[flatten]\nobjective = \"l1\"\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("`flatten.objective`"), "{e}");
        let c = Config::parse("[flatten]\nobjective = \"minimax\"\ncut = \"0.25\"\n", "f.toml").unwrap();
        let p = c.pipeline().unwrap();
        assert_eq!(p.flatten.objective, crate::flatten::Objective::Minimax);
        assert_eq!(p.flatten.cut, crate::flatten::CutChoice::At(0.25));
        let e = Config::parse("[watch]\nmode = \"inotify\"\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("mode"), "{e}");
        let e = resolve_profiles(&["nope".into()], None).unwrap_err();
        assert!(e.to_string().contains("garment-astm"), "{e}");
    }
}
