//! The `flatloft` binary: argument parsing, logging set-up and exit codes. The work is done
//! by the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use flatloft::contour::{self, Format, Limits, ReadOptions, Source};
use flatloft::daemon::Guard;
use flatloft::daemon::{Config, ConfigError, LogFormat, WatchMode, resolve_profiles};
use flatloft::daemon::{FsIncludes, InputPolicy, read_input};
use flatloft::flatten::{self, CutChoice, FlattenOptions, Objective};
use flatloft::geom::LengthUnit;
use flatloft::pipeline::{self, Clock, PipelineConfig};
use flatloft::report::FileSummary;
use flatloft::skin::{Correspondence, SamplingOptions, SkinOptions, SurfaceKind};
use flatloft::skin::{FairMode, FairOptions};

/// Turns ordered 3D contour curves into flat cutting patterns.
#[derive(Parser, Debug)]
#[command(
    name = "flatloft",
    version,
    about,
    long_about = None,
    after_help = "Logging: FLATLOFT_LOG or RUST_LOG sets the filter (error, warn, info, debug, or per module: flatloft=debug); NO_COLOR turns colour off (it is on only on a terminal). On a terminal `run` shows a progress bar; otherwise it logs a line per stage."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Log lines as text or as one JSON object per line (`watch` takes it from its config).
    #[arg(long, global = true, value_enum, default_value = "text")]
    log_format: LogFormat,
    /// No progress bar, even on a terminal (a line per stage is logged instead).
    #[arg(long, global = true)]
    no_progress: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Read contour files and print what was found: format, curves, lengths, box, warnings.
    Inspect(InspectArgs),
    /// Skin contour files and write DIR/<job>/: a cutting file per profile, strain.png,
    /// report.html, report.json and surface.obj.
    Run(RunArgs),
    /// Flatten a disk-topology triangle mesh (OBJ): DIR/<stem>/flat.obj and report.json.
    Flatten(FlattenArgs),
    /// Nest the parts of a strip packing instance (jagua-rs JSON) on its strip and write
    /// DIR/<name>/nest.json and nest.svg.
    Nest(NestArgs),
    /// Watch a hot folder: files dropped in DIR/inbox are processed into DIR/out/<job>-<hash>/
    /// and moved to DIR/done (or DIR/failed with an error report).
    Watch(WatchArgs),
    /// (internal) One job of the hot-folder service, told on stdin.
    #[command(name = "__job", hide = true)]
    Job,
}

#[derive(Args, Debug)]
struct NestArgs {
    /// The instance: JSON with `strip_height` (the strip's width) and `items` (each with an
    /// id, a demand, a simple polygon and its allowed orientations).
    input: PathBuf,
    /// Output folder; the nesting goes to DIR/<name>/.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Collision evaluations the search may spend (the result depends on it, not on time).
    #[arg(long, default_value_t = flatloft::nest::NestOptions::DEFAULT.budget)]
    budget: u64,
    /// Seed of the search's random choices.
    #[arg(long, default_value_t = flatloft::nest::NestOptions::DEFAULT.seed)]
    seed: u64,
}

/// Most bytes of a nesting instance read.
const MAX_INSTANCE_BYTES: u64 = 1 << 26;

fn nest_cmd(args: &NestArgs) -> ExitCode {
    use flatloft::nest;
    let fail = |what: String| {
        eprintln!("error: {}: {what}", args.input.display());
        ExitCode::from(2)
    };
    let bytes = match std::fs::metadata(&args.input) {
        Ok(m) if m.len() > MAX_INSTANCE_BYTES => {
            return fail(format!("{} bytes, over the limit of {MAX_INSTANCE_BYTES}", m.len()));
        }
        Ok(_) => match std::fs::read(&args.input) {
            Ok(b) => b,
            Err(e) => return fail(e.to_string()),
        },
        Err(e) => return fail(e.to_string()),
    };
    let inst = match nest::read_instance(&bytes) {
        Ok(i) => i,
        Err(e) => return fail(e.to_string()),
    };
    let opts = nest::NestOptions {
        budget: args.budget,
        seed: args.seed,
    };
    let n = match nest::nest(&inst, &opts) {
        Ok(n) => n,
        Err(e) => return fail(e.to_string()),
    };
    // one folder per instance, named as a job's folder is
    let dir = args.out.join(pipeline::safe_name(&inst.name));
    let written = std::fs::create_dir_all(&dir)
        .and_then(|()| std::fs::write(dir.join("nest.json"), nest::write_json(&n)))
        .and_then(|()| std::fs::write(dir.join("nest.svg"), nest::write_svg(&inst, &n)));
    if let Err(e) = written {
        eprintln!("error: {}: {e}", dir.display());
        return ExitCode::from(1);
    }
    println!(
        "{}: {} parts, strip {} x {:.4}, density {:.4}",
        dir.display(),
        n.placements.len(),
        n.strip_width,
        n.length,
        n.density
    );
    ExitCode::SUCCESS
}

