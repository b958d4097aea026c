//! The cutting files and reports, checked by outside readers: ezdxf (strict read + audit) for
//! DXF, rsvg-convert and the svg crate for SVG, a small HP-GL reader, the PNG decoder, JSON
//! Schema validation (Python jsonschema) and headless Chromium for the HTML. Outside tools
//! that are missing make a test skip with a notice, except under CI (`CI` set), where
//! .ci/run installs them and a missing tool is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

use flatloft::geom::Point2;
use flatloft::pipeline::JobOutput;
use serde_json::Value;

use crate::common::{process_example, root};

const EXAMPLES: [&str; 7] = [
    "cone_ellipses.json",
    "duct.obj",
    "naca0012_wing.json",
    "oblique_cylinder.csv",
    "skiff_offsets.csv",
    "wigley_hull.dxf",
    "wigley_stations.csv",
];

/// Run an example through the pipeline and write its files into a temporary folder.
fn written(example: &str) -> (tempfile::TempDir, JobOutput) {
    let out = process_example(example);
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in &out.files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    (dir, out)
}

/// A Python with `module`, or None (with a notice; a failure under CI).
fn python_with(module: &str, test: &str) -> Option<&'static str> {
    let ok = Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some("python3");
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{test}: python3 cannot import {module} under CI (.ci/run installs it with pip)"
    );
    eprintln!("SKIPPED {test}: python3 cannot import {module} (pip install {module})");
    None
}

fn check_dxf(files: &[PathBuf]) -> Vec<Value> {
    let out = Command::new("python3")
        .arg(root().join("scripts/check_dxf.py"))
        .args(files)
        .output()
        .unwrap();
    let v: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("check_dxf.py: {e}: {}", String::from_utf8_lossy(&out.stderr)));
    v.as_array().unwrap().clone()
}

/// Millimetres per unit of the job's model.
fn to_mm(out: &JobOutput) -> f64 {
    let unit: flatloft::geom::LengthUnit = out.report.input.units.parse().unwrap();
    unit.mm_per_unit()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn every_profile_writes_its_file_for_every_example() {
    for ex in EXAMPLES {
        let (_dir, out) = written(ex);
        let names: Vec<&str> = out.files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "surface.obj",
                "pattern-astm.dxf",
                "plates.dxf",
                "pattern.svg",
                "pattern.plt",
                "strain.png",
                "report.html",
                "report.json"
            ],
            "{ex}"
        );
        let listed: Vec<&str> = out.report.outputs.iter().map(|o| o.file.as_str()).collect();
        assert_eq!(listed, names[..6], "{ex}: the report lists what was written");
        assert_eq!(out.report.input.hash.len(), 64);
    }
}

