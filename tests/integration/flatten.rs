//! Flattening (issue 4): developable meshes unroll exactly, doubly curved ones match libigl's
//! ARAP (figures from ../shared/peers/selftest_results.json), bad topologies are refused, and
//! the skinned examples become cuttable pieces.

use std::f64::consts::PI;

use flatloft::flatten::{self, FlattenError, FlattenOptions, Objective, TriMesh};
use flatloft::geom::Point3;

/// The peer's `param_grid` from a function returning arrays.
fn grid(f: impl Fn(f64, f64) -> [f64; 3], nu: usize, nv: usize) -> TriMesh {
    TriMesh::grid(nu, nv, |u, v| {
        let p = f(u, v);
        Point3::new(p[0], p[1], p[2])
    })
}

fn sph(lon: f64, lat: f64) -> [f64; 3] {
    [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()]
}

fn band() -> TriMesh {
    let (lat0, lat1, lon) = (20f64.to_radians(), 30f64.to_radians(), 90f64.to_radians());
    grid(|u, v| sph(u * lon, lat0 + v * (lat1 - lat0)), 61, 9)
}

#[test]
fn developable_grids_unroll_exactly() {
    let cyl = grid(
        |u, v| [(u * 2.0 * PI / 3.0).cos(), (u * 2.0 * PI / 3.0).sin(), 0.5 * v],
        61,
        16,
    );
    let ha = 30f64.to_radians();
    let cone = grid(
        |u, v| {
            let s = 1.0 + 0.5 * v;
            [
                s * ha.sin() * (u * PI).cos(),
                s * ha.sin() * (u * PI).sin(),
                s * ha.cos(),
            ]
        },
        61,
        16,
    );
    for (name, m) in [("cylinder", cyl), ("cone", cone)] {
        let f = flatten::flatten(&m, None, &FlattenOptions::default()).unwrap();
        let d = &f.distortion;
        assert!(d.max_abs <= 1e-6, "{name}: {}", d.max_abs);
        assert_eq!((d.flipped_triangles, d.boundary_self_intersections), (0, 0));
        assert!((d.area_2d / d.area_3d - 1.0).abs() < 1e-6);
    }
}

#[test]
fn l2_matches_libigl_arap_on_the_peer_meshes() {
    // libigl ARAP (selftest_results.json): band max 0.2555451 %, rms 0.0876216 %; saddle max
    // 4.471323 %, rms 1.130414 %
    // cap (the peer's sphere_cap30, the same mesh face for face): max 3.5124856 %, rms 1.3161311 %
    let hypar = grid(|u, v| [u - 0.5, v - 0.5, (u - 0.5) * (v - 0.5)], 31, 31);
    for (name, m, max, rms) in [
        ("band", band(), 0.002555450627393263, 0.0008762160170070071),
        ("saddle", hypar, 0.04471323016344053, 0.011304138206694275),
        (
            "cap",
            TriMesh::spherical_cap(30f64.to_radians(), 24),
            0.035124856348024425,
            0.013161311242116678,
        ),
    ] {
        let d = flatten::flatten(&m, None, &FlattenOptions::default())
            .unwrap()
            .distortion;
        assert!(
            d.max_abs <= max * (1.0 + 1e-4),
            "{name}: max {} vs libigl {max}",
            d.max_abs
        );
        assert!(d.rms <= 1.02 * rms, "{name}: rms {} vs libigl {rms}", d.rms);
        assert_eq!(d.flipped_triangles, 0);
    }
}

#[test]
fn minimax_lowers_the_largest_strain() {
    let mut o = FlattenOptions::default();
    let l2 = flatten::flatten(&band(), None, &o).unwrap().distortion;
    o.objective = Objective::Minimax;
    let mm = flatten::flatten(&band(), None, &o).unwrap().distortion;
    assert!(
        mm.max_abs < 0.8 * l2.max_abs,
        "minimax {} vs l2 {}",
        mm.max_abs,
        l2.max_abs
    );
    assert!(
        mm.max_abs >= 0.00064 * 0.9,
        "cannot beat the strip floor Kw²/48 = 0.064 %"
    );
}

