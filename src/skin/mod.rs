//! Stage 2: skinning — adaptive sampling, G1 curved triangular patches and their jointly
//! optimal assembly (../shared/paper/method.md).
//!
//! [`skin`] runs the whole stage: smooth curves through the contours ([`curve`]), adaptive
//! samples ([`sampling`]), tangent planes ([`frames`]), Nielson patches ([`patch`]), their
//! curvature ([`curvature`]), the assembly ([`optimize`]) and the measured quality of the
//! result (G1 jump, interpolation error, ∫∫|K|).

pub mod assembly;
pub mod curvature;
pub mod curve;
pub mod frames;
pub mod optimize;
pub mod patch;
pub mod sampling;
pub mod tessellate;

use rayon::prelude::*;

use crate::contour::ContourSet;
use crate::geom::{Vec3, angle};

pub use assembly::{Lattice, Step, StripPath, Tri};
pub use optimize::Correspondence;
pub use sampling::SamplingOptions;

/// Options of the skinning stage.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct SkinOptions {
    /// Adaptive sampling limits.
    pub sampling: SamplingOptions,
    /// Input nodes turning more than this (radians) are corners of the contour.
    pub corner_angle: f64,
    /// Which assembly to build.
    pub correspondence: Correspondence,
    /// Most block-coordinate-descent sweeps of the joint optimisation.
    pub max_sweeps: usize,
    /// Gauss-image grid steps per patch for ∫∫|K| dA.
    pub gauss_image_steps: usize,
    /// Chord tolerance of the output mesh (relative to the model size, plus absolute mm).
    pub mesh_tolerance: crate::geom::Tolerance,
    /// Most subdivisions of a patch edge in the output mesh.
    pub max_mesh_steps: usize,
    /// Largest angle between a candidate triangle's plane and the geometric tangent plane at
    /// its corners before it counts as a fold (radians).
    pub max_fold_angle: f64,
    /// Half-width (in samples) of the banded DP used by the joint descent's local moves on
    /// open strips with more than `band_min_nodes` lattice nodes; `None` always runs the full DP.
    pub band: Option<usize>,
    /// Strips with fewer lattice nodes (m × n) use the full DP.
    pub band_min_nodes: usize,
    /// An interior curve whose neighbouring strips meet at more than this angle (radians,
    /// median along the curve) is a crease (a hard chine): joined G0, each side its own plane.
    pub crease_angle: f64,
}

impl SkinOptions {
    /// Defaults: corners above 45°, joint correspondence, 20 sweeps, 8 Gauss-image steps, mesh
    /// chord tolerance 0.05 % of the model size, at most 12 steps per patch edge.
    pub const DEFAULT: SkinOptions = SkinOptions {
        sampling: SamplingOptions::DEFAULT,
        corner_angle: std::f64::consts::FRAC_PI_4,
        correspondence: Correspondence::Joint,
        max_sweeps: 20,
        gauss_image_steps: 8,
        mesh_tolerance: crate::geom::Tolerance { abs_mm: 0.0, rel: 5e-4 },
        max_mesh_steps: 12,
        max_fold_angle: std::f64::consts::FRAC_PI_3,
        crease_angle: std::f64::consts::FRAC_PI_6,
        band: Some(6),
        band_min_nodes: 2500,
    };

    /// Set the correspondence.
    pub fn with_correspondence(mut self, c: Correspondence) -> Self {
        self.correspondence = c;
        self
    }

    /// Set the sampling.
    pub fn with_sampling(mut self, s: SamplingOptions) -> Self {
        self.sampling = s;
        self
    }
}

impl Default for SkinOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Energies of the three correspondences, each scored with its own tangent planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energies {
    /// Σ|∫∫K dA| of the joint result.
    pub joint: f64,
    /// Of the independent per-strip optimum.
    pub independent: f64,
    /// Of the equal arc-length pairing.
    pub arclength: f64,
}

