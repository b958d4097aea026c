//! An independent check of a flattening: spade's constrained Delaunay triangulation with
//! refinement (angle and area limits) meshes the flat piece inside its outline; every node is
//! mapped back onto the 3D design surface through the patch under it; the distortion of that
//! new mesh is computed with the same metrics, its edges measured along the surface. It
//! shares no triangle with the solver's mesh, so agreement of the two figures says the
//! reported strain is not an artefact of the mesh.
//! The only module that uses spade.

use spade::{AngleLimit, ConstrainedDelaunayTriangulation, RefinementParameters, Triangulation};

use crate::geom::{Point2, Point3, Vec3};

use super::{Distortion, FlattenError, TriMesh, metrics};

/// Refinement limits of the check mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CdtOptions {
    /// Smallest inner angle, degrees.
    pub min_angle_deg: f64,
    /// Largest triangle area as a multiple of the solver mesh's mean triangle area (the check
    /// mesh should be about as fine: much finer, it measures how the patches' parametrisation
    /// bends inside each solver triangle rather than the flattening).
    pub max_area_factor: f64,
    /// Most vertices the refinement may add.
    pub max_added_vertices: usize,
    /// Largest turn of the surface normal along a check edge measured as one circular arc,
    /// degrees; an edge turning more is measured in halves.
    pub max_turn_deg: f64,
    /// How many times an edge may be halved.
    pub max_splits: usize,
    /// An edge longer than this multiple of the longest edge of the solver's faces at its two
    /// ends is measured with its lifted midpoint too: the solver's mesh is that fine there
    /// because the surface bends on that scale, and a wrinkle between the edge's ends can
    /// leave their normals alike (the torso's hip: normals turning 25° and back across a
    /// 1.3 mm edge, 5 % longer on the surface than its arc; read from the torso's OBJ, 40°
    /// and back across a 0.22 mm edge whose end faces' longest edges are 0.25 and 0.27 mm,
    /// missed at 1.0). At 0.7 the Series 60's job takes 0.6 % more instructions.
    pub fine_span: f64,
    /// Such an edge is measured in halves where the two halves' arcs differ from the whole
    /// edge's by more than this fraction.
    pub arc_tolerance: f64,
}

impl Default for CdtOptions {
    fn default() -> Self {
        CdtOptions {
            min_angle_deg: 25.0,
            max_area_factor: 1.0,
            max_added_vertices: 20_000,
            max_turn_deg: 10.0,
            max_splits: 5,
            fine_span: 0.7,
            arc_tolerance: 1e-3,
        }
    }
}

/// Largest |check max strain − solver max strain| for which the check confirms the solver's
/// figures: two percentage points, above the check's own error on smooth surfaces (4e-4 to
/// 2.5e-3 on the cone, cylinder, duct and Wigley hulls, 1.4e-2 on the wing, whose nose turns
/// the normal by 130° across one check triangle). Beyond it the design surface bends faster
/// than the piece's mesh follows — the skiff's and the Series 60's stems (4e-2 and 4.4e-2),
/// the raw torso and DTC cuts — and the solver's figures describe the mesh there, not the
/// surface the sheet will be bent to.
pub const AGREEMENT: f64 = 0.02;

/// The check mesh and its distortion.
#[derive(Clone, Debug)]
pub struct CdtCheck {
    /// Its vertices.
    pub vertices: usize,
    /// Its triangles.
    pub faces: usize,
    /// The distortion measured on it.
    pub distortion: Distortion,
    /// Its largest |edge strain| measured on the piece's own mesh instead of the design
    /// surface (each edge by the solver's map on the faces at its ends, see [`check`]): the
    /// solver's own map, sampled by well-shaped triangles. Where this agrees with the solver and
    /// `distortion` does not, the piece's mesh does not follow the design surface; where this
    /// too differs, the piece's edges miss the direction of the largest strain (thin faces
    /// along the rulings measure little across them).
    pub on_mesh_max_abs: f64,
    /// The 3D centroid of its most strained triangle (largest principal strain).
    pub worst_at: Point3,
}

impl CdtCheck {
    /// |check max − solver max| for a solver max strain `solver_max`.
    pub fn difference(&self, solver_max: f64) -> f64 {
        (self.distortion.max_abs - solver_max).abs()
    }

