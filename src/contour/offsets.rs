//! Offsets tables as boat plans give them (the layout of bobm123/LinesTable):
//!
//! ```text
//! axis,name,stem,1,2,transom          <- header: station names
//! length,station,0,24,48,72           <- station positions along the boat
//! heights,sheer,2-8-6,2-6-1,2-3-5,2-1-6   <- one row per longitudinal line
//! ,chine,1-2-0,1-1-0,0-11-1,0-10-0        (empty first cell: same block)
//! widths,sheer,0-0-7,1-1-3,1-11-0,2-4-2   <- half-breadths, same lines
//! ,chine,0-0-7,0-8-3,1-4-7,1-9-7
//! ```
//!
//! Values are decimals or feet-inches-eighths `a-b-c` (`1-7-4` = 19.5 in); `x` marks a missing
//! value. Each longitudinal line becomes one curve through the stations, point
//! `(position, width, height)`, in the order the lines appear in the heights block. A line
//! with heights but no widths lies on the centreline (`y = 0`, warned). An `angle` row is
//! ignored (warned).
//!
//! What the table cannot carry comes from a header comment
//! `# flatloft: units=in scale=8 heights=down`, or from [`super::OffsetsOptions`]:
//! - `units`: the unit of the values (feet-inches-eighths imply inches);
//! - `scale`: multiply every value (a plan measured at 1/8 scale has `scale=8`);
//! - `heights=down|up`: heights measured down from a baseline above the boat become `z = -h`.
//!
//! Without a directive, a comment saying "measured down" or "1/N scale" sets `heights=down`
//! or `scale=N`, with a warning saying so.

use super::{ErrorKind, Located, Location, Provenance, RawCurve, RawSet, ReadOptions, ReadResult, Warning, text};
use crate::geom::{LengthUnit, Point3};

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Block {
    Heights,
    Widths,
}

/// One cell value: a decimal in the file's unit, or feet-inches-eighths (always inches).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    Missing,
    Decimal(f64),
    Inches(f64),
}

const ACCEPTED: &str = "a decimal (12.5), feet-inches-eighths (1-7-4), or x for missing";

fn value(cell: &str, at: Location) -> ReadResult<Value> {
    let c = cell.trim();
    if c.is_empty() || c.eq_ignore_ascii_case("x") || c == "-" {
        return Ok(Value::Missing);
    }
    let (neg, body) = match c.strip_prefix('-') {
        Some(rest) if rest.contains('-') => (true, rest),
        _ => (false, c),
    };
    let parts: Vec<&str> = body.split('-').collect();
    if parts.len() == 3 {
        let mut v = [0.0; 3];
        for (i, p) in parts.iter().enumerate() {
            v[i] = p
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0)
                .ok_or_else(|| {
                    Located::new(
                        at.clone(),
                        ErrorKind::NotANumber {
                            text: text::truncate(c, 30),
                            accepted: ACCEPTED,
                        },
                    )
                })?;
        }
        if v[1] >= 12.0 || v[2] >= 8.0 {
            return Err(Located::new(
                at,
                ErrorKind::Syntax(format!("'{c}': feet-inches-eighths need inches < 12 and eighths < 8")),
            ));
        }
        let inches = v[0] * 12.0 + v[1] + v[2] / 8.0;
        return Ok(Value::Inches(if neg { -inches } else { inches }));
    }
    match text::number(c, at.clone()) {
        Ok(v) => Ok(Value::Decimal(v)),
        Err(e) if matches!(e.kind, ErrorKind::NonFinite(_)) => Err(e),
        Err(_) => Err(Located::new(
            at,
            ErrorKind::NotANumber {
                text: text::truncate(c, 30),
                accepted: ACCEPTED,
            },
        )),
    }
}

struct Line {
    name: String,
    first_line: usize,
    heights: Option<(usize, Vec<Value>)>,
    widths: Option<(usize, Vec<Value>)>,
}

/// Split a CSV line (quotes respected) into trimmed cells.
fn cells(line: &str, n: usize) -> ReadResult<Vec<String>> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(line.as_bytes());
    let mut rec = csv::StringRecord::new();
    match rdr.read_record(&mut rec) {
        Ok(true) => Ok(rec.iter().map(str::to_string).collect()),
        Ok(false) => Ok(Vec::new()),
        Err(e) => Err(Located::syntax(n, format!("CSV: {e}"))),
    }
}

