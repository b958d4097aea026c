//! DXF drawings: one curve per 3D POLYLINE, 2D POLYLINE, LWPOLYLINE (with elevation and
//! extrusion direction), SPLINE, and per chain of LINEs joined end to end.
//!
//! - SPLINEs with control points are evaluated exactly (de Boor, [`crate::geom::BSpline`]) and
//!   sampled within `ReadOptions::curve_tolerance`; the exact spline is kept on the curve.
//!   Fit-point-only splines become polylines through their fit points.
//! - Bulges (arc segments) are sampled within the same tolerance.
//! - 2D entities are mapped from their object coordinate system to world coordinates by the
//!   DXF arbitrary-axis algorithm (AutoCAD DXF Reference, "Arbitrary Axis Algorithm").
//! - Order: by the numeric suffix of the layer name when every curve's layer has a distinct
//!   one (`STATION_07`), else by position of the curve's centroid along the axis of greatest
//!   spread. The order used is reported.
//! - `ReadOptions::layers` selects layers; `$INSUNITS` gives the unit.
//!
//! Parsing is done by the `dxf` crate (ixmilia dxf-rs).

use std::collections::BTreeMap;

use dxf::entities::{Entity, EntityType};

use super::{ErrorKind, Located, Location, RawCurve, RawSet, ReadOptions, ReadResult, Warning, text};
use crate::geom::{Aabb3, BSpline, LengthUnit, Point3, SplineCurve, Vec3};

/// Most samples per bulge arc or spline span refinement depth (2^12 pieces).
const MAX_DEPTH: u32 = 12;

fn entity_at(e: &Entity, kind: &str, index: usize) -> Location {
    Location::Entity {
        kind: kind.into(),
        handle: e.common.handle.0,
        index,
    }
}

/// World axes of an object coordinate system with normal `n` (arbitrary-axis algorithm).
fn ocs_axes(n: Vec3) -> Option<(Vec3, Vec3, Vec3)> {
    let n = n.try_normalize()?;
    let ax = if n.x.abs() < 1.0 / 64.0 && n.y.abs() < 1.0 / 64.0 {
        Vec3::Y.cross(n)
    } else {
        Vec3::Z.cross(n)
    }
    .normalize();
    let ay = n.cross(ax).normalize();
    Some((ax, ay, n))
}

/// Points of a 2D vertex list with bulges, in OCS (x, y), sampled within `tol`; `Err(n)`
/// as soon as more than `room` points would be made (`n`: the points the arcs ask for so
/// far), so that a drawing of many tight arcs is refused before its points are made.
fn bulged(verts: &[(f64, f64, f64)], closed: bool, tol: f64, room: usize) -> Result<Vec<(f64, f64)>, usize> {
    let n = verts.len();
    if n > room {
        return Err(n);
    }
    let mut out = Vec::with_capacity(n);
    let segs = if closed { n } else { n.saturating_sub(1) };
    if n == 0 {
        return Ok(out);
    }
    out.push((verts[0].0, verts[0].1));
    for i in 0..segs {
        let (x0, y0, b) = verts[i];
        let (x1, y1, _) = verts[(i + 1) % n];
        if b != 0.0 && b.is_finite() {
            let theta = 4.0 * b.atan(); // signed included angle, CCW positive
            let (cx, cy) = (x1 - x0, y1 - y0);
            let c = (cx * cx + cy * cy).sqrt();
            if c > 0.0 {
                let r = c / (2.0 * (theta / 2.0).sin().abs());
                let (mx, my) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                let d = (c / 2.0) / (theta / 2.0).tan();
                let (nx, ny) = (-cy / c, cx / c);
                let (ox, oy) = (mx + nx * d, my + ny * d);
                let a0 = (y0 - oy).atan2(x0 - ox);
                let phi_max = if tol < r {
                    2.0 * (1.0 - tol / r).acos()
                } else {
                    std::f64::consts::PI / 2.0
                };
                let k = ((theta.abs() / phi_max.max(1e-6)).ceil() as usize).clamp(1, 1 << MAX_DEPTH);
                // this arc's points, and one for every vertex still to come
                let asked = out.len() + k + (segs - i);
                if asked > room {
                    return Err(asked);
                }
                for s in 1..k {
                    let a = a0 + theta * s as f64 / k as f64;
                    out.push((ox + r * a.cos(), oy + r * a.sin()));
                }
            }
        }
        if i + 1 < n || !closed {
            out.push((x1, y1));
        }
    }
    Ok(out)
}