    /// Does it confirm a solver max strain `solver_max` (within [`AGREEMENT`])?
    pub fn agrees(&self, solver_max: f64) -> bool {
        self.difference(solver_max) <= AGREEMENT
    }
}

/// A flat piece remeshed by a refined constrained Delaunay triangulation, its nodes lifted
/// onto the surface ([`remesh`]).
struct Remeshed {
    /// The new mesh: its vertices are the lifted surface points.
    mesh: TriMesh,
    /// Each vertex's 2D position (in the flat piece it was made from).
    uv: Vec<Point2>,
    /// The unit surface normal at each vertex.
    normals: Vec<Vec3>,
    /// Where each vertex lies in the piece it was made from: a face and barycentric
    /// coordinates in it.
    located: Vec<(u32, [f64; 3])>,
}

/// Mesh the flat piece (`uv`, `faces`, its `boundary` loop; `locator` finds points in it)
/// with a refined CDT inside its outline (the outline's edges kept whole) and lift every node
/// onto the surface with `lift` (see [`check`]).
fn remesh(
    uv: &[Point2],
    faces: &[[u32; 3]],
    boundary: &[u32],
    locator: &Locator<'_>,
    lift: &impl Fn(usize, [f64; 3]) -> (Point3, Vec3),
    opts: &CdtOptions,
) -> Result<Remeshed, FlattenError> {
    let mut cdt: ConstrainedDelaunayTriangulation<spade::Point2<f64>> = ConstrainedDelaunayTriangulation::new();
    let mut handles = Vec::with_capacity(boundary.len());
    for &v in boundary {
        let p = uv[v as usize];
        let h = cdt
            .insert(spade::Point2::new(p.x(), p.y()))
            .map_err(|e| FlattenError::Solver(format!("CDT insert: {e:?}")))?;
        handles.push(h);
    }
    for w in 0..handles.len() {
        let (a, b) = (handles[w], handles[(w + 1) % handles.len()]);
        if a != b && cdt.can_add_constraint(a, b) {
            cdt.add_constraint(a, b);
        }
    }
    let area: f64 = faces.iter().map(|f| super::mesh::signed_area_2d(uv, f).abs()).sum();
    let params = RefinementParameters::<f64>::new()
        .exclude_outer_faces(true)
        .keep_constraint_edges()
        .with_angle_limit(AngleLimit::from_deg(opts.min_angle_deg))
        .with_max_allowed_area(area / faces.len().max(1) as f64 * opts.max_area_factor)
        .with_max_additional_vertices(opts.max_added_vertices);
    let excluded: std::collections::HashSet<_> = cdt.refine(params).excluded_faces.into_iter().collect();
    let mut tri = Vec::new();
    for f in cdt.inner_faces() {
        if excluded.contains(&f.fix()) {
            continue;
        }
        let [a, b, c] = f.vertices().map(|v| v.fix().index() as u32);
        tri.push([a, b, c]);
    }
    // number the vertices the faces use (those outside the outline are dropped) in order of
    // first use, and lift each: locate it in the piece's flat mesh (a uniform grid of face
    // boxes)
    let vertices: Vec<_> = cdt.vertices().map(|v| v.position()).collect();
    let mut used = vec![u32::MAX; vertices.len()];
    let mut out = Remeshed {
        mesh: TriMesh {
            positions: Vec::new(),
            faces: Vec::new(),
        },
        uv: Vec::new(),
        normals: Vec::new(),
        located: Vec::new(),
    };
    for f in tri.iter_mut() {
        for v in f.iter_mut() {
            let i = *v as usize;
            if used[i] == u32::MAX {
                used[i] = out.uv.len() as u32;
                let q = Point2::new(vertices[i].x, vertices[i].y);
                let (face, bary) = locator.locate(q);
                let (x, n) = lift(face, bary);
                out.mesh.positions.push(x);
                out.normals.push(n);
                out.uv.push(q);
                out.located.push((face as u32, bary));
            }
            *v = used[i];
        }
    }
    out.mesh.faces = tri;
    Ok(out)
}