/// Issue 4: on the 30° cap, minimax comes within 1.25 × Milnor's floor (2.305 %; libigl's
/// ARAP reaches 3.51 %), and the floor found on the mesh itself lies between the two.
#[test]
fn minimax_on_the_cap_comes_near_milnors_floor() {
    let cap = TriMesh::spherical_cap(30f64.to_radians(), 24);
    let mut o = FlattenOptions::default();
    o.objective = Objective::Minimax;
    let f = flatten::flatten(&cap, None, &o).unwrap();
    let milnor = flatten::milnor(1.0, 30f64.to_radians());
    assert!((milnor - 0.02305).abs() < 1e-5);
    let d = &f.distortion;
    assert!(d.max_abs <= 1.25 * milnor, "minimax {} vs floor {milnor}", d.max_abs);
    assert_eq!((d.flipped_triangles, d.boundary_self_intersections), (0, 0));
    let found = flatten::disk_floor(&cap, &f.disk.boundary, flatten::CENTRES);
    assert!(found.strain <= milnor && found.strain >= 0.95 * milnor, "{found:?}");
    assert!(
        d.principal_max >= found.strain,
        "the floor bounds every flattening: {} < {found:?}",
        d.principal_max
    );
}

#[test]
fn topologies_that_are_not_disks_are_refused_with_what_was_found() {
    // a closed tetrahedron
    let tet = TriMesh {
        positions: vec![
            Point3::new(0., 0., 0.),
            Point3::new(1., 0., 0.),
            Point3::new(0., 1., 0.),
            Point3::new(0., 0., 1.),
        ],
        faces: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    };
    let e = flatten::flatten(&tet, None, &FlattenOptions::default()).unwrap_err();
    assert!(matches!(&e, FlattenError::NotADisk(m) if m.contains("closed")), "{e}");
    // an annulus: a cylinder all the way round
    let mut ring = grid(|u, v| [(u * 2.0 * PI).cos(), (u * 2.0 * PI).sin(), v], 13, 3);
    let n = ring.positions.len() as u32;
    for f in ring.faces.iter_mut() {
        for v in f.iter_mut() {
            if *v >= n - 3 {
                *v -= n - 3; // the last column is the first
            }
        }
    }
    let e = flatten::flatten(&ring, None, &FlattenOptions::default()).unwrap_err();
    assert!(e.to_string().contains("2 boundary loops"), "{e}");
    // three faces on one edge
    let fan = TriMesh {
        positions: vec![
            Point3::new(0., 0., 0.),
            Point3::new(1., 0., 0.),
            Point3::new(0., 1., 0.),
            Point3::new(0., -1., 0.),
            Point3::new(0., 0., 1.),
        ],
        faces: vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    };
    let e = flatten::flatten(&fan, None, &FlattenOptions::default()).unwrap_err();
    assert!(e.to_string().contains("shared by 3 faces"), "{e}");
}

#[test]
fn skinned_developable_examples_flatten_without_strain() {
    for (file, max_strain) in [("cone_ellipses.json", 1e-4), ("oblique_cylinder.csv", 1e-4)] {
        let out = crate::common::process_example(file);
        assert!(!out.report.pieces.is_empty());
        for p in &out.report.pieces {
            assert!(p.strain.max_abs <= max_strain, "{file} {}: {}", p.id, p.strain.max_abs);
            assert_eq!((p.flipped_triangles, p.boundary_self_intersections), (0, 0));
            assert!(p.cut_length > 0.0, "closed contours give annular strips, cut open");
        }
    }
}

