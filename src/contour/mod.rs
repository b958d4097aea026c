//! Stage 1: read contour files of every supported format into one validated [`ContourSet`].
//!
//! Readers work on bytes (`&[u8]`) and never touch the file system: a wing JSON that names
//! airfoil files gets them through an [`Includes`] supplied by the caller. Each reader
//! produces a [`RawSet`] in the file's unit; `validate::validate` then converts to
//! millimetres, repairs what can be repaired (with a [`Warning`]) and rejects the rest with a
//! [`ContourError`] that names the place.
//!
//! ```
//! use flatloft::contour::{read, NoIncludes, ReadOptions, Source};
//! let json = br#"{"units": "cm", "curves": [
//!     {"points": [[0,0,0],[10,0,0]]},
//!     {"points": [[0,5,1],[10,5,1]]}]}"#;
//! let parsed = read(json, &Source::new("demo.json"), &ReadOptions::default(), &mut NoIncludes).unwrap();
//! assert_eq!(parsed.set.curves.len(), 2);
//! assert_eq!(parsed.set.curves[0].points[1].coord(0), 100.0); // millimetres
//! ```

mod airfoil;
mod detect;
mod dxf;
mod error;
mod json;
mod model;
mod obj;
mod offsets;
pub mod synth;
mod table;
mod text;
pub mod truths;
mod validate;

pub use detect::Format;
pub use error::{ContourError, ErrorKind, Located, Location, ReadResult, Warning};
pub use model::{ContourSet, Curve, CurveViolation, Provenance, Violation};
pub use validate::ValidateOptions;

use crate::geom::{LengthUnit, Point3, SplineCurve};

/// A curve as a reader found it: coordinates in the file's unit, closure possibly unknown.
#[derive(Clone, Debug, PartialEq)]
pub struct RawCurve {
    /// Name from the file, or empty (a name `C<i>` is generated).
    pub name: String,
    /// `Some` when the file says; `None` lets validation decide from the geometry.
    pub closed: Option<bool>,
    /// Points in the file's unit.
    pub points: Vec<Point3>,
    /// The line each point came from (empty when the format is not line-based).
    pub lines: Vec<usize>,
    /// The exact definition, in the file's unit, when the file has one, with the parameter of
    /// each of `points`.
    pub spline: Option<SplineCurve>,
    /// Where the curve starts in the file.
    pub origin: Location,
    /// What its points are, as far as the format says.
    pub provenance: Provenance,
}

impl RawCurve {
    /// A curve with a name and origin and no points yet.
    pub fn new(name: impl Into<String>, origin: Location) -> Self {
        RawCurve {
            name: name.into(),
            closed: None,
            points: Vec::new(),
            lines: Vec::new(),
            spline: None,
            origin,
            provenance: Provenance::Unstated,
        }
    }
}

/// What a reader returns: curves in file order and the unit, before validation.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RawSet {
    /// Job name from the file, if it has one.
    pub name: Option<String>,
    /// Unit from the file, if it says.
    pub unit: Option<LengthUnit>,
    /// Curves in skinning order.
    pub curves: Vec<RawCurve>,
    /// Notes and repairs made while reading.
    pub warnings: Vec<Warning>,
    /// How the skinning order was decided, when the format does not fix it (DXF).
    pub order: Option<String>,
}

/// Limits that protect a service from hostile or mistaken inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest input accepted, in bytes.
    pub max_file_bytes: usize,
    /// Most points accepted over all curves (after sampling splines).
    pub max_points: usize,
}

impl Limits {
    /// 64 MiB and 500,000 points: validating a curve costs a few microseconds a point (its
    /// segments go into an R*-tree), so the largest file accepted is checked in seconds.
    pub const DEFAULT: Limits = Limits {
        max_file_bytes: 64 << 20,
        max_points: 500_000,
    };
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Options of offsets-table reading that the table itself cannot carry (they may also come
/// from a `# flatloft: key=value` header comment in the file, see `offsets`).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct OffsetsOptions {
    /// Multiply every value by this (a plan measured at 1/8 scale has scale 8).
    pub scale: Option<f64>,
    /// Heights are measured down from a baseline above the boat.
    pub heights_down: Option<bool>,
}

/// Options of every reader.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Force a format instead of detecting it.
    pub format: Option<Format>,
    /// Unit to assume when the file does not say (and to override what it says).
    pub unit: Option<LengthUnit>,
    /// DXF: read only these layers (all when empty). Names compare case-insensitively.
    pub layers: Vec<String>,
    /// Force all curves open (`Some(false)`) or closed (`Some(true)`), where the format leaves it open.
    pub closed: Option<bool>,
    /// Offsets tables: scale and height direction.
    pub offsets: OffsetsOptions,
    /// Chord tolerance for sampling exact curves (DXF splines, bulge arcs), in the file's unit.
    pub curve_tolerance: f64,
    /// Size limits.
    pub limits: Limits,
    /// Validation tolerances.
    pub validate: ValidateOptions,
}

impl ReadOptions {
    /// Default chord tolerance for exact curves, in the file's unit.
    pub const DEFAULT_CURVE_TOLERANCE: f64 = 1e-3;

    /// Set the forced format.
    pub fn with_format(mut self, f: Format) -> Self {
        self.format = Some(f);
        self
    }

    /// Set the unit.
    pub fn with_unit(mut self, u: LengthUnit) -> Self {
        self.unit = Some(u);
        self
    }