/// Mesh the flat piece (`uv`, `faces` over 3D `positions`, its `boundary` loop) with a refined
/// CDT (`remesh`) and measure it; `lift(face, barycentric)` gives the 3D surface point under
/// a point of a piece face and the unit surface normal there. The same CDT mesh is measured on
/// the piece's own mesh too ([`CdtCheck::on_mesh_max_abs`]).
///
/// Each check edge's 3D length is its length along the surface, not its chord: a check
/// triangle may span a curved place that the solver's mesh resolves with smaller triangles
/// (a developable strip's solver mesh runs along the rulings), and a chord there is shorter
/// than the surface by (Lκ)²/24 — a strain of the check mesh, not of the flattening. The arc
/// is estimated from the chord c and the end normals as a circular arc:
/// `s = c · (θ/2) / sin(θ/2)` with θ the turn of the normals in the plane of the chord,
/// `θ = asin(n_a·d) − asin(n_b·d)`, d = chord / c (error O((cκ)⁴)).
pub fn check(
    positions: &[Point3],
    uv: &[Point2],
    faces: &[[u32; 3]],
    boundary: &[u32],
    lift: impl Fn(usize, [f64; 3]) -> (Point3, Vec3),
    opts: &CdtOptions,
) -> Result<CdtCheck, FlattenError> {
    let locator = Locator::new(uv, faces);
    let r = remesh(uv, faces, boundary, &locator, &lift, opts)?;
    let (mesh, p2, n3) = (&r.mesh, &r.uv, &r.normals);
    let disk = mesh.disk()?;
    // an edge whose normals turn by more than the arc estimate can follow (a wing's nose) is
    // measured in pieces: its 2D midpoint lifted, and each half measured again; so is an
    // edge longer than the solver's faces at its ends where the arcs through its lifted
    // midpoint differ from its own (a wrinkle between ends whose normals are alike)
    let cos_turn = opts.max_turn_deg.to_radians().cos();
    let lift2 = |q: Point2| {
        let (f, bary) = locator.locate(q);
        lift(f, bary)
    };
    let size: Vec<f64> = faces
        .iter()
        .map(|f| {
            let p = f.map(|i| positions[i as usize]);
            p[0].distance(p[1]).max(p[1].distance(p[2])).max(p[2].distance(p[0]))
        })
        .collect();
    let along = |i: usize, j: usize| {
        let (fi, fj) = (r.located[i].0 as usize, r.located[j].0 as usize);
        let fine = mesh.positions[i].distance(mesh.positions[j]) > opts.fine_span * size[fi].min(size[fj]);
        along_surface(
            (p2[i], mesh.positions[i], n3[i]),
            (p2[j], mesh.positions[j], n3[j]),
            &lift2,
            Splits {
                cos_turn,
                depth: opts.max_splits,
                fine: fine.then_some(opts.arc_tolerance),
            },
        )
    };
    let distortion = metrics::distortion_with(mesh, &disk, p2, Some(&along));
    let worst = (0..mesh.faces.len())
        .max_by(|&a, &b| {
            let m = |f: usize| distortion.principal[f][0].abs().max(distortion.principal[f][1].abs());
            m(a).total_cmp(&m(b))
        })
        .unwrap_or(0);
    let worst_at = Point3::affine(&mesh.faces[worst].map(|i| mesh.positions[i as usize]), &[1.0 / 3.0; 3]);
    // the solver's own map on each of its faces: J = E3 · E2⁻¹ (the face's 3D edge vectors
    // over its 2D ones), so that a 2D direction d has the 3D length |J d| on it. A check edge
    // is measured on the mesh by its ends' faces, |J d| averaged: a chord between points of
    // two faces would cut across the mesh's folds (a crease) and read a stretch there
    let jacobian: Vec<Option<[Vec3; 2]>> = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| uv[i as usize]);
            let (e1, e2) = (b - a, c - a);
            let det = e1.perp_dot(e2);
            if det.abs() < 1e-300 {
                return None;
            }
            let [p0, p1, p2] = f.map(|i| positions[i as usize]);
            let (q1, q2) = (p1 - p0, p2 - p0);
            let cols = [(q1 * e2.y - q2 * e1.y) / det, (q2 * e1.x - q1 * e2.x) / det];
            cols.iter().all(|v| v.is_finite()).then_some(cols)
        })
        .collect();
    let on_mesh_length = |i: usize, j: usize| {
        let d = p2[j] - p2[i];
        let along = |v: usize| jacobian[r.located[v].0 as usize].map(|[a, b]| (a * d.x + b * d.y).length());
        match (along(i), along(j)) {
            (Some(x), Some(y)) => 0.5 * (x + y),
            (Some(x), None) | (None, Some(x)) => x,
            (None, None) => mesh.positions[i].distance(mesh.positions[j]),
        }
    };
    let on_mesh_max_abs = metrics::max_abs_strain_with(&disk, p2, &on_mesh_length);
    Ok(CdtCheck {
        vertices: mesh.positions.len(),
        faces: mesh.faces.len(),
        on_mesh_max_abs,
        distortion,
        worst_at,
    })
}

