//! The skinning stage against analytic truth (issue 3): developable surfaces are recovered
//! (energy → 0 under refinement, far below a plain loft), non-developable controls are not,
//! the surface is G1 and interpolates the contours.

use flatloft::contour::{self, ContourSet, NoIncludes, ReadOptions, Source, synth};
use flatloft::skin::{self, SamplingOptions, Skin, SkinOptions};

fn skin_at(set: &ContourSet, refine: f64) -> Skin {
    let opts = SkinOptions::default().with_sampling(SamplingOptions::default().refined(refine));
    skin::skin(set, &opts).expect("skins")
}

fn wing(twist_deg: f64) -> ContourSet {
    let j = format!(
        r#"{{"units": "m", "sections": [
        {{"naca": "0012", "points": 41, "chord": 0.8059, "le": [0, 0, 0]}},
        {{"naca": "0012", "points": 41, "chord": 0.4529, "le": [0.6907, 1.1963, 0], "twist_deg": {twist_deg}, "twist_axis": 0.25}}]}}"#
    );
    contour::read(
        j.as_bytes(),
        &Source::new("wing.json"),
        &ReadOptions::default(),
        &mut NoIncludes,
    )
    .unwrap()
    .set
}

/// The developable cases of the issue.
fn developable_cases() -> Vec<(&'static str, ContourSet)> {
    vec![
        (
            "cone, 2 closed curves, rotated starts, different counts",
            synth::elliptic_cone(400.0, 250.0, 600.0, 0.55, 2, &[48, 36], 0.35),
        ),
        (
            "cone, 3 closed curves, rotated, uneven counts",
            synth::elliptic_cone(400.0, 250.0, 600.0, 0.55, 3, &[48, 36, 30], 0.35),
        ),
        (
            "cone, non-uniform input sampling",
            synth::elliptic_cone_warped(300.0, 300.0, 500.0, 0.5, 2, &[40, 40], 0.0, 0.6),
        ),
        (
            "elliptic cone, non-uniform sampling, rotated",
            synth::elliptic_cone_warped(400.0, 250.0, 600.0, 0.55, 2, &[44, 36], 0.5, 0.5),
        ),
        (
            "cylinder cut by non-parallel planes",
            synth::oblique_cylinder(150.0, 200.0, 0.25, 3, 40),
        ),
    ]
}

#[test]
fn developable_truths_are_recovered() {
    let mut notes = Vec::new();
    for (name, set) in developable_cases() {
        let coarse = skin_at(&set, 1.0);
        let fine = skin_at(&set, 0.5);
        let e = (coarse.energies, fine.energies);
        notes.push(format!(
            "{name}: joint {:.3e} -> {:.3e} (x{:.1}), independent {:.3e}, arc-length {:.3e}",
            e.0.joint,
            e.1.joint,
            e.0.joint / e.1.joint,
            e.1.independent,
            e.1.arclength
        ));
        for s in [&coarse, &fine] {
            let en = s.energies;
            assert!(
                en.joint <= en.independent + 1e-12 && en.joint <= en.arclength + 1e-12,
                "{name}: joint {en:?}"
            );
            assert!(s.g1_max_normal_jump <= 1e-6, "{name}: G1 {}", s.g1_max_normal_jump);
            assert!(
                s.interpolation_max_error <= 1e-9 * set.unit.mm_per_unit(),
                "{name}: {}",
                s.interpolation_max_error
            );
        }
        assert!(
            e.1.joint * 3.0 <= e.0.joint,
            "{name}: joint energy falls less than 3x per halving: {:.3e} -> {:.3e}",
            e.0.joint,
            e.1.joint
        );
    }
    eprintln!("{}", notes.join("\n"));
}

