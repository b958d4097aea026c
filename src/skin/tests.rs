//! The skinning's internals checked against exact answers: the DP against brute force and
//! against trying every start, the cached costs against the Gauss–Bonnet integral of each
//! patch, and the adaptive refinement against the surface it follows.

use super::optimize::{Admissible, StripCosts, brute_force, dp};
use super::{Skin, SkinOptions, frames};
use crate::contour::{ContourSet, synth};

fn skin_at(set: &ContourSet, refine: f64) -> Skin {
    let opts = SkinOptions::default().with_sampling(super::SamplingOptions::default().refined(refine));
    super::skin(set, &opts).expect("skins")
}

fn at_input_points() -> SkinOptions {
    let mut opts = SkinOptions::default();
    opts.sampling.max_turn = crate::geom::Angle::radians(10.0);
    opts.sampling.chord_tolerance.rel = 1.0;
    opts.sampling.max_spacing.rel = 10.0;
    opts.sampling.min_intervals = 1;
    opts.sampling.max_ratio = 10.0;
    opts
}

#[test]
fn dp_equals_brute_force_on_small_strips() {
    for (m, n, seed) in [(4, 5, 1.0), (6, 6, 2.0), (7, 5, 3.0), (5, 7, 0.5)] {
        // two wavy open curves
        let curve = |count: usize, y: f64, phase: f64| -> Vec<crate::geom::Point3> {
            (0..count)
                .map(|k| {
                    let x = k as f64 / (count - 1) as f64 * 100.0;
                    crate::geom::Point3::new(x, y, 10.0 * (x / 20.0 + phase).sin())
                })
                .collect()
        };
        let set = ContourSet {
            name: "t".into(),
            unit: crate::geom::LengthUnit::Mm,
            curves: vec![
                crate::contour::Curve {
                    name: "a".into(),
                    closed: false,
                    points: curve(m, 0.0, seed),
                    spline: None,
                    origin: Default::default(),
                    provenance: Default::default(),
                },
                crate::contour::Curve {
                    name: "b".into(),
                    closed: false,
                    points: curve(n, 40.0, 0.7 * seed),
                    spline: None,
                    origin: Default::default(),
                    provenance: Default::default(),
                },
            ],
        };
        let s = super::skin(&set, &at_input_points()).unwrap();
        let lat = &s.lattice;
        let n1 = frames::geometric(lat);
        let ok = Admissible::new(lat, 0, &n1, std::f64::consts::PI);
        let costs = StripCosts::new(lat, 0, &n1.above[0], &n1.below[1], &ok);
        let (best, path) = dp(&costs);
        let brute = brute_force(&costs);
        assert!(
            (best - brute).abs() <= 1e-12 * brute.max(1.0),
            "m={} n={}: dp {best} brute {brute}",
            lat.count(0),
            lat.count(1)
        );
        assert!((costs.path_cost(&path) - best).abs() < 1e-12);
    }
}

#[test]
fn cached_costs_equal_gauss_bonnet_of_the_patch() {
    let set = synth::elliptic_cone(400.0, 250.0, 600.0, 0.6, 2, &[20, 16], 0.2);
    let s = skin_at(&set, 1.0);
    let lat = &s.lattice;
    let n = &s.chosen.normals;
    let ok = Admissible::new(lat, 0, n, std::f64::consts::PI);
    let costs = StripCosts::new(lat, 0, &n.above[0], &n.below[1], &ok);
    for t in s.chosen.paths[0].triangles() {
        let direct = super::curvature::gauss_bonnet(&s.chosen.patch(lat, 0, t));
        assert!(
            (costs.signed(t) - direct).abs() < 1e-12,
            "{t:?}: {} vs {direct}",
            costs.signed(t)
        );
    }
}

