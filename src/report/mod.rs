//! Report models: the serde types written as JSON. Geometry types do not derive `Serialize`;
//! this module converts into these types, so the report format can change without touching
//! the algorithms.

mod common;
mod error;
mod flatten;
mod html;
mod inspect;
mod skin;

pub use flatten::{FlattenReport, Floor, piece as piece_report};
pub use html::check as check_template;
pub use inspect::FileSummary;
pub use skin::{JobInput, OutputFile, Report, SheetReport, SplitReport, build as build_report};

pub use common::{Tool, round};
pub use error::ErrorReport;

use crate::export::{ExportError, Outputs};

/// report.html and report.json of `report`, whose job wrote `outputs`, in that order, as
/// (file name, contents); the HTML rendered from `template`.
pub fn render(report: &skin::Report, outputs: &Outputs, template: &str) -> Result<[(String, Vec<u8>); 2], ExportError> {
    let (svg, svg_profile) = &outputs.pattern;
    let figures = html::Figures {
        pattern_svg: svg,
        pattern_profile: svg_profile,
        strain_png: outputs.strain_png(),
        strain_end: outputs.strain_end,
    };
    let html = html::render(template, report, &figures).map_err(|e| ExportError::new("report.html", e))?;
    let json = serde_json::to_vec_pretty(report).map_err(|e| ExportError::new("report.json", e))?;
    Ok([("report.html".into(), html.into_bytes()), ("report.json".into(), json)])
}