/// When [`along_surface`] measures an edge in halves.
#[derive(Clone, Copy)]
struct Splits {
    /// Halve where the end normals turn by more than acos of this.
    cos_turn: f64,
    /// Halvings left.
    depth: usize,
    /// With `Some(tol)`, halve too where the arcs through the lifted midpoint differ from the
    /// whole edge's by more than `tol` of it ([`CdtOptions::fine_span`]).
    fine: Option<f64>,
}

/// Length along the surface of the lifted 2D segment between `a` and `b` (each a 2D point, its
/// lifted 3D point and unit normal): the circular-arc estimate [`arc_length`] where the
/// normals turn by less than `acos(cos_turn)` (and, for a `fine` edge, the arcs through the
/// lifted 2D midpoint agree with it), else the sum over the two halves at that midpoint, at
/// most `depth` times deep.
fn along_surface(
    a: (Point2, Point3, Vec3),
    b: (Point2, Point3, Vec3),
    lift: &impl Fn(Point2) -> (Point3, Vec3),
    s: Splits,
) -> f64 {
    let whole = arc_length(a.1, a.2, b.1, b.2);
    if s.depth == 0 {
        return whole;
    }
    let smooth = a.2.dot(b.2) >= s.cos_turn;
    if smooth && s.fine.is_none() {
        return whole;
    }
    let m2 = Point2(0.5 * (a.0.0 + b.0.0));
    let (m3, nm) = lift(m2);
    if smooth && let Some(tol) = s.fine {
        let halves = arc_length(a.1, a.2, m3, nm) + arc_length(m3, nm, b.1, b.2);
        if (halves - whole).abs() <= tol * whole {
            return whole;
        }
    }
    let m = (m2, m3, nm);
    let s = Splits {
        depth: s.depth - 1,
        ..s
    };
    along_surface(a, m, lift, s) + along_surface(m, b, lift, s)
}

/// Length along the surface between `a` and `b` (unit normals `na`, `nb`), as the circular
/// arc through them whose tangents turn with the normals (see [`check`]).
pub(super) fn arc_length(a: Point3, na: Vec3, b: Point3, nb: Vec3) -> f64 {
    let chord = b - a;
    let c = chord.length();
    if c <= 0.0 {
        return 0.0;
    }
    let d = chord / c;
    let theta = na.dot(d).clamp(-1.0, 1.0).asin() - nb.dot(d).clamp(-1.0, 1.0).asin();
    let half = 0.5 * theta.abs();
    if half < 1e-8 { c } else { c * half / half.sin() }
}

