//! The exact unrolling of a strip's ruling triangulation: the start of its flattening.
//!
//! The patches of a strip are fixed by flat triangles of samples (two on one contour, one on
//! the other), consecutive triangles sharing a bridge. Laid out in the plane one after the
//! other across their shared bridges, with their 3D side lengths, these triangles form the
//! isometric development of the strip's ruled approximation (the piecewise-planar surface a
//! plain loft would be). Each tessellation vertex of a patch is placed at its barycentric
//! parameter in that patch's unrolled triangle. On a developable strip this is already close
//! to the flattening, so ARAP starts near its minimum (rather than from Tutte's circle, whose
//! shape ARAP has to undo over hundreds of steps).

use std::collections::BTreeMap;

use super::TriMesh;
use crate::geom::Point2;

/// The unrolled start of a piece whose face `f` lies in patch `params[f].0` at barycentric
/// parameters `params[f].1` (its three corners' (u, v); the patch corners are (0, 0), (1, 0)
/// and (0, 1), counter-clockwise about the surface normal). Patches are joined where they
/// share two corner vertices of the piece, so a strip cut open along a bridge unrolls as a
/// chain from one side of the cut to the other. `None` when a patch's corners cannot be found
/// or laid out (a degenerate triangle), or some vertex is left unplaced.
pub(super) fn unrolled_start(m: &TriMesh, params: &[(u32, [[f64; 2]; 3])]) -> Option<Vec<Point2>> {
    if params.len() != m.faces.len() || m.faces.is_empty() {
        return None;
    }
    // the corner vertices of each patch, from the faces at its parameter corners
    let patches = params.iter().map(|p| p.0 as usize).max()? + 1;
    let mut corners: Vec<[Option<u32>; 3]> = vec![[None; 3]; patches];
    for (f, (t, uv)) in params.iter().enumerate() {
        for (c, &v) in uv.iter().zip(&m.faces[f]) {
            let k = match *c {
                [0.0, 0.0] => 0,
                [1.0, _] => 1,
                [_, 1.0] => 2,
                _ => continue,
            };
            corners[*t as usize][k] = Some(v);
        }
    }
    let corners: Vec<[u32; 3]> = corners
        .into_iter()
        .map(|c| Some([c[0]?, c[1]?, c[2]?]))
        .collect::<Option<_>>()?;
    // patches sharing an edge (two corner vertices): the chain of the strip
    let mut by_edge: BTreeMap<[u32; 2], Vec<usize>> = BTreeMap::new();
    for (t, c) in corners.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (c[e], c[(e + 1) % 3]);
            by_edge.entry([a.min(b), a.max(b)]).or_default().push(t);
        }
    }
    let pos = |v: u32| m.positions[v as usize];
    let mut flat: Vec<Option<[Point2; 3]>> = vec![None; patches];
    let mut placed: BTreeMap<u32, Point2> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..patches {
        if flat[seed].is_some() {
            continue;
        }
        // a new component starts in its own frame (a strip is one component)
        let c = corners[seed];
        let (l01, l02, l12) = (
            pos(c[0]).distance(pos(c[1])),
            pos(c[0]).distance(pos(c[2])),
            pos(c[1]).distance(pos(c[2])),
        );
        let p1 = Point2::new(l01, 0.0);
        let tri = [Point2::ORIGIN, p1, apex(Point2::ORIGIN, p1, l02, l12)?];
        for (k, &v) in c.iter().enumerate() {
            placed.entry(v).or_insert(tri[k]);
        }
        flat[seed] = Some(tri);
        queue.push_back(seed);
        while let Some(t) = queue.pop_front() {
            let c = corners[t];
            let tri = flat[t]?;
            for e in 0..3 {
                let (a, b) = (c[e], c[(e + 1) % 3]);
                for &o in &by_edge[&[a.min(b), a.max(b)]] {
                    if flat[o].is_some() {
                        continue;
                    }
                    // the neighbour's corners in its own (counter-clockwise) order: the shared
                    // edge runs b → a there, so its third corner lies to the left of b → a
                    let oc = corners[o];
                    let ka = oc.iter().position(|&x| x == a)?;
                    let kb = oc.iter().position(|&x| x == b)?;
                    let kc = 3 - ka - kb;
                    let (pa, pb) = (tri[e], tri[(e + 1) % 3]);
                    let third = oc[kc];
                    let p = apex(pb, pa, pos(b).distance(pos(third)), pos(a).distance(pos(third)))?;
                    let mut ot = [Point2::ORIGIN; 3];
                    ot[ka] = pa;
                    ot[kb] = pb;
                    ot[kc] = p;
                    placed.entry(third).or_insert(p);
                    flat[o] = Some(ot);
                    queue.push_back(o);
                }
            }
        }
    }
    // every vertex at its barycentric place in its patch's unrolled triangle
    let mut uv: Vec<Option<Point2>> = vec![None; m.positions.len()];
    for (&v, &p) in &placed {
        uv[v as usize] = Some(p);
    }
    for (f, (t, bary)) in params.iter().enumerate() {
        let tri = flat[*t as usize]?;
        for (c, &v) in bary.iter().zip(&m.faces[f]) {
            let slot = &mut uv[v as usize];
            if slot.is_none() {
                let w = [1.0 - c[0] - c[1], c[0], c[1]];
                *slot = Some(Point2(w[0] * tri[0].0 + w[1] * tri[1].0 + w[2] * tri[2].0));
            }
        }
    }
    uv.into_iter().collect()
}

/// The point at distances `la` from `a` and `lb` from `b`, to the left of a → b; `None` for a
/// degenerate edge. Lengths violating the triangle inequality (rounding on needle triangles)
/// are clamped onto the line.
fn apex(a: Point2, b: Point2, la: f64, lb: f64) -> Option<Point2> {
    let d = b - a;
    let l = d.length();
    if !l.is_finite() || l <= 0.0 || !la.is_finite() || !lb.is_finite() {
        return None;
    }
    let x = (la * la - lb * lb + l * l) / (2.0 * l);
    let y = (la * la - x * x).max(0.0).sqrt();
    let (ex, ey) = (d / l, d.perp() / l);
    Some(a + x * ex + y * ey)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point3;

    /// Two patches of a cylinder strip (radius 1, height 1), one grid step each: the unrolled
    /// corners keep every 3D side length, and the layout is counter-clockwise.
    #[test]
    fn two_triangles_of_a_cylinder_unroll_isometrically() {
        let p = |th: f64, z: f64| Point3::new(th.cos(), th.sin(), z);
        // patch 0: p0, p1 (lower), q0 (upper); patch 1: p1, q1, q0
        let m = TriMesh {
            positions: vec![p(0.0, 0.0), p(0.5, 0.0), p(0.0, 1.0), p(0.5, 1.0)],
            faces: vec![[0, 1, 2], [1, 3, 2]],
        };
        let params = vec![
            (0, [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
            (1, [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
        ];
        let uv = unrolled_start(&m, &params).expect("unrolls");
        for f in &m.faces {
            for e in 0..3 {
                let (a, b) = (f[e] as usize, f[(e + 1) % 3] as usize);
                let l2 = uv[a].distance(uv[b]);
                assert!((l2 - m.positions[a].distance(m.positions[b])).abs() < 1e-12);
            }
            let [a, b, c] = f.map(|v| uv[v as usize]);
            let area = (b - a).perp_dot(c - a);
            assert!(area > 0.0, "counter-clockwise");
        }
    }
}