struct Found {
    layer: String,
    curve: RawCurve,
}

/// Read a DXF drawing.
pub(super) fn read(bytes: &[u8], opts: &ReadOptions) -> ReadResult<RawSet> {
    let drawing = load(bytes)?;
    let unit = unit_of(&drawing);
    let wanted = |layer: &str| opts.layers.is_empty() || opts.layers.iter().any(|l| l.eq_ignore_ascii_case(layer));
    let tol = opts.curve_tolerance;
    let mut found: Vec<Found> = Vec::new();
    let mut lines: BTreeMap<String, Vec<(usize, u64, Point3, Point3)>> = BTreeMap::new();
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let mut layers_seen: Vec<String> = Vec::new();
    let mut warnings = Vec::new();
    let mut budget = text::PointBudget::new(opts.limits.max_points);
    for (index, e) in drawing.entities().enumerate() {
        let layer = e.common.layer.clone();
        if !layers_seen.contains(&layer) {
            layers_seen.push(layer.clone());
        }
        if !wanted(&layer) {
            continue;
        }
        let p3 = |p: &dxf::Point| Point3::new(p.x, p.y, p.z);
        // sampled arcs and splines count against the budget as they are made
        let (room, spent) = (budget.remaining(), budget.clone());
        let mut push = |kind: &str, pts: Vec<Point3>, closed: bool, spline: Option<SplineCurve>| -> ReadResult<()> {
            let at = entity_at(e, kind, index);
            budget.take(pts.len(), || at.clone())?;
            if let Some(i) = pts.iter().position(|p| !p.is_finite()) {
                return Err(Located::new(
                    at,
                    ErrorKind::NonFinite(format!("{:?} (vertex {i})", pts[i].to_array())),
                ));
            }
            let name = if e.common.handle.0 != 0 {
                format!("{layer} {kind} {:X}", e.common.handle.0)
            } else {
                format!("{layer} {kind} {index}")
            };
            let mut rc = RawCurve::new(name, at);
            rc.closed = Some(closed);
            rc.points = pts;
            rc.spline = spline;
            found.push(Found {
                layer: layer.clone(),
                curve: rc,
            });
            Ok(())
        };
        match &e.specific {
            EntityType::Polyline(p) => {
                if p.is_polyface_mesh() || p.is_3d_polygon_mesh() {
                    *skipped.entry("POLYLINE mesh".into()).or_default() += 1;
                    continue;
                }
                let pts = if p.is_3d_polyline() {
                    p.vertices().map(|v| p3(&v.location)).collect()
                } else {
                    let v: Vec<_> = p.vertices().map(|v| (v.location.x, v.location.y, v.bulge)).collect();
                    let at = entity_at(e, "POLYLINE", index);
                    planar(&at, &p.normal, p.location.z, &v, p.is_closed(), tol, (room, &spent))?
                };
                push("POLYLINE", pts, p.is_closed(), None)?;
            }
            EntityType::LwPolyline(p) => {
                let v: Vec<_> = p.vertices.iter().map(|v| (v.x, v.y, v.bulge)).collect();
                let at = entity_at(e, "LWPOLYLINE", index);
                let (normal, elevation) = (&p.extrusion_direction, e.common.elevation);
                let pts = planar(&at, normal, elevation, &v, p.is_closed(), tol, (room, &spent))?;
                push("LWPOLYLINE", pts, p.is_closed(), None)?;
            }
            EntityType::Spline(sp) => {
                let at = entity_at(e, "SPLINE", index);
                let (pts, closed, spline) = spline_points(sp, &at, tol, (room, &spent))?;
                push("SPLINE", pts, closed, spline)?;
            }
            EntityType::Line(l) => {
                lines
                    .entry(layer.clone())
                    .or_default()
                    .push((index, e.common.handle.0, p3(&l.p1), p3(&l.p2)));
            }
            other => {
                let name = format!("{other:?}");
                let kind = name.split('(').next().unwrap_or("entity").to_ascii_uppercase();
                *skipped.entry(kind).or_default() += 1;
            }
        }
    }
    found.extend(line_chains(lines, &mut budget)?);
    let skipped_list = skipped
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect::<Vec<_>>()
        .join(", ");
    if !skipped.is_empty() {
        warnings.push(Warning {
            at: Location::File,
            message: format!("ignored entities that are not curves flatloft reads: {skipped_list}"),
        });
    }
    if found.is_empty() {
        return Err(nothing_found(opts, &layers_seen, &skipped_list));
    }
    let order = order_curves(&mut found);
    Ok(RawSet {
        name: None,
        unit,
        curves: found.into_iter().map(|f| f.curve).collect(),
        warnings,
        order: Some(order),
    })
}

