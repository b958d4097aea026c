//! Integral Gaussian curvature of a patch (method.md §5).
//!
//! 1. **Gauss–Bonnet, boundary only** — the DP edge cost. For a patch T bounded by curves
//!    with interior corner angles θ_c and geodesic curvature κ_g (traversed counter-clockwise
//!    about the normal), `∫∫_T K dA = Σ_c θ_c − π − Σ_edges ∫ κ_g ds`, with
//!    `κ_g ds = ((C' × C'')·N / |C'|²) dt` and N the edge's normal fence. An edge shared by
//!    two patches is traversed both ways with the same fence, so its term cancels in sums;
//!    the cost is therefore the absolute value per patch, `|∫∫_T K dA|`.
//! 2. **Gauss image** — the true figure `∫∫|K| dA` for reporting: unit normals on a
//!    barycentric grid, summed solid angles `Ω(a,b,c) = 2·atan2(a·(b×c), 1 + a·b + b·c + c·a)`
//!    (Van Oosterom & Strackee 1983).

use crate::geom::{Point3, Vec3};

use super::patch::{Corner, Edge, Patch};

/// Gauss–Legendre nodes and weights on [0, 1], 8 points.
const GL8: [(f64, f64); 8] = {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    [
        (0.5 - 0.5 * X[3], 0.5 * W[3]),
        (0.5 - 0.5 * X[2], 0.5 * W[2]),
        (0.5 - 0.5 * X[1], 0.5 * W[1]),
        (0.5 - 0.5 * X[0], 0.5 * W[0]),
        (0.5 + 0.5 * X[0], 0.5 * W[0]),
        (0.5 + 0.5 * X[1], 0.5 * W[1]),
        (0.5 + 0.5 * X[2], 0.5 * W[2]),
        (0.5 + 0.5 * X[3], 0.5 * W[3]),
    ]
};

/// Quadrature of an edge in its direction: nodes `(t, C'(t), w·(C' × C'')/|C'|²)` of 8-point
/// Gauss–Legendre (weight w) on each piece between the spline's knots (C'' jumps there), and
/// the derivatives at the two ends. A contour edge's quadrature depends only on the curve and
/// its two samples, so the lattice computes it once per edge ([`super::assembly::Lattice`]).
#[derive(Clone, Debug)]
pub struct EdgeQuad {
    nodes: Vec<(f64, Vec3, Vec3)>,
    /// C'(0) and C'(1).
    pub ends: (Vec3, Vec3),
}

impl EdgeQuad {
    /// The quadrature of edge `e`.
    pub fn of(e: &Edge) -> EdgeQuad {
        let mut breaks = vec![0.0, 1.0];
        if let Edge::Contour { u0, u1, .. } = *e {
            let (lo, hi) = (u0.min(u1), u0.max(u1));
            let mut k = lo.floor() + 1.0;
            while k < hi {
                breaks.push((k - u0) / (u1 - u0));
                k += 1.0;
            }
            breaks.sort_by(f64::total_cmp);
        }
        let mut nodes = Vec::with_capacity(8 * (breaks.len() - 1));
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b - a <= 0.0 {
                continue;
            }
            for (x, wt) in GL8 {
                let t = a + (b - a) * x;
                let (_, d1, d2) = e.derivs(t);
                let l2 = d1.length_squared();
                let scaled = if l2 > 0.0 {
                    d1.cross(d2) * (wt * (b - a) / l2)
                } else {
                    Vec3::ZERO
                };
                nodes.push((t, d1, scaled));
            }
        }
        EdgeQuad {
            nodes,
            ends: (e.derivs(0.0).1, e.derivs(1.0).1),
        }
    }

    /// `∫ κ_g ds` against the fence of end normals `n0`, `n1`:
    /// `κ_g ds = ((C' × C'')·N / |C'|²) dt`, `N = normalize(C' × [c0 (1 − t) + c1 t])`,
    /// `c0 = n0 × C'(0)`, `c1 = n1 × C'(1)`.
    pub fn geodesic_curvature(&self, n0: Vec3, n1: Vec3) -> f64 {
        let (c0, c1) = (n0.cross(self.ends.0), n1.cross(self.ends.1));
        // per node (w (C' × C'')/|C'|²)·x/|x|, x = C' × blend (see [`kg_node`])
        let mut sum = 0.0;
        for &(t, d1, scaled) in &self.nodes {
            let x = d1.cross(c0 * (1.0 - t) + c1 * t);
            let len = x.length();
            if len > 0.0 {
                sum += scaled.dot(x) / len;
            }
        }
        sum
    }
}