/// Read an offsets table.
pub(super) fn read(bytes: &[u8], opts: &ReadOptions) -> ReadResult<RawSet> {
    let src = text::utf8(bytes)?;
    let mut warnings = Vec::new();
    let settings = settings(src, opts, &mut warnings)?;
    let table = rows(src, &mut warnings)?;
    table_curves(table, settings, opts, warnings)
}

/// How the table's values are read: from directives, the options, or phrases in comments.
struct Settings {
    unit: Option<LengthUnit>,
    scale: f64,
    down: bool,
}

/// The table's rows: the station positions and the lines' heights and widths.
struct Table {
    stations: Option<(usize, Vec<Value>)>,
    lines: Vec<Line>,
    any_inches: bool,
    any_decimal: bool,
}

/// The directives (`# flatloft: units=… scale=… heights=…`), else the options, else phrases
/// in ordinary comments ("measured down", "1/8 scale"), each phrase with a warning.
fn settings(src: &str, opts: &ReadOptions, warnings: &mut Vec<Warning>) -> ReadResult<Settings> {
    let mut unit: Option<LengthUnit> = None;
    let mut scale = opts.offsets.scale;
    let mut down = opts.offsets.heights_down;
    let (mut scale_set, mut down_set) = (scale.is_some(), down.is_some());
    for (line, k, v) in text::directives(src) {
        let at = Location::Line(line);
        match k.as_str() {
            "units" | "unit" => {
                unit = Some(
                    v.parse()
                        .map_err(|_| Located::new(at, ErrorKind::UnknownUnit(v.clone())))?,
                )
            }
            "scale" if !scale_set => {
                let s = text::number(&v, at.clone())?;
                if s <= 0.0 {
                    return Err(Located::new(
                        at,
                        ErrorKind::Syntax(format!("scale {s} must be positive")),
                    ));
                }
                scale = Some(s);
                scale_set = true;
            }
            "heights" if !down_set => {
                down = Some(match v.to_ascii_lowercase().as_str() {
                    "down" => true,
                    "up" => false,
                    _ => {
                        return Err(Located::new(
                            at,
                            ErrorKind::Syntax(format!("heights='{v}'; accepted: up, down")),
                        ));
                    }
                });
                down_set = true;
            }
            "scale" | "heights" => {}
            other => warnings.push(Warning {
                at,
                message: format!("ignored directive '{other}' (offsets tables accept: units, scale, heights)"),
            }),
        }
    }
    // Phrases in ordinary comments, when no directive or option said otherwise.
    for (n, line) in text::numbered_lines(src) {
        let l = line.trim().trim_start_matches('"');
        if !l.starts_with('#') {
            continue;
        }
        let lower = l.to_ascii_lowercase();
        if !down_set && lower.contains("measured down") {
            down = Some(true);
            down_set = true;
            warnings.push(Warning {
                at: Location::Line(n),
                message:
                    "heights are measured down (from the comment); z = -height. Override with '# flatloft: heights=up'"
                        .into(),
            });
        }
        if !scale_set && let Some(s) = scale_phrase(&lower) {
            scale = Some(s);
            scale_set = true;
            warnings.push(Warning {
                at: Location::Line(n),
                message: format!("values are at 1/{s} scale (from the comment); multiplied by {s}. Override with '# flatloft: scale=1'"),
            });
        }
    }
    Ok(Settings {
        unit,
        scale: scale.unwrap_or(1.0),
        down: down.unwrap_or(false),
    })
}

