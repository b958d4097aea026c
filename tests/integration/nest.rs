//! `flatloft nest`, the real binary: the files it writes, read back, and the ESICUP instance
//! fu from ../shared/data/nesting when it is there.

use std::process::Command;

use flatloft::geom::Point2;
use serde_json::Value;

/// Run `flatloft nest` on `instance` (a file) into a fresh folder; the folder and stdout.
fn nest(instance: &std::path::Path, budget: u64) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .arg("nest")
        .arg(instance)
        .arg("--out")
        .arg(dir.path())
        .arg("--budget")
        .arg(budget.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    (dir, String::from_utf8(out.stdout).unwrap())
}

/// Every placed outline of nest.json `n` for instance `inst`, by the file's own rule
/// (mirror across y, turn, move).
fn outlines(inst: &Value, n: &Value) -> Vec<Vec<Point2>> {
    n["placements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let item = inst["items"]
                .as_array()
                .unwrap()
                .iter()
                .find(|i| i["id"] == p["item"])
                .unwrap();
            let (s, c) = p["rotation_deg"].as_f64().unwrap().to_radians().sin_cos();
            let (x, y) = (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap());
            let mirrored = p["mirrored"].as_bool().unwrap();
            item["shape"]["data"]
                .as_array()
                .unwrap()
                .iter()
                .map(|q| {
                    let (mut qx, qy) = (q[0].as_f64().unwrap(), q[1].as_f64().unwrap());
                    if mirrored {
                        qx = -qx;
                    }
                    Point2::new(c * qx - s * qy + x, s * qx + c * qy + y)
                })
                .collect()
        })
        .collect()
}

/// The parts of nest.json lie on the strip, the length and density are theirs, no two of
/// them overlap (no vertex of one deep inside another), and every copy is there.
fn check(inst: &Value, dir: &std::path::Path, name: &str) -> f64 {
    let n: Value = serde_json::from_slice(&std::fs::read(dir.join(name).join("nest.json")).unwrap()).unwrap();
    let (w, l) = (n["strip_width"].as_f64().unwrap(), n["length"].as_f64().unwrap());
    let parts = outlines(inst, &n);
    let demand: u64 = inst["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["demand"].as_u64().unwrap())
        .sum();
    assert_eq!(parts.len() as u64, demand, "{name}: every copy placed");
    let tol = 1e-4 * w.max(l);
    let reach = parts.iter().flatten().map(|p| p.x()).fold(0.0, f64::max);
    assert!((reach - l).abs() <= tol, "{name}: length {l}, parts reach {reach}");
    for p in parts.iter().flatten() {
        assert!(
            p.x() >= -tol && p.y() >= -tol && p.y() <= w + tol,
            "{name}: {p:?} off the strip"
        );
    }
    let area: f64 = parts.iter().map(|p| flatloft::nest::polygon_area(p)).sum();
    assert!(
        (n["density"].as_f64().unwrap() - area / (w * l)).abs() < 1e-6,
        "{name}: density"
    );
    for (a, pa) in parts.iter().enumerate() {
        for pb in parts.iter().skip(a + 1) {
            for (x, poly) in pa.iter().map(|x| (x, pb)).chain(pb.iter().map(|x| (x, pa))) {
                let inside = crate::common::inside(*x, poly);
                assert!(
                    !inside || crate::common::distance_to_polygon(*x, poly) < 10.0 * tol,
                    "{name}: parts overlap at {x:?}"
                );
            }
        }
    }
    let svg = std::fs::read_to_string(dir.join(name).join("nest.svg")).unwrap();
    assert_eq!(
        svg.matches("<polygon").count(),
        parts.len(),
        "{name}: one polygon per part"
    );
    n["density"].as_f64().unwrap()
}

#[test]
fn the_binary_nests_an_instance_it_writes_and_the_files_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let inst = serde_json::json!({
        "name": "plates",
        "strip_height": 100.0,
        "items": [
            {"id": 3, "demand": 4, "allowed_orientations": [0.0, 90.0, 180.0, 270.0],
             "shape": {"type": "simple_polygon", "data": [[0, 0], [60, 0], [60, 20], [20, 20], [20, 45], [0, 45]]}},
            {"id": 8, "demand": 3, "orientation": {"rotation": {"mode": "stepped", "step": 90}, "reflection_axes": [90]},
             "shape": {"type": "simple_polygon", "data": [[0, 0], [30, 0], [0, 30]]}}
        ]
    });
    let path = dir.path().join("plates.json");
    std::fs::write(&path, serde_json::to_vec(&inst).unwrap()).unwrap();
    let (out, stdout) = nest(&path, 200_000);
    assert!(stdout.contains("7 parts"), "{stdout}");
    let density = check(&inst, out.path(), "plates");
    assert!(density > 0.4, "{density}");
    // the same budget and seed: the same file, byte for byte
    let (again, _) = nest(&path, 200_000);
    assert_eq!(
        std::fs::read(out.path().join("plates/nest.json")).unwrap(),
        std::fs::read(again.path().join("plates/nest.json")).unwrap()
    );
}

#[test]
fn a_bad_instance_is_refused_with_where_and_what() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    std::fs::write(&path, br#"{"name": "b", "strip_height": 10, "items": [{"id": 5, "demand": 1, "shape": {"type": "simple_polygon", "data": [[0, 0], [2, 0], [2, 30], [0, 30]]}, "allowed_orientations": [0]}]}"#).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .args(["nest", path.to_str().unwrap(), "--out", dir.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.json") && err.contains("item 5") && err.contains("wider than the strip"),
        "{err}"
    );
}

#[test]
fn the_esicup_instance_fu_nests_within_reach_of_its_record() {
    let Some(data) = crate::common::shared_data("the_esicup_instance_fu_nests_within_reach_of_its_record") else {
        return;
    };
    let path = data.join("nesting/fu.json");
    let inst: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let (out, _) = nest(&path, 300_000);
    let density = check(&inst, out.path(), "fu");
    // the best known is 0.9239 (records.csv); the bench measures the default budget
    assert!(density > 0.75, "{density}");
}
