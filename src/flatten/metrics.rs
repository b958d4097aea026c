//! Distortion of a flattening, with the same definitions as the peer
//! (../shared/peers/flatten_peer.py `distortion`): edge strain `l2d/l3d − 1` over unique edges
//! (max stretch, max compression, max |·|, mean |·|, RMS, area-weighted), per-triangle area
//! ratio, corner-angle change, Jacobian singular values σ1 ≥ σ2, flipped triangles (2D signed
//! area ≤ 0 against the majority orientation) and crossing boundary segments.

use super::TriMesh;
use super::mesh::Disk;
use crate::geom::{Point2, Vec2};

/// Below this ratio of 2D to 3D area a triangle counts as collapsed: a millionth of its area
/// is far beyond any sheet's compression, and it is where a solver that keeps orientations
/// stalls against a flip.
pub(super) const COLLAPSED_AREA_RATIO: f64 = 1e-6;

/// The figures of one flattening.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Distortion {
    /// Largest edge stretch `max(l2d/l3d − 1)`.
    pub max_stretch: f64,
    /// Largest edge compression `max(1 − l2d/l3d)` (positive number).
    pub max_compression: f64,
    /// Largest |strain|.
    pub max_abs: f64,
    /// Mean |strain| over edges.
    pub mean_abs: f64,
    /// RMS strain over edges.
    pub rms: f64,
    /// Area-weighted mean |strain| (each edge carries a third of its faces' area).
    pub area_weighted_mean: f64,
    /// Fraction of the 3D area in triangles whose area grew.
    pub area_fraction_stretched: f64,
    /// Smallest per-triangle area ratio A2/A3.
    pub area_ratio_min: f64,
    /// Largest per-triangle area ratio.
    pub area_ratio_max: f64,
    /// Mean corner-angle change, degrees.
    pub angle_change_mean_deg: f64,
    /// Largest corner-angle change, degrees.
    pub angle_change_max_deg: f64,
    /// Largest σ1/σ2.
    pub sigma_ratio_max: f64,
    /// Largest principal strain, max over triangles of max(σ1 − 1, 1 − σ2): what the
    /// geodesic-disk floor (`flatten::floor`) bounds from below.
    pub principal_max: f64,
    /// Triangles flipped in 2D.
    pub flipped_triangles: usize,
    /// Triangles not flipped but squeezed to less than `COLLAPSED_AREA_RATIO` of their 3D
    /// area: a near-flip that no sheet material can follow.
    pub collapsed_triangles: usize,
    /// Pairs of boundary segments that cross.
    pub boundary_self_intersections: usize,
    /// 3D area.
    pub area_3d: f64,
    /// 2D area.
    pub area_2d: f64,
    /// Per-triangle σ1 − 1 and σ2 − 1 (principal strains), for heat maps.
    pub principal: Vec<[f64; 2]>,
}

fn angle2(u: Vec2, v: Vec2) -> f64 {
    u.perp_dot(v).abs().atan2(u.dot(v))
}

/// Singular values of the 2×2 matrix [[a, b], [c, d]] (σ1 ≥ σ2 ≥ 0).
pub(super) fn singular_values(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let (e, f, g, h) = ((a + d) / 2.0, (a - d) / 2.0, (c + b) / 2.0, (c - b) / 2.0);
    let (q, r) = ((e * e + h * h).sqrt(), (f * f + g * g).sqrt());
    (q + r, (q - r).abs())
}

/// Distortion of `uv` as a flattening of `m`.
pub(super) fn distortion(m: &TriMesh, disk: &Disk, uv: &[Point2]) -> Distortion {
    distortion_with(m, disk, uv, None)
}

/// The largest |l2d/l3d − 1| over the edges of `disk`, 3D lengths from `length3`: the
/// `max_abs` of [`distortion_with`] without the rest of its figures.
pub(super) fn max_abs_strain_with(disk: &Disk, uv: &[Point2], length3: &dyn Fn(usize, usize) -> f64) -> f64 {
    let (mut stretch, mut compression) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (e, _) in &disk.edges {
        let (i, j) = (e[0] as usize, e[1] as usize);
        let s = uv[i].distance(uv[j]) / length3(i, j) - 1.0;
        stretch = stretch.max(s);
        compression = compression.max(-s);
    }
    stretch.max(compression)
}

