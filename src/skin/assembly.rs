//! Which sample joins which: one monotone lattice path per strip (Fuchs–Kedem–Uselton 1977),
//! and the patches it implies.

use crate::geom::{Point3, Vec3};

use super::curvature::{EdgeQuad, gauss_bonnet_with};
use super::curve::SmoothCurve;
use super::patch::{Corner, Edge, Patch};
use super::sampling::Sample;

/// One step of a lattice path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// Triangle T_A(i, j) = (p_i, p_{i+1}, q_j): advance on the lower curve P.
    A,
    /// Triangle T_B(i, j) = (p_i, q_{j+1}, q_j): advance on the upper curve Q.
    B,
}

/// A triangle of a strip: its kind and lattice node (unwrapped indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Tri {
    /// A or B.
    pub step: Step,
    /// Lower-curve index (unwrapped; mod m for closed curves).
    pub i: usize,
    /// Upper-curve index (unwrapped).
    pub j: usize,
}

/// The triangulation of one strip: a start bridge and the steps from it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct StripPath {
    /// Start node (i, j): bridge p_i – q_j.
    pub start: (usize, usize),
    /// The steps, (m − 1) A and (n − 1) B for open curves, m A and n B for closed.
    pub steps: Vec<Step>,
}

impl StripPath {
    /// The triangles in path order.
    pub fn triangles(&self) -> Vec<Tri> {
        let (mut i, mut j) = self.start;
        self.steps
            .iter()
            .map(|&s| {
                let t = Tri { step: s, i, j };
                match s {
                    Step::A => i += 1,
                    Step::B => j += 1,
                }
                t
            })
            .collect()
    }

    /// The one representation of a closed strip's tiling (`m` samples on the lower curve):
    /// several start bridges describe the same triangles when the path begins or ends with a
    /// fan of A triangles at q₀; start at the first bridge of that fan, with the start row
    /// reduced mod m. Open paths are returned as they are.
    pub fn canonical_closed(mut self, m: usize) -> StripPath {
        let ends_at_q0 =
            |p: &StripPath| p.steps.last() == Some(&Step::A) && p.steps.iter().filter(|&&s| s == Step::B).count() > 0;
        let mut turns = 0;
        while ends_at_q0(&self) && turns < m {
            // the last triangle is (start + m − 1, n) → (start + m, n), a fan triangle at q_n ≡ q₀
            self.steps.pop();
            self.steps.insert(0, Step::A);
            self.start.0 = (self.start.0 + m - 1) % m;
            turns += 1;
        }
        self.start.0 %= m;
        self
    }

    /// The bridges (nodes) in path order, first and last included.
    pub fn bridges(&self) -> Vec<(usize, usize)> {
        let (mut i, mut j) = self.start;
        let mut out = vec![(i, j)];
        for s in &self.steps {
            match s {
                Step::A => i += 1,
                Step::B => j += 1,
            }
            out.push((i, j));
        }
        out
    }
}

/// Every curve's samples with the data the patches need.
#[derive(Clone, Debug)]
pub struct Lattice {
    /// The smooth contours.
    pub curves: Vec<SmoothCurve>,
    /// Samples per curve.
    pub samples: Vec<Vec<Sample>>,
    /// Sample parameters made increasing along each curve (closed curves wrap past the end).
    pub unwrapped: Vec<Vec<f64>>,
    /// Curves where the strips on either side meet at an angle (G0, not G1).
    pub creases: Vec<bool>,
    /// Per curve, per contour edge (sample i → i + 1): its quadrature forward and backward,
    /// computed once (it depends only on the curve and the two samples, not on normals).
    quad: Vec<Vec<(EdgeQuad, EdgeQuad)>>,
}

impl Lattice {
    /// Build from curves and their samples.
    pub fn new(curves: Vec<SmoothCurve>, samples: Vec<Vec<Sample>>) -> Self {
        let unwrapped = curves
            .iter()
            .zip(&samples)
            .map(|(c, s)| {
                let mut out = Vec::with_capacity(s.len());
                let mut add = 0.0;
                for (k, x) in s.iter().enumerate() {
                    if k > 0 && x.u + add <= out[k - 1] {
                        add += c.segments() as f64;
                    }
                    out.push(x.u + add);
                }
                out
            })
            .collect();
        let creases = vec![false; curves.len()];
        let mut lat = Lattice {
            curves,
            samples,
            unwrapped,
            creases,
            quad: Vec::new(),
        };
        lat.quad = (0..lat.len())
            .map(|c| {
                let n = lat.count(c);
                let edges = if lat.closed() { n } else { n.saturating_sub(1) };
                (0..edges)
                    .map(|i| {
                        let corner = |x: usize| Corner {
                            p: lat.p(c, x),
                            n: Vec3::ZERO,
                        };
                        let e = Edge::Contour {
                            curve: &lat.curves[c],
                            u0: lat.u(c, i),
                            u1: lat.u(c, i + 1),
                            a: corner(i),
                            b: corner(i + 1),
                        };
                        let back = Edge::Contour {
                            curve: &lat.curves[c],
                            u0: lat.u(c, i + 1),
                            u1: lat.u(c, i),
                            a: corner(i + 1),
                            b: corner(i),
                        };
                        (EdgeQuad::of(&e), EdgeQuad::of(&back))
                    })
                    .collect()
            })
            .collect();
        lat
    }

