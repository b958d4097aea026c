//! Point tables: one row per point, grouped by curve, in skinning order.
//!
//! - **CSV point lists** (`--format csv`): header `curve,x,y,z`, optionally a `closed` column
//!   (the same value on every row of a curve) and a `point` column (increasing within a curve).
//! - **Station tables** (`--format stations`): a `station` (or `level`, `section`, `frame`)
//!   column instead of `curve`, optionally `contour` for stations with several contours; with
//!   no `closed` column the closure is decided from the geometry (see `validate`).
//!
//! Coordinate columns may carry their unit as a suffix: `x_mm`, `y_cm`, `z (m)`, `x[in]`. A
//! `# flatloft: units=m` comment, or `--units`, gives the unit when the header does not.
//! Lines starting with `#` are comments.

use std::collections::{BTreeMap, HashMap};

use super::{ErrorKind, Located, Location, RawCurve, RawSet, ReadOptions, ReadResult, Warning, text};
use crate::geom::{LengthUnit, Point3, UnknownName};

/// Which flavour of point table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// `curve,x,y,z`.
    Points,
    /// `station,x,y,z` and named columns.
    Stations,
}

const POINTS_EXPECTED: &str = "curve,x,y,z (optional: closed, point; units as x_mm or x (mm))";
const STATIONS_EXPECTED: &str =
    "station (or level, section, frame),x,y,z (optional: contour, point, closed; units as x_mm)";

/// Split a coordinate column name into axis and unit: `x`, `x_mm`, `x (mm)`, `x[mm]`.
fn coord_column(name: &str) -> Option<(usize, Option<Result<LengthUnit, UnknownName>>)> {
    let n = name.trim().to_ascii_lowercase();
    let mut chars = n.chars();
    let axis = match chars.next()? {
        'x' => 0,
        'y' => 1,
        'z' => 2,
        _ => return None,
    };
    let rest = chars.as_str().trim();
    if rest.is_empty() {
        return Some((axis, None));
    }
    let unit = rest
        .strip_prefix('_')
        .or_else(|| rest.strip_prefix('(').and_then(|r| r.strip_suffix(')')))
        .or_else(|| rest.strip_prefix('[').and_then(|r| r.strip_suffix(']')))?;
    Some((axis, Some(unit.parse::<LengthUnit>())))
}

struct Columns {
    key: usize,
    key_name: String,
    contour: Option<usize>,
    point: Option<usize>,
    closed: Option<usize>,
    xyz: [usize; 3],
    unit: Option<LengthUnit>,
}

fn header(cells: &[String], kind: Kind, line: usize) -> ReadResult<Columns> {
    let (keys, expected): (&[&str], _) = match kind {
        Kind::Points => (&["curve", "name", "contour_name"], POINTS_EXPECTED),
        Kind::Stations => (&["station", "level", "section", "frame"], STATIONS_EXPECTED),
    };
    let lower: Vec<String> = cells.iter().map(|c| c.trim().to_ascii_lowercase()).collect();
    let find = |names: &[&str]| lower.iter().position(|c| names.contains(&c.as_str()));
    let key = find(keys).ok_or_else(|| {
        Located::new(
            Location::Line(line),
            ErrorKind::MissingColumn {
                name: keys[0].to_string(),
                expected,
            },
        )
    })?;
    let mut xyz = [usize::MAX; 3];
    let mut unit: Option<LengthUnit> = None;
    for (i, c) in cells.iter().enumerate() {
        let Some((axis, u)) = coord_column(c) else {
            continue;
        };
        if xyz[axis] != usize::MAX {
            continue; // first matching column wins (e.g. `x` before `x_raw`)
        }
        xyz[axis] = i;
        match u {
            None => {}
            Some(Err(bad)) => {
                return Err(Located::new(Location::Line(line), ErrorKind::UnknownUnit(bad.given)));
            }
            Some(Ok(u)) => match unit {
                Some(first) if first != u => {
                    return Err(Located::new(
                        Location::Line(line),
                        ErrorKind::MixedUnits { first, second: u },
                    ));
                }
                _ => unit = Some(u),
            },
        }
    }
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        if xyz[axis] == usize::MAX {
            return Err(Located::new(
                Location::Line(line),
                ErrorKind::MissingColumn {
                    name: name.to_string(),
                    expected,
                },
            ));
        }
    }
    Ok(Columns {
        key,
        key_name: lower[key].clone(),
        contour: if kind == Kind::Stations {
            find(&["contour"])
        } else {
            None
        },
        point: find(&["point", "index", "i"]),
        closed: find(&["closed"]),
        xyz,
        unit,
    })
}