/// A loft aligns closed sections before it pairs them, and so does the arc-length baseline:
/// rotating where the file starts each level of a cone leaves its energy as it was with the
/// starts lined up (within what the samples' own placement changes).
#[test]
fn the_arc_length_baseline_aligns_rotated_starts() {
    for rotate in [0.35, 1.3, 2.9] {
        let lined = synth::elliptic_cone(400.0, 250.0, 600.0, 0.55, 3, &[48, 36, 30], 0.0);
        let turned = synth::elliptic_cone(400.0, 250.0, 600.0, 0.55, 3, &[48, 36, 30], rotate);
        let (a, b) = (skin_at(&lined, 1.0).energies, skin_at(&turned, 1.0).energies);
        eprintln!(
            "rotate {rotate}: arc-length {:.3e} lined up, {:.3e} turned; joint {:.3e}",
            a.arclength, b.arclength, b.joint
        );
        assert!(
            (b.arclength / a.arclength - 1.0).abs() < 0.25,
            "rotate {rotate}: {:.3e} vs {:.3e}",
            b.arclength,
            a.arclength
        );
    }
}

/// Issue 3: the untwisted tapered wing's energy falls at least 3x per halving. Its sections are
/// scaled copies, sampled at shared arc-length fractions (`sampling::share_fractions`).
#[test]
fn untwisted_wing_converges_3x_per_halving() {
    let set = wing(0.0);
    let (a, b) = (skin_at(&set, 1.0).energies.joint, skin_at(&set, 0.5).energies.joint);
    eprintln!("untwisted wing: joint {a:.3e} -> {b:.3e} (x{:.1})", a / b);
    assert!(b * 3.0 <= a, "{a:.3e} -> {b:.3e}");
}

fn helix() -> ContourSet {
    synth::helix_tangent_developable(100.0, 30.0, &[20.0, 80.0], 0.75, 40)
}

/// Issue 3: on the tangent developable of a helix the energy falls at least 3x per halving
/// (both curves are helices on one axis with one pitch: shared arc-length fractions).
#[test]
fn helix_tangent_developable_converges_3x_per_halving() {
    let (a, b) = (
        skin_at(&helix(), 1.0).energies.joint,
        skin_at(&helix(), 0.5).energies.joint,
    );
    eprintln!("helix tangent developable: joint {a:.3e} -> {b:.3e} (x{:.1})", a / b);
    assert!(b * 3.0 <= a, "{a:.3e} -> {b:.3e}");
}

#[test]
fn helix_tangent_developable_energy_falls_under_refinement() {
    let (coarse, fine) = (skin_at(&helix(), 1.0), skin_at(&helix(), 0.5));
    assert!(fine.energies.joint * 2.5 <= coarse.energies.joint);
    assert!(fine.energies.joint <= fine.energies.independent.min(fine.energies.arclength));
    assert!(fine.g1_max_normal_jump <= 1e-6 && fine.interpolation_max_error <= 1e-9);
}

#[test]
fn untwisted_wing_is_developable_and_beats_independent() {
    let coarse = skin_at(&wing(0.0), 1.0);
    let fine = skin_at(&wing(0.0), 0.5);
    assert!(fine.energies.joint < 0.5 * coarse.energies.joint);
    assert!(fine.energies.joint <= fine.energies.independent.min(fine.energies.arclength));
    assert!(fine.g1_max_normal_jump <= 1e-6);
}

#[test]
fn non_developable_controls_keep_their_curvature() {
    // With only two curves a sphere zone is indistinguishable from the cone through them; the
    // interior curves carry the sphere's curvature.
    let sphere = synth::sphere_zone(500.0, &[0.2, 0.4, 0.6, 0.8], 48);
    let wigley = synth::wigley(6000.0, 600.0, 375.0, 11, 13);
    for (name, set, min) in [
        ("sphere zone", sphere, 0.3),
        ("twisted wing", wing(20.0), 0.02),
        ("Wigley hull", wigley, 0.1),
    ] {
        let s = skin_at(&set, 1.0);
        assert!(
            s.energies.joint > min,
            "{name}: energy {} should be clearly nonzero",
            s.energies.joint
        );
        assert!(s.total_abs_curvature > min, "{name}: ∫∫|K| {}", s.total_abs_curvature);
    }
    // twisting the wing keeps its energy up under refinement, where the untwisted one falls
    let (tw, un) = (
        skin_at(&wing(20.0), 0.5).energies.joint,
        skin_at(&wing(0.0), 0.5).energies.joint,
    );
    assert!(tw > 10.0 * un, "twisted {tw} vs untwisted {un}");
    // a developable control of the same size stays near zero
    let cone = skin_at(&synth::elliptic_cone(400.0, 400.0, 600.0, 0.6, 4, &[48], 0.0), 1.0);
    assert!(cone.energies.joint < 0.05, "{}", cone.energies.joint);
}