/// Issue 4's developable truths on open strips: the tapered untwisted wing example and the
/// helix's tangent developable flatten with max strain ≤ 1e-4 and seams matching to 1e-5.
#[test]
fn developable_open_strips_flatten_without_strain() {
    let wing = crate::common::process_example("naca0012_wing.json");
    for p in &wing.report.pieces {
        assert!(p.strain.max_abs <= 1e-4, "wing {}: {}", p.id, p.strain.max_abs);
        assert!(p.seam_mismatch.expect("a strip piece") <= 1e-5, "wing {}", p.id);
        assert_eq!((p.flipped_triangles, p.boundary_self_intersections), (0, 0));
    }
    use flatloft::skin::{self, SkinOptions};
    // three curves, so that the middle one is a seam between two pieces
    let set = flatloft::contour::synth::helix_tangent_developable(100.0, 30.0, &[20.0, 50.0, 80.0], 0.75, 40);
    let s = skin::skin(&set, &SkinOptions::default()).unwrap();
    let mesh = skin::tessellate(&s.lattice, &s.chosen, 3);
    let pieces = flatten::flatten_strips(&mesh, &FlattenOptions::default()).unwrap();
    assert_eq!(pieces.len(), 2);
    for (i, p) in pieces.iter().enumerate() {
        let d = &p.flat.distortion;
        assert!(d.max_abs <= 1e-4, "helix piece {i}: {}", d.max_abs);
        assert_eq!((d.flipped_triangles, d.boundary_self_intersections), (0, 0));
        let seam = flatten::seam_mismatch(&pieces, i);
        eprintln!(
            "helix tangent developable piece {i}: max strain {:.3e}, seam {seam:.3e}",
            d.max_abs
        );
        assert!(seam <= 1e-5, "helix piece {i}: seam {seam}");
    }
}

#[test]
fn annular_strips_are_cut_along_a_bridge_where_the_option_says() {
    use flatloft::flatten::CutChoice;
    let auto = crate::common::process_example("duct.obj");
    for p in &auto.report.pieces {
        let c = p.cut.as_ref().expect("a duct's strips are annular");
        // four evenly spaced, and up to two more through the worst places they leave
        assert_eq!(c.chosen, "auto", "{}", p.id);
        assert!((4..=6).contains(&c.compared), "{}: {}", p.id, c.compared);
        assert!(p.cut_length > 0.0);
    }
    let curves = &auto.report.curves;
    for f in [0.0, 0.37] {
        let mut cfg = flatloft::pipeline::PipelineConfig::default();
        cfg.flatten.cut = CutChoice::At(f);
        let out = crate::common::process_example_with("duct.obj", &cfg);
        assert_eq!(out.report.flatten.cut, format!("{f}"));
        for (k, p) in out.report.pieces.iter().enumerate() {
            let c = p.cut.as_ref().unwrap();
            assert_eq!((c.chosen.as_str(), c.compared), ("option", 1), "{}", p.id);
            // the nearest sample of the lower contour: within one sample spacing of f
            let spacing = 1.0 / curves[k].samples as f64;
            let off = (c.at - f).rem_euclid(1.0).min((f - c.at).rem_euclid(1.0));
            assert!(off <= spacing, "{}: cut at {} for {f}", p.id, c.at);
            assert!((c.lower_sample as usize) < curves[k].samples);
            assert!((c.upper_sample as usize) < curves[k + 1].samples);
            assert_eq!((p.flipped_triangles, p.boundary_self_intersections), (0, 0));
        }
    }
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .args(["run", "--cut", "1.5", "x.csv"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("0 <= f < 1"));
}

#[test]
fn every_example_flattens_into_cuttable_pieces_with_vt() {
    let dir = tempfile::tempdir().unwrap();
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .arg("run")
        .args(
            std::fs::read_dir(crate::common::root().join("watch/examples"))
                .unwrap()
                .filter_map(|e| {
                    let p = e.unwrap().path();
                    p.is_file().then_some(p)
                }),
        )
        .arg("--out")
        .arg(dir.path())
        .status()
        .unwrap();
    assert!(status.success());
    let mut jobs = 0;
    for e in std::fs::read_dir(dir.path()).unwrap() {
        let job = e.unwrap().path();
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(job.join("report.json")).unwrap()).unwrap();
        let obj = std::fs::read_to_string(job.join("surface.obj")).unwrap();
        let pieces = report["pieces"].as_array().unwrap();
        assert_eq!(pieces.len(), report["curves"].as_array().unwrap().len() - 1);
        for p in pieces {
            assert_eq!(p["flipped_triangles"], 0, "{}", job.display());
            assert_eq!(p["boundary_self_intersections"], 0, "{}", job.display());
        }
        assert!(
            obj.contains("\nvt ")
                && obj
                    .lines()
                    .filter(|l| l.starts_with("f "))
                    .all(|l| l
                        .split_whitespace()
                        .skip(1)
                        .all(|t| t.split('/').count() == 3 && !t.contains("//")))
        );
        jobs += 1;
    }
    assert_eq!(jobs, 7);
}