/// The unit a `# flatloft: units=…` directive gives; other directives are ignored with a
/// warning.
fn directive_unit(src: &str, warnings: &mut Vec<Warning>) -> ReadResult<Option<LengthUnit>> {
    let mut unit = None;
    for (line, k, v) in text::directives(src) {
        match k.as_str() {
            "units" | "unit" => {
                unit = Some(
                    v.parse::<LengthUnit>()
                        .map_err(|_| Located::new(Location::Line(line), ErrorKind::UnknownUnit(v.clone())))?,
                )
            }
            other => warnings.push(Warning {
                at: Location::Line(line),
                message: format!("ignored directive '{other}' (point tables accept: units)"),
            }),
        }
    }
    Ok(unit)
}

/// The cell delimiter, told from the first line that is not a comment: a tab or a
/// semicolon where it has no comma, else a comma.
fn delimiter(src: &str) -> u8 {
    let first = src.lines().find(|l| !l.trim_start().starts_with('#'));
    let only = |d: char| first.is_some_and(|l| l.contains(d) && !l.contains(','));
    if only('\t') {
        b'\t'
    } else if only(';') {
        b';'
    } else {
        b','
    }
}

/// A `closed` cell's value (in column `col`, from 0, of line `line`).
fn closed_value(cell: &str, line: usize, col: usize) -> ReadResult<bool> {
    text::boolean(cell).ok_or_else(|| {
        Located::new(
            Location::LineCol(line, col + 1),
            ErrorKind::Syntax(format!(
                "'closed' is '{}'; accepted: true/false, yes/no, 1/0",
                text::truncate(cell, 20)
            )),
        )
    })
}

/// The curves of a point table as its rows are read.
struct Rows {
    kind: Kind,
    curves: Vec<RawCurve>,
    /// Each curve's key (its name, or section/contour) → its index.
    seen: HashMap<String, usize>,
    /// The section (station) of each curve, for a station given as several contours.
    sections: Vec<String>,
    /// Each curve's `closed` cell and the line it was first given on.
    closed_cell: Vec<Option<(bool, usize)>>,
    /// The last `point` cell of the current curve.
    last_point: Option<f64>,
    budget: text::PointBudget,
}

impl Rows {
    /// The row of `cells` on `line`, read by the columns `c`.
    fn add(&mut self, c: &Columns, cells: &[String], line: usize) -> ReadResult<()> {
        let kind = self.kind;
        let cell = |i: usize| cells.get(i).map(String::as_str).unwrap_or("");
        let need = [c.key, c.xyz[0], c.xyz[1], c.xyz[2]]
            .into_iter()
            .chain(c.contour)
            .max()
            .unwrap_or(0);
        if cells.len() <= need {
            return Err(Located::syntax(
                line,
                format!(
                    "{} cells, the header has at least {}; every row needs a value in each column",
                    cells.len(),
                    need + 1
                ),
            ));
        }
        let mut key = cell(c.key).to_string();
        if key.is_empty() {
            return Err(Located::syntax(line, format!("empty '{}' cell", c.key_name)));
        }
        let section = key.clone();
        if let Some(ci) = c.contour {
            key = format!("{key}/{}", cell(ci));
        }
        let mut xyz = [0.0; 3];
        for (axis, v) in xyz.iter_mut().enumerate() {
            let col = c.xyz[axis];
            *v = text::number(cell(col), Location::LineCol(line, col + 1))?;
        }
        let idx = match self.seen.get(&key) {
            Some(&i) if i + 1 == self.curves.len() => i,
            Some(&i) => {
                return Err(Located::syntax(
                    line,
                    format!(
                        "rows of {} '{key}' are not contiguous (it started at {}); group the rows by curve, in skinning order",
                        c.key_name, self.curves[i].origin
                    ),
                ));
            }
            None => {
                let name = match kind {
                    Kind::Points => key.clone(),
                    Kind::Stations => format!("{} {key}", c.key_name),
                };
                let mut rc = RawCurve::new(name, Location::Line(line));
                rc.closed = match kind {
                    Kind::Points => Some(false),
                    Kind::Stations => None,
                };
                self.seen.insert(key.clone(), self.curves.len());
                self.sections.push(section);
                self.curves.push(rc);
                self.closed_cell.push(None);
                self.last_point = None;
                self.curves.len() - 1
            }
        };
        if let Some(ci) = c.closed {
            let v = closed_value(cell(ci), line, ci)?;
            match self.closed_cell[idx] {
                Some((prev, first_line)) if prev != v => {
                    return Err(Located::syntax(
                        line,
                        format!(
                            "'closed' changes within curve '{key}' (it was {prev} on line {first_line}); it must be the same on every row of a curve"
                        ),
                    ));
                }
                Some(_) => {}
                None => {
                    self.closed_cell[idx] = Some((v, line));
                    self.curves[idx].closed = Some(v);
                }
            }
        }
        if let Some(pi) = c.point {
            let p = text::number(cell(pi), Location::LineCol(line, pi + 1))?;
            if self.last_point.is_some_and(|q| p <= q) {
                return Err(Located::syntax(
                    line,
                    format!("'point' {p} does not increase within '{key}'; list the points in order along the curve"),
                ));
            }
            self.last_point = Some(p);
        }
        self.budget.take(1, || Location::Line(line))?;
        self.curves[idx].points.push(Point3::new(xyz[0], xyz[1], xyz[2]));
        self.curves[idx].lines.push(line);
        Ok(())
    }
}