#[derive(Args, Debug)]
struct WatchArgs {
    /// The hot folder (inbox/, processing/, out/, done/, failed/ are created in it); default
    /// `watch.dir` of the config, or ./watch.
    dir: Option<PathBuf>,
    /// Configuration file (TOML; see deploy/flatloft.toml). Flags override it.
    #[arg(long, env = "FLATLOFT_CONFIG")]
    config: Option<PathBuf>,
    /// Process what is in the inbox now, then exit (for cron, CI and demos).
    #[arg(long)]
    once: bool,
    /// Check the configuration (its keys, profiles and report template), print what it
    /// selects and exit: 0 when it is good, 2 with the error otherwise. Creates nothing.
    #[arg(long, conflicts_with_all = ["once", "seed"])]
    check: bool,
    /// auto (native events, polling on network file systems), native or poll.
    #[arg(long, value_enum)]
    mode: Option<WatchMode>,
    /// Rescan interval, milliseconds.
    #[arg(long)]
    poll_ms: Option<u64>,
    /// A file not closed by its writer is taken once unchanged this long, milliseconds.
    #[arg(long)]
    quiet_ms: Option<u64>,
    /// Jobs at once (0: one per core).
    #[arg(long)]
    workers: Option<usize>,
    /// Per-job timeout, seconds.
    #[arg(long)]
    timeout_s: Option<f64>,
    /// Cutting-file profile (built-in name, NAME in the profiles folder, or a .toml file);
    /// repeat for several. Default: the config's, or every built-in profile.
    #[arg(long = "profile", value_name = "PROFILE")]
    profiles: Vec<String>,
    /// Process a file again even when its content was processed before.
    #[arg(long)]
    no_skip_duplicates: bool,
    /// Copy this folder's files (and subfolders, e.g. airfoil files) into the inbox first:
    /// `flatloft watch out/hot --seed watch/examples --once` is the demo on the examples.
    #[arg(long, value_name = "DIR")]
    seed: Option<PathBuf>,
}

/// Copy `from`'s tree into `to` (existing files are kept), each file by a temporary name
/// renamed into place, so the service never sees a half-copied file. Returns the files copied
/// at the top (the inputs) and in folders (the files inputs name).
fn seed(from: &std::path::Path, to: &std::path::Path) -> std::io::Result<(usize, usize)> {
    std::fs::create_dir_all(to)?;
    let (mut n, mut nested) = (0, 0);
    let mut entries: Vec<_> = std::fs::read_dir(from)?.collect::<Result<_, _>>()?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let target = to.join(e.file_name());
        if e.file_type()?.is_dir() {
            let (a, b) = seed(&e.path(), &target)?;
            nested += a + b;
        } else if !target.exists() {
            let tmp = to.join(format!(".{}.part", e.file_name().to_string_lossy()));
            std::fs::copy(e.path(), &tmp)?;
            std::fs::rename(&tmp, &target)?;
            n += 1;
        }
    }
    Ok((n, nested))
}

