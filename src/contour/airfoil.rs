//! Airfoil sections placed by a wing JSON: the tapered-wing loft case.
//!
//! ```json
//! {"name": "m6", "units": "m", "sections": [
//!   {"airfoil": "naca0012.dat", "chord": 0.8059, "le": [0, 0, 0]},
//!   {"naca": "0012", "chord": 0.4529, "le": [0.6907, 1.1963, 0], "twist_deg": 0, "dihedral_deg": 0}]}
//! ```
//!
//! Each section is a unit-chord airfoil, from a Selig or Lednicer `.dat` file (`airfoil`, read
//! through [`Includes`]) or generated from the NACA 4-digit formula (`naca`, with `points` per
//! surface, cosine spacing, `closed_te` for the closed-trailing-edge variant). It is scaled by
//! `chord`, twisted by `twist_deg` (nose up positive) about the spanwise axis through
//! `twist_axis` (fraction of chord, default 0 = leading edge), rolled by `dihedral_deg` about
//! the chord line, and moved to the leading-edge position `le`. Chord runs along +x, thickness
//! along +z, span along +y. Sections are skinned in the order listed. A section whose first and
//! last points coincide (closed trailing edge) is a closed curve; otherwise the trailing edge
//! is open and the curve is open.
//!
//! NACA 4-digit thickness and camber: NACA Report 460 (Jacobs, Ward, Pinkerton 1933);
//! yt = 5t(0.2969√x − 0.1260x − 0.3516x² + 0.2843x³ − 0.1015x⁴), thickness applied normal to
//! the camber line.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::{ErrorKind, Includes, Located, Location, Provenance, RawCurve, RawSet, ReadOptions, ReadResult, text};
use crate::geom::{LengthUnit, Point2, Point3, Vec3};

/// A unit-chord airfoil outline in Selig order (upper TE → LE → lower TE), in the x–z plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Airfoil {
    /// Name from the file's first line.
    pub name: String,
    /// (x, z) pairs.
    pub points: Vec<Point2>,
}

/// Parse a Selig or Lednicer `.dat` file.
pub(super) fn parse_dat(bytes: &[u8]) -> ReadResult<Airfoil> {
    let src = text::utf8(bytes)?;
    let mut name = String::new();
    let mut rows: Vec<(usize, [f64; 2])> = Vec::new();
    for (n, line) in text::numbered_lines(src) {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = t.split([' ', '\t', ',']).filter(|s| !s.is_empty()).collect();
        let nums: Option<Vec<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
        match nums {
            Some(v) if v.len() == 2 => {
                if !(v[0].is_finite() && v[1].is_finite()) {
                    return Err(Located::new(Location::Line(n), ErrorKind::NonFinite(t.to_string())));
                }
                rows.push((n, [v[0], v[1]]));
            }
            _ if rows.is_empty() && name.is_empty() => name = t.to_string(),
            _ => {
                return Err(Located::syntax(
                    n,
                    format!(
                        "'{}': expected two numbers 'x y' per line after the name line",
                        text::truncate(t, 40)
                    ),
                ));
            }
        }
    }
    if rows.is_empty() {
        return Err(Located::new(Location::File, ErrorKind::Empty));
    }
    // Lednicer: a count line "NU. NL." with values far above 1, then upper and lower LE→TE.
    let (first_line, first) = rows[0];
    let points = if first[0] > 1.5 && first[1] > 1.5 && first[0].fract() == 0.0 && first[1].fract() == 0.0 {
        let (nu, nl) = (first[0] as usize, first[1] as usize);
        let body: Vec<Point2> = rows[1..].iter().map(|r| Point2::from(r.1)).collect();
        if body.len() != nu + nl {
            return Err(Located::syntax(
                first_line,
                format!(
                    "Lednicer counts say {nu} upper + {nl} lower points, the file has {}",
                    body.len()
                ),
            ));
        }
        let mut pts: Vec<Point2> = body[..nu].iter().rev().copied().collect();
        let lower = &body[nu..];
        let skip = usize::from(lower.first() == pts.last());
        pts.extend_from_slice(&lower[skip..]);
        pts
    } else {
        rows.iter().map(|r| Point2::from(r.1)).collect()
    };
    if points.len() < 3 {
        return Err(Located::new(
            Location::File,
            ErrorKind::TooFewPoints { distinct: points.len() },
        ));
    }
    Ok(Airfoil { name, points })
}

/// A NACA 4-digit designation that names no airfoil.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum NacaError {
    /// Not all digits.
    #[error("digits only")]
    NotDigits,
    /// Not four digits, or points outside 3..=2000.
    #[error("'{digits}' with {points} points: need 4 digits and 3..2000 points")]
    Size {
        /// The designation.
        digits: String,
        /// The points asked for.
        points: usize,
    },
    /// No thickness, or camber without its position.
    #[error("'{0}': thickness must be positive, and camber needs a camber position")]
    Shape(String),
}