#[test]
fn flatten_cli_writes_flat_obj_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("band.obj");
    let m = band();
    let mut s = String::new();
    for p in &m.positions {
        s.push_str(&format!("v {} {} {}\n", p.coord(0), p.coord(1), p.coord(2)));
    }
    for f in &m.faces {
        s.push_str(&format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1));
    }
    std::fs::write(&mesh, s).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .args(["flatten"])
        .arg(&mesh)
        .arg("--out")
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let flat = std::fs::read_to_string(dir.path().join("o/band/flat.obj")).unwrap();
    assert_eq!(flat.lines().filter(|l| l.starts_with("vt ")).count(), m.positions.len());
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("o/band/report.json")).unwrap()).unwrap();
    assert!(r["pieces"][0]["strain"]["max_abs"].as_f64().unwrap() < 0.0026);
    // the floor of a disk across the band (width 10° on the unit sphere): Milnor's bound for a
    // radius of 5° is 0.0635 %; the mesh's own disk gets most of it, and the ratio is at least 1
    let floor = r["pieces"][0]["floor"]["milnor"].as_f64().unwrap();
    assert!(floor > 0.0004 && floor <= 0.000635, "{floor}");
    assert!(r["pieces"][0]["max_over_floor"].as_f64().unwrap() >= 1.0);
    // a closed mesh is refused, naming what was found
    let closed = dir.path().join("tet.obj");
    std::fs::write(
        &closed,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .args(["flatten"])
        .arg(&closed)
        .arg("--out")
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a disk: the mesh is closed"));
}

#[test]
fn cdt_check_reproduces_the_solver_on_a_linear_lift() {
    // lifting each CDT node linearly inside the solver's triangle is the solver's own map: the
    // check then agrees with the solver's strain except on CDT edges that cross a crease between
    // two solver triangles, whose 3D chord is shorter than the unfolded length
    let cyl = grid(
        |u, v| [(u * 2.0 * PI / 3.0).cos(), (u * 2.0 * PI / 3.0).sin(), 0.5 * v],
        31,
        9,
    );
    let band = band();
    for (name, m) in [("cylinder", cyl), ("band", band)] {
        let f = flatten::flatten(&m, None, &FlattenOptions::default()).unwrap();
        let lift = |face: usize, b: [f64; 3]| {
            let c = m.faces[face].map(|i| m.positions[i as usize]);
            (Point3::affine(&c, &b), (c[1] - c[0]).cross(c[2] - c[0]).normalize())
        };
        let c = flatten::check(
            &m.positions,
            &f.uv,
            &m.faces,
            &f.disk.boundary,
            lift,
            &Default::default(),
        )
        .unwrap();
        eprintln!(
            "{name}: solver max {:.3e} rms {:.3e}; check max {:.3e} rms {:.3e} ({} faces)",
            f.distortion.max_abs, f.distortion.rms, c.distortion.max_abs, c.distortion.rms, c.faces
        );
        assert!(c.faces > 0);
        assert!(c.distortion.max_abs <= f.distortion.max_abs + 1e-3, "{name}");
        assert!((c.distortion.rms - f.distortion.rms).abs() <= 5e-4, "{name}");
        // measured on the solver's mesh itself (chords between points of its faces), the
        // check is the solver's map sampled by other triangles
        eprintln!("{name}: on the solver's mesh {:.3e}", c.on_mesh_max_abs);
        assert!(c.on_mesh_max_abs <= f.distortion.max_abs + 1e-3, "{name}");
    }
}