/// The drawing in `bytes`, the dxf crate fenced against panics.
fn load(bytes: &[u8]) -> ReadResult<dxf::Drawing> {
    let mut cursor = std::io::Cursor::new(bytes);
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dxf::Drawing::load(&mut cursor)))
        .map_err(|_| {
            Located::new(
                Location::File,
                ErrorKind::Syntax(
                    "the DXF parser failed on this file; it is not a readable ASCII or binary DXF".into(),
                ),
            )
        })?
        .map_err(|e| Located::new(Location::File, ErrorKind::Syntax(format!("not a readable DXF: {e}"))))
}

/// The drawing's unit (`$INSUNITS`), when it is a length flatloft knows.
fn unit_of(drawing: &dxf::Drawing) -> Option<LengthUnit> {
    match drawing.header.default_drawing_units {
        dxf::enums::Units::Millimeters => Some(LengthUnit::Mm),
        dxf::enums::Units::Centimeters => Some(LengthUnit::Cm),
        dxf::enums::Units::Meters => Some(LengthUnit::M),
        dxf::enums::Units::Inches => Some(LengthUnit::In),
        dxf::enums::Units::Feet => Some(LengthUnit::Ft),
        _ => None,
    }
}

/// One curve per chain of LINE entities that meet end to end, per layer.
fn line_chains(
    lines: BTreeMap<String, Vec<(usize, u64, Point3, Point3)>>,
    budget: &mut text::PointBudget,
) -> ReadResult<Vec<Found>> {
    let mut found = Vec::new();
    for (layer, segs) in lines {
        for chain in chain_lines(&segs)? {
            let first = segs[chain.first_seg];
            let at = Location::Entity {
                kind: "LINE".into(),
                handle: first.1,
                index: first.0,
            };
            budget.take(chain.points.len(), || at.clone())?;
            let mut rc = RawCurve::new(format!("{layer} LINE chain from entity {}", first.0), at);
            rc.closed = Some(chain.closed);
            rc.points = chain.points;
            found.push(Found {
                layer: layer.clone(),
                curve: rc,
            });
        }
    }
    Ok(found)
}

/// The error of a drawing with no curve to read: on the layers asked for, or at all.
fn nothing_found(opts: &ReadOptions, layers_seen: &[String], skipped_list: &str) -> Located {
    let msg = if !opts.layers.is_empty() {
        format!(
            "no curves on layer(s) {}; the drawing has layers: {}",
            opts.layers.join(", "),
            layers_seen.join(", ")
        )
    } else {
        format!(
            "no POLYLINE, LWPOLYLINE, SPLINE or LINE entities in the drawing's entities section (found: {}; curves inside blocks are not read, explode them)",
            if skipped_list.is_empty() {
                "nothing"
            } else {
                skipped_list
            }
        )
    };
    Located::new(Location::File, ErrorKind::NothingSelected(msg))
}