/// The skinned surface and what was measured on it.
#[derive(Debug)]
pub struct Skin {
    /// Curves and samples.
    pub lattice: Lattice,
    /// The chosen correspondence.
    pub correspondence: Correspondence,
    /// The chosen assembly with its normals and energy.
    pub chosen: optimize::Scored,
    /// All three energies.
    pub energies: Energies,
    /// Sweeps of the joint descent (0 for the other correspondences).
    pub iterations: usize,
    /// Moves the joint descent accepted.
    pub accepted_moves: usize,
    /// ∫∫|K| dA of the chosen assembly (Gauss image).
    pub total_abs_curvature: f64,
    /// Σ ∫∫K dA (signed) of the chosen assembly.
    pub total_signed_curvature: f64,
    /// Per strip and patch (in path order): (∫∫K dA, ∫∫|K| dA) from the Gauss image.
    pub patch_curvature: Vec<Vec<(f64, f64)>>,
    /// Largest angle between the two patches' normals across any shared edge, radians.
    pub g1_max_normal_jump: f64,
    /// Largest distance of the surface's contour edges from the input points and curves, mm.
    pub interpolation_max_error: f64,
    /// The model size (bounding-box diagonal, mm) used for relative tolerances.
    pub size: f64,
}

/// Errors of the skinning stage.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SkinError {
    /// The contour set does not satisfy the model's invariants.
    #[error("invalid contour set: {0}")]
    Invalid(String),
}

/// Skin a validated contour set.
pub fn skin(set: &ContourSet, opts: &SkinOptions) -> Result<Skin, SkinError> {
    set.check_invariants().map_err(SkinError::Invalid)?;
    let size = set.bbox().diagonal().max(1e-9);
    let curves: Vec<curve::SmoothCurve> = set
        .curves
        .iter()
        .map(|c| curve::SmoothCurve::new(c, opts.corner_angle))
        .collect();
    let samples = sampling::sample_all(&curves, &opts.sampling, size);
    let mut lat = Lattice::new(curves, samples);
    lat.creases = frames::detect_creases(&lat, opts.crease_angle);
    let n1 = frames::geometric(&lat);
    let strips = lat.len() - 1;
    let ok: Vec<optimize::Admissible> = (0..strips)
        .map(|k| optimize::Admissible::new(&lat, k, &n1, opts.max_fold_angle))
        .collect();
    let arc_paths = (0..strips).map(|k| optimize::arclength_path(&lat, k)).collect();
    let arc = optimize::score(&lat, arc_paths, &n1, &ok);
    let ind = optimize::score(&lat, optimize::independent(&lat, &n1, &ok), &n1, &ok);
    let start = if arc.better_than(&ind) {
        arc.clone()
    } else {
        ind.clone()
    };
    let nodes = (0..strips).map(|k| lat.count(k) * lat.count(k + 1)).max().unwrap_or(0);
    let band = opts.band.filter(|_| nodes > opts.band_min_nodes);
    let run_joint = || optimize::joint(&lat, start.clone(), &n1, &ok, opts.max_sweeps, band);
    let (chosen, iterations, accepted, joint_energy) = match opts.correspondence {
        Correspondence::Arclength => (arc.clone(), 0, 0, run_joint().best.energy),
        Correspondence::Independent => (ind.clone(), 0, 0, run_joint().best.energy),
        Correspondence::Joint => {
            let r = run_joint();
            let e = r.best.energy;
            (r.best, r.sweeps, r.accepted, e)
        }
    };
    let patch_curvature: Vec<Vec<(f64, f64)>> = (0..strips)
        .into_par_iter()
        .map(|k| {
            chosen.paths[k]
                .triangles()
                .into_iter()
                .map(|t| curvature::gauss_image(&chosen.patch(&lat, k, t), opts.gauss_image_steps))
                .collect()
        })
        .collect();
    let signed: f64 = patch_curvature.iter().flatten().map(|x| x.0).sum();
    let abs: f64 = patch_curvature.iter().flatten().map(|x| x.1).sum();
    let (g1, interp) = rayon::join(|| g1_jump(&lat, &chosen), || interpolation_error(&lat, &chosen));
    Ok(Skin {
        energies: Energies {
            joint: joint_energy,
            independent: ind.energy,
            arclength: arc.energy,
        },
        correspondence: opts.correspondence,
        iterations,
        accepted_moves: accepted,
        total_abs_curvature: abs,
        total_signed_curvature: signed,
        patch_curvature,
        g1_max_normal_jump: g1,
        interpolation_max_error: interp,
        size,
        chosen,
        lattice: lat,
    })
}