/// The rows of the table, grouped by line.
fn rows(src: &str, warnings: &mut Vec<Warning>) -> ReadResult<Table> {
    let mut stations: Option<(usize, Vec<Value>)> = None;
    let mut header_seen = false;
    let mut block: Option<Block> = None;
    let mut lines: Vec<Line> = Vec::new();
    let mut any_inches = false;
    let mut any_decimal = false;
    for (n, raw) in text::numbered_lines(src) {
        let t = raw.trim();
        if t.is_empty() || t.trim_start_matches('"').starts_with('#') {
            continue;
        }
        let row = cells(raw, n)?;
        if row.iter().all(|c| c.is_empty()) {
            continue;
        }
        let first = row[0].to_ascii_lowercase();
        if !header_seen {
            header_seen = true;
            if first == "axis" {
                continue;
            }
        }
        let label = row.get(1).cloned().unwrap_or_default();
        let mut vals = Vec::with_capacity(row.len().saturating_sub(2));
        for (i, c) in row.iter().enumerate().skip(2) {
            let v = value(c, Location::LineCol(n, i + 1))?;
            match v {
                Value::Inches(_) => any_inches = true,
                Value::Decimal(_) => any_decimal = true,
                Value::Missing => {}
            }
            vals.push(v);
        }
        match first.as_str() {
            "length" | "station" | "stations" | "position" => {
                if stations.is_some() {
                    return Err(Located::syntax(
                        n,
                        "a second station-position row; the table has exactly one 'length' row",
                    ));
                }
                stations = Some((n, vals));
                block = None;
                continue;
            }
            "height" | "heights" => block = Some(Block::Heights),
            "width" | "widths" | "breadth" | "breadths" | "half-breadth" | "half-breadths" | "halfbreadth" => {
                block = Some(Block::Widths)
            }
            "angle" | "angles" => {
                warnings.push(Warning {
                    at: Location::Line(n),
                    message: "ignored the 'angle' row (rake angles are not used for contours)".into(),
                });
                block = None;
                continue;
            }
            "" => {}
            other => {
                return Err(Located::syntax(
                    n,
                    format!(
                        "unknown row label '{}'; accepted in the first column: length, heights, widths, angle, or empty to continue a block",
                        text::truncate(other, 30)
                    ),
                ));
            }
        }
        let Some(b) = block else {
            return Err(Located::syntax(
                n,
                "a line row outside a heights or widths block; start the block with 'heights' or 'widths' in the first column",
            ));
        };
        if label.is_empty() {
            return Err(Located::syntax(n, "empty line name in the second column"));
        }
        let key = label.to_ascii_lowercase();
        let idx = match lines.iter().position(|l| l.name.to_ascii_lowercase() == key) {
            Some(i) => i,
            None => {
                lines.push(Line {
                    name: label.clone(),
                    first_line: n,
                    heights: None,
                    widths: None,
                });
                lines.len() - 1
            }
        };
        let slot = match b {
            Block::Heights => &mut lines[idx].heights,
            Block::Widths => &mut lines[idx].widths,
        };
        if let Some((prev, _)) = slot {
            return Err(Located::syntax(
                n,
                format!("line '{label}' appears twice in the {b:?} block (first on line {prev})").to_lowercase(),
            ));
        }
        *slot = Some((n, vals));
    }
    Ok(Table {
        stations,
        lines,
        any_inches,
        any_decimal,
    })
}