/// One quadrature node's `w · (C' × C'')·N / |C'|²`, N the fence at `t` from its end vectors
/// `c0`, `c1` (0 where C' vanishes or is parallel to the blend).
fn kg_node(t: f64, w: f64, d1: Vec3, d2: Vec3, c0: Vec3, c1: Vec3) -> f64 {
    // (C' × C'')·N / |C'|² with N = x / |x|, x = C' × blend, in one division
    let x = d1.cross(c0 * (1.0 - t) + c1 * t);
    let den = d1.length_squared() * x.length_squared().sqrt();
    if den > 0.0 { w * d1.cross(d2).dot(x) / den } else { 0.0 }
}

/// The Hermite basis derivatives at the [`GL8`] nodes: `C'(t) = chord·a + m0·b + m1·c` and
/// `C''(t) = chord·d + m0·e + m1·f` for the bridge `C` of [`Edge::Bridge`] (the expressions
/// of [`Edge::derivs`], evaluated once at compile time).
const GL8_HERMITE: [[f64; 6]; 8] = {
    let mut out = [[0.0; 6]; 8];
    let mut k = 0;
    while k < 8 {
        let t = GL8[k].0;
        let t2 = t * t;
        out[k] = [
            6.0 * t - 6.0 * t2,
            3.0 * t2 - 4.0 * t + 1.0,
            3.0 * t2 - 2.0 * t,
            6.0 - 12.0 * t,
            6.0 * t - 4.0,
            6.0 * t - 2.0,
        ];
        k += 1;
    }
    out
};

/// A bridge's `∫ κ_g ds` against its own fence and its end derivatives C'(0), C'(1): the
/// same quadrature as [`EdgeQuad::of`] then [`EdgeQuad::geodesic_curvature`] (a bridge is one
/// polynomial piece), without storing the nodes — the hot loop of the DP's patch costs.
pub(super) fn bridge_terms(e: &Edge) -> (f64, Vec3, Vec3) {
    let Edge::Bridge { a, b, m0, m1 } = *e else {
        let q = EdgeQuad::of(e);
        let (a, b) = e.ends();
        return (q.geodesic_curvature(a.n, b.n), q.ends.0, q.ends.1);
    };
    let chord = b.p - a.p;
    let (c0, c1) = (a.n.cross(m0), b.n.cross(m1));
    let mut sum = 0.0;
    for (&(t, w), h) in GL8.iter().zip(&GL8_HERMITE) {
        let d1 = chord * h[0] + m0 * h[1] + m1 * h[2];
        let d2 = chord * h[3] + m0 * h[4] + m1 * h[5];
        sum += kg_node(t, w, d1, d2, c0, c1);
    }
    (sum, m0, m1)
}

/// Interior angle at a corner between the outgoing edge direction `out` and the direction of
/// the other edge leaving the corner `back`, measured counter-clockwise about `n`.
pub(super) fn corner_angle(out: Vec3, back: Vec3, n: Vec3) -> f64 {
    out.cross(back).dot(n).atan2(out.dot(back))
}

#[cfg(test)]
/// `∫∫ K dA` of a patch by Gauss–Bonnet on its boundary.
pub(super) fn gauss_bonnet(p: &Patch) -> f64 {
    gauss_bonnet_with(&p.corners, &p.edges, None)
}

/// [`gauss_bonnet`] of the patch with these corners and edges, with the quadrature of edge
/// slot `known.0` given (`known.1`, in that
/// edge's direction) instead of computed.
pub(super) fn gauss_bonnet_with(corners: &[Corner; 3], edges: &[Edge; 3], known: Option<(usize, &EdgeQuad)>) -> f64 {
    // boundary V0 → V1 (E2), V1 → V2 (E0), V2 → V0 (E1)
    let order = [2usize, 0, 1];
    let mut kg = 0.0;
    let mut tangents = [(Vec3::ZERO, Vec3::ZERO); 3];
    for (slot, &e) in order.iter().enumerate() {
        let edge = &edges[e];
        let (a, b) = edge.ends();
        match (known, edge) {
            (Some((k, q)), _) if k == e => {
                kg += q.geodesic_curvature(a.n, b.n);
                tangents[slot] = q.ends;
            }
            (_, Edge::Bridge { .. }) => {
                let (g, t0, t1) = bridge_terms(edge);
                kg += g;
                tangents[slot] = (t0, t1);
            }
            _ => {
                let q = EdgeQuad::of(edge);
                kg += q.geodesic_curvature(a.n, b.n);
                tangents[slot] = q.ends;
            }
        }
    }
    // corner V_c: leaving along boundary edge c, arriving from boundary edge c − 1
    let mut theta = 0.0;
    for c in 0..3 {
        let out = tangents[c].0;
        let back = -tangents[(c + 2) % 3].1;
        theta += corner_angle(out, back, corners[c].n);
    }
    theta - std::f64::consts::PI - kg
}