/// The points of a SPLINE: sampled within `tol` from its control points (the B-spline kept
/// with the samples' parameters), or its fit points; closed when its ends meet. `budget`:
/// the points left, and the budget they are taken from.
fn spline_points(
    s: &dxf::entities::Spline,
    at: &Location,
    tol: f64,
    budget: (usize, &text::PointBudget),
) -> ReadResult<(Vec<Point3>, bool, Option<SplineCurve>)> {
    let (room, spent) = budget;
    let p3 = |p: &dxf::Point| Point3::new(p.x, p.y, p.z);
    if !s.control_points.is_empty() {
        let degree = usize::try_from(s.degree_of_curve).unwrap_or(0);
        let weights = if s.weight_values.is_empty() {
            vec![]
        } else {
            s.weight_values.clone()
        };
        let sp = BSpline::new(
            degree,
            s.knot_values.clone(),
            s.control_points.iter().map(p3).collect(),
            weights,
        )
        .map_err(|err| Located::new(at.clone(), ErrorKind::Syntax(format!("invalid spline: {err}"))))?;
        let (mut params, mut pts): (Vec<f64>, Vec<Point3>) = sp
            .sample(tol, MAX_DEPTH, room)
            .map_err(|n| spent.overdrawn(n, at.clone()))?
            .into_iter()
            .unzip();
        let closed = pts.len() > 3
            && pts
                .first()
                .zip(pts.last())
                .is_some_and(|(a, b)| a.distance(*b) <= tol * 1e-3);
        if closed {
            pts.pop();
            params.pop();
        }
        Ok((pts, closed, Some(SplineCurve { spline: sp, params })))
    } else if !s.fit_points.is_empty() {
        let mut pts: Vec<Point3> = s.fit_points.iter().map(p3).collect();
        let closed = s.is_closed() || (pts.len() > 3 && pts.first() == pts.last());
        if closed && pts.len() > 3 && pts.first() == pts.last() {
            pts.pop();
        }
        Ok((pts, closed, None))
    } else {
        Err(Located::new(
            at.clone(),
            ErrorKind::Syntax("a SPLINE with neither control points nor fit points".into()),
        ))
    }
}

/// The 3D points of a planar polyline's vertices `(x, y, bulge)` in its object coordinate
/// system (extrusion `normal`, at `elevation`), arcs sampled within `tol`.
fn planar(
    at: &Location,
    normal: &dxf::Vector,
    elevation: f64,
    v: &[(f64, f64, f64)],
    closed: bool,
    tol: f64,
    budget: (usize, &text::PointBudget),
) -> ReadResult<Vec<Point3>> {
    let (room, spent) = budget;
    let (ax, ay, az) = ocs_axes(Vec3::new(normal.x, normal.y, normal.z))
        .ok_or_else(|| Located::new(at.clone(), ErrorKind::Syntax("zero extrusion direction".into())))?;
    Ok(bulged(v, closed, tol, room)
        .map_err(|n| spent.overdrawn(n, at.clone()))?
        .into_iter()
        .map(|(x, y)| Point3(ax * x + ay * y + az * elevation))
        .collect())
}

/// The trailing number of a name (`STATION_07` → 7).
fn numeric_suffix(s: &str) -> Option<f64> {
    let t = s.trim_end();
    let digits_start = t
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_ascii_digit() || *c == '.')
        .last()
        .map(|(i, _)| i)?;
    t[digits_start..].trim_start_matches('.').parse().ok()
}

/// Sort curves into skinning order; returns how.
fn order_curves(found: &mut [Found]) -> String {
    let suffixes: Option<Vec<f64>> = found.iter().map(|f| numeric_suffix(&f.layer)).collect();
    if let Some(s) = &suffixes {
        let mut sorted = s.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        if sorted.len() == s.len() && found.len() > 1 {
            found.sort_by(|a, b| {
                numeric_suffix(&a.layer)
                    .unwrap_or(0.0)
                    .total_cmp(&numeric_suffix(&b.layer).unwrap_or(0.0))
            });
            return "by the numeric suffix of the layer name".into();
        }
    }
    let centroid = |f: &Found| {
        let n = f.curve.points.len().max(1) as f64;
        Point3(f.curve.points.iter().fold(Vec3::ZERO, |a, p| a + p.0) / n)
    };
    let mut bb = Aabb3::EMPTY;
    for f in found.iter() {
        bb.add(centroid(f));
    }
    let axis = bb.longest_axis();
    found.sort_by(|a, b| centroid(a).coord(axis).total_cmp(&centroid(b).coord(axis)));
    format!(
        "by the position of each curve's centroid along {} (the axis of greatest spread)",
        ["x", "y", "z"][axis]
    )
}

struct Chain {
    first_seg: usize,
    points: Vec<Point3>,
    closed: bool,
}