/// Barycentric (u, v) of parameter `t` along edge `e` of a patch (E0 = V1→V2, E1 = V2→V0,
/// E2 = V0→V1), with b = (1 − u − v, u, v).
pub fn edge_uv(e: usize, t: f64) -> (f64, f64) {
    match e {
        0 => (1.0 - t, t),
        1 => (0.0, 1.0 - t),
        _ => (t, 0.0),
    }
}

/// Interior quadrature points along an edge for G1 measurement.
const G1_POINTS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// Angle between the tangent planes with normals `a` and `b` (unsigned: a patch whose
/// parametrisation folds over still has its tangent plane).
fn plane_angle(a: Vec3, b: Vec3) -> f64 {
    let t = angle(a, b);
    t.min(std::f64::consts::PI - t)
}

/// Largest normal jump across shared edges: bridges between consecutive triangles of a strip
/// and contour edges of interior curves shared by two strips.
fn g1_jump(lat: &Lattice, s: &optimize::Scored) -> f64 {
    let strips = s.paths.len();
    let tris: Vec<Vec<Tri>> = s.paths.iter().map(StripPath::triangles).collect();
    let mut worst: f64 = 0.0;
    let normal_on = |k: usize, t: Tri, e: usize, tt: f64| -> Vec3 {
        let p = s.patch(lat, k, t);
        let (u, v) = edge_uv(e, tt);
        p.normal(u, v)
    };
    for (k, tk) in tris.iter().enumerate() {
        let count = tk.len();
        let pairs = if lat.closed() { count } else { count - 1 };
        for x in 0..pairs {
            let (a, b) = (tk[x], tk[(x + 1) % count]);
            // the bridge between consecutive triangles: a's trailing bridge is E0 (A) or E2 (B)
            // traversed one way; b's leading bridge is E1, the other way
            let ea = match a.step {
                Step::A => 0,
                Step::B => 2,
            };
            for &t in &G1_POINTS {
                let na = normal_on(k, a, ea, t);
                let nb = normal_on(k, b, 1, 1.0 - t);
                worst = worst.max(plane_angle(na, nb));
            }
        }
    }
    // contour edges of interior curves: A-triangles of strip k (lower curve k) and
    // B-triangles of strip k − 1 (upper curve k) share them
    for k in 1..strips {
        if lat.creases[k] {
            continue; // joined G0 by design
        }
        let lower: Vec<Tri> = tris[k].iter().copied().filter(|t| t.step == Step::A).collect();
        let upper: Vec<Tri> = tris[k - 1].iter().copied().filter(|t| t.step == Step::B).collect();
        let m = lat.count(k);
        for a in &lower {
            let Some(b) = upper.iter().find(|b| b.j % m == a.i % m) else {
                continue;
            };
            for &t in &G1_POINTS {
                let na = normal_on(k, *a, 2, t); // E2: p_i → p_{i+1}
                let nb = normal_on(k - 1, *b, 0, 1.0 - t); // E0: q_{j+1} → q_j
                worst = worst.max(plane_angle(na, nb));
            }
        }
    }
    worst
}

/// Distance of the surface's contour edges from the input points and from the smooth curves.
fn interpolation_error(lat: &Lattice, s: &optimize::Scored) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, path) in s.paths.iter().enumerate() {
        for t in path.triangles() {
            let p = s.patch(lat, k, t);
            let (curve, e, u0, u1) = match t.step {
                Step::A => (k, 2usize, lat.u(k, t.i), lat.u(k, t.i + 1)),
                Step::B => (k + 1, 0usize, lat.u(k + 1, t.j + 1), lat.u(k + 1, t.j)),
            };
            let c = &lat.curves[curve];
            let segs = c.segments() as f64;
            let (lo, hi) = (u0.min(u1), u0.max(u1));
            // input points inside the edge (integer parameters), and a few interior points
            let mut us: Vec<f64> = ((lo.ceil() as i64)..=(hi.floor() as i64)).map(|x| x as f64).collect();
            us.extend([0.25, 0.5, 0.75].iter().map(|f| lo + f * (hi - lo)));
            for u in us {
                let tt = (u - u0) / (u1 - u0);
                let (a, b) = edge_uv(e, tt);
                let on_patch = p.point(a, b);
                let uw = if c.is_closed() { u.rem_euclid(segs) } else { u };
                let mut err = on_patch.distance(c.point(uw));
                if uw.fract() == 0.0 {
                    let idx = (uw as usize) % c.points().len();
                    err = err.max(on_patch.distance(c.points()[idx]));
                }
                worst = worst.max(err);
            }
        }
    }
    worst
}