/// Solid angle of the spherical triangle of unit vectors a, b, c (signed).
pub(super) fn solid_angle(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    2.0 * a.dot(b.cross(c)).atan2(1.0 + a.dot(b) + b.dot(c) + c.dot(a))
}

/// What the Gauss image of one patch shows: its curvature integrals, and whether the patch
/// turns inside out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct GaussImage {
    /// ∫∫K dA.
    pub signed: f64,
    /// ∫∫|K| dA.
    pub abs: f64,
    /// Where the patch turns inside out, if it does: the grid point whose normal `S_u × S_v` points
    /// furthest away from the corners' tangent planes, and the cosine of that normal with the
    /// corners' mean normal (below 0).
    pub inversion: Option<(Point3, f64)>,
}

/// The Gauss image of a patch on a barycentric grid of `r` steps: (∫∫K dA, ∫∫|K| dA) as the
/// sum of the (signed) solid angles of the grid's normal triangles, the normals on the
/// boundary taken from the edges' fences; and the inversion test.
///
/// An inversion: the parametric normal `S_u × S_v` at a grid point (boundary points included,
/// corners excluded) has a negative dot product with the mean of the three corner normals.
/// The tangent plane is still continuous there, but the map turns over — the surface doubles
/// back on itself, which a sheet cannot do. It happens in slivers of fans: a contour edge far
/// shorter than the two bridges, with the tangent planes turning along them (measured on the
/// torso: 0.2–1.3 mm against 33–99 mm, 13–48° from the apex to the short edge) — the
/// side-vertex blend between two bridges a hair apart then turns inside out.
pub(super) fn gauss_image(p: &Patch, r: usize) -> GaussImage {
    let r = r.max(1);
    let idx = |i: usize, j: usize| -> usize { i * (r + 1) + j };
    let mut normals = vec![Vec3::ZERO; (r + 1) * (r + 1)];
    let mean = (p.corners[0].n + p.corners[1].n + p.corners[2].n).normalize_or_zero();
    // the most turned grid point: (cosine with the corners' mean normal, u, v)
    let mut turned: Option<(f64, f64, f64)> = None;
    for i in 0..=r {
        for j in 0..=r - i {
            let (u, v) = (i as f64 / r as f64, j as f64 / r as f64);
            // on the boundary the normal is the edge's fence (cheaper than the blend); the
            // blend's own normal is still needed there for the inversion test
            let edge = if i + j == r && i > 0 && j > 0 {
                Some(p.edge_normal(0, v))
            } else if i == 0 && j > 0 && j < r {
                Some(p.edge_normal(1, 1.0 - v))
            } else if j == 0 && i > 0 && i < r {
                Some(p.edge_normal(2, u))
            } else {
                None
            };
            let own = p.normal(u, v);
            let c = own.dot(mean);
            if c < 0.0 && turned.is_none_or(|t| c < t.0) {
                turned = Some((c, u, v));
            }
            normals[idx(i, j)] = edge.unwrap_or(own);
        }
    }
    let (mut signed, mut abs) = (0.0, 0.0);
    for i in 0..r {
        for j in 0..r - i {
            let (a, b, c) = (normals[idx(i, j)], normals[idx(i + 1, j)], normals[idx(i, j + 1)]);
            let o = solid_angle(a, b, c);
            signed += o;
            abs += o.abs();
            if j + 1 < r - i {
                let d = normals[idx(i + 1, j + 1)];
                let o = solid_angle(b, d, c);
                signed += o;
                abs += o.abs();
            }
        }
    }
    GaussImage {
        signed,
        abs,
        inversion: turned.map(|(c, u, v)| (p.point(u, v), c)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point3;
    use crate::skin::patch::Corner;
    use std::f64::consts::FRAC_PI_2;

    fn corner(p: Vec3) -> Corner {
        Corner {
            p: Point3(p),
            n: p.normalize(),
        }
    }

    #[test]
    fn sphere_octant_gives_half_pi() {
        let (a, b, c) = (corner(Vec3::X), corner(Vec3::Y), corner(Vec3::Z));
        let patch = Patch::new([a, b, c], [Edge::bridge(b, c), Edge::bridge(c, a), Edge::bridge(a, b)]);
        let gb = gauss_bonnet(&patch);
        assert!((gb - FRAC_PI_2).abs() < 1e-6, "{gb}");
        let GaussImage { signed, abs, inversion } = gauss_image(&patch, 24);
        assert_eq!(inversion, None);
        assert!((signed - FRAC_PI_2).abs() < 5e-3, "{signed}");
        assert!((abs - FRAC_PI_2).abs() < 5e-3, "{abs}");
    }

    /// A sliver of a fan taken from the MakeHuman torso (strip 15, under the bust): its top
    /// edge is 0.2 mm long, its bridges 33 mm, and its tangent planes turn by 30° from the
    /// apex to the top (and by 11° across the top). The side-vertex blend turns inside out.
    /// The same corners with a top ten times wider do not, nor does the sliver with one plane.
    #[test]
    fn a_sliver_whose_planes_turn_turns_inside_out() {
        let c = |p: [f64; 3], n: [f64; 3]| Corner {
            p: Point3::new(p[0], p[1], p[2]),
            n: Vec3::from_array(n).normalize(),
        };
        let apex = c([116.06, 350.0, 100.12], [0.913380, -0.120746, 0.388789]);
        let a = c([113.702551, 375.0, 122.306916], [0.992198, 0.047319, -0.115342]);
        let b = c([113.705473, 375.0, 122.507533], [0.996594, -0.025360, 0.078471]);
        let fan = |apex: Corner, a: Corner, b: Corner| {
            gauss_image(
                &Patch::new(
                    [apex, a, b],
                    [Edge::bridge(a, b), Edge::bridge(b, apex), Edge::bridge(apex, a)],
                ),
                8,
            )
            .inversion
        };
        let (at, cos) = fan(apex, a, b).expect("the sliver turns inside out");
        assert!(cos < -0.9, "{cos}");
        assert!(at.coord(1) > 350.0 && at.coord(1) < 375.0, "{at:?}");
        let wider = Corner {
            p: Point3::new(113.7, 375.0, 120.3),
            ..a
        };
        assert_eq!(fan(apex, wider, b), None);
        let one_plane = |q: Corner| Corner { n: a.n, ..q };
        assert_eq!(fan(one_plane(apex), a, one_plane(b)), None);
    }

    #[test]
    fn cached_and_bridge_quadrature_equal_the_fence_formula_both_ways() {
        use crate::geom::V3;
        use crate::skin::patch::fence_with;
        // ∫κ_g by the fence of the patch module (jets), node by node, against EdgeQuad
        let (a, b) = (
            corner(Vec3::new(1.0, 0.1, 0.0)),
            Corner {
                p: Point3::new(0.2, 1.0, 0.4),
                n: Vec3::new(0.1, 0.9, 0.3).normalize(),
            },
        );
        for e in [Edge::bridge(a, b), Edge::bridge(b, a)] {
            let (c0, c1) = e.fence_ends();
            let mut direct = 0.0;
            for (x, w) in GL8 {
                let (_, d1, d2) = e.derivs(x);
                let n = fence_with(c0, c1, x, V3::<f64>::cst(d1)).val();
                direct += w * d1.cross(d2).dot(n) / d1.length_squared();
            }
            let q = EdgeQuad::of(&e);
            assert!((q.geodesic_curvature(e.ends().0.n, e.ends().1.n) - direct).abs() < 1e-14);
            // the bridge's own loop: the same sum and the same end derivatives
            let (g, t0, t1) = bridge_terms(&e);
            assert!((g - direct).abs() < 1e-14, "{g} {direct}");
            assert_eq!((t0, t1), q.ends);
        }
    }

    #[test]
    fn cylinder_patch_is_flat_in_gauss_measure() {
        // corners on a cylinder of radius 1 about z with its true normals
        let cyl = |th: f64, z: f64| Corner {
            p: Point3::new(th.cos(), th.sin(), z),
            n: Vec3::new(th.cos(), th.sin(), 0.0),
        };
        let (a, b, c) = (cyl(0.0, 0.0), cyl(0.3, 0.0), cyl(0.0, 1.0));
        let patch = Patch::new([a, b, c], [Edge::bridge(b, c), Edge::bridge(c, a), Edge::bridge(a, b)]);
        let gb = gauss_bonnet(&patch);
        assert!(gb.abs() < 1e-3, "{gb}");
    }

    #[test]
    fn patch_normal_on_an_edge_is_the_fence() {
        let (a, b, c) = (
            corner(Vec3::new(1.0, 0.1, 0.0)),
            corner(Vec3::new(0.1, 1.0, 0.2)),
            corner(Vec3::new(0.0, 0.3, 1.0)),
        );
        let patch = Patch::new([a, b, c], [Edge::bridge(b, c), Edge::bridge(c, a), Edge::bridge(a, b)]);
        for k in 1..10 {
            let t = k as f64 / 10.0;
            // edge E2 = V0 → V1 is v = 0, u = t
            let (_, n, _) = patch.frame(t, 0.0);
            let e = patch.edges[2];
            let d = e.eval(t).1;
            let f = e.fence(t, d).val();
            let a = crate::geom::angle(n, f);
            assert!(a < 1e-12, "{a}");
        }
    }
}
