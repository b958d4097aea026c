//! Errors and warnings of the contour stage. Each names the file, the place in it, and what
//! would have been accepted.

use std::fmt;

use crate::geom::LengthUnit;

/// A place in an input file.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Location {
    /// The file as a whole.
    #[default]
    File,
    /// A line (1-based).
    Line(usize),
    /// A line and column (1-based).
    LineCol(usize, usize),
    /// A DXF entity: its type, handle (0 when the file has none) and index among the entities read.
    Entity {
        /// Entity type, e.g. `POLYLINE`.
        kind: String,
        /// The entity handle, 0 when the file has no handles.
        handle: u64,
        /// Position among the drawing's entities (0-based).
        index: usize,
    },
    /// A curve of the model (0-based index and name), optionally a point of it (0-based) and the
    /// line that point came from.
    Curve {
        /// Index of the curve in file order.
        index: usize,
        /// The curve's name.
        name: String,
        /// A point of it, 0-based.
        point: Option<usize>,
        /// The file line of that point or curve, when known.
        line: Option<usize>,
    },
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::File => Ok(()),
            Location::Line(l) => write!(f, "line {l}"),
            Location::LineCol(l, c) => write!(f, "line {l}, column {c}"),
            Location::Entity { kind, handle, index } => {
                write!(f, "entity {index} ({kind}")?;
                if *handle != 0 {
                    write!(f, ", handle {handle:X}")?;
                }
                write!(f, ")")
            }
            Location::Curve {
                index,
                name,
                point,
                line,
            } => {
                write!(f, "curve {index} '{name}'")?;
                if let Some(p) = point {
                    write!(f, ", point {p}")?;
                }
                if let Some(l) = line {
                    write!(f, " (line {l})")?;
                }
                Ok(())
            }
        }
    }
}

/// The longest piece of an input an error message quotes, in characters.
pub(super) const EXCERPT_CHARS: usize = 40;

/// At most [`EXCERPT_CHARS`] characters of `s`, control characters shown as `?`, with `…`
/// when cut: an error message quotes enough of the input to find the place, never a whole
/// line of it (error reports are read by more people than the input was).
pub(super) fn excerpt(s: &str) -> String {
    let mut out: String = s
        .chars()
        .take(EXCERPT_CHARS)
        .map(|c| if c.is_control() { '?' } else { c })
        .collect();
    if s.chars().nth(EXCERPT_CHARS).is_some() {
        out.push('…');
    }
    out
}