/// Geometry of one strip that the flattening report needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StripGeometry {
    /// Area-weighted mean Gaussian curvature (Gauss image / area), 1/mm².
    pub mean_curvature: f64,
    /// Median distance from the lower contour's mesh vertices to the upper contour's, mm.
    pub width: f64,
    /// Largest distance of a mesh face centroid from the G1 surface, mm.
    pub surface_deviation: f64,
}

impl Skin {
    /// Curvature, width and tessellation deviation of strip `k` of `mesh`.
    pub fn strip_geometry(&self, mesh: &tessellate::Mesh, k: usize) -> StripGeometry {
        let faces = &mesh.strips[k];
        let params = &mesh.face_params[k];
        let tris = self.chosen.paths[k].triangles();
        let mut area = vec![0.0; tris.len()];
        let mut deviation: f64 = 0.0;
        for (f, (ti, uv)) in faces.iter().zip(params) {
            let [a, b, c] = f.map(|i| mesh.positions[i as usize]);
            area[*ti as usize] += 0.5 * (b - a).cross(c - a).length();
            let patch = self.chosen.patch(&self.lattice, k, tris[*ti as usize]);
            let (u, v) = (
                (uv[0][0] + uv[1][0] + uv[2][0]) / 3.0,
                (uv[0][1] + uv[1][1] + uv[2][1]) / 3.0,
            );
            let centroid = crate::geom::Point3::affine(&[a, b, c], &[1.0 / 3.0; 3]);
            deviation = deviation.max(centroid.distance(patch.point(u, v)));
        }
        let total: f64 = area.iter().sum();
        let signed: f64 = self.patch_curvature[k].iter().map(|x| x.0).sum();
        let used: std::collections::BTreeSet<u32> = faces.iter().flatten().copied().collect();
        let on = |c: usize| -> Vec<crate::geom::Point3> {
            used.iter()
                .filter(|&&v| mesh.on_curve[v as usize] == Some(c as u32))
                .map(|&v| mesh.positions[v as usize])
                .collect()
        };
        let (lower, upper) = (on(k), on(k + 1));
        let mut widths: Vec<f64> = lower
            .iter()
            .map(|p| upper.iter().map(|q| p.distance(*q)).fold(f64::INFINITY, f64::min))
            .filter(|w| w.is_finite())
            .collect();
        widths.sort_by(f64::total_cmp);
        StripGeometry {
            mean_curvature: if total > 0.0 { signed / total } else { 0.0 },
            width: widths.get(widths.len() / 2).copied().unwrap_or(0.0),
            surface_deviation: deviation,
        }
    }
}

/// The lift's Gauss–Newton stops once a step moves the patch parameters by less than this
/// (the parameters run over [0, 1]: a thousand-millimetre patch moves by 1e-7 mm).
const LIFT_STEP: f64 = 1e-10;
/// Gauss–Newton steps of the lift on one patch.
const LIFT_STEPS: usize = 8;
/// Distances this close (mm) count as equal in the lift's descent.
const LIFT_FLAT: f64 = 1e-12;
/// Halvings of a lift step that does not bring the point closer.
const LIFT_HALVINGS: usize = 12;
/// Most patches the lift walks through from the face's own (a point near a fan's common
/// corner may have its closest point a few thin patches away).
const LIFT_HOPS: usize = 8;
/// Farthest a lifted point may lie from its face's point, as a fraction of the face's
/// longest edge.
const LIFT_REACH: f64 = 0.25;

/// Where a lift's search on one patch ended: its parameters and distance to the target, and,
/// when the search ran into a bridge towards a neighbouring patch of the strip, which side
/// (`-1` previous, `+1` next) and where along the bridge (from its lower end, 0..1).
struct Projected {
    u: f64,
    v: f64,
    distance: f64,
    exit: Option<(i8, f64)>,
}

