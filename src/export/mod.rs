//! Stage 5: writers. Every writer takes values and an `impl Write`; numbers are written with
//! fixed decimals so that outputs are byte-stable. Cutting files are drawn from one
//! [`sheet::Sheet`] per [`profile::Profile`], so every format carries the same geometry.

mod drawing;
mod dxf;
mod font;
mod heatmap;
mod hpgl;
mod job;
mod label;
mod layout;
mod obj;
mod part;
mod polygon;
mod profile;
mod sheet;
mod split;
mod svg;

pub use drawing::{PieceDrawing, TEXT_ADVANCE};
pub use heatmap::SCALE_QUANTILE;
pub use obj::write_flat;
pub use polygon::{perimeter, signed_area};
pub use profile::{BUILT_IN, check_distinct};
pub use sheet::{Sheet, build as build_sheet, build_picture};

pub use job::{ExportError, JobParts, OutputFile, Outputs, SheetUse, write_outputs};
pub use part::{Forming, Part, PartFacts, PartId, Side};
pub use profile::{Format, Method, NestRules, Profile, ProfileError, Turns};
pub use split::SplitPiece;

/// Options of the outputs.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ExportOptions {
    /// The cutting-file profiles to write (each writes its own file).
    pub profiles: Vec<Profile>,
    /// The HTML report template (templates/report.html unless replaced).
    pub report_template: String,
    /// When the job's files were made, for the files that state it (ASTM `Creation Date:`
    /// `dd-mm-yyyy` and `Creation Time:` `hh:mm:ss`): the caller's clock, as the core reads
    /// none; `None` leaves the lines out.
    pub created: Option<(String, String)>,
}

/// The report template that ships with flatloft.
pub const REPORT_TEMPLATE: &str = include_str!("../../templates/report.html");

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            profiles: Profile::all_built_in(),
            report_template: REPORT_TEMPLATE.to_string(),
            created: None,
        }
    }
}
