//! The lift: the point of the G1 surface under a point of the tessellation — the closest
//! surface point, found by a damped Gauss–Newton search in the face's patch that walks across
//! bridges into the neighbouring patches of the strip. The CDT check (`flatten::cdt`) maps its
//! nodes onto the design surface through it.

use crate::geom::{Dual, Point3, Vec3};

use super::{Skin, Step, Tri, patch};

/// The lift's Gauss–Newton stops once a step moves the patch parameters by less than this
/// (the parameters run over [0, 1]: a thousand-millimetre patch moves by 1e-4 mm, and the
/// step after it would be smaller by the residual times the curvature): far below what the
/// check's strains can see, and a tighter stop only adds steps.
const LIFT_STEP: f64 = 1e-7;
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
fn project_on_patch(patch: &patch::Patch<'_>, t: Tri, target: Point3, mut u: f64, mut v: f64) -> Projected {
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
    /// `k` of `mesh`: the surface point closest to the face's point (from the interpolated
    /// patch parameters, `project_on_patch` on the face's patch and on across bridges into its
    /// neighbours, the closest point found kept), with the unit surface normal there. `triangles` are strip `k`'s (`chosen.paths[k].triangles()`, computed once by the
    /// caller).
    pub fn lift(&self, mesh: &super::Mesh, k: usize, triangles: &[Tri], face: usize, bary: [f64; 3]) -> (Point3, Vec3) {
        let (ti, uv) = mesh.face_params[k][face];
        let corners = mesh.strips[k][face].map(|i| mesh.positions[i.index()]);
        let target = Point3::affine(&corners, &bary);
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
        let first = self.chosen.patch(&self.lattice, k, triangles[cur]);
        let mut best = (f64::INFINITY, first, u, v);
        let mut patch = first;
        for _ in 0..LIFT_HOPS {
            let pr = project_on_patch(&patch, triangles[cur], target, u, v);
            if pr.distance < best.0 {
                best = (pr.distance, patch, pr.u, pr.v);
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
            patch = self.chosen.patch(&self.lattice, k, triangles[cur]);
        }
        let face_n = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        let (_, at, u, v) = best;
        let (p, n) = at.point_normal(u, v);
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