/// The parameters of the point at `s` (0 at the lower contour, 1 at the upper) along the
/// bridge of `t` shared with the previous (`side = -1`) or next (`side = +1`) triangle of
/// its strip. With b = (1 − u − v, u, v) on the corners V0, V1, V2 ([`assembly::Lattice::parts`]):
/// the previous bridge p_i – q_j is edge E1 (u = 0, V0 = p_i, V2 = q_j); the next one is E0 of
/// a T_A (b0 = 0, from V1 = p_{i+1} to V2 = q_j) and E2 of a T_B (v = 0, from V0 = p_i to
/// V1 = q_{j+1}). Each edge's curve is linear in the barycentric coordinates
/// ([`patch::Patch::eval`] reduces to the edge on it).
fn bridge_params(t: Tri, side: i8, s: f64) -> (f64, f64) {
    match (side, t.step) {
        (-1, _) => (0.0, s),
        (_, Step::A) => (1.0 - s, s),
        (_, Step::B) => (s, 0.0),
    }
}

/// The closest point to `target` on `patch` from (u, v): damped Gauss–Newton (a step is
/// halved until it brings the point closer) kept inside the patch's parameter triangle. A
/// step that leaves through a contour edge slides along it (the piece ends there); one that
/// leaves through a bridge stops on it, reporting the exit so the caller goes on in the
/// neighbour.
fn project_on_patch(
    patch: &patch::Patch<'_>,
    t: Tri,
    target: crate::geom::Point3,
    mut u: f64,
    mut v: f64,
) -> Projected {
    use crate::geom::{Dual, Point3};
    let near_corner = |u: f64, v: f64| {
        let w = 1.0 - u - v;
        [u, v, w].iter().filter(|x| **x < 1e-9).count() >= 2
    };
    // which edge is which: E0 (b0 = 0), E1 (u = 0), E2 (v = 0); bridges lead to a neighbour
    let side_of = |e: usize| -> Option<i8> {
        match (e, t.step) {
            (1, _) => Some(-1),
            (0, Step::A) | (2, Step::B) => Some(1),
            _ => None,
        }
    };
    // (u, v) + (du, dv) kept in the triangle: the point, and the bridge it stopped on
    let clip = |u: f64, v: f64, du: f64, dv: f64| -> (f64, f64, Option<i8>) {
        let w = 1.0 - u - v;
        let mut hit: Option<(f64, usize)> = None;
        for (e, value, rate) in [(0usize, w, -(du + dv)), (1, u, du), (2, v, dv)] {
            if value + rate < 0.0 {
                let alpha = (value / -rate).clamp(0.0, 1.0);
                if hit.is_none_or(|(h, _)| alpha < h) {
                    hit = Some((alpha, e));
                }
            }
        }
        let Some((alpha, e)) = hit else {
            return (u + du, v + dv, None);
        };
        let (bu, bv) = ((u + alpha * du).max(0.0), (v + alpha * dv).max(0.0));
        if let Some(side) = side_of(e) {
            return (bu, bv, Some(side));
        }
        // a contour edge: slide along it with what is left of the step (E1 is a bridge)
        let (ru, rv) = ((1.0 - alpha) * du, (1.0 - alpha) * dv);
        if e == 0 {
            let nu = (bu + 0.5 * (ru - rv)).clamp(0.0, 1.0);
            (nu, 1.0 - nu, None)
        } else {
            ((bu + ru).clamp(0.0, 1.0), 0.0, None)
        }
    };
    let mut distance = patch.point(u, v).distance(target);
    let mut exit = None;
    'steps: for _ in 0..LIFT_STEPS {
        if near_corner(u, v) {
            break; // the side-vertex blend is singular at its corners
        }
        let s = patch.eval(Dual::var_u(u), Dual::var_v(v));
        let (su, sv) = s.grad();
        let r = target - Point3(s.val());
        let (a, b, c) = (su.dot(su), su.dot(sv), sv.dot(sv));
        let det = a * c - b * b;
        if det.abs() < 1e-300 {
            break;
        }
        let (g0, g1) = (su.dot(r), sv.dot(r));
        let (du, dv) = ((c * g0 - b * g1) / det, (a * g1 - b * g0) / det);
        if !(du.is_finite() && dv.is_finite()) {
            break;
        }
        let mut scale = 1.0;
        for _ in 0..LIFT_HALVINGS {
            let (nu, nv, side) = clip(u, v, scale * du, scale * dv);
            let d = patch.point(nu, nv).distance(target);
            // equal within rounding still counts: near the foot the distance is flat, and a
            // step refused there would leave the point off by the last step's length
            if d <= distance + LIFT_FLAT {
                let moved = (nu - u).abs() + (nv - v).abs();
                (u, v, distance) = (nu, nv, d);
                if let Some(side) = side {
                    let along = match (side, t.step) {
                        (-1, _) | (_, Step::A) => v,
                        (_, Step::B) => u,
                    };
                    exit = Some((side, along.clamp(0.0, 1.0)));
                    break 'steps;
                }
                if moved < LIFT_STEP {
                    break 'steps;
                }
                continue 'steps;
            }
            scale *= 0.5;
        }
        break; // no step brings it closer: converged
    }
    Projected { u, v, distance, exit }
}