    /// The quadrature of contour edge `i → i + 1` (unwrapped `i`) of curve `c`, forward.
    pub fn contour_quad(&self, c: usize, i: usize) -> &EdgeQuad {
        &self.quad[c][i % self.quad[c].len()].0
    }

    /// `∫∫ K dA` of triangle `t` of strip `k` with the given corner normals (as
    /// [`Lattice::patch_with`]), by Gauss–Bonnet with the cached contour-edge quadrature.
    pub fn gauss_bonnet(&self, k: usize, t: Tri, normals: [Vec3; 3]) -> f64 {
        let (corners, edges) = self.parts(k, t, normals);
        match t.step {
            // E2 = p_i → p_{i+1} on curve k
            Step::A => gauss_bonnet_with(&corners, &edges, Some((2, self.contour_quad(k, t.i)))),
            // E0 = q_{j+1} → q_j on curve k + 1, backwards
            Step::B => {
                let e = &self.quad[k + 1][t.j % self.quad[k + 1].len()].1;
                gauss_bonnet_with(&corners, &edges, Some((0, e)))
            }
        }
    }

    /// Number of curves.
    pub fn len(&self) -> usize {
        self.curves.len()
    }

    /// True when there are no curves.
    pub fn is_empty(&self) -> bool {
        self.curves.is_empty()
    }

    /// Closed curves?
    pub fn closed(&self) -> bool {
        self.curves[0].is_closed()
    }

    /// Samples on curve `k`.
    pub fn count(&self, k: usize) -> usize {
        self.samples[k].len()
    }

    /// Unwrapped parameter of (unwrapped) sample index `i` on curve `k`.
    pub fn u(&self, k: usize, i: usize) -> f64 {
        let n = self.count(k);
        let laps = (i / n) as f64;
        self.unwrapped[k][i % n] + laps * self.curves[k].segments() as f64
    }

    /// Parameter of a signed sample index (negative: laps before the first sample).
    pub fn u_signed(&self, k: usize, i: i64) -> f64 {
        let n = self.count(k) as i64;
        let laps = i.div_euclid(n) as f64;
        self.unwrapped[k][i.rem_euclid(n) as usize] + laps * self.curves[k].segments() as f64
    }

    /// Position of (unwrapped) sample `i` on curve `k`.
    pub fn p(&self, k: usize, i: usize) -> Point3 {
        self.samples[k][i % self.count(k)].p
    }

    /// The patch of triangle `t` in strip `k` (lower curve k, upper k + 1) with normals `nl`
    /// on the lower and `nu` on the upper curve. Vertices run counter-clockwise about the
    /// normals `t × d` (curve direction × towards the upper curve).
    pub fn patch<'a>(&'a self, k: usize, t: Tri, nl: &[Vec3], nu: &[Vec3]) -> Patch<'a> {
        self.patch_with(k, t, self.corner_normals(k, t, nl, nu))
    }

    /// The normals at the corners V0, V1, V2 of triangle `t` of strip `k` from per-sample
    /// normals `nl` (lower curve) and `nu` (upper curve).
    pub fn corner_normals(&self, k: usize, t: Tri, nl: &[Vec3], nu: &[Vec3]) -> [Vec3; 3] {
        let (m, n) = (self.count(k), self.count(k + 1));
        match t.step {
            Step::A => [nl[t.i % m], nl[(t.i + 1) % m], nu[t.j % n]],
            Step::B => [nl[t.i % m], nu[(t.j + 1) % n], nu[t.j % n]],
        }
    }

    /// The patch of triangle `t` in strip `k` with the given normals at its corners V0, V1, V2
    /// (T_A: p_i, p_{i+1}, q_j; T_B: p_i, q_{j+1}, q_j).
    pub fn patch_with<'a>(&'a self, k: usize, t: Tri, normals: [Vec3; 3]) -> Patch<'a> {
        let (corners, edges) = self.parts(k, t, normals);
        Patch::new(corners, edges)
    }

    /// The corners and boundary edges of [`Lattice::patch_with`] (without the patch's fences,
    /// which the boundary integrals do not need).
    pub fn parts<'a>(&'a self, k: usize, t: Tri, normals: [Vec3; 3]) -> ([Corner; 3], [Edge<'a>; 3]) {
        let (i, j) = (t.i, t.j);
        match t.step {
            Step::A => {
                let v0 = Corner {
                    p: self.p(k, i),
                    n: normals[0],
                };
                let v1 = Corner {
                    p: self.p(k, i + 1),
                    n: normals[1],
                };
                let v2 = Corner {
                    p: self.p(k + 1, j),
                    n: normals[2],
                };
                let e2 = Edge::Contour {
                    curve: &self.curves[k],
                    u0: self.u(k, i),
                    u1: self.u(k, i + 1),
                    a: v0,
                    b: v1,
                };
                ([v0, v1, v2], [Edge::bridge(v1, v2), Edge::bridge(v2, v0), e2])
            }
            Step::B => {
                let v0 = Corner {
                    p: self.p(k, i),
                    n: normals[0],
                };
                let v1 = Corner {
                    p: self.p(k + 1, j + 1),
                    n: normals[1],
                };
                let v2 = Corner {
                    p: self.p(k + 1, j),
                    n: normals[2],
                };
                let e0 = Edge::Contour {
                    curve: &self.curves[k + 1],
                    u0: self.u(k + 1, j + 1),
                    u1: self.u(k + 1, j),
                    a: v1,
                    b: v2,
                };
                ([v0, v1, v2], [e0, Edge::bridge(v2, v0), Edge::bridge(v0, v1)])
            }
        }
    }
}