    /// Select DXF layers.
    pub fn with_layers(mut self, layers: Vec<String>) -> Self {
        self.layers = layers;
        self
    }

    /// Set the limits.
    pub fn with_limits(mut self, limits: Limits) -> Self {
        self.limits = limits;
        self
    }
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            format: None,
            unit: None,
            layers: Vec::new(),
            closed: None,
            offsets: OffsetsOptions::default(),
            curve_tolerance: Self::DEFAULT_CURVE_TOLERANCE,
            limits: Limits::DEFAULT,
            validate: ValidateOptions::default(),
        }
    }
}

/// The BLAKE3 hash of an input's bytes: the job's identity. Two inputs with the same bytes
/// are the same job, whatever their names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ContentHash(pub blake3::Hash);

impl ContentHash {
    /// The hash of `bytes`.
    pub fn of(bytes: &[u8]) -> ContentHash {
        ContentHash(blake3::hash(bytes))
    }

    /// All 64 hex digits.
    pub fn hex(&self) -> String {
        self.0.to_hex().to_string()
    }

    /// The job's id: the first 12 hex digits. It names the job's output folder
    /// (`<job>-<id>`), by which a repeated input finds its outputs.
    pub fn job_id(&self) -> String {
        self.0.to_hex()[..12].to_string()
    }
}

/// The name of an input: shown in errors and used for the job's default name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Source {
    /// Display name (usually the path as given).
    pub display: String,
}

impl Source {
    /// A source called `display`.
    pub fn new(display: impl Into<String>) -> Self {
        Source {
            display: display.into(),
        }
    }

    /// The file name's extension, lower case, without the dot.
    pub fn extension(&self) -> Option<String> {
        let name = self.file_name();
        let dot = name.rfind('.')?;
        (dot > 0).then(|| name[dot + 1..].to_ascii_lowercase())
    }

    /// The last path component.
    pub fn file_name(&self) -> &str {
        self.display.rsplit(['/', '\\']).next().unwrap_or(&self.display)
    }

    /// The file name without its extension.
    pub fn stem(&self) -> &str {
        let name = self.file_name();
        match name.rfind('.') {
            Some(dot) if dot > 0 => &name[..dot],
            _ => name,
        }
    }
}

/// Access to files that an input names (the airfoil files of a wing JSON). The shell decides
/// what may be read; the core never opens files.
pub trait Includes {
    /// The bytes of the file `name`, as written in the input.
    fn load(&mut self, name: &str) -> Result<Vec<u8>, IncludeError>;
}

/// A file an input names that could not be had.
#[derive(Debug, thiserror::Error)]
pub enum IncludeError {
    /// This input may name no other file.
    #[error("this input may not name other files (asked for '{0}')")]
    NotAllowed(String),
    /// The name leaves the input's folder (`..`, an absolute path).
    #[error("only relative paths below the wing file's folder are accepted (no '..', no absolute path)")]
    OutsideFolder,
    /// The shell could not read it.
    #[error(transparent)]
    Unreadable(Box<dyn std::error::Error + Send + Sync>),
}

/// An [`Includes`] that refuses everything.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoIncludes;

impl Includes for NoIncludes {
    fn load(&mut self, name: &str) -> Result<Vec<u8>, IncludeError> {
        Err(IncludeError::NotAllowed(name.into()))
    }
}

/// A read and validated contour file.
#[derive(Clone, Debug, PartialEq)]
pub struct Parsed {
    /// The model.
    pub set: ContourSet,
    /// The format that was read.
    pub format: Format,
    /// How the format was chosen (`--format`, extension, content).
    pub format_reason: String,
    /// Repairs and notes.
    pub warnings: Vec<Warning>,
    /// How the skinning order was decided.
    pub order: String,
}

/// Read and validate one contour file.
pub fn read(
    bytes: &[u8],
    source: &Source,
    opts: &ReadOptions,
    includes: &mut dyn Includes,
) -> Result<Parsed, ContourError> {
    let fail = |l: Located| ContourError {
        file: source.display.clone(),
        at: l.at,
        kind: l.kind,
    };
    if bytes.len() > opts.limits.max_file_bytes {
        return Err(fail(Located::new(
            Location::File,
            ErrorKind::FileTooLarge {
                bytes: bytes.len(),
                limit: opts.limits.max_file_bytes,
            },
        )));
    }
    let (format, format_reason) = match opts.format {
        Some(f) => (f, "given with --format".to_string()),
        None => detect::detect(bytes, source).map_err(fail)?,
    };
    let raw = read_raw(format, bytes, opts, includes).map_err(fail)?;
    let order = raw.order.clone().unwrap_or_else(|| format!("file order ({})", format));
    let (set, warnings) = validate::validate(raw, source, opts).map_err(fail)?;
    Ok(Parsed {
        set,
        format,
        format_reason,
        warnings,
        order,
    })
}

/// Run one format's reader without validation.
pub fn read_raw(format: Format, bytes: &[u8], opts: &ReadOptions, includes: &mut dyn Includes) -> ReadResult<RawSet> {
    match format {
        Format::Json => json::read(bytes, opts),
        Format::PointsCsv => table::read(bytes, opts, table::Kind::Points),
        Format::Stations => table::read(bytes, opts, table::Kind::Stations),
        Format::Offsets => offsets::read(bytes, opts),
        Format::Dxf => dxf::read(bytes, opts),
        Format::Wing => airfoil::read_wing(bytes, opts, includes),
        Format::Obj => obj::read(bytes, opts),
    }
}
