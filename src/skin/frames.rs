//! Tangent planes at the samples (method.md §4): the unit normal `n = normalize(t × d)` with
//! `t` the curve tangent and `d` a cross direction pointing from curve k towards curve k + 1,
//! so that every normal is oriented the same way.
//!
//! - [`geometric`] (N1, independent of the triangulation): `d` towards the closest points on
//!   the neighbouring curves (a Bessel-type cross tangent); strips are then decoupled.
//! - [`from_assembly`] (N2, dependent on the triangulation, which couples the strips): `d`
//!   towards the middle of the sample's fan of bridges on each neighbouring curve — the
//!   discrete ruling through the sample — using the fans of **both** neighbouring strips on an
//!   interior curve.

use crate::geom::{Point3, Vec3, closest_on_polyline, cross_direction};

use super::assembly::{Lattice, Step, StripPath};

/// Normal from tangent and the up/down directions; `fallback` when they are degenerate.
pub(super) fn normal(t: Vec3, up: Option<Vec3>, down: Option<Vec3>, fallback: Vec3) -> Vec3 {
    let Some(d) = cross_direction(up.and_then(Vec3::try_normalize), down.and_then(Vec3::try_normalize)) else {
        return fallback;
    };
    t.cross(d).try_normalize().unwrap_or(fallback)
}

/// Tangent-plane normals per curve and sample, as seen from the strip above the curve
/// (`above`, used by strip k for curve k) and from the strip below it (`below`, used by strip
/// k − 1 for curve k). They differ only on crease curves, where the two strips meet at an
/// angle (a hard chine) and each takes its one-sided plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Normals {
    /// Seen from the strip above.
    pub above: Vec<Vec<Vec3>>,
    /// Seen from the strip below.
    pub below: Vec<Vec<Vec3>>,
}

impl Normals {
    /// Both sides from `up` and `down` directions per curve and sample.
    fn from_dirs(
        lat: &Lattice,
        up: &[Vec<Option<Vec3>>],
        down: &[Vec<Option<Vec3>>],
        fallback: Option<&Normals>,
    ) -> Normals {
        let side = |above: bool| -> Vec<Vec<Vec3>> {
            (0..lat.len())
                .map(|k| Self::curve_side(lat, k, above, up, down, fallback))
                .collect()
        };
        Normals {
            above: side(true),
            below: side(false),
        }
    }

    /// One side of curve `k` from the fan directions (the only inputs it depends on are
    /// `up[k]`, `down[k]` and the fallback of curve `k`).
    fn curve_side(
        lat: &Lattice,
        k: usize,
        above: bool,
        up: &[Vec<Option<Vec3>>],
        down: &[Vec<Option<Vec3>>],
        fallback: Option<&Normals>,
    ) -> Vec<Vec3> {
        lat.samples[k]
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let fb = fallback
                    .map(|f| if above { f.above[k][i] } else { f.below[k][i] })
                    .unwrap_or_else(|| any_perpendicular(s.t));
                // a corner sample's planes are fixed by its crease (`assembly::Crossings`);
                // this is the one after it
                if let Some(pl) = &lat.planes[k][i] {
                    return pl.after[usize::from(!above)];
                }
                let (u, d) = match (lat.creases[k], above) {
                    (false, _) => (up[k][i], down[k][i]),
                    (true, true) => (up[k][i], None),
                    (true, false) => (None, down[k][i]),
                };
                normal(s.t, u, d, fb)
            })
            .collect()
    }

    /// Recompute curves `k` and `k + 1` (the two a change of strip `k`'s path moves) from
    /// `fans`; every other curve is unchanged.
    pub fn update_strip(&mut self, lat: &Lattice, k: usize, fans: &Fans, fallback: &Normals) {
        for c in [k, k + 1] {
            self.above[c] = Self::curve_side(lat, c, true, &fans.up, &fans.down, Some(fallback));
            self.below[c] = Self::curve_side(lat, c, false, &fans.up, &fans.down, Some(fallback));
        }
    }
}

#[cfg(test)]
/// Unit directions from each sample to the closest points of the neighbouring curves.
pub(super) fn closest_dirs(lat: &Lattice) -> Fans {
    closest_dirs_reusing(lat, None)
}

