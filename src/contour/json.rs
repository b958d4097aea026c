//! Canonical JSON contours (schema: `schema/contours.schema.json`):
//!
//! ```json
//! {"name": "hull", "units": "mm", "curves": [
//!   {"name": "C0", "closed": false, "points": [[0, 0, 0], [1, 0, 0]]}, ...]}
//! ```
//! `name` and `units` are optional (defaults: the file stem, mm); curves are in skinning order.
//! Keys starting with `_` (`_comment`, `_provenance`) are ignored; any other unknown key is an
//! error, so a misspelt `"closed"` is not silently dropped.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::{ErrorKind, Located, Location, RawCurve, RawSet, ReadOptions, ReadResult, text};
use crate::geom::{LengthUnit, Point3};

#[derive(Deserialize)]
struct FileDoc {
    name: Option<String>,
    units: Option<String>,
    curves: Vec<CurveDoc>,
    #[serde(flatten)]
    extra: BTreeMap<String, serde_json::Value>,
}

#[derive(Deserialize)]
struct CurveDoc {
    name: Option<String>,
    closed: Option<bool>,
    points: Vec<[f64; 3]>,
    #[serde(flatten)]
    extra: BTreeMap<String, serde_json::Value>,
}

/// Reject unknown keys that do not start with `_`.
fn check_keys(extra: &BTreeMap<String, serde_json::Value>, allowed: &'static str, at: Location) -> ReadResult<()> {
    match extra.keys().find(|k| !k.starts_with('_')) {
        Some(k) => Err(Located::new(
            at,
            ErrorKind::Syntax(format!(
                "unknown key '{}'; accepted: {allowed} (keys starting with '_' are ignored)",
                text::truncate(k, 40)
            )),
        )),
        None => Ok(()),
    }
}

/// Read canonical JSON.
pub(super) fn read(bytes: &[u8], opts: &ReadOptions) -> ReadResult<RawSet> {
    let src = text::utf8(bytes)?;
    if src.trim().is_empty() {
        return Err(Located::new(Location::File, ErrorKind::Empty));
    }
    let doc: FileDoc = serde_json::from_str(src).map_err(|e| {
        Located::new(
            Location::LineCol(e.line(), e.column()),
            ErrorKind::Syntax(format!(
                "{e}; expected {{\"name\"?, \"units\"?, \"curves\": [{{\"name\"?, \"closed\"?, \"points\": [[x,y,z], ...]}}]}}"
            )),
        )
    })?;
    check_keys(&doc.extra, "name, units, curves", Location::File)?;
    let unit = doc
        .units
        .as_deref()
        .map(|u| {
            u.parse::<LengthUnit>()
                .map_err(|_| Located::new(Location::File, ErrorKind::UnknownUnit(text::truncate(u, 20))))
        })
        .transpose()?;
    let mut budget = text::PointBudget::new(opts.limits.max_points);
    let mut curves = Vec::with_capacity(doc.curves.len());
    for (i, c) in doc.curves.into_iter().enumerate() {
        let name = c.name.unwrap_or_default();
        let at = Location::Curve {
            index: i,
            name: name.clone(),
            point: None,
            line: None,
        };
        check_keys(&c.extra, "name, closed, points", at.clone())?;
        budget.take(c.points.len(), || at.clone())?;
        let mut rc = RawCurve::new(name, at);
        rc.closed = c.closed;
        rc.points = c.points.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect();
        curves.push(rc);
    }
    Ok(RawSet {
        name: doc.name,
        unit,
        curves,
        ..RawSet::default()
    })
}
