//! Format detection from the file name and the content.

use std::str::FromStr;

use super::{ErrorKind, Located, Location, ReadResult, Source};
use crate::geom::{UnknownName, parse_choice};

/// An input format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Format {
    /// Canonical JSON (`schema/contours.schema.json`).
    Json,
    /// CSV point list `curve,x,y,z[,closed]`.
    #[value(name = "csv")]
    PointsCsv,
    /// Station table `station,x,y,z` or named columns (`level,y_cm,point,x_cm,z_cm`).
    Stations,
    /// Boat-plan offsets table (station row, heights and widths blocks).
    Offsets,
    /// DXF drawing (POLYLINE, LWPOLYLINE, LINE chains, SPLINE).
    Dxf,
    /// Wing JSON placing Selig/Lednicer airfoil sections.
    Wing,
    /// Wavefront OBJ `l` polylines.
    Obj,
}

crate::geom::display_as_choice!(Format);

impl FromStr for Format {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        parse_choice("format", s)
    }
}

/// Choose the format from the extension, confirmed or refined by the content.
pub(super) fn detect(bytes: &[u8], source: &Source) -> ReadResult<(Format, String)> {
    let head = &bytes[..bytes.len().min(64 * 1024)];
    // Decode the head leniently: detection only looks at ASCII keywords.
    let text = String::from_utf8_lossy(head);
    let ext = source.extension();
    let by_content = sniff(&text);
    let by_ext = match ext.as_deref() {
        Some("json") => Some(if by_content == Some(Format::Wing) {
            Format::Wing
        } else {
            Format::Json
        }),
        Some("csv") | Some("txt") | Some("tsv") => Some(match by_content {
            Some(f @ (Format::PointsCsv | Format::Stations | Format::Offsets)) => f,
            _ => Format::PointsCsv,
        }),
        Some("dxf") => Some(Format::Dxf),
        Some("obj") => Some(Format::Obj),
        Some("dat") => {
            return Err(Located::new(
                Location::File,
                ErrorKind::Unsupported(
                    "an airfoil .dat file is a single section; place two or more sections with a wing JSON (see README, 'Wing JSON')".into(),
                ),
            ));
        }
        _ => None,
    };
    match (by_ext, by_content) {
        (Some(f), Some(c)) if f == c => Ok((f, format!("extension .{} and content", ext.unwrap_or_default()))),
        (Some(f), _) => Ok((f, format!("extension .{}", ext.unwrap_or_default()))),
        (None, Some(c)) => Ok((c, "content".into())),
        (None, None) => Err(Located::new(
            Location::File,
            ErrorKind::UnknownFormat {
                accepted: crate::geom::accepted::<Format>(),
            },
        )),
    }
}

/// Guess the format from the first lines of the text.
fn sniff(text: &str) -> Option<Format> {
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') {
        // wing files place sections; canonical files list curves
        return Some(if trimmed.contains("\"sections\"") && !trimmed.contains("\"curves\"") {
            Format::Wing
        } else {
            Format::Json
        });
    }
    let mut lines = trimmed
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    let first = lines.next()?;
    if first == "0" && lines.next().is_some_and(|l| l.eq_ignore_ascii_case("SECTION")) {
        return Some(Format::Dxf);
    }
    if first.starts_with("v ") || first.starts_with("o ") || first.starts_with("g ") {
        return Some(Format::Obj);
    }
    let cells: Vec<String> = first
        .split([',', ';', '\t'])
        .map(|c| c.trim().trim_matches('"').to_ascii_lowercase())
        .collect();
    let has = |names: &[&str]| cells.iter().any(|c| names.contains(&c.as_str()));
    let coord = |axis: char| {
        cells
            .iter()
            .any(|c| c.len() == 1 && c.starts_with(axis) || c.starts_with(&format!("{axis}_")))
    };
    if coord('x') && coord('y') && coord('z') {
        if has(&["curve", "name", "contour_name"]) {
            return Some(Format::PointsCsv);
        }
        if has(&["station", "level", "section", "frame"]) {
            return Some(Format::Stations);
        }
    }
    let second: Option<Vec<String>> = lines.next().map(|l| {
        l.split(',')
            .map(|c| c.trim().trim_matches('"').to_ascii_lowercase())
            .collect()
    });
    if cells.first().is_some_and(|c| c == "axis")
        || second.is_some_and(|s| s.first().is_some_and(|c| c == "length" || c == "station"))
    {
        return Some(Format::Offsets);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn det(name: &str, body: &str) -> Format {
        detect(body.as_bytes(), &Source::new(name)).unwrap().0
    }

    #[test]
    fn detects_each_format() {
        assert_eq!(det("a.json", "{\"curves\": []}"), Format::Json);
        assert_eq!(det("a.json", "{\"sections\": []}"), Format::Wing);
        assert_eq!(det("a.csv", "# c\ncurve,x,y,z\n"), Format::PointsCsv);
        assert_eq!(det("a.csv", "station,x,y,z\n"), Format::Stations);
        assert_eq!(det("a.csv", "level,y_cm,point,x_cm,z_cm\n"), Format::Stations);
        assert_eq!(det("a.csv", "Axis,NAME,1,2\nlength,station,0,1\n"), Format::Offsets);
        assert_eq!(det("noext", "  0\nSECTION\n"), Format::Dxf);
        assert_eq!(det("a.obj", "v 0 0 0\n"), Format::Obj);
        assert_eq!(det("noext", "v 0 0 0\nl 1 2\n"), Format::Obj);
        assert!(detect(b"hello", &Source::new("noext")).is_err());
        assert!(detect(b"x", &Source::new("a.dat")).is_err());
    }
}