/// [`closest_dirs`], taking a curve's directions from `earlier` (the directions of an earlier
/// lattice of the same curves) where its samples are the same there: they depend only on the
/// curve's samples and on its neighbouring curves.
pub(super) fn closest_dirs_reusing(lat: &Lattice, earlier: Option<(&Lattice, &Fans)>) -> Fans {
    // closed curves: repeat the first point so the closing segment is searched too
    let dense: Vec<Vec<(f64, Point3)>> = lat
        .curves
        .iter()
        .map(|c| {
            let mut d = c.dense(8);
            if c.is_closed() {
                d.push((c.segments() as f64, d[0].1));
            }
            d
        })
        .collect();
    let last = lat.len() - 1;
    let dirs = |k: usize, other: Option<usize>| -> Vec<Option<Vec3>> {
        lat.samples[k]
            .iter()
            .map(|s| other.and_then(|o| (closest_on_polyline(&dense[o], s.p) - s.p).try_normalize()))
            .collect()
    };
    let same = |k: usize| {
        earlier
            .filter(|(e, _)| e.samples.get(k) == Some(&lat.samples[k]))
            .map(|(_, f)| f)
    };
    let up = (0..lat.len())
        .map(|k| match same(k) {
            Some(f) => f.up[k].clone(),
            None => dirs(k, (k < last).then_some(k + 1)),
        })
        .collect();
    let down = (0..lat.len())
        .map(|k| match same(k) {
            Some(f) => f.down[k].clone(),
            None => dirs(k, k.checked_sub(1)),
        })
        .collect();
    Fans { up, down }
}

#[cfg(test)]
/// N1: normals from closest points on the neighbouring curves.
pub(super) fn geometric(lat: &Lattice) -> Normals {
    geometric_from(lat, &closest_dirs(lat))
}

/// N1 from the directions [`closest_dirs`] gives.
pub(super) fn geometric_from(lat: &Lattice, closest: &Fans) -> Normals {
    Normals::from_dirs(lat, &closest.up, &closest.down, None)
}

/// Interior curves where the surface has a crease: the median angle, across the curve,
/// between the directions to the two neighbouring curves (`closest`, from [`closest_dirs`];
/// each projected normal to the tangent) exceeds `min_angle`. A straight continuation gives 0.
pub(super) fn detect_creases(lat: &Lattice, closest: &Fans, min_angle: f64) -> Vec<bool> {
    let Fans { up, down } = closest;
    (0..lat.len())
        .map(|k| {
            if k == 0 || k + 1 == lat.len() {
                return false;
            }
            let mut angles: Vec<f64> = lat.samples[k]
                .iter()
                .enumerate()
                .filter_map(|(i, s)| {
                    let proj = |v: Vec3| (v - s.t * v.dot(s.t)).try_normalize();
                    let (u, d) = (proj(up[k][i]?)?, proj(-down[k][i]?)?);
                    Some(crate::geom::angle(u, d))
                })
                .collect();
            if angles.is_empty() {
                return false;
            }
            angles.sort_by(f64::total_cmp);
            angles[angles.len() / 2] > min_angle
        })
        .collect()
}

/// A unit vector perpendicular to `t` (last resort for degenerate cross directions).
fn any_perpendicular(t: Vec3) -> Vec3 {
    t.any_orthonormal_vector()
}

/// For each sample of the curve on side `lower` of strip path `path`, the point on the other
/// curve in the middle of its fan of bridges.
fn fan_targets(lat: &Lattice, k: usize, path: &StripPath, lower: bool) -> Vec<Option<Point3>> {
    let (own, other) = if lower { (k, k + 1) } else { (k + 1, k) };
    let (n_own, n_other) = (lat.count(own), lat.count(other));
    let closed = lat.closed();
    // (min, max) signed index on the other curve per own sample; on a closed strip the last
    // row (or column) is the first one again, so its partners are shifted back a lap
    let mut range: Vec<Option<(i64, i64)>> = vec![None; n_own];
    let own_start = if lower { path.start.0 } else { path.start.1 };
    let bridges = path.bridges();
    let used = if closed {
        &bridges[..bridges.len() - 1]
    } else {
        &bridges[..]
    };
    for &(i, j) in used {
        let (a, mut b) = if lower { (i, j as i64) } else { (j, i as i64) };
        if closed && a >= own_start + n_own {
            b -= n_other as i64;
        }
        let slot = &mut range[a % n_own];
        *slot = Some(match *slot {
            None => (b, b),
            Some((lo, hi)) => (lo.min(b), hi.max(b)),
        });
    }
    let segs = lat.curves[other].segments() as f64;
    if closed {
        return range
            .into_iter()
            .map(|r| {
                r.map(|(lo, hi)| {
                    let u = 0.5 * (lat.u_signed(other, lo) + lat.u_signed(other, hi));
                    lat.curves[other].point(u.rem_euclid(segs))
                })
            })
            .collect();
    }
    // Open strips: the discrete correspondence (each triangle pairs the middle of its contour
    // edge with its apex) fitted by local linear least squares over the nearest triangles, so
    // that the ruling's foot is not quantised to the other curve's samples.
    let pairs: Vec<(f64, f64)> = path
        .triangles()
        .into_iter()
        .map(|t| {
            let (up, uq) = match t.step {
                Step::A => (0.5 * (lat.u(k, t.i) + lat.u(k, t.i + 1)), lat.u(k + 1, t.j)),
                Step::B => (lat.u(k, t.i), 0.5 * (lat.u(k + 1, t.j) + lat.u(k + 1, t.j + 1))),
            };
            if lower { (up, uq) } else { (uq, up) }
        })
        .collect();
    let mut pairs = pairs;
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0)); // stable; nearly always sorted already
    let own_u: Vec<f64> = (0..n_own).map(|a| lat.u(own, a)).collect();
    range
        .into_iter()
        .enumerate()
        .map(|(a, r)| {
            r.map(|(lo, hi)| {
                let mid = 0.5 * (lat.u_signed(other, lo) + lat.u_signed(other, hi));
                let x0 = own_u[a];
                let fitted = local_fit(&pairs, x0, FIT_PAIRS).unwrap_or(mid);
                // stay within the fan widened by one sample on either side
                let (lo_u, hi_u) = (
                    lat.u(other, (lo.max(1) - 1) as usize),
                    lat.u(other, ((hi + 1) as usize).min(n_other - 1)),
                );
                lat.curves[other].point(fitted.clamp(lo_u.min(hi_u), lo_u.max(hi_u)))
            })
        })
        .collect()
}

