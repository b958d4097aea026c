//! What `flatloft inspect` prints, as data.

use serde::Serialize;

use super::common::round;
use crate::contour::Parsed;

/// One curve's summary.
#[derive(Debug, Serialize)]
pub struct CurveSummary {
    /// Position in skinning order.
    pub index: usize,
    /// Name.
    pub name: String,
    /// Points after validation.
    pub points: usize,
    /// Closed or open.
    pub closed: bool,
    /// Polyline length, in the file's unit.
    pub length: f64,
    /// Whether an exact spline definition is kept.
    pub exact_spline: bool,
}

/// One file's summary.
#[derive(Debug, Serialize)]
pub struct FileSummary {
    /// The file as given.
    pub file: String,
    /// `ok` or `error`.
    pub status: &'static str,
    /// Detected format.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    /// Why that format.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub format_reason: Option<String>,
    /// Job name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The file's unit (lengths and boxes below are in it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
    /// How the skinning order was decided.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<String>,
    /// Curves.
    pub curves: Vec<CurveSummary>,
    /// Bounding box `[min, max]` in the file's unit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bbox: Option<[[f64; 3]; 2]>,
    /// Warnings, as text.
    pub warnings: Vec<String>,
    /// The error, when status is `error`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl FileSummary {
    /// Summary of a read file.
    pub fn from_parsed(file: &str, p: &Parsed) -> Self {
        let to_unit = 1.0 / p.set.unit.mm_per_unit();
        let bb = p.set.bbox();
        let corner = |c: crate::geom::Point3| c.to_array().map(|v| round(v * to_unit, 6));
        FileSummary {
            file: file.to_string(),
            status: "ok",
            format: Some(p.format.to_string()),
            format_reason: Some(p.format_reason.clone()),
            name: Some(p.set.name.clone()),
            units: Some(p.set.unit.to_string()),
            order: Some(p.order.clone()),
            curves: p
                .set
                .curves
                .iter()
                .enumerate()
                .map(|(i, c)| CurveSummary {
                    index: i,
                    name: c.name.clone(),
                    points: c.points.len(),
                    closed: c.closed,
                    length: round(c.length() * to_unit, 6),
                    exact_spline: c.spline.is_some(),
                })
                .collect(),
            bbox: Some([corner(bb.min), corner(bb.max)]),
            warnings: p.warnings.iter().map(ToString::to_string).collect(),
            error: None,
        }
    }

    /// Summary of a file that failed, with the error's full text.
    pub fn from_error(file: &str, error: String) -> Self {
        FileSummary {
            file: file.to_string(),
            status: "error",
            format: None,
            format_reason: None,
            name: None,
            units: None,
            order: None,
            curves: Vec::new(),
            bbox: None,
            warnings: Vec::new(),
            error: Some(error),
        }
    }

    /// Human-readable text.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        if let Some(e) = &self.error {
            let _ = writeln!(s, "error: {e}");
            return s;
        }
        let units = self.units.as_deref().unwrap_or("");
        let _ = writeln!(
            s,
            "{}: {} ({}), job '{}', units {units}",
            self.file,
            self.format.as_deref().unwrap_or(""),
            self.format_reason.as_deref().unwrap_or(""),
            self.name.as_deref().unwrap_or("")
        );
        let closed = self.curves.iter().filter(|c| c.closed).count();
        let _ = writeln!(
            s,
            "  {} curves ({}), {} points; order: {}",
            self.curves.len(),
            if closed == 0 { "open" } else { "closed" },
            self.curves.iter().map(|c| c.points).sum::<usize>(),
            self.order.as_deref().unwrap_or("")
        );
        if let Some([lo, hi]) = self.bbox {
            let _ = writeln!(
                s,
                "  bbox [{:.3}, {:.3}, {:.3}] .. [{:.3}, {:.3}, {:.3}] {units}",
                lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
            );
        }
        let w = self
            .curves
            .iter()
            .map(|c| c.name.chars().count())
            .max()
            .unwrap_or(4)
            .max(4);
        let _ = writeln!(
            s,
            "  {:>4}  {:<w$}  {:>7}  {:<6}  {:>14}",
            "#",
            "name",
            "points",
            "kind",
            format!("length [{units}]")
        );
        for c in &self.curves {
            let _ = writeln!(
                s,
                "  {:>4}  {:<w$}  {:>7}  {:<6}  {:>14.4}{}",
                c.index,
                c.name,
                c.points,
                if c.closed { "closed" } else { "open" },
                c.length,
                if c.exact_spline { "  (exact spline)" } else { "" }
            );
        }
        for wmsg in &self.warnings {
            let _ = writeln!(s, "  warning: {wmsg}");
        }
        s
    }
}
