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
    /// Curves where the strips on either side meet at an angle (G0, not G1); set with
    /// [`Lattice::set_creases`].
    pub creases: Vec<bool>,
    /// Per strip, the crease lines across it from the corners of its curves.
    pub crossings: Vec<Crossings>,
    /// Per curve and sample, the two tangent planes of a corner sample (`None` elsewhere).
    pub planes: Vec<Vec<Option<CornerPlanes>>>,
    /// Has any sample corner planes? (Most inputs have no corner: their patches skip the
    /// corner tests.)
    any_planes: bool,
    /// Per curve, per contour edge (sample i → i + 1): its quadrature forward and backward,
    /// computed once (it depends only on the curve and the two samples, not on normals).
    quad: Vec<Vec<(EdgeQuad, EdgeQuad)>>,
}

impl Lattice {
    /// Build from curves and their samples.
    pub fn new(curves: Vec<SmoothCurve>, samples: Vec<Vec<Sample>>) -> Self {
        Self::reusing(curves, samples, None)
    }

    /// [`Lattice::new`], taking each curve's contour-edge quadrature from `earlier` where that
    /// lattice has the same samples on the same curve (a pruning round's lattice).
    pub fn reusing(curves: Vec<SmoothCurve>, samples: Vec<Vec<Sample>>, earlier: Option<&Lattice>) -> Self {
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
            crossings: Vec::new(),
            planes: Vec::new(),
            any_planes: false,
            quad: Vec::new(),
        };
        lat.quad = (0..lat.len())
            .map(|c| {
                if let Some(e) = earlier.filter(|e| e.samples.get(c) == Some(&lat.samples[c])) {
                    return e.quad[c].clone();
                }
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
        lat.corner_creases();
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

    /// Triangle `t` of strip `k` on the loft surface `on` (its corners' normals the
    /// surface's).
    pub fn patch_on<'a>(&'a self, k: usize, t: Tri, on: super::loft::OnStrip<'a>) -> Patch<'a> {
        let (corners, edges) = self.parts(k, t, [Vec3::Z; 3]);
        Patch::on_strip(corners, edges, on)
    }

    /// The normals at the corners V0, V1, V2 of triangle `t` of strip `k` from per-sample
    /// normals `nl` (lower curve) and `nu` (upper curve).
    pub fn corner_normals(&self, k: usize, t: Tri, nl: &[Vec3], nu: &[Vec3]) -> [Vec3; 3] {
        let (m, n) = (self.count(k), self.count(k + 1));
        let base = match t.step {
            Step::A => [nl[t.i % m], nl[(t.i + 1) % m], nu[t.j % n]],
            Step::B => [nl[t.i % m], nu[(t.j + 1) % n], nu[t.j % n]],
        };
        self.with_planes(k, t, base)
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
                let (e0, e1) = (
                    self.bridge(k, i + 1, j, v1, v2),
                    self.bridge(k, i, j, v0, v2).reversed(),
                );
                ([v0, v1, v2], [e0, e1, e2])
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
                let (e1, e2) = (
                    self.bridge(k, i, j, v0, v2).reversed(),
                    self.bridge(k, i, j + 1, v0, v1),
                );
                ([v0, v1, v2], [e0, e1, e2])
            }
        }
    }
}

/// How close a corner of the other curve must be, as a multiple of the nearest sample's
/// distance, for a corner to be joined to it (corner to corner: a chine continues as one
/// crease line) rather than to the nearest sample.
const CORNER_MATCH: f64 = 1.5;

/// The crease lines across one strip from the corners of its two curves.
///
/// A corner of a contour (a hard chine, the cleft of a body section) is where the surface has
/// two tangent planes, one through each one-sided tangent; the surface creases along a line
/// that runs from it across the strip. That line is a bridge from the corner to its partner on
/// the other curve (the other curve's nearest corner if that is about as near as its nearest
/// sample, else its nearest sample). The triangles before the crease bridge take the plane of
/// the incoming tangent, those after it the plane of the outgoing one, and the crease bridge
/// leaves the corner along the line both planes contain, so that one curve serves both
/// sides. Each side's patches are then G1 with their own plane at the corner, where a single
/// plane makes the patches on one side twist through up to 90° (the MakeHuman torso's
/// gluteal cleft).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Crossings {
    /// Per sample of the lower curve: its partner on the upper curve, if it is a corner.
    pub lower: Vec<Option<usize>>,
    /// Per sample of the upper curve: its partner on the lower curve, if it is a corner.
    pub upper: Vec<Option<usize>>,
    /// The crease bridges (lower sample, upper sample) every admissible path contains: the
    /// partners that fit one monotone path, in path order.
    pub forced: Vec<(usize, usize)>,
}