/// With a crease across the strip (a cone over a V and over a teardrop, `synth::creased_cone`):
/// the DP's optimum is the brute force's, it contains the crease bridge, and the cached costs
/// of the triangles at the corner (integrated whole, with their side's plane) are the Gauss–
/// Bonnet integrals of their patches.
#[test]
fn creased_strips_keep_the_dp_exact_and_the_costs_true() {
    for closed in [false, true] {
        let set = synth::creased_cone(closed, 2, 150.0, 500.0, if closed { 10 } else { 7 });
        let s = super::skin(&set, &at_input_points()).unwrap();
        let lat = &s.lattice;
        let forced = lat.crossings[0].forced.clone();
        assert_eq!(forced.len(), 1, "closed {closed}: {forced:?}");
        let n1 = frames::geometric(lat);
        let ok = Admissible::new(lat, 0, &n1, std::f64::consts::PI);
        let costs = StripCosts::new(lat, 0, &n1.above[0], &n1.below[1], &ok);
        if !closed {
            let (best, path) = dp(&costs);
            let brute = brute_force(&costs);
            assert!(
                (best - brute).abs() <= 1e-12 * brute.max(1.0),
                "dp {best} brute {brute}"
            );
            assert!(path.bridges().contains(&forced[0]), "{path:?} misses {forced:?}");
        }
        let n = &s.chosen.normals;
        let ok = Admissible::new(lat, 0, n, std::f64::consts::PI);
        let costs = StripCosts::new(lat, 0, &n.above[0], &n.below[1], &ok);
        let (m, q) = (lat.count(0), lat.count(1));
        let path = &s.chosen.paths[0];
        assert!(
            path.bridges().iter().any(|&(i, j)| (i % m, j % q) == forced[0]),
            "closed {closed}: the chosen path misses the crease bridge"
        );
        for t in path.triangles() {
            let direct = super::curvature::gauss_bonnet(&s.chosen.patch(lat, 0, t));
            assert!(
                (costs.signed(t) - direct).abs() < 1e-12,
                "closed {closed} {t:?}: {} vs {direct}",
                costs.signed(t)
            );
        }
    }
}

#[test]
fn signed_total_curvature_does_not_depend_on_the_triangulation() {
    // Gauss–Bonnet with fixed tangent planes: interior edges cancel and the angles around each
    // interior vertex sum to 2π, so Σ ∫∫K over a strip is the same for every tiling
    // (method.md §10 invariant 2; a check of the sign conventions)
    let set = synth::elliptic_cone(400.0, 300.0, 600.0, 0.7, 2, &[30, 24], 0.2);
    let s = skin_at(&set, 1.0);
    let lat = &s.lattice;
    let n1 = frames::geometric(lat);
    let ok = Admissible::new(lat, 0, &n1, std::f64::consts::PI);
    let costs = StripCosts::new(lat, 0, &n1.above[0], &n1.below[1], &ok);
    let total = |p: &super::StripPath| -> f64 { p.triangles().into_iter().map(|t| costs.signed(t)).sum() };
    let a = total(&super::optimize::arclength_path(lat, 0));
    let b = total(&dp(&costs).1);
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
}

#[test]
fn closed_dp_by_divide_and_conquer_equals_trying_every_start() {
    use super::optimize::dp_every_start;
    for (counts, rot, turn) in [
        (vec![20, 16], 0.2, 0.6),
        (vec![31, 17], 0.9, 0.4),
        (vec![24, 40], -0.5, 0.7),
        (vec![13, 13], 1.3, 0.55),
    ] {
        let set = synth::elliptic_cone(400.0, 250.0, 600.0, turn, 2, &counts, rot);
        let s = skin_at(&set, 1.0);
        let lat = &s.lattice;
        for normals in [frames::geometric(lat), s.chosen.normals.clone()] {
            let ok = Admissible::new(lat, 0, &normals, std::f64::consts::PI / 3.0);
            let costs = StripCosts::new(lat, 0, &normals.above[0], &normals.below[1], &ok);
            let (fast, path) = dp(&costs);
            let (slow, _) = dp_every_start(&costs);
            assert!(
                (fast - slow).abs() <= 1e-12 * slow.max(1.0),
                "{counts:?}: divide and conquer {fast}, every start {slow}"
            );
            assert!((costs.path_cost(&path) - fast).abs() <= 1e-12 * fast.max(1.0));
        }
    }
}

