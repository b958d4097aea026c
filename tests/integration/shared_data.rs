//! Every contour set in ../shared/data parses with the expected curve counts (skipped with a
//! notice when the folder is absent).

use flatloft::contour::{Format, ReadOptions};
use flatloft::geom::{LengthUnit, distance_to_segment};

use crate::common::{read_path, shared_data};

#[test]
fn shared_contour_sets_have_expected_counts() {
    let Some(d) = shared_data("shared_contour_sets_have_expected_counts") else {
        return;
    };
    let cases: &[(&str, Format, usize, bool)] = &[
        ("series60_cb060_stations.csv", Format::Stations, 21, false),
        ("wigley_hull_stations.csv", Format::Stations, 21, false),
        ("sport_dory_offsets.csv", Format::Offsets, 6, false),
        ("sport_dory_offsets_with_angles.csv", Format::Offsets, 6, false),
        ("bolger_cartopper_offsets.csv", Format::Offsets, 3, false),
        ("chapelle_chesapeake_sharpie_offsets.csv", Format::Offsets, 5, false),
        ("gokstad_ship_offsets.csv", Format::Offsets, 5, false),
        ("makehuman_torso_sections.csv", Format::Stations, 19, true),
        ("makehuman_torso_sections.obj", Format::Obj, 19, true),
        ("lopes_andrade_freeform_curves.csv", Format::PointsCsv, 3, false),
        // stations 0–20; station 21 has two contours (bulb and stem), left out with a warning
        ("dtc_container_ship_stations.csv", Format::Stations, 21, false),
    ];
    for (file, format, count, closed) in cases {
        let p = read_path(&d.join(file), &ReadOptions::default()).unwrap_or_else(|e| panic!("{file}: {e}"));
        if file.starts_with("dtc") {
            assert!(
                p.warnings
                    .iter()
                    .any(|w| w.message.contains("station '21' has 2 contours")),
                "{:?}",
                p.warnings
            );
        }
        assert_eq!(p.format, *format, "{file}");
        assert_eq!(p.set.curves.len(), *count, "{file}");
        assert_eq!(p.set.closed(), *closed, "{file}");
    }
}

#[test]
fn shared_tables_have_their_real_units_and_sizes() {
    let Some(d) = shared_data("shared_tables_have_their_real_units_and_sizes") else {
        return;
    };
    let s60 = read_path(&d.join("series60_cb060_stations.csv"), &ReadOptions::default()).unwrap();
    assert!(s60.set.curves.iter().all(|c| c.points.len() == 41));
    assert!((s60.set.bbox().size().x - 25500.0).abs() < 1e-6, "Lpp 25.5 m");
    // Car Topper: feet-inches-eighths (inches), heights measured down
    let ct = read_path(&d.join("bolger_cartopper_offsets.csv"), &ReadOptions::default()).unwrap();
    assert_eq!(ct.set.unit, LengthUnit::In);
    assert!(ct.set.bbox().max.coord(2) < 0.0, "heights measured down give z < 0");
    // Gokstad: mm at 1/16 scale: stations 0..1440 mm become 0..23.04 m
    let gk = read_path(&d.join("gokstad_ship_offsets.csv"), &ReadOptions::default()).unwrap();
    assert!((gk.set.bbox().size().x - 23040.0).abs() < 1e-6);
    // torso perimeters (data.md: about 103 cm at the hips, 83 cm under the armpit)
    let t = read_path(&d.join("makehuman_torso_sections.csv"), &ReadOptions::default()).unwrap();
    let last = t.set.curves.last().unwrap().length() / 10.0;
    assert!((last - 83.0).abs() < 1.5, "{last}");
}

