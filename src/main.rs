//! The `flatloft` binary: argument parsing, logging set-up and exit codes. The work is done
//! by the library.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use flatloft::contour::{self, Format, Limits, ReadOptions, Source};
use flatloft::daemon::fs::{FsIncludes, read_limited};
use flatloft::geom::LengthUnit;
use flatloft::report::inspect::FileSummary;

/// Turns ordered 3D contour curves into flat cutting patterns.
#[derive(Parser, Debug)]
#[command(name = "flatloft", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Read contour files and print what was found: format, curves, lengths, box, warnings.
    Inspect(InspectArgs),
}

/// How input files are read (shared by every command that reads contours).
#[derive(Args, Debug, Clone)]
struct InputArgs {
    /// Input format instead of detecting it: json, csv, stations, offsets, dxf, wing, obj.
    #[arg(long, value_parser = parse_format)]
    format: Option<Format>,
    /// Unit of the coordinates when the file does not say (mm, cm, m, in, ft).
    #[arg(long, value_parser = parse_unit)]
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

fn parse_format(s: &str) -> Result<Format, String> {
    s.parse()
}

fn parse_unit(s: &str) -> Result<LengthUnit, String> {
    s.parse()
}

/// Read and validate one file from disk.
fn read_file(path: &std::path::Path, opts: &ReadOptions) -> Result<contour::Parsed, String> {
    let display = path.display().to_string();
    let bytes = read_limited(path, opts.limits.max_file_bytes)
        .map_err(|e| format!("{display}: cannot read: {e}"))?;
    let mut includes = FsIncludes::beside(path, opts.limits.max_file_bytes);
    contour::read(&bytes, &Source::new(display), opts, &mut includes).map_err(|e| e.to_string())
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
                FileSummary::from_error(&display, e)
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
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("FLATLOFT_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .init();
    let cli = Cli::parse();
    match &cli.command {
        Command::Inspect(a) => inspect(a),
    }
}