#[test]
fn rulings_of_a_developable_piece_keep_their_length() {
    use flatloft::skin::{self, SkinOptions};
    let set = flatloft::contour::synth::oblique_cylinder(150.0, 200.0, 0.25, 2, 40);
    let s = skin::skin(&set, &SkinOptions::default()).unwrap();
    let mesh = skin::tessellate(&s.lattice, &s.chosen, 3);
    let pieces = flatten::flatten_strips(&mesh, &FlattenOptions::default()).unwrap();
    let p = &pieces[0];
    assert_eq!(p.rulings.len(), mesh.bridges[0].len(), "every bridge is a ruling");
    // a ruling is a straight line of the surface: flat, it is as long as in 3D, up to the
    // piece's own strain (the skinned cylinder is developable only to its skinning energy)
    let tol = (2.0 * p.flat.distortion.max_abs).max(1e-5);
    for (r, &(i, j)) in p.rulings.iter().zip(&mesh.bridges[0]) {
        let a = mesh.positions[mesh.corners[&(0, i)].index()];
        let b = mesh.positions[mesh.corners[&(1, j)].index()];
        let l2 = r[0].distance(r[1]);
        let e = (l2 / a.distance(b) - 1.0).abs();
        assert!(
            e <= tol,
            "ruling {i}-{j}: {l2} vs {} ({e:.2e} > tol {tol:.2e})",
            a.distance(b)
        );
    }
}

#[test]
fn the_cdt_check_on_the_design_surface_agrees_with_the_solver() {
    // the pipeline's check: the CDT nodes lifted onto the G1 surface, its edges measured along
    // it (an edge whose normals turn by more than 10° in halves, lifted again). It differs
    // from the solver's figures by the tessellation's own chord effect (the solver measures
    // against its flat triangles, the check against the surface): small on pieces of a few
    // dozen triangles, larger on the wing, whose nose turns the normal by more than a
    // right angle across one check triangle (which is why long edges are measured in halves)
    for (file, tol) in [
        ("oblique_cylinder.csv", 1.5e-3),
        ("cone_ellipses.json", 1.5e-3),
        ("duct.obj", 2e-3),
        ("wigley_hull.dxf", 2.5e-3),
        ("naca0012_wing.json", 2e-2),
    ] {
        let out = crate::common::process_example(file);
        // a clean skin: no patch turns inside out
        assert_eq!(out.report.skin.inverted_patches, 0, "{file}");
        for p in &out.report.pieces {
            assert_eq!(p.inverted_patches, Some(0), "{file} {}", p.id);
            let c = p
                .check
                .as_ref()
                .unwrap_or_else(|| panic!("{file}: {} has a check", p.id));
            eprintln!(
                "{file} {}: solver {:.3e}, check {:.3e}, on the solver's mesh {:.3e} ({} faces)",
                p.id, p.strain.max_abs, c.max_abs, c.on_mesh_max_abs, c.faces
            );
            // the check's triangles on the solver's own mesh sample the solver's map in other
            // directions than its edges: on these clean pieces they find what its edges find
            assert!(
                (c.on_mesh_max_abs - p.strain.max_abs).abs() <= tol,
                "{file} {}: on the mesh {:.3e}",
                p.id,
                c.on_mesh_max_abs
            );
            assert!(
                c.max_abs_difference <= tol,
                "{file} {}: {:.3e}",
                p.id,
                c.max_abs_difference
            );
            assert!(c.agrees && c.tolerance >= tol, "{file} {}", p.id);
        }
    }
    // the skiff's stem curls across the grid's triangles, where the check and the solver part,
    // so the pipeline refines that strip's mesh where the surface bows from its chords; the
    // solver then sees the stem's strain and the check confirms it, with no warning left
    let skiff = crate::common::process_example("skiff_offsets.csv");
    assert_eq!(skiff.report.skin.inverted_patches, 0);
    assert!(skiff.report.skin.mesh.refined_vertices > 0);
    assert!(
        skiff.report.warnings.iter().all(|w| !w.contains("independent check")),
        "{:?}",
        skiff.report.warnings
    );
    for p in &skiff.report.pieces {
        let c = p.check.as_ref().expect("a check");
        eprintln!(
            "skiff {}: solver {:.3e}, check {:.3e}",
            p.id, p.strain.max_abs, c.max_abs
        );
        assert!(
            c.agrees && c.max_abs_difference <= 3e-3,
            "{} {}",
            p.id,
            c.max_abs_difference
        );
    }
    let stem = &skiff.report.pieces[1];
    assert!(
        stem.strain.max_abs > 0.015,
        "the stem's strain is seen: {}",
        stem.strain.max_abs
    );
}

