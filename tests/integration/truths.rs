//! Generated ground truths (`contour::truths`): surfaces with a known answer, sampled the way
//! real files are, through the whole job up to the independent check.
//!
//! `truths_hold_their_invariants` runs 102 cases in the normal test run and asserts what the
//! skin guarantees on every input. `truths_acceptance_table` (ignored: `cargo test --release
//! --test integration truths_acceptance -- --ignored --nocapture`) runs 1,200 and prints, per
//! family, how many miss each target of the skinning's acceptance (check strain ≤ 1e-4 on
//! developables, no folds, interpolation ≤ 1e-6 of the model size, ∫∫|K| ≤ 1.2× the truth).

use std::collections::BTreeMap;

use flatloft::contour::truths::{Family, Truth, truth};
use flatloft::contour::{self, ReadOptions, Source};
use flatloft::flatten::{self, FlattenOptions};
use flatloft::geom::Point2;
use flatloft::skin::{self, SkinOptions};
use flatloft::verify;

/// What one case measured.
#[derive(Debug)]
struct Measured {
    /// Largest check strain over the pieces.
    check: f64,
    /// Patches that turn inside out.
    inverted: usize,
    /// Flipped flat triangles over the pieces.
    flipped: usize,
    /// Interpolation error over the model size.
    interpolation: f64,
    /// Largest normal jump across patch edges, radians.
    g1: f64,
    /// ∫∫|K| dA of the skin.
    abs_curvature: f64,
    /// Energies: joint, independent, arc length.
    energies: (f64, f64, f64),
}

fn run(t: &Truth) -> Result<Measured, String> {
    let parsed = contour::read(
        t.json.as_bytes(),
        &Source::new("truth.json"),
        &ReadOptions::default(),
        &mut contour::NoIncludes,
    )
    .map_err(|e| format!("read: {e}"))?;
    let opts = SkinOptions::default();
    let s = skin::skin(&parsed.set, &opts).map_err(|e| format!("skin: {e}"))?;
    let tol = opts.mesh_tolerance.at_size(s.size);
    let steps = skin::choose_steps(&s.lattice, &s.chosen, tol, opts.max_mesh_steps);
    let grid = skin::grid(&s.lattice, &s.chosen, steps);
    let fopts = FlattenOptions::default();
    let mut pieces = flatten::flatten_strips(&grid.mesh, &fopts).map_err(|(k, e)| format!("flatten {k}: {e}"))?;
    let all: Vec<usize> = (0..pieces.len()).collect();
    let mut figures = verify::measure(&pieces, &s, &grid.mesh, &all);
    let vopts = verify::Options {
        mesh_tolerance: tol,
        max_growth: opts.mesh_max_growth,
        flatten: &fopts,
    };
    verify::refine(&s, grid, &vopts, &mut pieces, &mut figures);
    let check = figures
        .iter()
        .map(|f| f.check.as_ref().map_or(f64::INFINITY, |c| c.distortion.max_abs))
        .fold(0.0, f64::max);
    Ok(Measured {
        check,
        inverted: s.inversions.len(),
        flipped: pieces.iter().map(|p| p.flat.distortion.flipped_triangles).sum(),
        interpolation: s.interpolation_max_error / s.size,
        g1: s.g1_max_normal_jump,
        abs_curvature: s.total_abs_curvature,
        energies: (s.energies.joint, s.energies.independent, s.energies.arclength),
    })
}

/// The seeds of `family` in this run: every family draws from its own stream, and the
/// acceptance table uses seeds from 1000 on, which the normal run never sees.
fn cases(family: Family, seeds: std::ops::Range<u64>, airfoils: &[Vec<Point2>]) -> Vec<Truth> {
    seeds.map(|seed| truth(family, seed, airfoils)).collect()
}