/// [`distortion`] with the 3D length of each edge given by `length3(i, j)` instead of the
/// chord between its end vertices (the CDT check measures its edges along the surface).
pub(super) fn distortion_with(
    m: &TriMesh,
    disk: &Disk,
    uv: &[Point2],
    length3: Option<&dyn Fn(usize, usize) -> f64>,
) -> Distortion {
    let nf = m.faces.len();
    let a3: Vec<f64> = (0..nf).map(|f| m.face_area(f)).collect();
    let a2s: Vec<f64> = m.faces.iter().map(|f| super::mesh::signed_area_2d(uv, f)).collect();
    let pos = a2s.iter().filter(|a| **a > 0.0).count();
    let sign = if pos * 2 >= nf { 1.0 } else { -1.0 };
    let a2: Vec<f64> = a2s.iter().map(|a| a * sign).collect();
    let mut d = Distortion {
        flipped_triangles: a2.iter().filter(|a| **a <= 0.0).count(),
        collapsed_triangles: a2
            .iter()
            .zip(&a3)
            .filter(|(a, b)| **a > 0.0 && **a < COLLAPSED_AREA_RATIO * **b)
            .count(),
        ..Default::default()
    };
    d.area_3d = a3.iter().sum();
    d.area_2d = a2.iter().sum();
    // edges
    let mut face_third = vec![0.0; nf];
    for (f, a) in a3.iter().enumerate() {
        face_third[f] = a / 3.0;
    }
    let (mut sum_abs, mut sum_sq, mut wsum, mut wabs) = (0.0, 0.0, 0.0, 0.0);
    d.max_stretch = f64::NEG_INFINITY;
    d.max_compression = f64::NEG_INFINITY;
    for (e, faces) in &disk.edges {
        let (i, j) = (e[0] as usize, e[1] as usize);
        let l3 = match length3 {
            Some(f) => f(i, j),
            None => m.positions[i].distance(m.positions[j]),
        };
        let s = uv[i].distance(uv[j]) / l3 - 1.0;
        d.max_stretch = d.max_stretch.max(s);
        d.max_compression = d.max_compression.max(-s);
        sum_abs += s.abs();
        sum_sq += s * s;
        let w: f64 = faces.iter().flatten().map(|&f| face_third[f as usize]).sum();
        wsum += w;
        wabs += w * s.abs();
    }
    let ne = disk.edges.len().max(1) as f64;
    d.max_abs = d.max_stretch.max(d.max_compression);
    d.mean_abs = sum_abs / ne;
    d.rms = (sum_sq / ne).sqrt();
    d.area_weighted_mean = wabs / wsum.max(f64::MIN_POSITIVE);
    // triangles
    let x = super::arap::local_frames(m);
    let (mut ang_sum, mut ang_max, mut stretched) = (0.0, 0.0f64, 0.0);
    d.area_ratio_min = f64::INFINITY;
    d.area_ratio_max = f64::NEG_INFINITY;
    for (t, f) in m.faces.iter().enumerate() {
        let ratio = a2[t] / a3[t];
        d.area_ratio_min = d.area_ratio_min.min(ratio);
        d.area_ratio_max = d.area_ratio_max.max(ratio);
        if ratio > 1.0 {
            stretched += a3[t];
        }
        let u = f.map(|i| uv[i as usize]);
        for k in 0..3 {
            let (p, q, r) = (k, (k + 1) % 3, (k + 2) % 3);
            let a_3 = angle2(x[t][q] - x[t][p], x[t][r] - x[t][p]);
            let a_2 = angle2(u[q] - u[p], u[r] - u[p]);
            let da = (a_2 - a_3).abs().to_degrees();
            ang_sum += da;
            ang_max = ang_max.max(da);
        }
        // J = Q P⁻¹ with P = [x1 − x0, x2 − x0], Q = [u1 − u0, u2 − u0]
        let (p11, p21, p12, p22) = (x[t][1].x(), x[t][1].y(), x[t][2].x(), x[t][2].y());
        let det = p11 * p22 - p12 * p21;
        let (q1, q2) = (u[1] - u[0], u[2] - u[0]);
        let (q11, q21, q12, q22) = (q1.x, q1.y, q2.x, q2.y);
        let (i11, i12, i21, i22) = (p22 / det, -p12 / det, -p21 / det, p11 / det);
        let (ja, jb, jc, jd) = (
            q11 * i11 + q12 * i21,
            q11 * i12 + q12 * i22,
            q21 * i11 + q22 * i21,
            q21 * i12 + q22 * i22,
        );
        let (s1, s2) = singular_values(ja, jb, jc, jd);
        d.principal.push([s1 - 1.0, s2 - 1.0]);
        d.sigma_ratio_max = d.sigma_ratio_max.max(s1 / s2.max(1e-300));
        d.principal_max = d.principal_max.max(s1 - 1.0).max(1.0 - s2);
    }
    d.angle_change_mean_deg = ang_sum / (3.0 * nf as f64);
    d.angle_change_max_deg = ang_max;
    d.area_fraction_stretched = stretched / d.area_3d;
    d.boundary_self_intersections = crossings(&disk.boundary, uv);
    d
}

/// Properly crossing pairs of boundary segments that share no vertex (sweep over x).
pub fn crossings(boundary: &[u32], uv: &[Point2]) -> usize {
    let n = boundary.len();
    let seg = |s: usize| (boundary[s] as usize, boundary[(s + 1) % n] as usize);
    let mut order: Vec<usize> = (0..n).collect();
    let lo = |s: usize| uv[seg(s).0].x().min(uv[seg(s).1].x());
    let hi = |s: usize| uv[seg(s).0].x().max(uv[seg(s).1].x());
    order.sort_by(|&a, &b| lo(a).total_cmp(&lo(b)));
    let orient = |o: Point2, d: Vec2, x: Point2| d.perp_dot(x - o);
    let mut active: Vec<usize> = Vec::new();
    let mut count = 0;
    for &s in &order {
        active.retain(|&a| hi(a) >= lo(s));
        let (a0, a1) = seg(s);
        for &t in &active {
            let (b0, b1) = seg(t);
            if a0 == b0 || a0 == b1 || a1 == b0 || a1 == b1 {
                continue;
            }
            let (p, r) = (uv[a0], uv[a1] - uv[a0]);
            let (q, sv) = (uv[b0], uv[b1] - uv[b0]);
            let o1 = orient(p, r, q);
            let o2 = orient(p, r, uv[b1]);
            let o3 = orient(q, sv, p);
            let o4 = orient(q, sv, uv[a1]);
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                count += 1;
            }
        }
        active.push(s);
    }
    count
}