/// Read a point table.
pub(super) fn read(bytes: &[u8], opts: &ReadOptions, kind: Kind) -> ReadResult<RawSet> {
    let src = text::utf8(bytes)?;
    let mut warnings = Vec::new();
    let directive_unit = directive_unit(src, &mut warnings)?;
    let delimiter = delimiter(src);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .delimiter(delimiter)
        .trim(csv::Trim::All)
        .from_reader(src.as_bytes());
    let mut cols: Option<Columns> = None;
    let mut rows = Rows {
        kind,
        curves: Vec::new(),
        seen: HashMap::new(),
        sections: Vec::new(),
        closed_cell: Vec::new(),
        last_point: None,
        budget: text::PointBudget::new(opts.limits.max_points),
    };
    let mut record = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut record).map_err(|e| {
            let line = e.position().map(|p| p.line() as usize).unwrap_or(0);
            Located::new(Location::Line(line), ErrorKind::Syntax(format!("CSV: {e}")))
        })?;
        if !more {
            break;
        }
        let line = record.position().map(|p| p.line() as usize).unwrap_or(0);
        if record.iter().all(str::is_empty) {
            continue;
        }
        let cells: Vec<String> = record.iter().map(|s| s.to_string()).collect();
        match &cols {
            None => cols = Some(header(&cells, kind, line)?),
            Some(c) => rows.add(c, &cells, line)?,
        }
    }
    let Rows {
        mut curves, sections, ..
    } = rows;
    let Some(c) = cols else {
        return Err(Located::new(Location::File, ErrorKind::Empty));
    };
    if c.contour.is_some() {
        split_sections(&mut curves, &sections, &c.key_name, &mut warnings)?;
    }
    let unit = match (c.unit, directive_unit) {
        (Some(a), Some(b)) if a != b => {
            return Err(Located::new(
                Location::File,
                ErrorKind::MixedUnits { first: a, second: b },
            ));
        }
        (a, b) => a.or(b),
    };
    Ok(RawSet {
        name: None,
        unit,
        curves,
        warnings,
        order: None,
    })
}