/// Join LINE segments whose end points coincide into chains. A point shared by more than two
/// segments is a branch, which no contour has.
fn chain_lines(segs: &[(usize, u64, Point3, Point3)]) -> ReadResult<Vec<Chain>> {
    let mut bb = Aabb3::EMPTY;
    for s in segs {
        bb.add(s.2);
        bb.add(s.3);
    }
    let tol = 1e-9 * bb.diagonal().max(1.0);
    // node ids by merging close end points (quantised grid, neighbours checked)
    let key = |p: Point3| -> (i64, i64, i64) {
        let q = |v: f64| (v / tol).round() as i64;
        (q(p.coord(0)), q(p.coord(1)), q(p.coord(2)))
    };
    let mut nodes: BTreeMap<(i64, i64, i64), usize> = BTreeMap::new();
    let mut node_of = |p: Point3| -> usize {
        let k = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(&id) = nodes.get(&(k.0 + dx, k.1 + dy, k.2 + dz)) {
                        return id;
                    }
                }
            }
        }
        let id = nodes.len();
        nodes.insert(k, id);
        id
    };
    let ends: Vec<(usize, usize)> = segs.iter().map(|s| (node_of(s.2), node_of(s.3))).collect();
    let n_nodes = ends.iter().map(|e| e.0.max(e.1) + 1).max().unwrap_or(0);
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n_nodes];
    for (i, &(a, b)) in ends.iter().enumerate() {
        if a == b {
            continue; // zero-length line
        }
        adj[a].push(i);
        adj[b].push(i);
    }
    if let Some(node) = adj.iter().position(|a| a.len() > 2) {
        let s = segs[adj[node][2]];
        return Err(Located::new(
            Location::Entity {
                kind: "LINE".into(),
                handle: s.1,
                index: s.0,
            },
            ErrorKind::Syntax(format!(
                "{} LINEs meet at one point; LINE chains must not branch",
                adj[node].len()
            )),
        ));
    }
    let mut used = vec![false; segs.len()];
    let mut chains = Vec::new();
    // open chains start at degree-1 nodes, then the remaining cycles
    let mut starts: Vec<usize> = (0..n_nodes).filter(|&n| adj[n].len() == 1).collect();
    starts.extend((0..n_nodes).filter(|&n| adj[n].len() == 2));
    for start in starts {
        let Some(&first) = adj[start].iter().find(|&&s| !used[s]) else {
            continue;
        };
        let mut pts = vec![if ends[first].0 == start {
            segs[first].2
        } else {
            segs[first].3
        }];
        let (mut node, mut seg) = (start, first);
        // the earliest LINE of the chain and whether the walk runs along it
        let mut earliest = (usize::MAX, true);
        loop {
            used[seg] = true;
            if segs[seg].0 < earliest.0 {
                earliest = (segs[seg].0, ends[seg].0 == node);
            }
            let next = if ends[seg].0 == node { ends[seg].1 } else { ends[seg].0 };
            let p = if ends[seg].0 == node { segs[seg].3 } else { segs[seg].2 };
            node = next;
            if node == start {
                break;
            }
            pts.push(p);
            match adj[node].iter().find(|&&s| !used[s]) {
                Some(&s) => seg = s,
                None => break,
            }
        }
        let closed = node == start;
        if !earliest.1 {
            // run the way the file's first LINE of this chain runs
            pts.reverse();
            if closed {
                pts.rotate_right(1);
            }
        }
        chains.push(Chain {
            first_seg: first,
            points: pts,
            closed,
        });
    }
    chains.sort_by_key(|c| segs[c.first_seg].0);
    Ok(chains)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arbitrary_axis_of_z_is_identity() {
        let (x, y, z) = ocs_axes(Vec3::Z).unwrap();
        assert_eq!((x, y, z), (Vec3::X, Vec3::Y, Vec3::Z));
    }

    #[test]
    fn bulge_half_circle() {
        // bulge 1 = 180° CCW arc from (0,0) to (2,0): passes below, through (1,-1)
        let pts = bulged(&[(0.0, 0.0, 1.0), (2.0, 0.0, 0.0)], false, 1e-4, 1 << 20).unwrap();
        assert!(pts.len() > 10);
        for (x, y) in &pts {
            assert!((((x - 1.0).powi(2) + y * y).sqrt() - 1.0).abs() < 1e-12);
            assert!(*y <= 1e-12);
        }
    }

    #[test]
    fn suffixes() {
        assert_eq!(numeric_suffix("STATION_07"), Some(7.0));
        assert_eq!(numeric_suffix("ST12"), Some(12.0));
        assert_eq!(numeric_suffix("POLY"), None);
    }
}