/// Options that sample exactly the input points: no refinement limits.
#[test]
fn closed_result_does_not_depend_on_start_index() {
    let base = synth::elliptic_cone(400.0, 250.0, 600.0, 0.55, 3, &[48, 36, 30], 0.35);
    let a = skin_at(&base, 1.0);
    let mut rotated = base.clone();
    rotated.curves[1].points.rotate_left(11);
    rotated.curves[2].points.rotate_left(7);
    let b = skin_at(&rotated, 1.0);
    assert!(
        (a.energies.joint - b.energies.joint).abs() <= 1e-9 * a.energies.joint.max(1e-9),
        "{} vs {}",
        a.energies.joint,
        b.energies.joint
    );
    assert_eq!(a.chosen.paths, b.chosen.paths, "the same triangles, by sample index");
    // (the independent optimum can differ: its DP has exact ties between tilings, broken by
    // rounding, that its tangent planes then score differently)
    assert_eq!(
        a.lattice.samples.iter().map(Vec::len).collect::<Vec<_>>(),
        b.lattice.samples.iter().map(Vec::len).collect::<Vec<_>>()
    );
}

#[test]
fn every_example_is_g1_interpolating_and_joint_is_best() {
    let dir = crate::common::root().join("watch/examples");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if !path.is_file() {
            continue;
        }
        let p = crate::common::read_path(&path, &ReadOptions::default()).unwrap();
        let s = skin::skin(&p.set, &SkinOptions::default()).unwrap();
        let en = s.energies;
        assert!(
            s.g1_max_normal_jump <= 1e-6,
            "{}: G1 {}",
            path.display(),
            s.g1_max_normal_jump
        );
        assert!(
            s.interpolation_max_error <= 1e-9 * p.set.unit.mm_per_unit(),
            "{}: {}",
            path.display(),
            s.interpolation_max_error
        );
        assert!(
            en.joint <= en.independent.min(en.arclength) + 1e-12,
            "{}: {en:?}",
            path.display()
        );
        assert_eq!(s.chosen.folds, 0, "{}: patches across a fold", path.display());
        n += 1;
    }
    assert_eq!(n, 7);
}

#[test]
fn shared_data_skins() {
    let Some(d) = crate::common::shared_data("shared_data_skins") else {
        return;
    };
    for (file, curves) in [
        ("series60_cb060_stations.csv", None),
        ("dtc_container_ship_stations.csv", Some(21)), // stations 0–20 (the reader leaves out 21)
        ("makehuman_torso_sections.csv", None),
    ] {
        let p = crate::common::read_path(&d.join(file), &ReadOptions::default()).unwrap();
        if let Some(c) = curves {
            assert_eq!(p.set.curves.len(), c, "{file}");
        }
        let s = skin::skin(&p.set, &SkinOptions::default()).unwrap_or_else(|e| panic!("{file}: {e}"));
        let en = s.energies;
        eprintln!(
            "{file}: joint {:.4} independent {:.4} arc-length {:.4} (G1 {:.1e}, folds {})",
            en.joint, en.independent, en.arclength, s.g1_max_normal_jump, s.chosen.folds
        );
        assert!(
            en.joint <= en.independent.min(en.arclength) + 1e-12 || s.chosen.folds > 0,
            "{file}"
        );
    }
}