/// The config file (if any) with the command line's overrides, checked.
fn watch_config(args: &WatchArgs) -> Result<Config, ConfigError> {
    let mut c = match &args.config {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    if let Some(d) = &args.dir {
        c.watch.dir = d.clone();
    }
    c.watch.mode = args.mode.unwrap_or(c.watch.mode);
    c.watch.poll_ms = args.poll_ms.unwrap_or(c.watch.poll_ms);
    c.watch.quiet_ms = args.quiet_ms.unwrap_or(c.watch.quiet_ms);
    c.jobs.workers = args.workers.unwrap_or(c.jobs.workers);
    c.jobs.timeout_s = args.timeout_s.unwrap_or(c.jobs.timeout_s);
    if !args.profiles.is_empty() {
        c.output.profiles = args.profiles.clone();
    }
    if args.no_skip_duplicates {
        c.watch.skip_duplicates = false;
    }
    c.check("command line")?;
    // profiles and template must load now, not at the first job
    c.pipeline().map_err(|e| match &args.config {
        Some(p) => ConfigError {
            origin: format!("{}: {}", p.display(), e.origin),
            message: e.message,
        },
        None => e,
    })?;
    Ok(c)
}

fn watch(args: &WatchArgs) -> ExitCode {
    let cfg = match watch_config(args) {
        Ok(c) => c,
        Err(e) => {
            init_logging("info", LogFormat::Text, None);
            eprintln!("error: configuration: {e}");
            return ExitCode::from(2);
        }
    };
    if args.check {
        println!(
            "configuration good: hot folder {}, profiles {}",
            cfg.watch.dir.display(),
            cfg.output.profiles.join(", ")
        );
        return ExitCode::SUCCESS;
    }
    init_logging(&cfg.log.level, cfg.log.format, None);
    let root = cfg.watch.dir.clone();
    if let Some(from) = &args.seed {
        match seed(from, &root.join("inbox")) {
            // the files in folders are not jobs: the inputs name them (a wing's airfoils)
            Ok((inputs, named)) => println!(
                "seeded {inputs} input(s), and {named} file(s) in folders that inputs name, from {} into {}",
                from.display(),
                root.join("inbox").display()
            ),
            Err(e) => {
                eprintln!(
                    "error: cannot seed {} from {}: {e}",
                    root.join("inbox").display(),
                    from.display()
                );
                return ExitCode::from(1);
            }
        }
    }
    match flatloft::daemon::serve_folder(cfg, args.config.clone(), args.once) {
        Ok(s) => {
            if args.once {
                println!(
                    "{} done, {} already done, {} failed; outputs in {}, failures in {}",
                    s.done,
                    s.duplicate,
                    s.failed,
                    root.join("out").display(),
                    root.join("failed").display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!(error = %e, "critical: stopping");
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

#[derive(Args, Debug)]
struct FlattenArgs {
    /// Triangle mesh (OBJ with v and f).
    mesh: PathBuf,
    /// Output folder; writes DIR/<stem>/flat.obj and report.json.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// l2 (the ARAP fit) or minimax (lower the largest strain).
    #[arg(long, value_enum, default_value_t = Objective::L2)]
    objective: Objective,
    /// Unit of the mesh's coordinates (mm, cm, m, in, ft).
    #[arg(long, value_enum, ignore_case = true, default_value_t = LengthUnit::Mm)]
    units: LengthUnit,
}

fn flatten_cmd(args: &FlattenArgs) -> ExitCode {
    let display = args.mesh.display().to_string();
    let bytes = match read_input(&args.mesh, InputPolicy::own(Limits::DEFAULT.max_file_bytes)) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let mut mesh = match flatten::read_obj(&bytes, &display) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let mm = args.units.mm_per_unit();
    for p in &mut mesh.positions {
        *p = p.scaled(mm);
    }
    let mut opts = FlattenOptions::default();
    opts.objective = args.objective;
    let flat = match flatten::flatten(&mesh, None, &opts) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {display}: {e}");
            return ExitCode::from(1);
        }
    };
    let stem = pipeline::safe_name(Source::new(display.clone()).stem());
    let mut obj = Vec::new();
    if let Err(e) = flatloft::export::write_flat(&mut obj, &mesh.positions, &mesh.faces, &flat.uv, args.units) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    let report = flatloft::report::FlattenReport {
        tool: flatloft::report::Tool::THIS,
        input: display.clone(),
        units: args.units.to_string(),
        objective: args.objective.to_string(),
        pieces: vec![{
            let boundary = &flat.disk.boundary;
            let disk = flatten::disk_floor(&mesh, boundary, flatten::CENTRES);
            let mean = flatten::mean_curvature(&mesh, boundary);
            let floor = flatloft::report::Floor::of(&disk, mean, 1.0 / mm);
            flatloft::report::piece_report(
                flatloft::flatten::PieceId(0).to_string(),
                None,
                &flat,
                mesh.faces.len(),
                1.0 / mm,
            )
            .with_floor(floor)
        }],
    };
    let json = serde_json::to_vec_pretty(&report).expect("report serialises");
    match write_job(
        &args.out,
        &stem,
        &[("flat.obj".into(), obj), ("report.json".into(), json)],
    ) {
        Ok(dir) => {
            let s = &report.pieces[0].strain;
            println!(
                "{display}: -> {} (max strain {:.4e}, rms {:.4e}, {} iterations)",
                dir.display(),
                s.max_abs,
                s.rms,
                flat.iterations
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {display}: cannot write outputs in {}: {e}", args.out.display());
            ExitCode::from(1)
        }
    }
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Contour files to process.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output folder; each job writes into DIR/<job>/.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Assembly of the patches: joint (default), independent, arclength.
    #[arg(long, value_enum, default_value_t = Correspondence::Joint)]
    correspondence: Correspondence,
    /// The surface along the correspondence: patches (default; the scoring patches
    /// themselves) or loft (the Hermite loft along the continuous correspondence).
    #[arg(long, value_enum, default_value_t = SurfaceKind::Patches)]
    surface: SurfaceKind,
    /// Sampling: largest turning angle between samples, degrees.
    #[arg(long, default_value_t = 10.0)]
    max_turn_deg: f64,
    /// Sampling: largest chordal deviation, as a fraction of the model size.
    #[arg(long, default_value_t = 1e-3)]
    chord_tol: f64,
    /// Sampling: largest spacing, as a fraction of the model size.
    #[arg(long, default_value_t = 0.05)]
    max_spacing: f64,
    /// Largest ratio of sample counts on neighbouring curves.
    #[arg(long, default_value_t = 3.0)]
    max_ratio: f64,
    /// Most lattice nodes of one strip (the product of its two curves' sample counts); a job
    /// over it is refused before it is assembled.
    #[arg(long, default_value_t = SkinOptions::DEFAULT.max_strip_nodes)]
    max_strip_nodes: usize,
    /// Fairing of noisy raw contours (mesh cuts): auto (the curves whose curvature jumps
    /// from point to point), always (every curve without a corner) or off (every curve runs
    /// through all its points).
    #[arg(long, value_enum, default_value_t = FairMode::Auto)]
    fair: FairMode,
    /// Fairing tolerance: largest distance of an input point from its faired curve, as a
    /// fraction of the model size.
    #[arg(long, default_value_t = 2e-3)]
    fair_tol: f64,
    /// Flattening: l2 (the ARAP fit) or minimax (lower the largest strain).
    #[arg(long, value_enum, default_value_t = Objective::L2)]
    objective: Objective,
    /// Where strips between closed contours are cut open, along a bridge: auto (the least
    /// distorted of a few), or a fraction 0 <= f < 1 of the lower contour's length from its
    /// first point.
    #[arg(long, default_value_t = CutChoice::Auto)]
    cut: CutChoice,
    /// Cutting-file profile (built-in name or a .toml file); repeat for several. Default:
    /// every built-in profile (garment-astm, shipyard-plate, laser-svg, plotter-hpgl).
    #[arg(long = "profile", value_name = "PROFILE")]
    profiles: Vec<String>,
    /// Stop (exit 1, naming the input) when the process's resident memory passes this, MiB;
    /// the hot folder's workers have the same limit (jobs.max_memory_mb).
    #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u64).range(1..=1 << 20))]
    max_memory_mb: u64,
    /// Stop (exit 1, naming the input) when one input takes longer than this, s (jobs.timeout_s).
    #[arg(long, default_value_t = 300.0, value_parser = parse_seconds)]
    timeout_s: f64,
    #[command(flatten)]
    input: InputArgs,
}

/// A job time limit: more than 0 and at most a week of seconds.
fn parse_seconds(s: &str) -> anyhow::Result<f64> {
    let v: f64 = s.parse()?;
    if v.is_finite() && v > 0.0 && v <= 7.0 * 86_400.0 {
        Ok(v)
    } else {
        anyhow::bail!("must be more than 0 and at most 604800 seconds, found {s}")
    }
}

/// The shell's monotonic clock.
struct WallClock(std::time::Instant);

impl Clock for WallClock {
    fn now_ms(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64() * 1e3
    }
}

/// The folder name of job `job` from `input`: the job's name, or `<job>-2`, `<job>-3`, … when
/// an earlier input of this run had the same name (two inputs never write into one folder).
fn job_folder(written: &mut Vec<(String, String)>, job: &str, input: &str) -> String {
    let first = written.iter().find(|(j, _)| j == job).map(|(_, i)| i.clone());
    let mut name = job.to_string();
    let mut k = 1;
    while written.iter().any(|(j, _)| *j == name) {
        k += 1;
        name = format!("{job}-{k}");
    }
    if let Some(first) = first {
        eprintln!("note: {input}: job name '{job}' is also {first}'s; writing it as {name}");
    }
    written.push((name.clone(), input.to_string()));
    name
}

/// Write a job's files into `dir/<job>/`, each to a temporary name first and then renamed,
/// the report last.
fn write_job(dir: &std::path::Path, job: &str, files: &[(String, Vec<u8>)]) -> std::io::Result<PathBuf> {
    let target = dir.join(job);
    std::fs::create_dir_all(&target)?;
    for (name, bytes) in files {
        let tmp = target.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, bytes)?;
        std::fs::rename(&tmp, target.join(name))?;
    }
    Ok(target)
}

fn run(args: &RunArgs, bar: Option<&indicatif::ProgressBar>) -> ExitCode {
    // what is printed goes around the progress bar
    let say = |f: &dyn Fn()| match bar {
        Some(b) => b.suspend(f),
        None => f(),
    };
    let mut cfg = PipelineConfig::default();
    cfg.read = args.input.options();
    cfg.export.created = flatloft::daemon::creation_stamp();
    let mut sampling = SamplingOptions::default();
    sampling.max_turn = flatloft::geom::Angle::degrees(args.max_turn_deg);
    sampling.chord_tolerance.rel = args.chord_tol;
    sampling.max_spacing.rel = args.max_spacing;
    sampling.max_ratio = args.max_ratio;
    let fair = match FairOptions::with(args.fair, args.fair_tol) {
        Ok(f) => f,
        Err(e) => {
            say(&|| eprintln!("error: --fair-tol {e}"));
            return ExitCode::from(2);
        }
    };
    cfg.skin = SkinOptions::default()
        .with_correspondence(args.correspondence)
        .with_surface(args.surface)
        .with_sampling(sampling)
        .with_fair(fair);
    cfg.skin.max_strip_nodes = args.max_strip_nodes;
    cfg.flatten.objective = args.objective;
    cfg.flatten.cut = args.cut;
    if !args.profiles.is_empty() {
        match resolve_profiles(&args.profiles, None) {
            Ok(p) => cfg.export.profiles = p,
            Err(e) => {
                say(&|| eprintln!("error: {e}"));
                return ExitCode::from(2);
            }
        }
    }
    let mut failed = false;
    let guard = Guard::start(
        args.max_memory_mb << 20,
        std::time::Duration::from_secs_f64(args.timeout_s),
    );
    let mut written: Vec<(String, String)> = Vec::new();
    for (index, input) in args.inputs.iter().enumerate() {
        let display = input.display().to_string();
        let bytes = match read_input(input, InputPolicy::own(cfg.read.limits.max_file_bytes)) {
            Ok(b) => b,
            Err(e) => {
                say(&|| eprintln!("error: {e}"));
                failed = true;
                continue;
            }
        };
        let mut includes = FsIncludes::beside(input, cfg.read.limits.max_file_bytes);
        let mut clock = Progress {
            clock: WallClock(std::time::Instant::now()),
            bar,
            base: (index * pipeline::STAGES.len()) as u64,
        };
        if let Some(b) = bar {
            b.set_prefix(
                input
                    .file_name()
                    .map_or(display.clone(), |n| n.to_string_lossy().to_string()),
            );
            b.set_message(pipeline::STAGES[0]);
        }
        // the report records the file's name, not the path it was given by (reports are mailed)
        let name = input
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or(display.clone());
        let shown = display.clone();
        let span = tracing::info_span!("job", file = shown.as_str());
        let _g = span.enter();
        guard.job(Some(&display));
        let processed = pipeline::process(&bytes, &Source::new(name), &mut includes, &cfg, &mut clock);
        guard.job(None);
        match processed {
            Ok(mut out) => match write_job(&args.out, &job_folder(&mut written, &out.job, &display), &out.files) {
                Ok(dir) => {
                    let s = &out.report.skin;
                    out.job = dir
                        .file_name()
                        .map(|n| n.to_string_lossy().to_string())
                        .unwrap_or(out.job);
                    say(&|| {
                        println!(
                            "{display}: {} -> {} (energy {:.6} [{}], arc-length {:.6}, independent {:.6}, G1 {:.1e} rad)",
                            out.job,
                            dir.display(),
                            s.energy,
                            s.correspondence,
                            s.baseline_arclength_energy,
                            s.baseline_independent_energy,
                            s.g1_max_normal_jump_rad
                        )
                    });
                }
                Err(e) => {
                    say(&|| eprintln!("error: {display}: cannot write outputs in {}: {e}", args.out.display()));
                    failed = true;
                }
            },
            Err(e) => {
                say(&|| eprintln!("error: {e}"));
                failed = true;
            }
        }
    }
    if failed { ExitCode::from(1) } else { ExitCode::SUCCESS }
}

/// How input files are read (shared by every command that reads contours).
#[derive(Args, Debug, Clone)]
struct InputArgs {
    /// Input format instead of detecting it: json, csv, stations, offsets, dxf, wing, obj.
    #[arg(long, value_enum, ignore_case = true)]
    format: Option<Format>,
    /// Unit of the coordinates when the file does not say (mm, cm, m, in, ft).
    #[arg(long, value_enum, ignore_case = true)]
    units: Option<LengthUnit>,
    /// DXF: read only this layer (repeat for several).
    #[arg(long = "layer", value_name = "LAYER")]
    layers: Vec<String>,
    /// Read every curve as closed.
    #[arg(long, conflicts_with = "open")]
    closed: bool,
    /// Read every curve as open.
    #[arg(long)]
    open: bool,
    /// Offsets tables: multiply every value (a plan measured at 1/8 scale: 8).
    #[arg(long)]
    scale: Option<f64>,
    /// Offsets tables: heights are measured down from a baseline above the boat.
    #[arg(long)]
    heights_down: bool,
    /// Largest input file accepted, in bytes.
    #[arg(long, default_value_t = Limits::DEFAULT.max_file_bytes)]
    max_file_bytes: usize,
    /// Most points accepted in one file.
    #[arg(long, default_value_t = Limits::DEFAULT.max_points)]
    max_points: usize,
}

impl InputArgs {
    fn options(&self) -> ReadOptions {
        let mut o = ReadOptions::default()
            .with_layers(self.layers.clone())
            .with_limits(Limits {
                max_file_bytes: self.max_file_bytes,
                max_points: self.max_points,
            });
        o.format = self.format;
        o.unit = self.units;
        o.closed = match (self.closed, self.open) {
            (true, _) => Some(true),
            (_, true) => Some(false),
            _ => None,
        };
        o.offsets.scale = self.scale;
        o.offsets.heights_down = self.heights_down.then_some(true);
        o
    }
}

#[derive(Args, Debug)]
struct InspectArgs {
    /// Contour files to read.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    input: InputArgs,
}

/// Read and validate one file from disk.
fn read_file(path: &std::path::Path, opts: &ReadOptions) -> anyhow::Result<contour::Parsed> {
    let display = path.display().to_string();
    let bytes = read_input(path, InputPolicy::own(opts.limits.max_file_bytes))?;
    let mut includes = FsIncludes::beside(path, opts.limits.max_file_bytes);
    Ok(contour::read(&bytes, &Source::new(display), opts, &mut includes)?)
}

fn inspect(args: &InspectArgs) -> ExitCode {
    let opts = args.input.options();
    let mut failed = false;
    let mut summaries = Vec::new();
    for f in &args.files {
        let display = f.display().to_string();
        let s = match read_file(f, &opts) {
            Ok(p) => FileSummary::from_parsed(&display, &p),
            Err(e) => {
                failed = true;
                FileSummary::from_error(&display, e.to_string())
            }
        };
        summaries.push(s);
    }
    if args.json {
        match serde_json::to_string_pretty(&summaries) {
            Ok(j) => println!("{j}"),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    } else {
        for s in &summaries {
            if s.error.is_some() {
                eprint!("{}", s.to_text());
            } else {
                print!("{}", s.to_text());
            }
        }
    }
    if failed { ExitCode::from(1) } else { ExitCode::SUCCESS }
}

/// Logging to stderr (text or JSON lines), or to the journal when run by systemd with its
/// socket present (`JOURNAL_STREAM`). `FLATLOFT_LOG`, else `RUST_LOG`, overrides the level
/// filter. Colours only on a terminal, and never under `NO_COLOR` (no-color.org). Lines are
/// written around `bar` when there is one, so that it is redrawn below them.
fn init_logging(level: &str, format: LogFormat, bar: Option<indicatif::ProgressBar>) {
    use std::io::IsTerminal;
    use tracing_subscriber::prelude::*;
    let filter = tracing_subscriber::EnvFilter::try_from_env("FLATLOFT_LOG")
        .or_else(|_| tracing_subscriber::EnvFilter::try_from_default_env())
        // jagua-rs reports each shape it could not simplify at info level: a note per part
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(format!("{level},jagua_rs=warn")));
    let ansi = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty());
    if std::env::var_os("JOURNAL_STREAM").is_some()
        && let Ok(journald) = tracing_journald::layer()
    {
        let _ = tracing_subscriber::registry().with(filter).with(journald).try_init();
        return;
    }
    let writer = Stderr(bar);
    let _ = match format {
        LogFormat::Json => tracing_subscriber::fmt()
            .json()
            .with_writer(writer)
            .with_env_filter(filter)
            .try_init(),
        LogFormat::Text => tracing_subscriber::fmt()
            .with_writer(writer)
            .with_ansi(ansi)
            .with_env_filter(filter)
            .try_init(),
    };
}

/// stderr for log lines: each line is written whole, around the progress bar if there is one.
#[derive(Clone)]
struct Stderr(Option<indicatif::ProgressBar>);

/// One log line, written when it is dropped.
struct StderrLine(Option<indicatif::ProgressBar>, Vec<u8>);

impl<'a> tracing_subscriber::fmt::MakeWriter<'a> for Stderr {
    type Writer = StderrLine;
    fn make_writer(&'a self) -> StderrLine {
        StderrLine(self.0.clone(), Vec::new())
    }
}

impl std::io::Write for StderrLine {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.1.extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Drop for StderrLine {
    fn drop(&mut self) {
        use std::io::Write as _;
        let write = || {
            let _ = std::io::stderr().lock().write_all(&self.1);
        };
        match &self.0 {
            Some(bar) => bar.suspend(write),
            None => write(),
        }
    }
}

/// The job's clock, reporting each stage as it ends: to the progress bar on a terminal, as a
/// log line otherwise.
struct Progress<'a> {
    clock: WallClock,
    bar: Option<&'a indicatif::ProgressBar>,
    /// The bar's position when this input started (the stages of the inputs before it).
    base: u64,
}

impl Clock for Progress<'_> {
    fn now_ms(&mut self) -> f64 {
        self.clock.now_ms()
    }
    fn stage(&mut self, done: &str, ms: f64) {
        let next = pipeline::STAGES.iter().position(|s| *s == done).map_or(0, |i| i + 1);
        match self.bar {
            Some(bar) => {
                // set, not counted: an input that failed part-way leaves no gap for the next
                bar.set_position(self.base + next as u64);
                bar.set_message(pipeline::STAGES.get(next).copied().unwrap_or("writing").to_string());
            }
            None => tracing::info!(stage = done, ms = ms.round(), "stage done"),
        }
    }
}

/// A progress bar over every stage of every input, on stderr, when stderr is a terminal, the
/// logs are text and it was not turned off.
fn progress_bar(cli: &Cli, inputs: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if cli.no_progress || cli.log_format != LogFormat::Text || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new((inputs * pipeline::STAGES.len()) as u64);
    let style = indicatif::ProgressStyle::with_template("{spinner} {prefix} [{bar:24}] {msg} ({elapsed})")
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    Some(bar)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match &cli.command {
        Command::Watch(a) => watch(a),
        Command::Job => {
            let json = std::env::var("FLATLOFT_LOG_FORMAT").is_ok_and(|f| f == "json");
            init_logging("info", if json { LogFormat::Json } else { LogFormat::Text }, None);
            ExitCode::from(flatloft::daemon::worker_main())
        }
        Command::Run(a) => {
            let bar = progress_bar(&cli, a.inputs.len());
            init_logging("info", cli.log_format, bar.clone());
            let code = run(a, bar.as_ref());
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            code
        }
        other => {
            init_logging("info", cli.log_format, None);
            match other {
                Command::Inspect(a) => inspect(a),
                Command::Flatten(a) => flatten_cmd(a),
                Command::Nest(a) => nest_cmd(a),
                Command::Watch(_) | Command::Job | Command::Run(_) => unreachable!("handled above"),
            }
        }
    }
}