#[test]
fn dxf_files_pass_ezdxf_strict_read_and_audit() {
    let Some(_) = python_with("ezdxf", "dxf_files_pass_ezdxf_strict_read_and_audit") else {
        return;
    };
    for ex in EXAMPLES {
        let (dir, out) = written(ex);
        let to_mm = to_mm(&out);
        let r = check_dxf(&[dir.path().join("pattern-astm.dxf"), dir.path().join("plates.dxf")]);
        for f in &r {
            assert!(f.get("error").is_none(), "{ex}: {f}");
            assert_eq!(f["version"], "AC1009", "{ex}: R12");
            assert_eq!(f["audit_errors"], 0, "{ex}: {}", f["audit_messages"]);
            assert_eq!(f["audit_fixes"], 0, "{ex}: {}", f["audit_messages"]);
        }
        let (astm, plate) = (&r[0], &r[1]);
        // ASTM layout: one block per piece, one insert each, the ASTM layers only
        let ids: Vec<String> = part_ids(&out.report, "garment-astm")
            .iter()
            .map(|p| p.to_uppercase().replace('-', "_"))
            .collect();
        let blocks: Vec<String> = astm["blocks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_str().unwrap().to_string())
            .collect();
        let mut sorted = ids.clone();
        sorted.sort();
        assert_eq!(blocks, sorted, "{ex}");
        assert_eq!(astm["inserts"], astm["blocks"], "{ex}");
        for l in astm["layers"].as_array().unwrap() {
            assert!(
                ["1", "2", "3", "4", "7", "8", "14"].contains(&l.as_str().unwrap()),
                "{ex}: layer {l}"
            );
        }
        let texts: Vec<(&str, &str)> = astm["texts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| (t["block"].as_str().unwrap(), t["text"].as_str().unwrap()))
            .collect();
        assert!(
            texts.contains(&("", "ASTM/D13 Proposal 1 Version: D6673-10")) && texts.contains(&("", "Units: METRIC"))
        );
        for b in &blocks {
            assert!(
                texts.iter().any(|(k, t)| k == b && t.starts_with("Piece Name: ")),
                "{ex} {b}"
            );
            assert!(
                texts.iter().any(|(k, t)| k == b && t.starts_with("Quantity: ")),
                "{ex} {b}"
            );
        }
        // outlines: the sew line (garment) and the CUT line (plate) are the piece's 2D mesh
        // boundary: area and perimeter to 1e-6
        let polys = |f: &Value, layer: &str| -> Vec<Value> {
            f["polylines"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|p| p["layer"] == layer)
                .cloned()
                .collect()
        };
        let sew = polys(astm, "14");
        let cut = polys(plate, "CUT");
        let garment_cut = polys(astm, "1");
        assert_eq!(sew.len(), out.report.pieces.len(), "{ex}");
        assert_eq!(cut.len(), out.report.pieces.len(), "{ex}");
        for (i, p) in out.report.pieces.iter().enumerate() {
            let (area, per) = (p.area_2d * to_mm * to_mm, p.perimeter_2d * to_mm);
            let block = &ids[i];
            let s = sew.iter().find(|s| s["block"] == block.as_str()).unwrap();
            for (what, poly) in [("sew line", s), ("plate CUT", &cut[i])] {
                assert_eq!(poly["closed"], true, "{ex} {what}");
                let (a, l) = (poly["area"].as_f64().unwrap(), poly["perimeter"].as_f64().unwrap());
                assert!(rel(a, area) < 1e-6, "{ex} {} {what}: area {a} vs {area}", p.id);
                assert!(rel(l, per) < 1e-6, "{ex} {} {what}: perimeter {l} vs {per}", p.id);
            }
            // the garment cut line lies the seam allowance (10 mm) outside: longer and larger
            let g = garment_cut.iter().find(|s| s["block"] == block.as_str()).unwrap();
            let (ga, gl) = (g["area"].as_f64().unwrap(), g["perimeter"].as_f64().unwrap());
            assert!(ga > area + 0.9 * 10.0 * per && gl > per, "{ex} {}: allowance", p.id);
        }
        assert_eq!(plate["insunits"], 4, "{ex}: millimetres");
        for l in plate["layers"].as_array().unwrap() {
            assert!(
                ["CUT", "MARK", "BEND", "PARTDATA"].contains(&l.as_str().unwrap()),
                "{ex}: layer {l}"
            );
        }
        let partdata: Vec<&str> = plate["texts"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|t| t["layer"] == "PARTDATA")
            .map(|t| t["text"].as_str().unwrap())
            .collect();
        for key in [
            "PLATE: ",
            "QUANTITY: ",
            "SIDE: ",
            "JOB: ",
            "BETWEEN: ",
            "AREA: ",
            "MAX_STRAIN: ",
            "STRAIN_FLOOR: ",
            "FORMING: ",
        ] {
            assert_eq!(
                partdata.iter().filter(|t| t.starts_with(key)).count(),
                out.report.pieces.len(),
                "{ex}: {key}"
            );
        }
        // the stations and waterlines marked on a plate are listed with it
        for (key, axis) in [("STATIONS: ", "x = "), ("WATERLINES: ", "z = ")] {
            let listed: Vec<&&str> = partdata.iter().filter(|t| t.starts_with(key)).collect();
            assert!(listed.len() <= out.report.pieces.len(), "{ex}: {key}");
            for t in &listed {
                assert!(t[key.len()..].starts_with(axis) && t.contains(" MM"), "{ex}: {t}");
            }
            if ex == "skiff_offsets.csv" {
                // 3.6 m long, 0.8 m high: every plate crosses stations 1000 mm and waterlines
                // 250 mm apart
                assert_eq!(listed.len(), out.report.pieces.len(), "{ex}: {key}");
            }
        }
        // the plate id is marked as stroked geometry on MARK, not as font text
        assert!(
            polys(plate, "MARK").len() >= out.report.pieces.len() * 5,
            "{ex}: stroked ids"
        );
        assert!(
            plate["texts"]
                .as_array()
                .unwrap()
                .iter()
                .all(|t| t["layer"] == "PARTDATA")
        );
        assert!(
            !out.report.warnings.iter().any(|w| w.contains("stands beside")),
            "{ex}: {:?}",
            out.report.warnings
        );
        markings_lie_inside_their_parts(ex, astm, plate);
        one_id_everywhere(ex, &dir, &out, astm, plate);
    }
}

fn xy(v: &Value) -> Point2 {
    Point2::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

fn points_of(poly: &Value) -> Vec<Point2> {
    poly["xy"].as_array().unwrap().iter().map(xy).collect()
}

/// A TEXT's glyph box as ezdxf reads it: from the insert along the rotation, at most one cap
/// height per character wide (the bound the writer sizes boxes with), from 0.3 cap heights
/// below the baseline to the cap height; closed.
fn text_box(t: &Value) -> Vec<Point2> {
    let (at, h) = (xy(&t["insert"]), t["height"].as_f64().unwrap());
    let a = t["rotation"].as_f64().unwrap().to_radians();
    let w = flatloft::export::TEXT_ADVANCE * h * t["text"].as_str().unwrap().chars().count() as f64;
    let (c, s) = (a.cos(), a.sin());
    let mut b: Vec<Point2> = [[0.0, -0.3 * h], [w, -0.3 * h], [w, h], [0.0, h], [0.0, -0.3 * h]]
        .iter()
        .map(|[x, y]| Point2::new(at.x() + c * x - s * y, at.y() + s * x + c * y))
        .collect();
    b.dedup();
    b
}

/// Read back by ezdxf: in the garment file every notch starts on its block's cut line and
/// ends inside it, no deeper than the 10 mm seam allowance, and every piece text, grain line
/// and turn or curve point belongs to its block's piece; in the plate file every text and
/// every MARK line lies inside exactly one CUT outline, so that nesting software assigns it
/// to its part by containment.
fn markings_lie_inside_their_parts(ex: &str, astm: &Value, plate: &Value) {
    use crate::common::{distance_to_polygon, inside, polyline_inside};
    let of = |f: &Value, key: &str, layer: &str| -> Vec<Value> {
        f[key]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["layer"] == layer)
            .cloned()
            .collect()
    };
    let cut_of = |block: &str| -> Vec<Point2> {
        points_of(
            of(astm, "polylines", "1")
                .iter()
                .find(|p| p["block"] == block)
                .unwrap_or_else(|| panic!("{ex}: no cut line in {block}")),
        )
    };
    let notches = of(astm, "segments", "4");
    let blocks = astm["blocks"].as_array().unwrap().len();
    assert_eq!(notches.is_empty(), blocks < 2, "{ex}: notches where pieces meet");
    for n in &notches {
        let cut = cut_of(n["block"].as_str().unwrap());
        let (a, b) = (xy(&n["start"]), xy(&n["end"]));
        assert!(
            distance_to_polygon(a, &cut) <= 0.01,
            "{ex}: notch {n} starts off the cut line"
        );
        assert!(inside(b, &cut), "{ex}: notch {n} points out of the piece");
        assert!(
            (b.x() - a.x()).hypot(b.y() - a.y()) <= 10.0 + 1e-6,
            "{ex}: notch {n} deeper than the allowance"
        );
    }
    for g in of(astm, "segments", "7") {
        let cut = cut_of(g["block"].as_str().unwrap());
        assert!(
            polyline_inside(&[xy(&g["start"]), xy(&g["end"])], &cut),
            "{ex}: grain {g}"
        );
    }
    for t in of(astm, "texts", "1").iter().filter(|t| t["block"] != "") {
        let cut = cut_of(t["block"].as_str().unwrap());
        assert!(t["height"].as_f64().unwrap() > 0.0, "{ex}: {t}");
        assert!(polyline_inside(&text_box(t), &cut), "{ex}: text {t} outside its piece");
    }
    let turns = of(astm, "points", "2").len() + of(astm, "points", "3").len();
    let cut_points: usize = of(astm, "polylines", "1")
        .iter()
        .map(|p| p["points"].as_u64().unwrap() as usize)
        .sum();
    assert_eq!(
        turns, cut_points,
        "{ex}: a turn or curve point at every point of every cut line"
    );
    let cuts: Vec<Vec<Point2>> = of(plate, "polylines", "CUT").iter().map(points_of).collect();
    let owner = |pts: &[Point2]| -> usize {
        let owners: Vec<usize> = (0..cuts.len()).filter(|&i| polyline_inside(pts, &cuts[i])).collect();
        assert_eq!(owners.len(), 1, "{ex}: {pts:?} lies inside {} plates", owners.len());
        owners[0]
    };
    for t in plate["texts"].as_array().unwrap() {
        assert!(t["height"].as_f64().unwrap() > 0.0, "{ex}: {t}");
        owner(&text_box(t));
    }
    for m in of(plate, "polylines", "MARK") {
        owner(&points_of(&m));
    }
    for m in of(plate, "segments", "MARK") {
        let (a, b) = (xy(&m["start"]), xy(&m["end"]));
        // a match mark starts on the edge: its inner end and its middle are inside
        let mid = a.midpoint(b);
        let i = owner(&[mid, b]);
        assert!(
            distance_to_polygon(a, &cuts[i]) <= 0.01 || inside(a, &cuts[i]),
            "{ex}: {m}"
        );
    }
}

/// The ids of the parts `profile`'s file holds, in piece order: each piece's, or its parts'
/// where it was split to fit the sheet.
fn part_ids(r: &flatloft::report::Report, profile: &str) -> Vec<String> {
    let sheet = r
        .sheets
        .iter()
        .find(|s| s.profile == profile)
        .expect("the profile's sheet");
    r.pieces
        .iter()
        .flat_map(|p| match sheet.splits.iter().find(|s| s.piece == p.id) {
            Some(split) => split.parts.clone(),
            None => vec![p.id.clone()],
        })
        .collect()
}

/// One id per part: the report's piece ids (or their parts' where a piece was split) are the
/// garment blocks and their piece names, the plate ids in PARTDATA, the SVG's groups and the
/// surface's objects.
fn one_id_everywhere(ex: &str, dir: &tempfile::TempDir, out: &JobOutput, astm: &Value, plate: &Value) {
    let ids: Vec<String> = out.report.pieces.iter().map(|p| p.id.clone()).collect();
    let mut sorted = ids.clone();
    sorted.sort();
    let texts = |f: &Value, prefix: &str| -> Vec<String> {
        let mut v: Vec<String> = f["texts"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|t| t["text"].as_str()?.strip_prefix(prefix).map(str::to_string))
            .collect();
        v.sort();
        v
    };
    let sorted_parts = |profile: &str| {
        let mut v = part_ids(&out.report, profile);
        v.sort();
        v
    };
    assert_eq!(
        texts(astm, "Piece Name: "),
        sorted_parts("garment-astm"),
        "{ex}: garment piece names"
    );
    assert_eq!(
        texts(plate, "PLATE: "),
        sorted_parts("shipyard-plate"),
        "{ex}: plate ids"
    );
    let svg = std::fs::read_to_string(dir.path().join("pattern.svg")).unwrap();
    let groups: Vec<String> = svg
        .lines()
        .filter_map(|l| l.strip_prefix("<g id=\"")?.split('"').next().map(str::to_string))
        .collect();
    assert_eq!(groups, part_ids(&out.report, "laser-svg"), "{ex}: SVG groups");
    let obj = std::fs::read_to_string(dir.path().join("surface.obj")).unwrap();
    let objects: Vec<String> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("o ").map(str::to_string))
        .collect();
    assert_eq!(objects, ids, "{ex}: surface objects");
}

/// HP-GL read back: the polylines drawn with each pen, in mm.
fn read_hpgl(text: &str, per_mm: f64) -> Vec<(u32, Vec<Point2>)> {
    let mut out: Vec<(u32, Vec<Point2>)> = Vec::new();
    let mut pen = 0;
    let mut at = Point2::ORIGIN;
    for cmd in text.split(';').map(str::trim).filter(|c| !c.is_empty()) {
        let (op, args) = cmd.split_at(2);
        let raw: Vec<f64> = args
            .split(',')
            .filter(|a| !a.is_empty())
            .map(|a| a.trim().parse::<f64>().unwrap())
            .collect();
        let nums: Vec<f64> = raw.iter().map(|v| v / per_mm).collect();
        match op {
            "IN" | "PA" | "PG" => {}
            "SP" => pen = raw.first().map(|&p| p as u32).unwrap_or(0),
            "PU" => {
                if nums.len() >= 2 {
                    at = Point2::new(nums[nums.len() - 2], nums[nums.len() - 1]);
                }
            }
            "PD" => {
                let mut line = vec![at];
                for c in nums.chunks(2) {
                    at = Point2::new(c[0], c[1]);
                    line.push(at);
                }
                out.push((pen, line));
            }
            other => panic!("unexpected HP-GL command {other}"),
        }
    }
    out
}

#[test]
fn hpgl_reads_back_to_the_same_outlines() {
    for ex in ["skiff_offsets.csv", "cone_ellipses.json"] {
        let (_dir, out) = written(ex);
        let plt = String::from_utf8(out.files.iter().find(|(n, _)| n == "pattern.plt").unwrap().1.clone()).unwrap();
        assert!(plt.starts_with("IN;PA;") && plt.trim_end().ends_with("PU;SP0;"), "{ex}");
        let cuts: Vec<Vec<Point2>> = read_hpgl(&plt, 40.0)
            .into_iter()
            .filter(|(pen, _)| *pen == 1)
            .map(|(_, l)| l)
            .collect();
        assert_eq!(cuts.len(), out.report.pieces.len(), "{ex}: one cut per piece");
        let to_mm = to_mm(&out);
        for (c, p) in cuts.iter().zip(&out.report.pieces) {
            assert_eq!(c.first(), c.last(), "{ex}: closed");
            let ring = &c[..c.len() - 1];
            let area = flatloft::export::signed_area(ring).abs();
            let per = flatloft::export::perimeter(ring);
            // 0.025 mm plotter steps
            let (a, l) = (p.area_2d * to_mm * to_mm, p.perimeter_2d * to_mm);
            assert!((area - a).abs() < 0.0125 * l * 2.0, "{ex} {}: area {area} vs {a}", p.id);
            assert!(
                (per - l).abs() < 0.0125 * ring.len() as f64 * 2.0,
                "{ex} {}: perimeter {per} vs {l}",
                p.id
            );
        }
    }
}

/// A user's own profile, passed as a file to `flatloft run --profile`: a 1000 mm roll turns the
/// skiff's 3.8 m panels down the roll so that every cut lies on it; a 300 mm roll, narrower
/// than either panel every way, gets each split into parts that lie on it; a 60 mm tape with a
/// 25 mm seam allowance, too narrow for any part of a panel, still gets its file, with a
/// warning naming the pieces.
#[test]
fn user_profile_files_lay_long_pieces_down_the_roll_split_the_wide_and_warn_when_none_fits() {
    let d = tempfile::tempdir().unwrap();
    for (name, width, allowance) in [("roll", 1000.0, 0.0), ("strip", 300.0, 0.0), ("tape", 60.0, 25.0)] {
        let prof = d.path().join(format!("{name}.toml"));
        std::fs::write(
            &prof,
            format!(
                "name = \"{name}\"\nformat = \"hpgl\"\nfile = \"{name}.plt\"\nsheet_width_mm = {width}\nspacing_mm = 10.0\nseam_allowance_mm = {allowance}\nmark_length_mm = 5.0\n"
            ),
        )
        .unwrap();
        let out_dir = d.path().join(name);
        let out = Command::new(env!("CARGO_BIN_EXE_flatloft"))
            .arg("run")
            .arg(crate::common::root().join("watch/examples/skiff_offsets.csv"))
            .arg("--out")
            .arg(&out_dir)
            .arg("--profile")
            .arg(&prof)
            .output()
            .unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let job = out_dir.join("skiff_offsets");
        let plt = std::fs::read_to_string(job.join(format!("{name}.plt"))).unwrap();
        let cuts: Vec<Vec<Point2>> = read_hpgl(&plt, 40.0)
            .into_iter()
            .filter(|(pen, _)| *pen == 1)
            .map(|(_, l)| l)
            .collect();
        let right = cuts.iter().flatten().map(|p| p.x()).fold(f64::MIN, f64::max);
        let report: Value = serde_json::from_slice(&std::fs::read(job.join("report.json")).unwrap()).unwrap();
        let warned: Vec<&str> = report["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(Value::as_str)
            .filter(|w| w.contains("wider than the sheet"))
            .collect();
        let splits = report["sheets"][0]["splits"].as_array().unwrap();
        match name {
            "roll" | "strip" => {
                assert!(right <= width - 10.0 + 0.025, "{name}: a cut reaches x = {right} mm");
                assert!(warned.is_empty(), "{warned:?}");
                let split: Vec<&str> = splits.iter().filter_map(|s| s["piece"].as_str()).collect();
                let parts: usize = splits.iter().map(|s| s["parts"].as_array().unwrap().len()).sum();
                if name == "roll" {
                    assert!(split.is_empty() && cuts.len() == 2, "{name}: {split:?}");
                } else {
                    assert_eq!(split, ["P0", "P1"], "{name}");
                    assert_eq!(cuts.len(), parts, "{name}: one cut line per part");
                }
            }
            _ => {
                assert_eq!(cuts.len(), 2, "{name}");
                assert!(right > width, "{name}: {right}");
                assert_eq!(warned.len(), 1, "one warning for the profile: {:?}", report["warnings"]);
                let w = warned[0];
                assert!(
                    w.starts_with(&format!("{name}: 2 piece(s)"))
                        && w.contains("P0 ")
                        && w.contains("P1 ")
                        && w.contains(&format!("{name}.plt")),
                    "{w}"
                );
            }
        }
    }
}

#[test]
fn svg_parses_with_the_svg_crate_and_is_sized_in_mm() {
    for ex in EXAMPLES {
        let (dir, out) = written(ex);
        let text = std::fs::read_to_string(dir.path().join("pattern.svg")).unwrap();
        let mut polygons = 0;
        let mut size = (String::new(), String::new(), String::new());
        for ev in svg::read(&text).unwrap() {
            if let svg::parser::Event::Tag(name, kind, attrs) = ev {
                if name == "svg" && kind != svg::node::element::tag::Type::End {
                    let get = |k: &str| attrs.get(k).map(|v| v.to_string()).unwrap_or_default();
                    size = (get("width"), get("height"), get("viewBox"));
                }
                if name == "polygon" {
                    polygons += 1;
                    assert_eq!(attrs.get("fill").map(|v| v.to_string()).as_deref(), Some("none"));
                }
            }
        }
        assert_eq!(polygons, part_ids(&out.report, "laser-svg").len(), "{ex}");
        let (w, h, vb) = size;
        assert_eq!(
            vb,
            format!("0 0 {} {}", w.trim_end_matches("mm"), h.trim_end_matches("mm")),
            "{ex}"
        );
    }
}

/// Non-white pixels of a PNG, and whether it has strongly red and blue ones.
fn ink(png: &[u8]) -> (usize, bool, bool) {
    let pm = tiny_skia::Pixmap::decode_png(png).unwrap();
    let (mut n, mut red, mut blue) = (0, false, false);
    for p in pm.pixels() {
        let (r, g, b) = (p.red(), p.green(), p.blue());
        if (r, g, b) != (255, 255, 255) {
            n += 1;
        }
        // a hairline is drawn antialiased, a light red where it is thinner than a pixel
        red |= r > 150 && g < 120 && b < 120 || r == 255 && g < 160 && b < 160 && g.abs_diff(b) < 8;
        blue |= b > 150 && r < 120;
    }
    (n, red, blue)
}

#[test]
fn strain_map_shows_the_pieces_and_the_legend() {
    let (_dir, out) = written("skiff_offsets.csv");
    let png = &out.files.iter().find(|(n, _)| n == "strain.png").unwrap().1;
    let (n, red, blue) = ink(png);
    let pm = tiny_skia::Pixmap::decode_png(png).unwrap();
    assert!(pm.width() >= 420 && pm.width() <= 1600, "{}", pm.width());
    assert!(n > (pm.width() * pm.height()) as usize / 10, "drawn: {n} pixels");
    assert!(red && blue, "the legend's ramp has both ends");
}

#[test]
fn pattern_svg_renders_non_blank_in_rsvg() {
    if Command::new("rsvg-convert").arg("--version").output().is_err() {
        assert!(std::env::var_os("CI").is_none(), "rsvg-convert missing under CI");
        eprintln!("SKIPPED pattern_svg_renders_non_blank_in_rsvg: rsvg-convert is not installed (librsvg2-bin)");
        return;
    }
    for ex in ["wigley_hull.dxf", "duct.obj"] {
        let (dir, _) = written(ex);
        // hairlines are invisible at a small scale: thicken them for the check
        let svg = std::fs::read_to_string(dir.path().join("pattern.svg"))
            .unwrap()
            .replace("stroke-width=\"0.010\"", "stroke-width=\"3\"");
        let src = dir.path().join("thick.svg");
        std::fs::write(&src, svg).unwrap();
        let png = dir.path().join("p.png");
        let st = Command::new("rsvg-convert")
            .args(["-w", "800", "-b", "white", "-o"])
            .arg(&png)
            .arg(&src)
            .status()
            .unwrap();
        assert!(st.success());
        let (n, _, _) = ink(&std::fs::read(&png).unwrap());
        assert!(n > 2000, "{ex}: {n} inked pixels");
    }
}

#[test]
fn report_html_is_self_contained() {
    let (_dir, out) = written("wigley_stations.csv");
    let html = String::from_utf8(out.files.iter().find(|(n, _)| n == "report.html").unwrap().1.clone()).unwrap();
    assert!(!html.contains("{{"), "every placeholder filled");
    for bad in ["src=\"http", "href=\"http", "@import", "url(http"] {
        assert!(!html.contains(bad), "external asset: {bad}");
    }
    assert!(html.contains("data:image/png;base64,") && html.contains("<svg"));
    for p in &out.report.pieces {
        assert!(html.contains(&format!("<td>{}</td>", p.id)), "{}", p.id);
    }
    assert!(html.contains("joint (all strips together)") && html.contains("arc-length (plain loft)"));
}

/// Headless Chromium without a sandbox, network or first-run work.
const CHROMIUM_FLAGS: [&str; 9] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
];

#[test]
fn report_html_loads_in_headless_chromium() {
    let chromium = ["chromium", "chromium-browser", "google-chrome"].into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    let Some(chromium) = chromium else {
        eprintln!(
            "SKIPPED report_html_loads_in_headless_chromium: chromium is not installed (apt-get install chromium)"
        );
        return;
    };
    let (dir, _) = written("skiff_offsets.csv");
    let shot = dir.path().join("shot.png");
    let profile = tempfile::tempdir().unwrap();
    let st = Command::new(chromium)
        .args(CHROMIUM_FLAGS)
        .arg("--window-size=1200,1600")
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", dir.path().join("report.html").display()))
        .output()
        .unwrap();
    assert!(shot.exists(), "no screenshot: {}", String::from_utf8_lossy(&st.stderr));
    let (n, red, _) = ink(&std::fs::read(&shot).unwrap());
    assert!(n > 20_000, "the page shows content: {n} pixels");
    assert!(red, "the strain map shows on the page");
    // on a phone (390 px) and a laptop (1280 px) the page is no wider than the window, and
    // at 1280 px no table is cut off (each fits its box; on a phone a wide one scrolls
    // within it): measured by a script in a copy of the page, read back from the DOM
    let page = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    let probe = r#"<script>window.addEventListener('load', () => {
  const over = [...document.querySelectorAll('.wide')].filter(w => w.scrollWidth > w.clientWidth + 1).length;
  document.body.setAttribute('data-probe', `page=${document.documentElement.scrollWidth} window=${window.innerWidth} clipped=${over}`);
});</script></body>"#;
    let probed = dir.path().join("probed.html");
    std::fs::write(&probed, page.replace("</body>", probe)).unwrap();
    for (width, clipped_ok) in [(390, true), (1280, false)] {
        let out = Command::new(chromium)
            .args(CHROMIUM_FLAGS)
            .args(["--virtual-time-budget=2000", "--dump-dom"])
            .arg(format!("--window-size={width},900"))
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg(format!("file://{}", probed.display()))
            .output()
            .unwrap();
        let dom = String::from_utf8_lossy(&out.stdout);
        let probe = dom
            .split("data-probe=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .unwrap_or_else(|| {
                panic!(
                    "{width} px: no probe in the DOM: {}",
                    String::from_utf8_lossy(&out.stderr)
                )
            });
        let field = |k: &str| -> i64 {
            probe
                .split(' ')
                .find_map(|f| f.strip_prefix(&format!("{k}=")))
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("{probe}"))
        };
        assert!(
            field("page") <= field("window"),
            "{width} px: the page overflows: {probe}"
        );
        if !clipped_ok {
            assert_eq!(field("clipped"), 0, "{width} px: a table is cut off: {probe}");
        }
    }
}