/// A section (a station) given as several contours is a topology change — a bulbous bow and
/// its stem, a hull and its skeg — which one loft through one contour per section cannot
/// follow. At either end of the file the section is left out, with a warning (the loft ends
/// at the last section with one contour); in the middle it is an error naming it.
fn split_sections(
    curves: &mut Vec<RawCurve>,
    sections: &[String],
    key_name: &str,
    warnings: &mut Vec<Warning>,
) -> Result<(), Located> {
    // the curves of each section, in file order
    let mut of: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, s) in sections.iter().enumerate() {
        of.entry(s.as_str()).or_default().push(i);
    }
    let (Some(first), Some(last)) = (sections.first(), sections.last()) else {
        return Ok(());
    };
    let message = |s: &str, members: &[usize], what: &str| {
        let lines: Vec<String> = members.iter().map(|&j| curves[j].origin.to_string()).collect();
        format!(
            "{key_name} '{s}' has {} contours ({}): a section that splits into several contours cannot be lofted through; {what}",
            members.len(),
            lines.join(", ")
        )
    };
    let mut drop = vec![false; curves.len()];
    // in file order, so that the first split in the middle is the one named
    let mut split: Vec<(&str, &Vec<usize>)> = of.iter().filter(|(_, m)| m.len() > 1).map(|(s, m)| (*s, m)).collect();
    split.sort_by_key(|(_, m)| m[0]);
    for (s, members) in split {
        if s != first && s != last {
            let what = format!("split the file at {key_name} '{s}' and loft each part");
            return Err(Located::new(
                curves[members[0]].origin.clone(),
                ErrorKind::Syntax(message(s, members, &what)),
            ));
        }
        warnings.push(Warning {
            at: curves[members[0]].origin.clone(),
            message: message(s, members, "it was left out, and the loft ends at its neighbour"),
        });
        members.iter().for_each(|&j| drop[j] = true);
    }
    let mut k = 0;
    curves.retain(|_| {
        k += 1;
        !drop[k - 1]
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_points_with_units_and_closed() {
        let csv = "# demo\ncurve,x_cm,y_cm,z_cm,closed\nA,0,0,0,1\nA,1,0,0,1\nA,0,1,0,1\nB,0,0,1,yes\nB,1,0,1,yes\nB,0,1,1,yes\n";
        let r = read(csv.as_bytes(), &ReadOptions::default(), Kind::Points).unwrap();
        assert_eq!(r.unit, Some(LengthUnit::Cm));
        assert_eq!(r.curves.len(), 2);
        assert_eq!(r.curves[1].closed, Some(true));
        assert_eq!(r.curves[1].lines, vec![6, 7, 8]);
    }

    #[test]
    fn station_contours_become_curves() {
        let csv = "station,contour,x_m,y_m,z_m\n0,0,0,0,0\n0,0,0,1,1\n1,0,1,0,0\n1,0,1,1,1\n2,0,2,0,0\n2,0,2,1,1\n";
        let r = read(csv.as_bytes(), &ReadOptions::default(), Kind::Stations).unwrap();
        let names: Vec<_> = r.curves.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["station 0/0", "station 1/0", "station 2/0"]);
        assert_eq!(r.unit, Some(LengthUnit::M));
        assert!(r.warnings.is_empty());
    }

    /// A station split into two contours (DTC's bulb and stem) is left out at an end, with a
    /// warning naming it, and refused in the middle.
    #[test]
    fn a_station_with_two_contours_is_a_topology_change() {
        let end = "station,contour,x_m,y_m,z_m\n0,0,0,0,0\n0,0,0,1,1\n1,0,1,0,0\n1,0,1,1,1\n2,0,2,0,0\n2,0,2,1,1\n2,1,2,3,3\n2,1,2,4,4\n";
        let r = read(end.as_bytes(), &ReadOptions::default(), Kind::Stations).unwrap();
        let names: Vec<_> = r.curves.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["station 0/0", "station 1/0"]);
        assert_eq!(r.warnings.len(), 1);
        let w = r.warnings[0].to_string();
        assert!(
            w.contains("station '2' has 2 contours (line 6, line 8)") && w.contains("left out"),
            "{w}"
        );
        let middle = "station,contour,x_m,y_m,z_m\n0,0,0,0,0\n0,0,0,1,1\n1,0,1,0,0\n1,0,1,1,1\n1,1,1,3,3\n1,1,1,4,4\n2,0,2,0,0\n2,0,2,1,1\n";
        let e = read(middle.as_bytes(), &ReadOptions::default(), Kind::Stations).unwrap_err();
        assert_eq!(e.at, Location::Line(4));
        assert!(format!("{e:?}").contains("split the file at station '1'"), "{e:?}");
    }

    #[test]
    fn mixed_units_in_header() {
        let e = read(b"curve,x_mm,y_cm,z_mm\n", &ReadOptions::default(), Kind::Points).unwrap_err();
        assert!(matches!(e.kind, ErrorKind::MixedUnits { .. }));
    }
}