/// The check's lift is one map: a point on an edge between two patches lifts to the same
/// surface point from either face (the search walks into the neighbouring patch instead of
/// following a patch's formula beyond its domain), and it is never further from the face's
/// point than the surface point at the interpolated patch parameters.
#[test]
fn the_lift_agrees_across_patch_edges_and_is_no_worse_than_the_parameters() {
    use flatloft::skin::{self, SkinOptions};
    use std::collections::HashMap;
    let set = flatloft::contour::synth::elliptic_cone(400.0, 250.0, 600.0, 0.55, 3, &[48, 36, 30], 0.35);
    let s = skin::skin(&set, &SkinOptions::default()).unwrap();
    let mesh = skin::tessellate(&s.lattice, &s.chosen, 3);
    let (mut pairs, mut worst_pair, mut worse_than_start) = (0, 0.0f64, 0usize);
    for k in 0..mesh.strips.len() {
        let tris = s.chosen.paths[k].triangles();
        // faces on either side of each mesh edge
        let mut by_edge: HashMap<(flatloft::skin::VertexId, flatloft::skin::VertexId), Vec<(usize, usize)>> =
            HashMap::new();
        for (f, face) in mesh.strips[k].iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (face[e], face[(e + 1) % 3]);
                by_edge.entry((a.min(b), a.max(b))).or_default().push((f, e));
            }
        }
        let bary_of = |e: usize, t: f64| {
            let mut b = [0.0; 3];
            b[e] = 1.0 - t;
            b[(e + 1) % 3] = t;
            b
        };
        for sides in by_edge.values() {
            let [(f, e), (g, d)] = sides[..] else { continue };
            if mesh.face_params[k][f].0 == mesh.face_params[k][g].0 {
                continue; // inside one patch
            }
            // the same point of the edge, seen from each face (its own vertex order)
            let t_f = 0.37;
            let t_g = if mesh.strips[k][g][d] == mesh.strips[k][f][e] {
                t_f
            } else {
                1.0 - t_f
            };
            let (pf, _) = s.lift(&mesh, k, &tris, f, bary_of(e, t_f));
            let (pg, _) = s.lift(&mesh, k, &tris, g, bary_of(d, t_g));
            worst_pair = worst_pair.max(pf.distance(pg));
            pairs += 1;
        }
        // no worse than the surface at the interpolated parameters
        for (f, face) in mesh.strips[k].iter().enumerate() {
            let (ti, uv) = mesh.face_params[k][f];
            let b = [0.2, 0.5, 0.3];
            let target = flatloft::geom::Point3::affine(&face.map(|i| mesh.positions[i.index()]), &b);
            let (u, v) = (
                b[0] * uv[0][0] + b[1] * uv[1][0] + b[2] * uv[2][0],
                b[0] * uv[0][1] + b[1] * uv[1][1] + b[2] * uv[2][1],
            );
            let start = s
                .chosen
                .patch(&s.lattice, k, tris[ti as usize])
                .point(u, v)
                .distance(target);
            let (p, _) = s.lift(&mesh, k, &tris, f, b);
            if p.distance(target) > start * (1.0 + 1e-9) + 1e-12 {
                worse_than_start += 1;
            }
        }
    }
    eprintln!("{pairs} patch edges, largest disagreement {worst_pair:.3e} mm");
    assert!(pairs > 100);
    assert!(worst_pair < 1e-6, "{worst_pair}");
    assert_eq!(worse_than_start, 0);
}