/// Golden outputs of two examples, byte for byte. `FLATLOFT_UPDATE_GOLDEN=1` rewrites them
/// (review the diff).
#[test]
fn outputs_match_the_golden_files() {
    for ex in ["skiff_offsets.csv", "cone_ellipses.json"] {
        let (_dir, out) = written(ex);
        let golden = root().join("tests/golden").join(Path::new(ex).file_stem().unwrap());
        if std::env::var_os("FLATLOFT_UPDATE_GOLDEN").is_some() {
            let _ = std::fs::remove_dir_all(&golden);
            std::fs::create_dir_all(&golden).unwrap();
            for (name, bytes) in &out.files {
                std::fs::write(golden.join(name), bytes).unwrap();
            }
        }
        let mut expected: Vec<String> = std::fs::read_dir(&golden)
            .unwrap_or_else(|e| panic!("{}: {e} (FLATLOFT_UPDATE_GOLDEN=1 writes it)", golden.display()))
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        expected.sort();
        let mut names: Vec<String> = out.files.iter().map(|(n, _)| n.clone()).collect();
        names.sort();
        assert_eq!(names, expected, "{ex}");
        for (name, bytes) in &out.files {
            let want = std::fs::read(golden.join(name)).unwrap();
            assert!(
                *bytes == want,
                "{ex}: {name} differs from tests/golden (FLATLOFT_UPDATE_GOLDEN=1 rewrites it)"
            );
        }
    }
}