/// What went wrong, with the facts a user needs to fix it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file is larger than the configured limit.
    #[error(
        "file is {bytes} bytes, over the limit of {limit} bytes (raise --max-file-bytes, or jobs.max_file_bytes in the service)"
    )]
    FileTooLarge {
        /// Size of the file.
        bytes: usize,
        /// The limit.
        limit: usize,
    },
    /// More points than the configured limit.
    #[error("{count} points, over the limit of {limit} (raise --max-points, or jobs.max_points in the service)")]
    TooManyPoints {
        /// Points read so far.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// The file is empty or holds only comments.
    #[error("no data: the file is empty or holds only comments")]
    Empty,
    /// The file is not valid UTF-8 text.
    #[error("not UTF-8 text: {0}")]
    NotText(String),
    /// The format could not be told from the extension or the content.
    #[error("cannot tell the format from the name or the content; accepted: {accepted} (or pass --format)")]
    UnknownFormat {
        /// The list of formats.
        accepted: String,
    },
    /// A syntax error of the format; the text says what was expected.
    #[error("{0}")]
    Syntax(String),
    /// A value that should be a number is not.
    #[error("'{}' is not a number; accepted: {accepted}", excerpt(.text))]
    NotANumber {
        /// The offending text.
        text: String,
        /// What numbers look like here.
        accepted: &'static str,
    },
    /// A coordinate is NaN or infinite.
    #[error("coordinate is {0}; every coordinate must be a finite number")]
    NonFinite(String),
    /// A coordinate too large to measure with.
    #[error(
        "point {point:?} lies more than {limit_mm:e} mm from the origin along an axis; coordinates are accepted up to that (check the unit and the scale)"
    )]
    OutOfRange {
        /// The point, in the file's unit.
        point: [f64; 3],
        /// The limit, mm.
        limit_mm: f64,
    },
    /// A unit name that is not known.
    #[error("unknown unit '{}'; accepted: mm, cm, m, in, ft", excerpt(.0))]
    UnknownUnit(String),
    /// Two different units in one file.
    #[error("mixed units: {first} and {second} in one file; write every coordinate in one unit")]
    MixedUnits {
        /// The first unit seen.
        first: LengthUnit,
        /// The conflicting one.
        second: LengthUnit,
    },
    /// A required column is missing from a table header.
    #[error("missing column '{name}'; the header must have {expected}")]
    MissingColumn {
        /// The missing column.
        name: String,
        /// The columns the format needs.
        expected: &'static str,
    },
    /// Fewer than two curves.
    #[error("{count} curve(s); skinning needs at least 2 curves")]
    TooFewCurves {
        /// Curves found.
        count: usize,
    },
    /// Two neighbouring curves lie on top of each other (the same curve twice, e.g. on two DXF
    /// layers).
    #[error(
        "curves {a} '{a_name}' and {b} '{b_name}' coincide (within {tol:.3e} mm): a strip between them has no width; remove one (for a DXF, choose one layer with --layer)"
    )]
    CoincidentCurves {
        /// First curve index.
        a: usize,
        /// Its name.
        a_name: String,
        /// Second curve index.
        b: usize,
        /// Its name.
        b_name: String,
        /// The tolerance used.
        tol: f64,
    },
    /// A curve with too few distinct points.
    #[error("{distinct} distinct point(s); an open curve needs at least 2 and a closed curve at least 3")]
    TooFewPoints {
        /// Distinct points found.
        distinct: usize,
    },
    /// All of a curve's points coincide.
    #[error("zero-length curve: all its points coincide")]
    ZeroLength,
    /// Open and closed curves in one job.
    #[error(
        "open and closed curves mixed ({open} open, {closed} closed); all curves of a job must be open or all closed"
    )]
    MixedClosure {
        /// Open curves.
        open: usize,
        /// Closed curves.
        closed: usize,
    },
    /// A curve crosses or touches itself.
    #[error(
        "self-intersecting curve: segment {a} (points {a}-{a_end}) meets segment {b} (points {b}-{b_end}); contours must be simple"
    )]
    SelfIntersection {
        /// First segment.
        a: usize,
        /// Its end point index.
        a_end: usize,
        /// Second segment.
        b: usize,
        /// Its end point index.
        b_end: usize,
    },
    /// A curve whose segments crowd each other so that the self-intersection test would
    /// take too long.
    #[error(
        "a tangled curve: more than {pairs} pairs of its {segments} segments overlap in their bounding boxes (a section curve's segments meet their few neighbours); noise wider than the point spacing, or long segments crossing one region, are not accepted"
    )]
    Tangled {
        /// Pairs looked at before the test stopped.
        pairs: u64,
        /// Segments of the curve.
        segments: usize,
    },
    /// Something the format allows but flatloft does not read.
    #[error("{0}")]
    Unsupported(String),
    /// A file that a wing JSON names could not be read.
    #[error("cannot read '{name}': {message}")]
    Include {
        /// The file named.
        name: String,
        /// Why it failed.
        message: String,
    },
    /// No curve matched the selection (`--layer`, `--curves`).
    #[error("{0}")]
    NothingSelected(String),
}

/// An error of the contour stage: the file, the place and what went wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ContourError {
    /// The file's display name.
    pub file: String,
    /// Where in it.
    pub at: Location,
    /// What.
    pub kind: ErrorKind,
}

impl fmt::Display for ContourError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.at {
            Location::File => write!(f, "{}: {}", self.file, self.kind),
            at => write!(f, "{}: {}: {}", self.file, at, self.kind),
        }
    }
}

/// A problem that was repaired or a choice that was made; reported, not fatal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// Where.
    pub at: Location,
    /// What was done.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.at {
            Location::File => f.write_str(&self.message),
            at => write!(f, "{at}: {}", self.message),
        }
    }
}

/// A located error before the file name is attached (readers work on bytes and do not know
/// the file's name; [`super::read`] adds it).
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    /// Where.
    pub at: Location,
    /// What.
    pub kind: ErrorKind,
}

impl Located {
    /// An error at `at`.
    pub fn new(at: Location, kind: ErrorKind) -> Self {
        Located { at, kind }
    }

    /// A syntax error at a line.
    pub fn syntax(line: usize, msg: impl Into<String>) -> Self {
        Located::new(Location::Line(line), ErrorKind::Syntax(msg.into()))
    }
}

/// Result type of the readers.
pub type ReadResult<T> = Result<T, Located>;