impl Skin {
    /// The point of the G1 surface under barycentric point `bary` of face `face` of strip
    /// `k` of `mesh`: the surface point closest to the face's point (a few Gauss–Newton steps on
    /// the face's patch from the interpolated patch parameters), with the unit surface normal
    /// there. `triangles` are strip `k`'s (`chosen.paths[k].triangles()`, computed once by the
    /// caller).
    pub fn lift(
        &self,
        mesh: &tessellate::Mesh,
        k: usize,
        triangles: &[Tri],
        face: usize,
        bary: [f64; 3],
    ) -> (crate::geom::Point3, Vec3) {
        let (ti, uv) = mesh.face_params[k][face];
        let corners = mesh.strips[k][face].map(|i| mesh.positions[i as usize]);
        let target = crate::geom::Point3::affine(&corners, &bary);
        let (mut u, mut v) = (
            bary[0] * uv[0][0] + bary[1] * uv[1][0] + bary[2] * uv[2][0],
            bary[0] * uv[0][1] + bary[1] * uv[1][1] + bary[2] * uv[2][1],
        );
        // walk: project onto the face's patch; where the search runs into a bridge, go on in
        // the patch across it (a closed strip's triangles form a cycle)
        let n = triangles.len();
        let closed = self.lattice.closed();
        let mut cur = ti as usize;
        let mut came_from = usize::MAX;
        let mut best: Option<(f64, usize, f64, f64)> = None;
        for _ in 0..LIFT_HOPS {
            let t = triangles[cur];
            let patch = self.chosen.patch(&self.lattice, k, t);
            let pr = project_on_patch(&patch, t, target, u, v);
            if best.is_none_or(|b| pr.distance < b.0) {
                best = Some((pr.distance, cur, pr.u, pr.v));
            }
            let Some((side, s)) = pr.exit else { break };
            let next = match side {
                -1 if cur > 0 => cur - 1,
                -1 if closed => n - 1,
                1 if cur + 1 < n => cur + 1,
                1 if closed => 0,
                _ => break,
            };
            if next == came_from {
                break; // back and forth: the closest point is on the bridge between them
            }
            // enter the neighbour through the same bridge, just off its corners
            let s = s.clamp(1e-6, 1.0 - 1e-6);
            (u, v) = bridge_params(triangles[next], -side, s);
            (came_from, cur) = (cur, next);
        }
        let face_n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        let Some((_, at, u, v)) = best else {
            return (target, face_n.normalize_or_zero());
        };
        let patch = self.chosen.patch(&self.lattice, k, triangles[at]);
        let (p, n) = patch.point_normal(u, v);
        // a sliver patch can pull the search far from the face (two targets apart onto one
        // point); the face's own point is within the mesh tolerance of the surface, so it
        // stands in where the search ended further away than a quarter of the face
        let size = corners
            .iter()
            .zip(corners.iter().cycle().skip(1))
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f64::max);
        let far = p.distance(target);
        if !far.is_finite() || far > LIFT_REACH * size || !n.is_finite() {
            return (target, face_n.normalize_or_zero());
        }
        // the normal, on the side of the face's own orientation (counter-clockwise about it)
        (p, if n.dot(face_n) < 0.0 { -n } else { n })
    }
}