#[test]
fn report_schema_is_current_and_every_report_validates() {
    for (file, schema) in [
        (
            "schema/report.schema.json",
            schemars::schema_for!(flatloft::report::Report),
        ),
        (
            "schema/flatten-report.schema.json",
            schemars::schema_for!(flatloft::report::FlattenReport),
        ),
        (
            "schema/error.schema.json",
            schemars::schema_for!(flatloft::report::ErrorReport),
        ),
    ] {
        let text = serde_json::to_string_pretty(&schema).unwrap() + "\n";
        let path = root().join(file);
        if std::env::var_os("FLATLOFT_UPDATE_SCHEMA").is_some() {
            std::fs::write(&path, &text).unwrap();
        }
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(on_disk == text, "{file} is stale: run with FLATLOFT_UPDATE_SCHEMA=1");
    }
    let Some(py) = python_with("jsonschema", "report_schema_is_current_and_every_report_validates") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut reports = Vec::new();
    for ex in EXAMPLES {
        let (_d, out) = written(ex);
        let p = dir.path().join(format!("{ex}.json"));
        std::fs::write(&p, &out.files.last().unwrap().1).unwrap();
        reports.push(p);
    }
    let script = "import json, sys, jsonschema\n\
                  schema = json.load(open(sys.argv[1]))\n\
                  jsonschema.Draft202012Validator.check_schema(schema)\n\
                  v = jsonschema.Draft202012Validator(schema)\n\
                  bad = [(f, e.message) for f in sys.argv[2:] for e in v.iter_errors(json.load(open(f)))]\n\
                  print(bad[:5]); sys.exit(1 if bad else 0)\n";
    let st = Command::new(py)
        .args(["-c", script])
        .arg(root().join("schema/report.schema.json"))
        .args(&reports)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}{}",
        String::from_utf8_lossy(&st.stdout),
        String::from_utf8_lossy(&st.stderr)
    );
}