/// Plane cuts of a triangulated cylinder (24 facets, each quad split by a diagonal), as a
/// body scan's sections are: each level's points alternate between the facet edges (where
/// the polygon turns by 15°) and the diagonals (where it runs straight on), at a different
/// height fraction per level.
fn faceted_cylinder_cuts(levels: usize) -> String {
    let (r, facets) = (100.0f64, 24usize);
    let vertex = |k: usize| {
        let a = 2.0 * PI * k as f64 / facets as f64;
        [r * a.cos(), r * a.sin()]
    };
    let mut curves = Vec::new();
    for l in 0..levels {
        let f = 0.15 + 0.7 * ((l * 7) % levels) as f64 / levels as f64;
        let z = 40.0 * l as f64;
        let mut pts = Vec::new();
        for k in 0..facets {
            let (a, b) = (vertex(k), vertex(k + 1));
            pts.push(format!("[{:.6},{:.6},{z}]", a[0], a[1]));
            pts.push(format!(
                "[{:.6},{:.6},{z}]",
                a[0] + f * (b[0] - a[0]),
                a[1] + f * (b[1] - a[1])
            ));
        }
        curves.push(format!("{{\"closed\": true, \"points\": [{}]}}", pts.join(",")));
    }
    format!("{{\"units\": \"mm\", \"curves\": [{}]}}", curves.join(","))
}

/// Raw cuts of a mesh are faired (auto): every level becomes a B-spline within the fairing
/// tolerance of its points, and the cylinder they cut flattens as a cylinder — its pieces'
/// strain far below what the facets' kinks would give, and the check agrees. With fairing off
/// the curves run through every point and none is reported faired.
#[test]
fn raw_mesh_cuts_are_faired_and_flatten_as_the_body_they_cut() {
    use flatloft::contour::{NoIncludes, Source};
    use flatloft::pipeline::{self, NoClock, PipelineConfig};
    use flatloft::skin::{FairMode, FairOptions};
    let json = faceted_cylinder_cuts(5);
    let run_with = |mode: FairMode, rel: f64| {
        let mut cfg = PipelineConfig::default();
        let mut fair = FairOptions::DEFAULT;
        fair.mode = mode;
        fair.tolerance.rel = rel;
        cfg.skin = cfg.skin.with_fair(fair);
        pipeline::process(
            json.as_bytes(),
            &Source::new("cuts.json"),
            &mut NoIncludes,
            &cfg,
            &mut NoClock,
        )
        .unwrap()
    };
    let run = |mode: FairMode| run_with(mode, FairOptions::DEFAULT.tolerance.rel);
    let out = run(FairMode::Auto);
    let size = (200.0f64.powi(2) * 2.0 + 160.0f64.powi(2)).sqrt();
    let tol = FairOptions::DEFAULT.tolerance.rel * size;
    for c in &out.report.curves {
        let f = c
            .faired
            .as_ref()
            .unwrap_or_else(|| panic!("curve {} is not faired", c.index));
        assert!(f.max_deviation <= tol + 1e-9 && f.roughness >= 0.8, "{f:?}");
        assert!(f.control_points < c.input_points, "{f:?}");
    }
    for p in &out.report.pieces {
        assert!(p.strain.max_abs < 2e-3, "{}: {}", p.id, p.strain.max_abs);
        assert_eq!((p.flipped_triangles, p.boundary_self_intersections), (0, 0));
        assert!(p.check.as_ref().unwrap().agrees, "{}", p.id);
    }
    let html = String::from_utf8(out.files.iter().find(|(n, _)| n == "report.html").unwrap().1.clone()).unwrap();
    assert!(
        html.contains("5 (5 faired, input points within"),
        "the HTML counts them"
    );
    let off = run(FairMode::Off);
    assert!(off.report.curves.iter().all(|c| c.faired.is_none()));
    assert!(off.report.warnings.iter().all(|w| !w.contains("fairing tolerance")));
    // a tolerance far below the facets' sagitta (0.02 mm here): nothing can be faired, and
    // the report says so for every curve rather than staying silent
    let tight = run_with(FairMode::Auto, 1e-7);
    assert!(tight.report.curves.iter().all(|c| c.faired.is_none()));
    let said = tight
        .report
        .warnings
        .iter()
        .filter(|w| w.contains("are noisy") && w.contains("fairing tolerance"))
        .count();
    assert_eq!(said, 5, "{:?}", tight.report.warnings);
}