#[test]
fn truths_hold_their_invariants() {
    let mut failures = Vec::new();
    for family in Family::ALL {
        for t in cases(family, 0..17, &[]) {
            match run(&t) {
                Err(e) => failures.push(format!("{} seed {}: {e} ({})", family.name(), t.seed, t.description)),
                Ok(m) => {
                    let (joint, independent, _) = m.energies;
                    let mut bad = Vec::new();
                    if m.interpolation > 1e-6 {
                        bad.push(format!("interpolation {:.2e} of the size", m.interpolation));
                    }
                    if m.flipped > 0 {
                        bad.push(format!("{} flipped flat triangles", m.flipped));
                    }
                    if joint > independent * (1.0 + 1e-9) + 1e-12 {
                        bad.push(format!(
                            "joint {joint:.4e} above the independent optimum's {independent:.4e}"
                        ));
                    }
                    if !bad.is_empty() {
                        failures.push(format!(
                            "{} seed {}: {} ({})",
                            family.name(),
                            t.seed,
                            bad.join("; "),
                            t.description
                        ));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of 102 cases fail:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The airfoils of ../shared/data/airfoils at unit chord, read through a wing file.
fn shared_airfoils() -> Vec<Vec<Point2>> {
    let Some(dir) = crate::common::shared_data("truths_acceptance_table (the .dat wings)") else {
        return Vec::new();
    };
    let mut files: Vec<_> = std::fs::read_dir(dir.join("airfoils"))
        .expect("airfoils folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "dat"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| {
            let wing = r#"{"units": "mm", "sections": [{"airfoil": "foil.dat", "chord": 1, "le": [0, 0, 0]}, {"airfoil": "foil.dat", "chord": 1, "le": [0, 1, 0]}]}"#;
            let dir = tempfile::tempdir().expect("temp dir");
            std::fs::copy(p, dir.path().join("foil.dat")).expect("copy the airfoil");
            let path = dir.path().join("wing.json");
            std::fs::write(&path, wing).expect("write");
            let parsed = crate::common::read_path(&path, &ReadOptions::default()).expect("the wing reads");
            let c = &parsed.set.curves[0];
            let mut pts: Vec<Point2> = c.points.iter().map(|q| Point2::new(q.coord(0), q.coord(2))).collect();
            if c.closed {
                pts.push(pts[0]);
            }
            pts
        })
        .collect()
}

/// One case through the real binary, as a user runs it: the service's memory and time
/// limits guard the run, and report.json gives the figures.
fn run_binary(t: &Truth, dir: &std::path::Path) -> Result<Measured, String> {
    let input = dir.join(format!("{}-{}.json", t.family.name().replace(' ', "-"), t.seed));
    std::fs::write(&input, &t.json).map_err(|e| e.to_string())?;
    let out = dir.join(format!("out-{}", t.seed));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .args(["run", "--max-memory-mb", "4096", "--timeout-s", "120", "--out"])
        .arg(&out)
        // options to compare, e.g. FLATLOFT_TRUTHS_ARGS="--surface loft"
        .args(
            std::env::var("FLATLOFT_TRUTHS_ARGS")
                .unwrap_or_default()
                .split_whitespace(),
        )
        .arg(&input)
        .output()
        .map_err(|e| e.to_string())?;
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr);
        return Err(err
            .lines()
            .rfind(|l| l.contains("error"))
            .unwrap_or("failed")
            .to_string());
    }
    let stem = input.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
    let text = std::fs::read_to_string(out.join(stem).join("report.json")).map_err(|e| e.to_string())?;
    let r: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let skin = &r["skin"];
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    let pieces = r["pieces"].as_array().cloned().unwrap_or_default();
    // the model size, as the skin measures it: the diagonal of the input's bounding box
    let doc: serde_json::Value = serde_json::from_str(&t.json).map_err(|e| e.to_string())?;
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in doc["curves"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|c| c["points"].as_array().cloned().unwrap_or_default())
    {
        for i in 0..3 {
            lo[i] = lo[i].min(f(&p[i]));
            hi[i] = hi[i].max(f(&p[i]));
        }
    }
    let size = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
    Ok(Measured {
        check: pieces.iter().map(|p| f(&p["check"]["max_abs"])).fold(0.0, f64::max),
        inverted: skin["inverted_patches"].as_u64().unwrap_or(0) as usize,
        flipped: pieces
            .iter()
            .map(|p| p["flipped_triangles"].as_u64().unwrap_or(0) as usize)
            .sum(),
        interpolation: f(&skin["interpolation_max_error"]) / size,
        g1: f(&skin["g1_max_normal_jump_rad"]),
        abs_curvature: f(&skin["total_abs_curvature"]),
        energies: (
            f(&skin["joint_energy"]),
            f(&skin["baseline_independent_energy"]),
            f(&skin["baseline_arclength_energy"]),
        ),
    })
}

#[test]
#[ignore = "1,200 cases through the binary, a quarter of an hour: the acceptance table of the skinning"]
fn truths_acceptance_table() {
    let airfoils = shared_airfoils();
    let per_family: u64 = std::env::var("FLATLOFT_TRUTHS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let dir = tempfile::tempdir().expect("temp dir");
    println!(
        "{:<20} {:>5} {:>6} {:>10} {:>6} {:>7} {:>8} {:>7} {:>9} {:>10} {:>10}",
        "family",
        "cases",
        "errors",
        "check>1e-4",
        "folds",
        "interp",
        "g1>1e-6",
        "K>1.2x",
        "joint>arc",
        "check med",
        "check max"
    );
    for family in Family::ALL {
        let foils: &[Vec<Point2>] = if family == Family::Wing && !airfoils.is_empty() {
            &airfoils
        } else {
            &[]
        };
        let truths = cases(family, 1000..1000 + per_family, foils);
        // two cases at a time, one per core
        let (left, right) = truths.split_at(truths.len() / 2);
        let (a, b) = std::thread::scope(|s| {
            let ha = s.spawn(|| left.iter().map(|t| (t, run_binary(t, dir.path()))).collect::<Vec<_>>());
            let hb = s.spawn(|| right.iter().map(|t| (t, run_binary(t, dir.path()))).collect::<Vec<_>>());
            (ha.join().expect("runs"), hb.join().expect("runs"))
        });
        let mut count: BTreeMap<&str, usize> = BTreeMap::new();
        let mut checks = Vec::new();
        for (t, result) in a.into_iter().chain(b) {
            let m = match result {
                Ok(m) => m,
                Err(e) => {
                    println!("  {} seed {}: {e} ({})", family.name(), t.seed, t.description);
                    *count.entry("errors").or_default() += 1;
                    continue;
                }
            };
            checks.push(m.check);
            let mut miss = |k: &'static str, bad: bool| *count.entry(k).or_default() += usize::from(bad);
            miss("check", family.developable() && m.check > 1e-4);
            miss("folds", m.inverted + m.flipped > 0);
            miss("interp", m.interpolation > 1e-6);
            miss("g1", m.g1 > 1e-6);
            miss(
                "curvature",
                !family.developable() && m.abs_curvature > 1.2 * t.abs_curvature,
            );
            miss("arc", m.energies.0 > m.energies.2 * (1.0 + 1e-9));
        }
        checks.sort_by(f64::total_cmp);
        let at = |q: f64| {
            checks
                .get(((checks.len() as f64 - 1.0) * q) as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        let c = |k: &str| count.get(k).copied().unwrap_or(0);
        println!(
            "{:<20} {:>5} {:>6} {:>10} {:>6} {:>7} {:>8} {:>7} {:>9} {:>10.2e} {:>10.2e}",
            family.name(),
            per_family,
            c("errors"),
            c("check"),
            c("folds"),
            c("interp"),
            c("g1"),
            c("curvature"),
            c("arc"),
            at(0.5),
            at(1.0)
        );
    }
}

/// A refinement by hidden strain halves faces along longest-edge paths, which run long
/// through the slivers of a cone's narrow end: each path stops at its strip's budget, so the
/// mesh the verify stage flattens again stays within `mesh_max_growth` of the grid.
#[test]
fn refinement_stays_within_its_budget_where_longest_edge_paths_run_long() {
    let t = truth(Family::Cone, 1030, &[]);
    let parsed = contour::read(
        t.json.as_bytes(),
        &Source::new("cone.json"),
        &ReadOptions::default(),
        &mut contour::NoIncludes,
    )
    .expect("reads");
    let opts = SkinOptions::default();
    let s = skin::skin(&parsed.set, &opts).expect("skins");
    let tol = opts.mesh_tolerance.at_size(s.size);
    let steps = skin::choose_steps(&s.lattice, &s.chosen, tol, opts.max_mesh_steps);
    let grid = skin::grid(&s.lattice, &s.chosen, steps);
    let growth = 1.0;
    let refinement = skin::Refinement {
        tolerance: tol,
        // the verify stage's strain limit for a strip whose check disagrees
        strain: 0.5 * flatten::AGREEMENT,
        min_edge: 0.1 * tol,
        max_growth: growth,
    };
    let mesh = grid.refined(
        &s.lattice,
        &s.chosen,
        &skin::Frozen::new(),
        &Default::default(),
        &refinement,
    );
    // each strip's budget is its growth times its own vertices (those on a shared curve count
    // in both strips)
    let budget: f64 = grid
        .mesh
        .strips
        .iter()
        .map(|faces| growth * faces.iter().flatten().collect::<std::collections::BTreeSet<_>>().len() as f64)
        .sum();
    assert!(mesh.refined_vertices > 0, "the case refines");
    assert!(
        mesh.refined_vertices as f64 <= budget,
        "added {} vertices against a budget of {budget}",
        mesh.refined_vertices
    );
}