/// The garment file states when it was made (ASTM's `Creation Date:` and `Creation Time:`),
/// from `SOURCE_DATE_EPOCH` when it is set: two runs then write the same bytes.
#[test]
fn the_garment_file_states_its_creation_date_and_reruns_reproduce_it() {
    let d = tempfile::tempdir().unwrap();
    let run = |out: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_flatloft"))
            .arg("run")
            .arg(crate::common::root().join("watch/examples/cone_ellipses.json"))
            .arg("--out")
            .arg(d.path().join(out))
            .env("SOURCE_DATE_EPOCH", "951827696")
            .env("FLATLOFT_LOG", "error")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(d.path().join(out).join("cone_ellipses/pattern-astm.dxf")).unwrap()
    };
    let (a, b) = (run("a"), run("b"));
    assert!(
        a.contains("\r\nCreation Date: 29-02-2000\r\n"),
        "{}",
        &a[..a.len().min(2000)]
    );
    assert!(a.contains("\r\nCreation Time: 12:34:56\r\n"));
    assert_eq!(a, b, "a rerun with the same SOURCE_DATE_EPOCH writes the same file");
}

/// A part too small for its text at the profile's smallest height gets the text beside it,
/// with a leader from it to the part, and a warning that names the part and the file.
#[test]
fn text_too_large_for_its_part_stands_beside_it_with_a_leader_and_a_warning() {
    let d = tempfile::tempdir().unwrap();
    let prof = d.path().join("tiny.toml");
    std::fs::write(
        &prof,
        "name = \"tiny\"\nformat = \"svg\"\nfile = \"tiny.svg\"\nsheet_width_mm = 4000.0\ntext_height_mm = 2000.0\nmin_text_height_mm = 1000.0\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .arg("run")
        .arg(crate::common::root().join("watch/examples/cone_ellipses.json"))
        .arg("--out")
        .arg(d.path().join("o"))
        .arg("--profile")
        .arg(&prof)
        .env("FLATLOFT_LOG", "error")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value =
        serde_json::from_slice(&std::fs::read(d.path().join("o/cone_ellipses/report.json")).unwrap()).unwrap();
    let beside: Vec<&str> = report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .filter(|w| w.contains("stands beside the part"))
        .collect();
    assert_eq!(beside.len(), 2, "{:?}", report["warnings"]);
    assert!(
        beside[0].starts_with("P0: ") && beside[0].contains("tiny.svg"),
        "{}",
        beside[0]
    );
}

/// A user's report template lays out the report's own fields (here a list of the pieces by
/// id and max stretch); a name the context lacks is an error that names it, and the job
/// fails at report.html rather than writing a page with holes.
#[test]
fn a_users_report_template_restyles_the_pieces_and_unknown_names_are_errors() {
    let mut cfg = flatloft::pipeline::PipelineConfig::default();
    cfg.export.report_template =
        "<ol>{% for p in report.pieces %}<li>{{ p.id }}: {{ p.strain.max_stretch | pct }}</li>{% endfor %}</ol>\n"
            .into();
    let out = crate::common::process_example_with("cone_ellipses.json", &cfg);
    let html = String::from_utf8(out.files.iter().find(|(n, _)| n == "report.html").unwrap().1.clone()).unwrap();
    assert!(
        html.starts_with("<ol><li>P0: ") && html.contains("</li><li>P1: ") && html.ends_with("</ol>\n"),
        "{html}"
    );
    cfg.export.report_template = "<p>{{ report.nonesuch }}{{ flatloft_secret }}</p>".into();
    let bytes = std::fs::read(root().join("watch/examples/cone_ellipses.json")).unwrap();
    let mut includes = flatloft::contour::NoIncludes;
    let err = flatloft::pipeline::process(
        &bytes,
        &flatloft::contour::Source::new("cone_ellipses.json"),
        &mut includes,
        &cfg,
        &mut flatloft::pipeline::NoClock,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("report.html") && err.contains("undefined"), "{err}");
}

/// Each DXF profile's file is drawn by ezdxf's drawing add-on, and the HP-GL by its pen
/// moves (scripts/render.py, the renderer of the pictures in docs/img/): every drawing has
/// ink, and the cut lines' red.
#[test]
fn cutting_files_render_with_ezdxf_drawing_and_the_hpgl_pens() {
    let Some(_) = python_with(
        "matplotlib",
        "cutting_files_render_with_ezdxf_drawing_and_the_hpgl_pens",
    ) else {
        return;
    };
    for ex in ["skiff_offsets.csv", "wigley_hull.dxf"] {
        let (dir, _) = written(ex);
        let mut args = Vec::new();
        for f in ["pattern-astm.dxf", "plates.dxf", "pattern.plt"] {
            args.push(dir.path().join(f));
            args.push(dir.path().join(format!("{f}.png")));
        }
        let out = Command::new("python3")
            .arg(root().join("scripts/render.py"))
            .args(&args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{ex}: {}", String::from_utf8_lossy(&out.stderr));
        for f in ["pattern-astm.dxf", "plates.dxf", "pattern.plt"] {
            let (n, red, _) = ink(&std::fs::read(dir.path().join(format!("{f}.png"))).unwrap());
            assert!(n > 2000, "{ex} {f}: {n} inked pixels");
            if f != "pattern-astm.dxf" {
                assert!(red, "{ex} {f}: the cut line in red");
            }
        }
    }
}

/// Each cutting file's layout reports how much of its material becomes parts, and the
/// plotter file bears it out: the cut lines read back from the HP-GL lie within the reported
/// width and length, and their areas add up to the reported parts' area.
#[test]
fn every_layout_reports_its_utilisation_and_the_plotter_file_bears_it_out() {
    for ex in EXAMPLES {
        let (_dir, out) = written(ex);
        let r = &out.report;
        let to_mm = to_mm(&out);
        assert_eq!(
            r.sheets.len(),
            flatloft::export::BUILT_IN.len(),
            "{ex}: one per profile"
        );
        let pieces_mm2: f64 = r.pieces.iter().map(|p| p.area_2d).sum::<f64>() * to_mm * to_mm;
        for s in &r.sheets {
            assert_eq!(s.parts, part_ids(r, &s.profile).len(), "{ex} {}", s.profile);
            assert!(
                s.utilisation > 0.0 && s.utilisation <= 1.0,
                "{ex} {}: {}",
                s.profile,
                s.utilisation
            );
            let used = s.width_mm * s.length_mm;
            assert!(
                (s.utilisation - s.parts_area_mm2 / used).abs() < 1e-6,
                "{ex} {}",
                s.profile
            );
            assert!(s.width_mm >= s.sheet_width_mm, "{ex} {}", s.profile);
            // the cut lines hold the pieces, and their seam allowance where the profile has one
            assert!(s.parts_area_mm2 >= pieces_mm2 * (1.0 - 1e-9), "{ex} {}", s.profile);
        }
        let s = r.sheets.iter().find(|s| s.profile == "plotter-hpgl").expect("plotter");
        let plt = String::from_utf8(out.files.iter().find(|(n, _)| n == &s.file).unwrap().1.clone()).unwrap();
        let cuts: Vec<Vec<Point2>> = read_hpgl(&plt, 40.0)
            .into_iter()
            .filter(|(pen, _)| *pen == 1)
            .map(|(_, l)| l)
            .collect();
        assert_eq!(cuts.len(), s.parts, "{ex}");
        let (mut area, mut perimeter) = (0.0, 0.0);
        for c in &cuts {
            let ring = &c[..c.len() - 1];
            area += flatloft::export::signed_area(ring).abs();
            perimeter += flatloft::export::perimeter(ring);
            // within the layout, to the plotter's 0.025 mm step
            for p in ring {
                assert!(
                    (-0.025..=s.width_mm + 0.025).contains(&p.x()) && (-0.025..=s.length_mm + 0.025).contains(&p.y()),
                    "{ex}: {p:?} outside {} × {}",
                    s.width_mm,
                    s.length_mm
                );
            }
        }
        assert!(
            (area - s.parts_area_mm2).abs() <= 0.025 * perimeter,
            "{ex}: {area} mm² in the file, {} reported",
            s.parts_area_mm2
        );
        // the nested parts keep the profile's spacing from each other and from the roll's
        // edges, to the plotter's step and the engine's single precision
        let profile = flatloft::export::Profile::built_in("plotter-hpgl").unwrap();
        let spacing = profile.spacing_mm - 0.05;
        for (i, a) in cuts.iter().enumerate() {
            let ring = &a[..a.len() - 1];
            if s.width_mm == s.sheet_width_mm {
                let (lo, hi) = ring.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.x()), hi.max(p.x()))
                });
                assert!(
                    lo >= spacing && hi <= s.width_mm - spacing,
                    "{ex}: part {i} within {lo}..{hi}"
                );
            }
            for (j, b) in cuts.iter().enumerate().skip(i + 1) {
                let gap = crate::common::clearance(ring, &b[..b.len() - 1]);
                assert!(
                    gap.is_some_and(|g| g >= spacing),
                    "{ex}: parts {i} and {j} are {gap:?} apart"
                );
            }
        }
        eprintln!(
            "{ex}: {}",
            r.sheets
                .iter()
                .map(|s| format!("{} {:.1} %", s.profile, 100.0 * s.utilisation))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}