#[test]
fn series60_dxf_layers_agree() {
    let Some(d) = shared_data("series60_dxf_layers_agree") else {
        return;
    };
    let path = d.join("series60_stations.dxf");
    let layer = |l: &str| read_path(&path, &ReadOptions::default().with_layers(vec![l.into()])).unwrap();
    let poly = layer("STATIONS_POLY");
    let spline = layer("STATIONS_SPLINE");
    assert_eq!(poly.set.curves.len(), 21);
    assert_eq!(spline.set.curves.len(), 21);
    // The fit points of each spline lie on the corresponding polyline (the fit tolerance of
    // splines through every 4th polyline point is 0; allow the file's 0.1 mm of rounding).
    for (p, s) in poly.set.curves.iter().zip(&spline.set.curves) {
        for q in &s.points {
            let d = p
                .points
                .windows(2)
                .map(|w| distance_to_segment(*q, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d < 0.1, "{} vs {}: {d}", p.name, s.name);
        }
        assert!(p.points[0].distance(s.points[0]) < 0.1);
    }
}

/// Issue 4: the skinned Series 60, Wigley and torso flatten into pieces with no flipped
/// triangle, no crossing outline and seams matching within 5e-4, each with a floor and its ratio; every
/// cutting file is written (the torso's garment cut line included).
#[test]
fn shared_hulls_and_torso_flatten_into_matching_pieces() {
    let Some(d) = shared_data("shared_hulls_and_torso_flatten_into_matching_pieces") else {
        return;
    };
    use flatloft::contour::Source;
    use flatloft::daemon::FsIncludes;
    use flatloft::pipeline::{self, NoClock, PipelineConfig};
    for file in [
        "series60_cb060_stations.csv",
        "wigley_hull_stations.csv",
        "makehuman_torso_sections.csv",
        "makehuman_torso_sections.obj",
        "dtc_container_ship_stations.csv",
    ] {
        let path = d.join(file);
        let bytes = std::fs::read(&path).unwrap();
        let out = pipeline::process(
            &bytes,
            &Source::new(file),
            &mut FsIncludes::beside(&path, 1 << 26),
            &PipelineConfig::default(),
            &mut NoClock,
        )
        .unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(out.files.iter().any(|(n, _)| n == "pattern-astm.dxf"), "{file}");
        // real hulls and the torso's 2 cm girth bands hold their garment text inside, and the
        // hulls' plates hold their plate data inside too (a file that gives no unit, read as
        // mm, makes parts a few mm long, where text rightly stands beside them)
        let sized = !out.report.warnings.iter().any(|w| w.contains("gives no unit"));
        let beside: Vec<&String> = out
            .report
            .warnings
            .iter()
            .filter(|w| sized && w.contains("stands beside"))
            .filter(|w| w.contains("pattern-astm.dxf") || !file.starts_with("makehuman"))
            .collect();
        assert!(beside.is_empty(), "{file}: {beside:?}");
        // the Series 60's first assembly has patches that turn inside out at its stern and stem
        // fans; pruning one end of each such patch's contour edge leaves fewer
        if file == "series60_cb060_stations.csv" {
            let s = &out.report.skin;
            eprintln!(
                "{file}: {} samples pruned, {} patches inside out",
                s.pruned_samples, s.inverted_patches
            );
            assert!(s.pruned_samples > 0 && s.inverted_patches < 7, "{file}");
        }
        // the torso's levels and the DTC's stations are raw cuts of a triangle mesh: every one
        // is faired (the curve through every point creases at the facet kinks), within the
        // fairing tolerance; the designed hulls' stations are kept through every point
        let faired: Vec<_> = out.report.curves.iter().filter_map(|c| c.faired.as_ref()).collect();
        let agree = out
            .report
            .pieces
            .iter()
            .filter(|p| p.check.as_ref().is_some_and(|c| c.agrees))
            .count();
        if file == "dtc_container_ship_stations.csv" {
            assert_eq!(faired.len(), out.report.curves.len(), "{file}");
            // every check agrees: the keel piece's refinement by the strain its faces hide
            // halves by longest-edge propagation, and cuts no sliver
            eprintln!("{file}: {agree} of {} checks agree", out.report.pieces.len());
            assert_eq!(agree, out.report.pieces.len(), "{file}");
        } else if file.starts_with("makehuman_torso_sections") {
            assert_eq!(faired.len(), out.report.curves.len(), "{file}");
            // the tolerance is a fraction of the model size; the report is in the file's unit
            // (the CSV says cm; an OBJ says none, so it is read as mm)
            let set = read_path(&path, &ReadOptions::default()).unwrap().set;
            let size_mm = set.bbox().diagonal();
            let tol = flatloft::skin::FairOptions::DEFAULT.tolerance.rel * size_mm / set.unit.mm_per_unit();
            for f in &faired {
                assert!(f.max_deviation <= tol && f.roughness >= 0.8, "{file}: {f:?}");
            }
            // faired (and with shears refused, and the corners of the crotch levels continued
            // across the strips as creases), no patch turns inside out, and the check agrees
            // on every piece: the strips are refined by the strain their faces' bow and tilt
            // hide, and the check measures its edges through their midpoints where the
            // solver's faces are finer
            assert_eq!(out.report.skin.inverted_patches, 0, "{file}");
            eprintln!("{file}: {agree} of {} checks agree", out.report.pieces.len());
            assert_eq!(agree, out.report.pieces.len(), "{file}");
        } else {
            assert!(faired.is_empty(), "{file}");
        }
        for p in &out.report.pieces {
            assert_eq!(
                (p.flipped_triangles, p.boundary_self_intersections),
                (0, 0),
                "{file} {}",
                p.id
            );
            let seam = p.seam_mismatch.expect("a strip piece has seams");
            assert!(seam <= 5e-4, "{file} {}: seam mismatch {seam}", p.id);
            // every piece has a disk of one curvature sign somewhere, so a floor and a ratio,
            // and no flattening beats the floor
            let floor = p.floor.as_ref().expect("a strip piece has a floor");
            let ratio = p
                .max_over_floor
                .unwrap_or_else(|| panic!("{file} {}: no ratio, floor {floor:?}", p.id));
            assert!(
                floor.milnor > 0.0 && ratio >= 1.0,
                "{file} {}: {floor:?} ratio {ratio}",
                p.id
            );
            // the independent check confirms the hulls' figures on every piece; on some of the
            // torso's it does not (the faired levels still change shape fast between the hips and
            // the armpits): the report then says so, piece by piece
            let c = p.check.as_ref().unwrap_or_else(|| panic!("{file} {}: a check", p.id));
            let warned = out
                .report
                .warnings
                .iter()
                .any(|w| w.starts_with(&format!("{}: the independent check", p.id)));
            assert_eq!(warned, !c.agrees, "{file} {}", p.id);
            // and names the cause the same check mesh on the piece's own mesh points to: the
            // piece's edges (the check on its own mesh already differs from the solver) or the
            // surface (the check differs between the mesh and the surface)
            if let Some(w) = out
                .report
                .warnings
                .iter()
                .find(|w| w.starts_with(&format!("{}: the independent check", p.id)))
            {
                let edges = (c.on_mesh_max_abs - p.strain.max_abs).abs() > c.tolerance;
                let surface = (c.max_abs - c.on_mesh_max_abs).abs() > c.tolerance;
                assert_eq!(w.contains("edges miss"), edges, "{file} {}: {w}", p.id);
                assert_eq!(w.contains("bends faster"), surface || !edges, "{file} {}: {w}", p.id);
            }
            // patches that turn inside out are counted per piece and named in a warning
            let inverted = p.inverted_patches.expect("a strip piece counts its inverted patches");
            let named = out
                .report
                .warnings
                .iter()
                .any(|w| w.starts_with(&format!("{}: {inverted} of the strip's patches turn inside out", p.id)));
            assert_eq!(named, inverted > 0, "{file} {}", p.id);
            if file == "wigley_hull_stations.csv" {
                assert_eq!(inverted, 0, "{file} {}", p.id);
            }
            if !file.starts_with("makehuman_torso_sections") {
                assert!(
                    c.agrees,
                    "{file} {}: check {} vs solver {}",
                    p.id, c.max_abs, p.strain.max_abs
                );
            }
        }
    }
}

/// The Series 60's pieces are 1.29–1.38 m at their narrowest: on the laser profile's 1200 mm
/// bed every one is split into parts that fit, none runs past the bed, and nothing warns.
#[test]
fn series60_pieces_are_split_to_fit_the_laser_bed() {
    use flatloft::contour::Source;
    use flatloft::daemon::FsIncludes;
    use flatloft::export::Profile;
    use flatloft::pipeline::{self, NoClock, PipelineConfig};
    let Some(d) = shared_data("series60_pieces_are_split_to_fit_the_laser_bed") else {
        return;
    };
    let path = d.join("series60_cb060_stations.csv");
    let mut cfg = PipelineConfig::default();
    cfg.export.profiles = vec![Profile::built_in("laser-svg").unwrap()];
    let bytes = std::fs::read(&path).unwrap();
    let out = pipeline::process(
        &bytes,
        &Source::new(path.display().to_string()),
        &mut FsIncludes::beside(&path, 1 << 26),
        &cfg,
        &mut NoClock,
    )
    .unwrap();
    let s = &out.report.sheets[0];
    assert_eq!(s.width_mm, 1200.0, "no part runs past the bed");
    assert_eq!(s.splits.len(), out.report.pieces.len(), "every piece is split");
    assert!(s.parts > out.report.pieces.len());
    for split in &s.splits {
        assert!(split.across_mm > split.room_mm && split.parts.len() >= 2, "{split:?}");
        assert!(split.parts.iter().all(|p| p.starts_with(&format!("{}-", split.piece))));
    }
    let warned: Vec<&String> = out
        .report
        .warnings
        .iter()
        .filter(|w| w.contains("pattern.svg"))
        .collect();
    assert!(warned.is_empty(), "{warned:?}");
}