/// A contour's corner continues across the strips as a crease (`skin::Crossings`):
/// on a cone over a section with a corner (developable, its crease a straight line through the
/// apex), every corner is joined to the next section's corner by a bridge of the chosen
/// assembly, the surface is G1 everywhere else, and every piece unrolls without strain, as
/// the independent check confirms. With one tangent plane per sample, the patches on one
/// side of each corner would twist through it.
#[test]
fn creased_cones_keep_their_crease_and_unroll_without_strain() {
    use flatloft::contour::synth;
    use flatloft::pipeline::PipelineConfig;
    use flatloft::skin;
    use flatloft::verify;
    for closed in [false, true] {
        let set = synth::creased_cone(closed, 4, 150.0, 500.0, 49);
        let cfg = PipelineConfig::default();
        let s = skin::skin(&set, &cfg.skin).unwrap();
        let lat = &s.lattice;
        for k in 0..lat.len() - 1 {
            let corner = |c: usize| -> Vec<usize> { (0..lat.count(c)).filter(|&i| lat.samples[c][i].corner).collect() };
            let (lo, up) = (corner(k), corner(k + 1));
            assert_eq!((lo.len(), up.len()), (1, 1), "closed {closed}, strip {k}");
            assert_eq!(
                lat.crossings[k].forced,
                vec![(lo[0], up[0])],
                "closed {closed}, strip {k}"
            );
            let (m, n) = (lat.count(k), lat.count(k + 1));
            let joined = s.chosen.paths[k]
                .bridges()
                .iter()
                .any(|&(i, j)| (i % m, j % n) == (lo[0], up[0]));
            assert!(joined, "closed {closed}, strip {k}: the corners are not joined");
        }
        assert!(
            s.g1_max_normal_jump <= 1e-9,
            "closed {closed}: G1 {}",
            s.g1_max_normal_jump
        );
        assert!(s.inversions.is_empty(), "closed {closed}");
        let tol = cfg.skin.mesh_tolerance.at_size(s.size);
        let steps = skin::choose_steps(&s.lattice, &s.chosen, tol, cfg.skin.max_mesh_steps);
        let grid = skin::grid(&s.lattice, &s.chosen, steps);
        let pieces = flatten::flatten_strips(&grid.mesh, &cfg.flatten).unwrap();
        let all: Vec<usize> = (0..pieces.len()).collect();
        let figures = verify::measure(&pieces, &s, &grid.mesh, &all);
        for (p, f) in pieces.iter().zip(&figures) {
            let d = &p.flat.distortion;
            let c = f.check.as_ref().expect("a check");
            eprintln!(
                "creased cone (closed {closed}) piece {}: strain {:.2e}, check {:.2e}",
                p.strip, d.max_abs, c.distortion.max_abs
            );
            assert!(d.max_abs <= 1e-4, "closed {closed}, piece {}: {}", p.strip, d.max_abs);
            assert_eq!((d.flipped_triangles, d.boundary_self_intersections), (0, 0));
            assert!(c.agrees(d.max_abs), "closed {closed}, piece {}", p.strip);
        }
    }
}