/// A NACA 4-digit airfoil (`digits` like "2412") with `n` points per surface (cosine spacing),
/// in Selig order. The closed trailing edge uses −0.1036x⁴.
pub fn naca4(digits: &str, n: usize, closed_te: bool) -> Result<Airfoil, NacaError> {
    let d: Vec<u32> = digits
        .chars()
        .map(|c| c.to_digit(10))
        .collect::<Option<_>>()
        .ok_or(NacaError::NotDigits)?;
    if d.len() != 4 || !(3..=2000).contains(&n) {
        return Err(NacaError::Size {
            digits: digits.into(),
            points: n,
        });
    }
    let m = d[0] as f64 / 100.0;
    let p = d[1] as f64 / 10.0;
    let t = (d[2] * 10 + d[3]) as f64 / 100.0;
    if t <= 0.0 || (m > 0.0 && p == 0.0) {
        return Err(NacaError::Shape(digits.into()));
    }
    let a4 = if closed_te { -0.1036 } else { -0.1015 };
    let surf = |x: f64| -> (Point2, Point2) {
        let yt = 5.0 * t * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) + a4 * x.powi(4));
        let (yc, dyc) = if m == 0.0 {
            (0.0, 0.0)
        } else if x < p {
            (m / (p * p) * (2.0 * p * x - x * x), 2.0 * m / (p * p) * (p - x))
        } else {
            (
                m / ((1.0 - p) * (1.0 - p)) * ((1.0 - 2.0 * p) + 2.0 * p * x - x * x),
                2.0 * m / ((1.0 - p) * (1.0 - p)) * (p - x),
            )
        };
        let th = dyc.atan();
        (
            Point2::new(x - yt * th.sin(), yc + yt * th.cos()),
            Point2::new(x + yt * th.sin(), yc - yt * th.cos()),
        )
    };
    let xs: Vec<f64> = (0..n)
        .map(|i| 0.5 * (1.0 - (std::f64::consts::PI * i as f64 / (n - 1) as f64).cos()))
        .collect();
    let mut pts: Vec<Point2> = xs.iter().rev().map(|&x| surf(x).0).collect();
    pts.extend(xs.iter().skip(1).map(|&x| surf(x).1));
    if closed_te {
        pts.pop(); // the lower TE equals the upper TE
    }
    Ok(Airfoil {
        name: format!("NACA {digits}"),
        points: pts,
    })
}