/// The two tangent planes of a corner sample, seen from the strip above (`[0]`) and from the
/// strip below (`[1]`; they differ only on a crease curve, as [`super::frames::Normals`] do).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerPlanes {
    /// Unit normal of the plane through the incoming tangent.
    pub before: [Vec3; 2],
    /// Unit normal of the plane through the outgoing tangent.
    pub after: [Vec3; 2],
    /// Unit direction of the crease line, which both planes contain: towards the curve above
    /// (`[0]`), towards the curve below (`[1]`).
    pub line: [Vec3; 2],
    /// Unit direction in the plane before the corner, normal to the line, back along the
    /// incoming curve.
    pub back: [Vec3; 2],
    /// Unit direction in the plane after the corner, normal to the line, on along the curve.
    pub on: [Vec3; 2],
}

/// `x` wrapped into (−n/2, n/2] on closed curves (the nearest lap), `x` itself on open ones.
fn wrap(x: i64, n: usize, closed: bool) -> i64 {
    if !closed {
        return x;
    }
    let n = n as i64;
    let r = x.rem_euclid(n);
    if 2 * r > n { r - n } else { r }
}

impl Lattice {
    /// Set the crease curves (which make the corners' planes one-sided too).
    pub fn set_creases(&mut self, creases: Vec<bool>) {
        self.creases = creases;
        self.corner_planes();
    }

    /// The crease bridges (which depend on the samples only) and the corners' planes.
    fn corner_creases(&mut self) {
        let strips = self.len().saturating_sub(1);
        self.crossings = (0..strips).map(|k| self.crossings_of(k)).collect();
        self.corner_planes();
    }

    fn corner_planes(&mut self) {
        self.planes = (0..self.len())
            .map(|c| (0..self.count(c)).map(|i| self.planes_of(c, i)).collect())
            .collect();
        self.any_planes = self.planes.iter().flatten().any(Option::is_some);
    }

    /// The partner of corner sample `i` of curve `from` on curve `to`.
    fn partner(&self, from: usize, i: usize, to: usize) -> usize {
        let p = self.samples[from][i].p;
        let others = &self.samples[to];
        let dist = |j: &usize| others[*j].p.distance(p);
        let nearest = |it: &mut dyn Iterator<Item = usize>| it.min_by(|a, b| dist(a).total_cmp(&dist(b)));
        let near = nearest(&mut (0..others.len())).unwrap_or(0);
        match nearest(&mut (0..others.len()).filter(|&j| others[j].corner)) {
            Some(j) if dist(&j) <= CORNER_MATCH * dist(&near) => j,
            _ => near,
        }
    }