/// Triangles used by the local fit of the correspondence.
const FIT_PAIRS: usize = 6;

/// y at `x0` from the linear least-squares fit of the `count` pairs nearest in x; `pairs`
/// sorted by x (the nearest ones are then a window around x0: O(log n + count)).
fn local_fit(pairs: &[(f64, f64)], x0: f64, count: usize) -> Option<f64> {
    let n_all = pairs.len();
    let count = count.min(n_all);
    if count < 2 {
        return None;
    }
    // grow [lo, hi) from the insertion point, taking the nearer side (the lower on ties)
    let at = pairs.partition_point(|p| p.0 < x0);
    let (mut lo, mut hi) = (at, at);
    while hi - lo < count {
        let left = (lo > 0).then(|| (x0 - pairs[lo - 1].0).abs());
        let right = (hi < n_all).then(|| (pairs[hi].0 - x0).abs());
        match (left, right) {
            (Some(l), Some(r)) if l <= r => lo -= 1,
            (Some(_), None) => lo -= 1,
            (_, Some(_)) => hi += 1,
            (None, None) => break,
        }
    }
    let near = &pairs[lo..hi];
    let n = near.len() as f64;
    let (mx, my) = (
        near.iter().map(|p| p.0).sum::<f64>() / n,
        near.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = near.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = near.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 1e-18 {
        return None;
    }
    Some(my + sxy / sxx * (x0 - mx))
}

/// Unit directions from each sample towards the middle of its fans: `up[k][i]` towards curve
/// k + 1 (from strip k), `down[k][i]` towards curve k − 1 (from strip k − 1).
#[derive(Clone, Debug)]
pub struct Fans {
    /// Towards the curve above, per curve and sample.
    pub up: Vec<Vec<Option<Vec3>>>,
    /// Towards the curve below.
    pub down: Vec<Vec<Option<Vec3>>>,
}

/// The fan directions of an assembly.
pub(super) fn fans(lat: &Lattice, paths: &[StripPath]) -> Fans {
    let mut f = Fans {
        up: (0..lat.len()).map(|k| vec![None; lat.count(k)]).collect(),
        down: (0..lat.len()).map(|k| vec![None; lat.count(k)]).collect(),
    };
    for (k, path) in paths.iter().enumerate() {
        f.set_strip(lat, k, path);
    }
    f
}

impl Fans {
    /// Replace strip `k`'s fans (`up[k]` and `down[k + 1]`: no other entry depends on its
    /// path) with those of `path`.
    pub fn set_strip(&mut self, lat: &Lattice, k: usize, path: &StripPath) {
        for (i, q) in fan_targets(lat, k, path, true).into_iter().enumerate() {
            self.up[k][i] = q.and_then(|q| (q - lat.p(k, i)).try_normalize());
        }
        for (j, q) in fan_targets(lat, k, path, false).into_iter().enumerate() {
            self.down[k + 1][j] = q.and_then(|q| (q - lat.p(k + 1, j)).try_normalize());
        }
    }
}

/// N2: normals from the assembly (the fans of both neighbouring strips on interior curves,
/// one-sided on creases). `fallback` supplies the normal where a sample's directions are
/// degenerate.
pub(super) fn from_assembly(lat: &Lattice, paths: &[StripPath], fallback: &Normals) -> (Fans, Normals) {
    let f = fans(lat, paths);
    let n = Normals::from_dirs(lat, &f.up, &f.down, Some(fallback));
    (f, n)
}