/// One curve per line, in the order of the heights block.
fn table_curves(
    table: Table,
    settings: Settings,
    opts: &ReadOptions,
    mut warnings: Vec<Warning>,
) -> ReadResult<RawSet> {
    let Table {
        stations,
        mut lines,
        any_inches,
        any_decimal,
    } = table;
    let Settings { mut unit, scale, down } = settings;
    let Some((st_line, st)) = stations else {
        return Err(Located::new(
            Location::File,
            ErrorKind::Syntax("no station-position row; the table needs a row starting 'length,station,' with one position per station".into()),
        ));
    };
    if lines.is_empty() {
        return Err(Located::new(Location::File, ErrorKind::Empty));
    }
    if any_inches {
        match unit {
            None => unit = Some(LengthUnit::In),
            Some(LengthUnit::In) => {}
            Some(u) => {
                return Err(Located::new(
                    Location::File,
                    ErrorKind::MixedUnits {
                        first: u,
                        second: LengthUnit::In,
                    },
                ));
            }
        }
        if any_decimal {
            warnings.push(Warning {
                at: Location::File,
                message: "decimal values read as inches, the unit of the feet-inches-eighths values".into(),
            });
        }
    }
    let num = |v: Value| match v {
        Value::Decimal(d) | Value::Inches(d) => Some(d * scale),
        Value::Missing => None,
    };
    let mut budget = text::PointBudget::new(opts.limits.max_points);
    let mut curves = Vec::new();
    // Lines in the order of the heights block; widths-only lines are an error.
    lines.sort_by_key(|l| {
        (
            l.heights.is_none(),
            l.heights.as_ref().map(|h| h.0).unwrap_or(l.first_line),
        )
    });
    for (ci, l) in lines.iter().enumerate() {
        let Some((h_line, h)) = &l.heights else {
            return Err(Located::syntax(
                l.first_line,
                format!(
                    "line '{}' has widths but no heights; add its row to the heights block",
                    l.name
                ),
            ));
        };
        if l.widths.is_none() {
            warnings.push(Warning {
                at: Location::Line(*h_line),
                message: format!(
                    "line '{}' has no widths: it is taken to lie on the centreline (y = 0)",
                    l.name
                ),
            });
        }
        let mut rc = RawCurve::new(l.name.clone(), Location::Line(*h_line));
        rc.closed = Some(false);
        rc.provenance = Provenance::Design;
        for (s, sv) in st.iter().enumerate() {
            let Some(x) = num(*sv) else {
                continue;
            };
            let Some(z) = h.get(s).copied().and_then(num) else {
                continue;
            };
            let y = match &l.widths {
                None => Some(0.0),
                Some((_, w)) => w.get(s).copied().and_then(num),
            };
            let Some(y) = y else {
                continue;
            };
            budget.take(1, || Location::Line(*h_line))?;
            rc.points.push(Point3::new(x, y, if down { -z } else { z }));
            rc.lines.push(*h_line);
        }
        if rc.points.is_empty() {
            return Err(Located::new(
                Location::Curve {
                    index: ci,
                    name: l.name.clone(),
                    point: None,
                    line: Some(*h_line),
                },
                ErrorKind::TooFewPoints { distinct: 0 },
            ));
        }
        curves.push(rc);
    }
    if st.iter().all(|v| *v == Value::Missing) {
        return Err(Located::syntax(st_line, "the station-position row has no values"));
    }
    Ok(RawSet {
        name: None,
        unit,
        curves,
        warnings,
        order: Some("order of the lines in the heights block".into()),
    })
}

/// `1/N scale` in a comment gives `N`.
fn scale_phrase(lower: &str) -> Option<f64> {
    let i = lower.find("1/")?;
    let rest = &lower[i + 2..];
    let digits: String = rest.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    let after = rest[digits.len()..].trim_start();
    if !after.starts_with("scale") {
        return None;
    }
    digits.parse::<f64>().ok().filter(|s| *s > 0.0 && s.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feet_inches_eighths() {
        assert_eq!(value("1-7-4", Location::File).unwrap(), Value::Inches(19.5));
        assert_eq!(value("x", Location::File).unwrap(), Value::Missing);
        assert_eq!(value("2.5", Location::File).unwrap(), Value::Decimal(2.5));
        assert!(value("1-13-0", Location::File).is_err());
        assert!(value("a-b-c", Location::File).is_err());
    }

    #[test]
    fn small_table() {
        let t = "# flatloft: heights=down\naxis,name,a,b,c\nlength,station,0,1,2\nheights,sheer,0-1-0,0-1-0,0-1-0\n,keel,0-2-0,0-2-4,x\nwidths,sheer,0-3-0,0-4-0,0-3-0\n";
        let r = read(t.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(r.unit, Some(LengthUnit::In));
        assert_eq!(r.curves.len(), 2);
        assert_eq!(r.curves[0].points[1], Point3::new(1.0, 4.0, -1.0));
        assert_eq!(r.curves[1].points.len(), 2);
        assert_eq!(r.curves[1].points[1], Point3::new(1.0, 0.0, -2.5));
        assert!(r.warnings.iter().any(|w| w.message.contains("centreline")));
    }

    #[test]
    fn scale_phrases() {
        assert_eq!(scale_phrase("# measurements taken at 1/8 scale"), Some(8.0));
        assert_eq!(scale_phrase("# mm measured at 1/16 scale (250 mm = 4 m)"), Some(16.0));
        assert_eq!(scale_phrase("# 1/2 inch"), None);
    }
}