/// Point location in a 2D triangle mesh through a uniform grid of face bounding boxes.
struct Locator<'a> {
    uv: &'a [Point2],
    faces: &'a [[u32; 3]],
    lo: Point2,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl<'a> Locator<'a> {
    fn new(uv: &'a [Point2], faces: &'a [[u32; 3]]) -> Self {
        let lo = uv
            .iter()
            .fold(Point2::new(f64::INFINITY, f64::INFINITY), |a, &p| a.min(p));
        let hi = uv
            .iter()
            .fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |a, &p| a.max(p));
        let span = hi - lo;
        let n = (faces.len() as f64).sqrt().ceil().max(1.0);
        let cell = (span.x.max(span.y) / n).max(1e-12);
        let nx = (span.x / cell) as usize + 1;
        let ny = (span.y / cell) as usize + 1;
        let mut cells = vec![Vec::new(); nx * ny];
        for (fi, f) in faces.iter().enumerate() {
            let ps = f.map(|i| uv[i as usize]);
            let (p0, p1) = (ps[0].min(ps[1]).min(ps[2]) - lo, ps[0].max(ps[1]).max(ps[2]) - lo);
            let (i0, i1) = ((p0.x / cell) as usize, ((p1.x / cell) as usize).min(nx - 1));
            let (j0, j1) = ((p0.y / cell) as usize, ((p1.y / cell) as usize).min(ny - 1));
            for i in i0..=i1 {
                for j in j0..=j1 {
                    cells[j * nx + i].push(fi as u32);
                }
            }
        }
        Locator {
            uv,
            faces,
            lo,
            cell,
            nx,
            ny,
            cells,
        }
    }

    fn bary(&self, f: usize, q: Point2) -> [f64; 3] {
        let [a, b, c] = self.faces[f].map(|i| self.uv[i as usize]);
        let (ab, ac, aq) = (b - a, c - a, q - a);
        let det = ab.perp_dot(ac);
        let l1 = aq.perp_dot(ac) / det;
        let l2 = ab.perp_dot(aq) / det;
        [1.0 - l1 - l2, l1, l2]
    }

    /// The face containing `q` (or the nearest one by barycentric margin) and `q`'s
    /// barycentric coordinates in it, clamped into the face.
    fn locate(&self, q: Point2) -> (usize, [f64; 3]) {
        let d = q - self.lo;
        let i = ((d.x / self.cell).max(0.0) as usize).min(self.nx - 1);
        let j = ((d.y / self.cell).max(0.0) as usize).min(self.ny - 1);
        let mut best = (f64::NEG_INFINITY, 0usize, [1.0, 0.0, 0.0]);
        let search = |list: &[u32], best: &mut (f64, usize, [f64; 3])| {
            for &f in list {
                let b = self.bary(f as usize, q);
                let m = b[0].min(b[1]).min(b[2]);
                if m > best.0 {
                    *best = (m, f as usize, b);
                }
            }
        };
        search(&self.cells[j * self.nx + i], &mut best);
        if best.0 < -1e-9 {
            // near a cell border or outside every face: widen to the neighbours, then all
            for dj in [-1i64, 0, 1] {
                for di in [-1i64, 0, 1] {
                    let (x, y) = (i as i64 + di, j as i64 + dj);
                    if x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny {
                        search(&self.cells[y as usize * self.nx + x as usize], &mut best);
                    }
                }
            }
        }
        if best.0 < -1e-6 {
            let all: Vec<u32> = (0..self.faces.len() as u32).collect();
            search(&all, &mut best);
        }
        let b = best.2.map(|x| x.max(0.0));
        let s = b[0] + b[1] + b[2];
        (best.1, [b[0] / s, b[1] / s, b[2] / s])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ridge z = h·exp(−(x/w)²) across the segment from x = −L to L: the normals at both
    /// ends are alike (the surface is flat there), so the arc estimate is the chord; measured
    /// as a `fine` edge, through its lifted midpoints, it is the length of the ridge's profile.
    #[test]
    fn a_fine_edge_measures_a_wrinkle_its_end_normals_hide() {
        let (h, w, l) = (0.2, 0.3, 1.5);
        let lift = |q: Point2| {
            let x = q.x();
            let z = h * (-(x / w).powi(2)).exp();
            let slope = -2.0 * x / (w * w) * z;
            (Point3::new(x, q.y(), z), Vec3::new(-slope, 0.0, 1.0).normalize())
        };
        let end = |x: f64| {
            let (p, n) = lift(Point2::new(x, 0.0));
            (Point2::new(x, 0.0), p, n)
        };
        // the profile's length by the trapezoidal rule on a fine partition
        let n = 200_000;
        let exact: f64 = (0..n)
            .map(|i| {
                let (x0, x1) = (
                    -l + 2.0 * l * i as f64 / n as f64,
                    -l + 2.0 * l * (i + 1) as f64 / n as f64,
                );
                lift(Point2::new(x0, 0.0)).0.distance(lift(Point2::new(x1, 0.0)).0)
            })
            .sum();
        let splits = |fine| Splits {
            cos_turn: 10f64.to_radians().cos(),
            depth: 6,
            fine,
        };
        let coarse = along_surface(end(-l), end(l), &lift, splits(None));
        let fine = along_surface(end(-l), end(l), &lift, splits(Some(1e-4)));
        eprintln!("ridge: exact {exact:.6}, end arcs {coarse:.6}, fine {fine:.6}");
        assert!(
            (coarse - 2.0 * l).abs() < 1e-6,
            "the end normals alone see a flat edge: {coarse}"
        );
        assert!(
            exact > 2.0 * l * 1.02,
            "the test needs a ridge that lengthens the edge: {exact}"
        );
        assert!((fine - exact).abs() <= 2e-3 * exact, "fine {fine} exact {exact}");
    }
}