#[derive(Deserialize)]
struct WingDoc {
    name: Option<String>,
    units: Option<String>,
    sections: Vec<SectionDoc>,
    #[serde(flatten)]
    extra: BTreeMap<String, serde_json::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SectionDoc {
    name: Option<String>,
    airfoil: Option<String>,
    naca: Option<String>,
    points: Option<usize>,
    closed_te: Option<bool>,
    chord: f64,
    le: [f64; 3],
    #[serde(default)]
    twist_deg: f64,
    #[serde(default)]
    twist_axis: f64,
    #[serde(default)]
    dihedral_deg: f64,
}

/// Read a wing JSON and the airfoil files it names.
pub(super) fn read_wing(bytes: &[u8], opts: &ReadOptions, includes: &mut dyn Includes) -> ReadResult<RawSet> {
    let src = text::utf8(bytes)?;
    let doc: WingDoc = serde_json::from_str(src).map_err(|e| {
        Located::new(
            Location::LineCol(e.line(), e.column()),
            ErrorKind::Syntax(format!(
                "{e}; expected {{\"units\"?, \"sections\": [{{\"airfoil\": FILE | \"naca\": \"0012\", \"chord\", \"le\": [x,y,z], \"twist_deg\"?, \"twist_axis\"?, \"dihedral_deg\"?}}]}}"
            )),
        )
    })?;
    if let Some(k) = doc.extra.keys().find(|k| !k.starts_with('_')) {
        return Err(Located::new(
            Location::File,
            ErrorKind::Syntax(format!(
                "unknown key '{}'; accepted: name, units, sections",
                text::truncate(k, 30)
            )),
        ));
    }
    let unit = doc
        .units
        .as_deref()
        .map(|u| {
            u.parse::<LengthUnit>()
                .map_err(|_| Located::new(Location::File, ErrorKind::UnknownUnit(u.to_string())))
        })
        .transpose()?;
    let mut budget = text::PointBudget::new(opts.limits.max_points);
    let mut curves = Vec::new();
    for (i, s) in doc.sections.iter().enumerate() {
        let label = s.name.clone().unwrap_or_else(|| format!("section {i}"));
        let at = Location::Curve {
            index: i,
            name: label.clone(),
            point: None,
            line: None,
        };
        let bad = |msg: String| Located::new(at.clone(), ErrorKind::Syntax(msg));
        if !(s.chord.is_finite() && s.chord > 0.0) {
            return Err(bad(format!("chord {} must be a positive number", s.chord)));
        }
        if ![s.twist_deg, s.twist_axis, s.dihedral_deg]
            .iter()
            .chain(&s.le)
            .all(|v| v.is_finite())
        {
            return Err(Located::new(
                at.clone(),
                ErrorKind::NonFinite("a placement value".into()),
            ));
        }
        let foil = match (&s.airfoil, &s.naca) {
            (Some(file), None) => {
                let data = includes.load(file).map_err(|m| {
                    Located::new(
                        at.clone(),
                        ErrorKind::Include {
                            name: file.clone(),
                            message: m.to_string(),
                        },
                    )
                })?;
                parse_dat(&data).map_err(|e| {
                    Located::new(
                        at.clone(),
                        ErrorKind::Include {
                            name: file.clone(),
                            message: format!("{}: {}", e.at, e.kind),
                        },
                    )
                })?
            }
            (None, Some(d)) => {
                naca4(d, s.points.unwrap_or(61), s.closed_te.unwrap_or(false)).map_err(|e| bad(e.to_string()))?
            }
            _ => {
                return Err(bad(
                    "give exactly one of \"airfoil\" (a .dat file) or \"naca\" (4 digits)".into(),
                ));
            }
        };
        budget.take(foil.points.len(), || at.clone())?;
        let mut pts: Vec<Point2> = foil.points.clone();
        let closed = pts.len() > 3 && pts.first() == pts.last();
        if closed {
            pts.pop();
        }
        let (tw, dh) = (s.twist_deg.to_radians(), s.dihedral_deg.to_radians());
        let le = Vec3::from_array(s.le);
        let mut rc = RawCurve::new(label, at.clone());
        rc.closed = Some(closed);
        rc.provenance = Provenance::Design;
        rc.points = pts
            .iter()
            .map(|&q| {
                let (x, z) = (q.x(), q.y());
                // chord-scaled, about the twist pivot
                let (px, pz) = ((x - s.twist_axis) * s.chord, z * s.chord);
                let (tx, tz) = (px * tw.cos() + pz * tw.sin(), -px * tw.sin() + pz * tw.cos());
                let tx = tx + s.twist_axis * s.chord;
                // roll about the chord line (x axis) by the dihedral
                let local = Vec3::new(tx, -tz * dh.sin(), tz * dh.cos());
                Point3(le + local)
            })
            .collect();
        curves.push(rc);
    }
    Ok(RawSet {
        name: doc.name,
        unit,
        curves,
        warnings: Vec::new(),
        order: Some("order of the sections in the wing file".into()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naca0012_matches_formula_values() {
        let a = naca4("0012", 101, false).unwrap();
        assert_eq!(a.points.len(), 201);
        // open trailing edge half-thickness 0.00126 (data.md §2)
        assert!((a.points[0].y() - 0.00126).abs() < 1e-5);
        assert_eq!(a.points[100], Point2::ORIGIN);
        let c = naca4("0012", 101, true).unwrap();
        assert_eq!(c.points.len(), 200);
        assert!(c.points[0].y().abs() < 1e-12);
    }

    #[test]
    fn a_wing_s_clustered_points_are_design_and_all_kept() {
        // cosine spacing puts the points at the nose and the trailing edge far closer than 5 %
        // of the median spacing: a polyline of unknown provenance would have them merged
        let j = r#"{"units": "mm", "sections": [
            {"naca": "2412", "points": 200, "chord": 800, "le": [0, 0, 0]},
            {"naca": "2412", "points": 200, "chord": 450, "le": [300, 1200, 0]}]}"#;
        let parsed = crate::contour::read(
            j.as_bytes(),
            &crate::contour::Source::new("wing.json"),
            &crate::contour::ReadOptions::default(),
            &mut crate::contour::NoIncludes,
        )
        .unwrap();
        let foil = naca4("2412", 200, false).unwrap();
        for c in &parsed.set.curves {
            assert_eq!(c.provenance, Provenance::Design);
            assert_eq!(c.points.len(), foil.points.len(), "{}", c.name);
        }
        let spacing: Vec<f64> = foil.points.windows(2).map(|w| w[0].distance(w[1])).collect();
        let mut sorted = spacing.clone();
        sorted.sort_by(f64::total_cmp);
        assert!(spacing.iter().any(|&d| d < 0.05 * sorted[sorted.len() / 2]));
        assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
    }

    #[test]
    fn lednicer_is_converted_to_selig_order() {
        let led = "TEST\n3. 3.\n\n0 0\n0.5 0.05\n1 0\n\n0 0\n0.5 -0.05\n1 0\n";
        let a = parse_dat(led.as_bytes()).unwrap();
        let expected = [[1., 0.], [0.5, 0.05], [0., 0.], [0.5, -0.05], [1., 0.]].map(Point2::from);
        assert_eq!(a.points, expected);
    }
}