    fn crossings_of(&self, k: usize) -> Crossings {
        let (m, n, closed) = (self.count(k), self.count(k + 1), self.closed());
        let lower: Vec<Option<usize>> = (0..m)
            .map(|i| self.samples[k][i].corner.then(|| self.partner(k, i, k + 1)))
            .collect();
        let upper: Vec<Option<usize>> = (0..n)
            .map(|j| self.samples[k + 1][j].corner.then(|| self.partner(k + 1, j, k)))
            .collect();
        let mut nodes: Vec<(usize, usize)> = lower
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.map(|j| (i, j)))
            .chain(upper.iter().enumerate().filter_map(|(j, p)| p.map(|i| (i, j))))
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        // keep those that one monotone path can contain (on a closed strip, within one lap)
        let mut forced: Vec<(usize, usize)> = Vec::new();
        let (mut first, mut last) = (0, 0);
        for (i, j) in nodes {
            let jj = if closed && !forced.is_empty() {
                j + n * (last.max(j) - j).div_ceil(n)
            } else {
                j
            };
            let fits = match forced.is_empty() {
                true => true,
                false if closed => jj <= first + n,
                false => j >= last,
            };
            if fits {
                if forced.is_empty() {
                    first = jj;
                }
                last = jj;
                forced.push((i, j));
            }
        }
        Crossings { lower, upper, forced }
    }

    /// The two planes of sample `i` of curve `c` if it is a corner (see [`Crossings`]): each
    /// through one of its one-sided tangents and the cross direction towards its partners,
    /// combined as [`super::frames::normal`] combines the fan directions.
    fn planes_of(&self, c: usize, i: usize) -> Option<CornerPlanes> {
        let s = &self.samples[c][i];
        if !s.corner {
            return None;
        }
        let towards = |q: Option<Point3>| q.and_then(|q| (q - s.p).try_normalize());
        let up = towards(
            self.crossings
                .get(c)
                .and_then(|x| x.lower[i])
                .map(|j| self.samples[c + 1][j].p),
        );
        let down = towards(
            c.checked_sub(1)
                .and_then(|b| self.crossings[b].upper[i])
                .map(|j| self.samples[c - 1][j].p),
        );
        let both = crate::geom::cross_direction(up, down);
        // the cross direction (pointing up) seen from above and from below
        let (da, db) = if self.creases[c] {
            (up.or(both), down.map(|w| -w).or(both))
        } else {
            (both, both)
        };
        let t_in = self.curves[c].tangent(s.u, true);
        let normal_to = |v: Vec3, line: Vec3| (v - line * v.dot(line)).try_normalize();
        let side = |d: Option<Vec3>| -> Option<[Vec3; 5]> {
            let d = d?.try_normalize()?;
            Some([
                t_in.cross(d).try_normalize()?,
                s.t.cross(d).try_normalize()?,
                d,
                normal_to(-t_in, d)?,
                normal_to(s.t, d)?,
            ])
        };
        let (a, b) = (side(da)?, side(db)?);
        Some(CornerPlanes {
            before: [a[0], b[0]],
            after: [a[1], b[1]],
            line: [a[2], -b[2]],
            back: [a[3], b[3]],
            on: [a[4], b[4]],
        })
    }

    /// Curve, sample and view (0 from the strip above it, 1 from below) of corner `c` of
    /// triangle `t` of strip `k`.
    fn corner_sample(&self, k: usize, t: Tri, c: usize) -> (usize, usize, usize) {
        let (m, n) = (self.count(k), self.count(k + 1));
        match (t.step, c) {
            (_, 0) => (k, t.i % m, 0),
            (Step::A, 1) => (k, (t.i + 1) % m, 0),
            (Step::A, _) => (k + 1, t.j % n, 1),
            (Step::B, 1) => (k + 1, (t.j + 1) % n, 1),
            (Step::B, _) => (k + 1, t.j % n, 1),
        }
    }

    /// How far along the other curve bridge `i → j` of strip `k` (unwrapped) lies from the
    /// crease bridge at its end on the lower curve (`lower`) or the upper one, in samples of
    /// the other curve (negative: before it; 0: the crease bridge itself), or `None` if that
    /// end is no corner with planes.
    fn crease_offset(&self, k: usize, i: usize, j: usize, lower: bool) -> Option<i64> {
        if !self.any_planes {
            return None;
        }
        let (m, n, closed) = (self.count(k), self.count(k + 1), self.closed());
        let x = &self.crossings[k];
        let (curve, s) = if lower { (k, i % m) } else { (k + 1, j % n) };
        if !self.samples[curve][s].corner {
            return None;
        }
        self.planes[curve][s].as_ref()?;
        Some(if lower {
            wrap(j as i64 - x.lower[s]? as i64, n, closed)
        } else {
            wrap(i as i64 - x.upper[s]? as i64, m, closed)
        })
    }

    /// Does triangle `t` of strip `k` lie before (`Some(true)`) or after (`Some(false)`) the
    /// crease at its corner `c`, or is that corner no corner sample (`None`)?
    fn side(&self, k: usize, t: Tri, c: usize) -> Option<bool> {
        Some(match (t.step, c) {
            // the contour edge leaves the corner / arrives at it
            (Step::A, 0) => self.crease_offset(k, t.i, t.j, true).map(|_| false)?,
            (Step::B, 2) => self.crease_offset(k, t.i, t.j, false).map(|_| false)?,
            (Step::A, 1) => self.crease_offset(k, t.i + 1, t.j, true).map(|_| true)?,
            (Step::B, 1) => self.crease_offset(k, t.i, t.j + 1, false).map(|_| true)?,
            // a fan triangle: before the crease bridge if its far edge ends at or before it
            (Step::B, _) => self.crease_offset(k, t.i, t.j, true)? < 0,
            (Step::A, _) => self.crease_offset(k, t.i, t.j, false)? < 0,
        })
    }

    /// `normals` of triangle `t`'s corners with each corner sample's plane of the side the
    /// triangle lies on (see [`Crossings`]).
    pub fn with_planes(&self, k: usize, t: Tri, mut normals: [Vec3; 3]) -> [Vec3; 3] {
        if !self.any_planes {
            return normals;
        }
        for (c, n) in normals.iter_mut().enumerate() {
            let (curve, s, view) = self.corner_sample(k, t, c);
            if let (Some(before), Some(pl)) = (self.side(k, t, c), &self.planes[curve][s]) {
                *n = if before { pl.before[view] } else { pl.after[view] };
            }
        }
        normals
    }

    /// The unit tangent at which bridge `i → j` of strip `k` (unwrapped) leaves its end on
    /// curve `curve` (`lower`: curve k at sample i) towards `chord`, the other end minus this
    /// one, if that end is a corner sample: in the plane of the side the bridge lies on, or
    /// along the crease line if it is the crease bridge.
    fn corner_tangent(&self, k: usize, i: usize, j: usize, lower: bool, chord: Vec3) -> Option<Vec3> {
        let off = self.crease_offset(k, i, j, lower)?;
        let (curve, s, view) = if lower {
            (k, i % self.count(k), 0)
        } else {
            (k + 1, j % self.count(k + 1), 1)
        };
        let pl = self.planes[curve][s].as_ref()?;
        let line = pl.line[view];
        let side = match off.cmp(&0) {
            std::cmp::Ordering::Less => pl.back[view],
            std::cmp::Ordering::Greater => pl.on[view],
            std::cmp::Ordering::Equal => return Some(line),
        };
        // the chord turned about the crease line into the side's plane, at its own angle from
        // the line: the bridges of a fan keep their order about the corner, however thin the
        // fan and however far its plane is tilted from the side's (a projection into the plane
        // swaps two nearly parallel bridges)
        let alpha = chord.angle_between(line);
        Some(line * alpha.cos() + side * alpha.sin())
    }

    /// Is bridge `i → j` of strip `k` (unwrapped) a crease bridge (G0 by design)?
    pub fn is_crease_bridge(&self, k: usize, i: usize, j: usize) -> bool {
        [true, false]
            .into_iter()
            .any(|lower| self.crease_offset(k, i, j, lower) == Some(0))
    }

    /// The bridge of strip `k` from `a` (lower sample `i`) to `b` (upper sample `j`), both
    /// unwrapped: the Hermite cubic of [`Edge::bridge`], whose end derivatives at a corner
    /// sample follow [`Crossings`].
    fn bridge(&self, k: usize, i: usize, j: usize, a: Corner, b: Corner) -> Edge<'_> {
        let chord = b.p - a.p;
        let d = chord.length() * super::patch::FULLNESS;
        match (
            self.corner_tangent(k, i, j, true, chord),
            self.corner_tangent(k, i, j, false, -chord),
        ) {
            (None, None) => Edge::bridge(a, b),
            (t0, t1) => {
                let Edge::Bridge { m0, m1, .. } = Edge::bridge(a, b) else {
                    unreachable!("a bridge")
                };
                Edge::Bridge {
                    a,
                    b,
                    m0: t0.map_or(m0, |t| t * d),
                    m1: t1.map_or(m1, |t| -t * d),
                }
            }
        }
    }
}