/// The adaptive refinement (`skin::refine`) on a flat elliptic cylinder (tips of 4 mm radius)
/// tessellated on the coarsest grid: it halves faces where the surface bends until every
/// edge's sagitta is within the tolerance, keeps the mesh conforming (every vertex shared by
/// all faces around it, the same Euler characteristic), puts every new vertex on the G1
/// surface at its parameters in each face that uses it, keeps the bridge chains running
/// corner to corner and leaves frozen patches alone.
#[test]
fn refinement_follows_the_bend_and_keeps_the_mesh_whole() {
    use super::refine::{Frozen, Refinement};
    use super::tessellate;
    let set = synth::elliptic_cone(400.0, 40.0, 300.0, 1.0, 2, &[64], 0.0);
    let s = super::skin(&set, &SkinOptions::default()).unwrap();
    let tol = SkinOptions::default().mesh_tolerance.at_size(s.size);
    let opts = Refinement {
        tolerance: tol,
        strain: 0.0,
        min_edge: 0.1 * tol,
        max_growth: 4.0,
    };
    let g = tessellate::grid(&s.lattice, &s.chosen, 1);
    let mesh = g.refined(&s.lattice, &s.chosen, &Frozen::new(), &Default::default(), &opts);
    let grid = &g.mesh;
    let euler = |m: &super::Mesh| {
        let mut edges = std::collections::BTreeSet::new();
        for f in m.strips.iter().flatten() {
            for e in 0..3 {
                let (a, b) = (f[e], f[(e + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        m.positions.len() as i64 - edges.len() as i64 + m.face_count() as i64
    };
    eprintln!(
        "elliptic cylinder: grid {} vertices, refined {} (+{})",
        grid.positions.len(),
        mesh.positions.len(),
        mesh.refined_vertices
    );
    assert!(mesh.refined_vertices > grid.positions.len() / 2, "the tips are refined");
    assert_eq!(mesh.positions.len(), grid.positions.len() + mesh.refined_vertices);
    assert_eq!(mesh.edge_report().0, 0, "manifold");
    assert_eq!(euler(&mesh), euler(grid), "same topology");
    // every face corner is the surface point at its parameters in the face's own patch, and a
    // face's chords bow from the surface by at most about the tolerance
    let mut worst_gap: f64 = 0.0;
    let mut worst_sag: f64 = 0.0;
    for k in 0..mesh.strips.len() {
        let tris = s.chosen.paths[k].triangles();
        for (f, (ti, uv)) in mesh.strips[k].iter().zip(&mesh.face_params[k]) {
            let patch = s.chosen.patch(&s.lattice, k, tris[*ti as usize]);
            for c in 0..3 {
                let p = mesh.positions[f[c].index()];
                worst_gap = worst_gap.max(p.distance(patch.point(uv[c][0], uv[c][1])));
                let d = (c + 1) % 3;
                let mid = patch.point(0.5 * (uv[c][0] + uv[d][0]), 0.5 * (uv[c][1] + uv[d][1]));
                let sag = crate::geom::distance_to_segment(mid, p, mesh.positions[f[d].index()]);
                worst_sag = worst_sag.max(sag);
            }
        }
    }
    eprintln!(
        "  largest vertex-to-surface gap {worst_gap:.2e} mm, largest chord sagitta {worst_sag:.3} mm (tolerance {tol:.3} mm)"
    );
    assert!(worst_gap < 1e-6, "{worst_gap}");
    assert!(worst_sag <= tol, "{worst_sag} against {tol}");
    // the grid alone bows far more
    let grid_sag = {
        let tris = s.chosen.paths[0].triangles();
        grid.strips[0]
            .iter()
            .zip(&grid.face_params[0])
            .map(|(f, (ti, uv))| {
                let patch = s.chosen.patch(&s.lattice, 0, tris[*ti as usize]);
                let mid = patch.point(0.5 * (uv[0][0] + uv[1][0]), 0.5 * (uv[0][1] + uv[1][1]));
                crate::geom::distance_to_segment(mid, grid.positions[f[0].index()], grid.positions[f[1].index()])
            })
            .fold(0.0, f64::max)
    };
    assert!(
        grid_sag > 4.0 * tol,
        "the test needs a grid that is too coarse: {grid_sag}"
    );
    // bridge chains: consecutive vertices are mesh edges, from the lower corner to the upper
    let edges: std::collections::BTreeSet<(super::VertexId, super::VertexId)> = mesh.strips[0]
        .iter()
        .flat_map(|f| (0..3).map(move |e| (f[e].min(f[(e + 1) % 3]), f[e].max(f[(e + 1) % 3]))))
        .collect();
    for (chain, &(i, j)) in mesh.bridge_chains[0].iter().zip(&mesh.bridges[0]) {
        assert_eq!(chain[0], mesh.corners[&(0, i)]);
        assert_eq!(*chain.last().unwrap(), mesh.corners[&(1, j)]);
        for w in chain.windows(2) {
            assert!(edges.contains(&(w[0].min(w[1]), w[0].max(w[1]))), "chain edge {w:?}");
        }
    }
    // frozen patches keep the grid
    let all: Frozen = (0..s.chosen.paths[0].triangles().len() as u32)
        .map(|t| (0, t))
        .collect();
    let frozen = g.refined(&s.lattice, &s.chosen, &all, &Default::default(), &opts);
    assert_eq!(frozen.positions, grid.positions);
    assert_eq!(frozen.strips, grid.strips);
}

/// The refinement by hidden strain (`Refinement::strain`): with a bow tolerance far above the
/// elliptic cylinder's sagitta, the bow alone refines nothing; with a strain limit, faces are
/// halved until their bow times the turn of their normals per length is within it (or their
/// strip's budget runs out, or they reach the shortest edge), and strips in `plain` are left
/// to the bow tolerance alone.
#[test]
fn refinement_by_hidden_strain_bounds_bow_times_curvature() {
    use super::refine::{Frozen, Refinement};
    use super::tessellate;
    let set = synth::elliptic_cone(400.0, 40.0, 300.0, 1.0, 2, &[64], 0.0);
    let s = super::skin(&set, &SkinOptions::default()).unwrap();
    let tol = SkinOptions::default().mesh_tolerance.at_size(s.size);
    let g = tessellate::grid(&s.lattice, &s.chosen, 2);
    let strain = 0.01;
    let opts = |strain: f64| Refinement {
        tolerance: 1e3 * tol,
        strain,
        min_edge: 0.01 * tol,
        // longest-edge bisection rounds the cylinder's needles before it shortens their bowing
        // edges: 3074 vertices, where halving the face across from the side (not kept: it cut
        // the grid's smallest angle from 0.62 to 0.39 degrees) added 351
        max_growth: 16.0,
    };
    let none = g.refined(&s.lattice, &s.chosen, &Frozen::new(), &Default::default(), &opts(0.0));
    assert_eq!(none.refined_vertices, 0, "the bow tolerance alone refines nothing");
    let plain: std::collections::BTreeSet<u32> = [0].into();
    let left = g.refined(&s.lattice, &s.chosen, &Frozen::new(), &plain, &opts(strain));
    assert_eq!(left.refined_vertices, 0, "a plain strip is refined by the bow alone");
    let mesh = g.refined(
        &s.lattice,
        &s.chosen,
        &Frozen::new(),
        &Default::default(),
        &opts(strain),
    );
    assert_eq!(mesh.edge_report().0, 0, "manifold");
    // every face: its largest bow times the fastest turn of its normals per length, or the
    // strain its tilt hides
    let tris = s.chosen.paths[0].triangles();
    let measure = |m: &super::Mesh| {
        let mut worst: f64 = 0.0;
        for (f, (ti, uv)) in m.strips[0].iter().zip(&m.face_params[0]) {
            let patch = s.chosen.patch(&s.lattice, 0, tris[*ti as usize]);
            let (mut bow, mut kappa): (f64, f64) = (0.0, 0.0);
            // and its tilt against the surface: area 1/cos(tilt) − 1 more than the surface's
            let q = f.map(|i| m.positions[i.index()]);
            let mean = (0..3).fold(crate::geom::Vec3::ZERO, |acc, c| acc + patch.normal(uv[c][0], uv[c][1]));
            let cos = (q[1] - q[0]).cross(q[2] - q[0]).normalize().dot(mean.normalize());
            worst = worst.max(1.0 / cos - 1.0);
            for c in 0..3 {
                let d = (c + 1) % 3;
                let (p, q) = (m.positions[f[c].index()], m.positions[f[d].index()]);
                let mid = patch.point(0.5 * (uv[c][0] + uv[d][0]), 0.5 * (uv[c][1] + uv[d][1]));
                bow = bow.max(crate::geom::distance_to_segment(mid, p, q));
                let (na, nb) = (patch.normal(uv[c][0], uv[c][1]), patch.normal(uv[d][0], uv[d][1]));
                kappa = kappa.max(na.angle_between(nb) / p.distance(q));
            }
            worst = worst.max(bow * kappa);
        }
        worst
    };
    let (before, after) = (measure(&g.mesh), measure(&mesh));
    // the smallest face angle: longest-edge bisection keeps it above half the grid's (Rivara's
    // bound), where halving a face's short edge from the other side would cut slivers
    let smallest = |m: &super::Mesh| {
        m.strips[0]
            .iter()
            .flat_map(|f| {
                let p = f.map(|i| m.positions[i.index()]);
                (0..3).map(move |c| {
                    (p[(c + 1) % 3] - p[c])
                        .angle_between(p[(c + 2) % 3] - p[c])
                        .to_degrees()
                })
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (sharp_before, sharp_after) = (smallest(&g.mesh), smallest(&mesh));
    eprintln!(
        "elliptic cylinder: bow x curvature {before:.2e} on the grid, {after:.2e} refined (+{} vertices); smallest angle {sharp_before:.2} -> {sharp_after:.2} deg",
        mesh.refined_vertices
    );
    assert!(before > 4.0 * strain, "the test needs a coarse grid: {before}");
    assert!(mesh.refined_vertices > 0);
    assert!(after <= 1.05 * strain, "{after}");
    assert!(sharp_after >= 0.9 * sharp_before, "{sharp_before} -> {sharp_after}");
}
