//! pattern.svg: sized in mm with a matching viewBox, every piece drawn once with its outline
//! closed, every point on the sheet, deterministic (rendering: see exports.rs).

use flatloft::geom::Point2;

fn pattern(file: &str) -> String {
    let out = crate::common::process_example(file);
    let (_, svg) = out
        .files
        .iter()
        .find(|(n, _)| n == "pattern.svg")
        .expect("pattern.svg written");
    String::from_utf8(svg.clone()).unwrap()
}

fn attr<'a>(svg: &'a str, name: &str) -> &'a str {
    let i = svg.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    &svg[i..i + svg[i..].find('"').unwrap()]
}

#[test]
fn svg_is_sized_in_mm_and_draws_each_piece() {
    let svg = pattern("skiff_offsets.csv");
    let (w, h) = (attr(&svg, "width"), attr(&svg, "height"));
    assert!(w.ends_with("mm") && h.ends_with("mm"));
    let vb = attr(&svg, "viewBox");
    assert_eq!(vb, format!("0 0 {} {}", &w[..w.len() - 2], &h[..h.len() - 2]));
    assert_eq!(svg.matches("<polygon ").count(), 2, "two pieces between three lines");
    assert!(
        svg.contains(r##"stroke="#ff0000""##) && svg.contains("<polyline "),
        "cut outlines and match marks"
    );
    assert!(!svg.contains("fill=\"#"), "no fills");
    // every point lies on the sheet
    let (wv, hv): (f64, f64) = (w[..w.len() - 2].parse().unwrap(), h[..h.len() - 2].parse().unwrap());
    for chunk in svg.split("points=\"").skip(1) {
        for xy in chunk[..chunk.find('"').unwrap()].split(' ') {
            let (x, y) = xy.split_once(',').unwrap();
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!(
                (0.0..=wv).contains(&x) && (0.0..=hv).contains(&y),
                "{x},{y} outside {wv}x{hv}"
            );
        }
    }
    assert_eq!(svg, pattern("skiff_offsets.csv"), "byte-identical on a second run");
}

/// The pieces of an example: skinned, tessellated at the default tolerance and flattened.
fn pieces_of(ex: &str) -> Vec<flatloft::flatten::StripPiece> {
    let bytes = std::fs::read(crate::common::root().join("watch/examples").join(ex)).unwrap();
    let parsed = crate::common::read_bytes(ex, &bytes, &Default::default()).unwrap();
    let skinned = flatloft::skin::skin(&parsed.set, &Default::default()).unwrap();
    let opts = flatloft::skin::SkinOptions::default();
    let steps = flatloft::skin::choose_steps(
        &skinned.lattice,
        &skinned.chosen,
        opts.mesh_tolerance.at_size(skinned.size),
        opts.max_mesh_steps,
    );
    let mesh = flatloft::skin::tessellate(&skinned.lattice, &skinned.chosen, steps);
    flatloft::flatten::flatten_strips(&mesh, &Default::default()).unwrap()
}

/// The station and waterline lines a plate is marked with lie on their planes: every point,
/// mapped back onto the 3D piece through the flat triangle it lies on, has the level's x (or
/// z); and each line keeps its 3D length to within the piece's largest principal strain.
/// The shipyard profile draws them inside the piece, and lists them in PARTDATA (exports.rs).
#[test]
fn station_and_waterline_lines_lie_on_their_planes() {
    use flatloft::export::{self, Profile};
    for ex in ["skiff_offsets.csv", "wigley_stations.csv"] {
        let pieces = pieces_of(ex);
        let mut lines = 0;
        for p in &pieces {
            let (uv, pos) = (&p.flat.uv, &p.mesh.positions);
            // the 3D point under a 2D point of the piece, by barycentric coordinates in the flat
            // triangle that holds it best
            let lift = |q: Point2| {
                let mut best = (f64::NEG_INFINITY, flatloft::geom::Point3::ORIGIN);
                for f in &p.mesh.faces {
                    let [a, b, c] = f.map(|v| uv[v as usize]);
                    let d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
                    let l1 = ((b.x() - q.x()) * (c.y() - q.y()) - (c.x() - q.x()) * (b.y() - q.y())) / d;
                    let l2 = ((c.x() - q.x()) * (a.y() - q.y()) - (a.x() - q.x()) * (c.y() - q.y())) / d;
                    let l3 = 1.0 - l1 - l2;
                    let worst = l1.min(l2).min(l3);
                    if worst > best.0 {
                        let [pa, pb, pc] = f.map(|v| pos[v as usize].to_vec());
                        best = (worst, flatloft::geom::Point3(pa * l1 + pb * l2 + pc * l3));
                    }
                }
                assert!(best.0 > -1e-6, "{ex}: a section point off the piece");
                best.1
            };
            for (axis, spacing) in [(0, 300.0), (2, 100.0)] {
                for s in p.sections(axis, spacing).unwrap() {
                    lines += 1;
                    let pts: Vec<flatloft::geom::Point3> = s.points.iter().map(|&q| lift(q)).collect();
                    for x in &pts {
                        let v = x.to_array()[axis];
                        assert!(
                            (v - s.level).abs() < 1e-6 * spacing,
                            "{ex}: {v} on the plane {}",
                            s.level
                        );
                    }
                    let l3: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
                    let l2: f64 = s.points.windows(2).map(|w| w[1].distance(w[0])).sum();
                    // a line across a triangle stretches within its principal strains
                    let strain = p.flat.distortion.principal_max.max(p.flat.distortion.max_abs);
                    assert!(
                        (l2 - l3).abs() <= (strain + 1e-9) * l3 + 1e-9,
                        "{ex} piece-{}: {l2} flat vs {l3} on the surface (max strain {strain})",
                        p.strip
                    );
                }
            }
        }
        assert!(lines > 10, "{ex}: {lines} lines");
        // the plate sheet carries them, moved with their piece, clear of the edge by the
        // marking gap: every point drawn lies on its plane's line and the gap inside
        let plate = Profile::built_in("shipyard-plate").unwrap();
        let gap = plate.mark_gap_mm;
        let sh = export::build_sheet(&pieces, &[], &plate).unwrap();
        let mut drawn = 0;
        for (d, p) in sh.pieces.iter().zip(&pieces) {
            let own: Vec<_> = [(0, plate.station_spacing_mm), (2, plate.waterline_spacing_mm)]
                .into_iter()
                .flat_map(|(axis, sp)| p.sections(axis, sp).unwrap())
                .collect();
            for l in &d.sections {
                let on: Vec<Vec<Point2>> = own
                    .iter()
                    .filter(|o| o.level == l.level)
                    .map(|o| o.points.iter().map(|&q| d.placement.map(q)).collect())
                    .collect();
                assert!(!on.is_empty(), "{ex} {}: level {}", d.id(), l.level);
                for &q in &l.points {
                    assert!(
                        crate::common::distance_to_polygon(q, &d.outline) >= gap - 1e-6,
                        "{ex} {}",
                        d.id()
                    );
                    let off = on
                        .iter()
                        .flat_map(|line| {
                            line.windows(2)
                                .map(|w| crate::common::distance_to_polygon(q, &[w[0], w[1]]))
                        })
                        .fold(f64::INFINITY, f64::min);
                    assert!(off < 1e-6, "{ex} {}: {q:?} {off} off its line", d.id());
                }
                drawn += 1;
            }
        }
        assert!(drawn > 5, "{ex}: {drawn} lines drawn");
    }
}

/// On every example and every profile: no two pieces overlap and none leaves the sheet; every
/// notch starts on the cut line and runs inward, no deeper than the seam allowance; the grain
/// line, every text's glyph box and every stroke lie inside the part (exact polygon tests),
/// with non-zero size; and the id is the one every file uses.
#[test]
fn every_marking_lies_inside_its_part_on_every_profile() {
    use crate::common::{distance_to_polygon, inside, polyline_inside};
    use flatloft::export::{self, Profile};
    for ex in [
        "wigley_stations.csv",
        "cone_ellipses.json",
        "skiff_offsets.csv",
        "duct.obj",
        "oblique_cylinder.csv",
        "wigley_hull.dxf",
    ] {
        let pieces = pieces_of(ex);
        for profile in Profile::all_built_in() {
            let s = export::build_sheet(&pieces, &[], &profile).unwrap();
            let what = |a: &export::PieceDrawing| format!("{ex} {} {}", profile.name, a.id());
            assert!(s.warnings.is_empty(), "{ex} {}: {:?}", profile.name, s.warnings);
            for (i, a) in s.pieces.iter().enumerate() {
                assert_eq!(a.id().to_string(), format!("P{}", a.strip));
                for p in &a.cut {
                    assert!(
                        p.x() >= 0.0 && p.x() <= s.width && p.y() >= 0.0 && p.y() <= s.height,
                        "{}",
                        what(a)
                    );
                }
                for b in s.pieces.iter().skip(i + 1) {
                    assert!(
                        a.cut.iter().all(|p| !inside(*p, &b.cut)) && b.cut.iter().all(|p| !inside(*p, &a.cut)),
                        "{}: overlaps {}",
                        what(a),
                        b.id()
                    );
                }
                let allowance = profile.seam_allowance_mm;
                for m in &a.marks {
                    assert!(
                        distance_to_polygon(m[0], &a.cut) <= 0.01,
                        "{}: notch {m:?} off the cut line",
                        what(a)
                    );
                    assert!(inside(m[1], &a.cut), "{}: notch {m:?} points outward", what(a));
                    let depth = m[1].distance(m[0]);
                    assert!(depth > 0.0, "{}", what(a));
                    if allowance > 0.0 {
                        assert!(depth <= allowance + 1e-9, "{}: notch {depth} mm deep", what(a));
                        assert!(!inside(m[1], &a.outline) || distance_to_polygon(m[1], &a.outline) < 1e-6);
                    }
                }
                let g = a.grain;
                assert!(g[1].distance(g[0]) > 0.0, "{}: grain", what(a));
                assert!(polyline_inside(&g, &a.outline), "{}: grain {g:?}", what(a));
                assert!(!a.texts.is_empty() && a.leader.is_none(), "{}", what(a));
                for t in a.texts.iter().chain(&a.section_labels) {
                    assert!(t.height > 0.0 && t.width() > 0.0, "{}: {t:?}", what(a));
                    assert!(t.height <= profile.text_height_mm + 1e-9);
                    let mut c = t.corners().to_vec();
                    c.push(c[0]);
                    assert!(
                        polyline_inside(&c, &a.outline),
                        "{}: text {:?} at {:?}",
                        what(a),
                        t.text,
                        t.at
                    );
                }
                for st in a.strokes() {
                    assert!(polyline_inside(&st, &a.outline), "{}: stroke", what(a));
                }
                let title = a.texts.iter().find(|t| t.stroked);
                match profile.format {
                    flatloft::export::Format::DxfAstm => {
                        assert_eq!(a.texts[0].text, format!("Piece Name: {}", a.id()));
                        assert!(title.is_none());
                    }
                    _ => assert_eq!(title.map(|t| t.text.clone()), Some(a.id().to_string())),
                }
            }
        }
    }
}

/// The strain map's picture reads in strip order: each piece's box starts no higher on the
/// sheet than the one before it, and on one row (the same top) it stands to its right.
#[test]
fn the_picture_lays_the_pieces_out_in_strip_order_from_the_top() {
    use flatloft::export::{self, Profile};
    let preview = Profile::built_in("laser-svg").unwrap();
    for ex in ["wigley_stations.csv", "duct.obj", "skiff_offsets.csv"] {
        let pieces = pieces_of(ex);
        let s = export::build_picture(&pieces, &preview).unwrap();
        for w in s.pieces.windows(2) {
            let (a, b) = (w[0].placement.bbox, w[1].placement.bbox);
            assert!(w[0].strip < w[1].strip, "{ex}");
            let same_row = (a[1].y() - b[1].y()).abs() < 1e-9 || (a[0].y() - b[0].y()).abs() < 1e-9;
            assert!(
                b[1].y() <= a[0].y() + 1e-9 || (same_row && b[0].x() >= a[1].x()),
                "{ex}: {} at {b:?} is not after {} at {a:?}",
                w[1].id(),
                w[0].id()
            );
        }
    }
}

/// A sheet narrower than the pieces: each piece is split into parts that fit, which put back
/// together are the piece (area to 1e-9), keep the spacing on the sheet, carry ids that name
/// their piece, and get butt-seam marks at the same places along each split on both sides.
#[test]
fn pieces_wider_than_the_sheet_are_split_into_parts_that_fit() {
    use flatloft::export::{self, Profile};
    for (ex, width) in [
        ("cone_ellipses.json", 500.0),
        ("wigley_stations.csv", 300.0),
        ("duct.obj", 200.0),
    ] {
        let pieces = pieces_of(ex);
        for base in ["laser-svg", "garment-astm", "plotter-hpgl"] {
            let mut profile = Profile::built_in(base).unwrap();
            profile.sheet_width_mm = width;
            let whole = export::build_sheet(&pieces, &[], &Profile::built_in(base).unwrap()).unwrap();
            let s = export::build_sheet(&pieces, &[], &profile).unwrap();
            let what = format!("{ex} {base} at {width} mm");
            assert!(!s.splits.is_empty(), "{what}: nothing split");
            assert!(s.warnings.is_empty(), "{what}: {:?}", s.warnings);
            let room = width - 2.0 * profile.spacing_mm;
            for split in &s.splits {
                assert!(split.across_mm > room, "{what}");
                let parts: Vec<&export::PieceDrawing> =
                    s.pieces.iter().filter(|d| split.parts.contains(&d.id())).collect();
                assert_eq!(parts.len(), split.parts.len(), "{what}");
                for (k, p) in parts.iter().enumerate() {
                    let letter = char::from(b'a' + k as u8);
                    assert_eq!(p.id().to_string(), format!("{}-{letter}", split.piece), "{what}");
                    assert!(p.placement.fits, "{what}: {} fits", p.id());
                    let (lo, hi) = p.cut.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| {
                        (lo.min(q.x()), hi.max(q.x()))
                    });
                    assert!(
                        lo >= profile.spacing_mm - 1e-3 && hi <= width - profile.spacing_mm + 1e-3,
                        "{what}: {} at {lo}..{hi}",
                        p.id()
                    );
                }
                // the parts are the piece: their areas add up to its area
                let piece = whole.pieces.iter().find(|d| d.id() == split.piece).unwrap();
                let area: f64 = parts.iter().map(|p| export::signed_area(&p.outline).abs()).sum();
                let want = export::signed_area(&piece.outline).abs();
                assert!((area - want).abs() <= 1e-9 * want, "{what}: {area} against {want}");
                // each split line's marks, measured along the line on the flat piece's plane,
                // are the same on both sides of it
                // back to the piece's own plane: the inverse of a placement
                let back = |d: &export::PieceDrawing, q: flatloft::geom::Point2| {
                    let r = (q - d.placement.offset).to_vec();
                    let (sn, cs) = (-d.placement.angle).sin_cos();
                    flatloft::geom::Point2::new(cs * r.x - sn * r.y, sn * r.x + cs * r.y)
                };
                // the piece's own notches, which its parts keep
                let own: Vec<flatloft::geom::Point2> = piece.marks.iter().map(|m| back(piece, m[0])).collect();
                for line in &split.lines {
                    let (a, b) = (line[0], line[1]);
                    let dir = (b - a).normalize();
                    let normal = dir.perp();
                    let mut sides: [Vec<i64>; 2] = [Vec::new(), Vec::new()];
                    for p in &parts {
                        for m in &p.marks {
                            let (m0, m1) = (back(p, m[0]), back(p, m[1]));
                            if own.iter().any(|o| o.distance(m0) < 1e-6) {
                                continue;
                            }
                            let off = ((m0 - a).dot(normal), (m1 - a).dot(normal));
                            // a butt-seam mark runs across the line's normal, from outside it
                            if (m0 - m1).normalize().dot(normal).abs() > 0.999
                                && off.0.abs() <= profile.seam_allowance_mm + 1e-6
                            {
                                let side = usize::from(off.0 > off.1);
                                sides[side].push(((m0 - a).dot(dir) * 1000.0).round() as i64);
                            }
                        }
                    }
                    sides[0].sort();
                    sides[1].sort();
                    assert!(!sides[0].is_empty(), "{what}: marks along the split");
                    assert_eq!(sides[0], sides[1], "{what}: the marks match across the split");
                }
            }
        }
    }
}
