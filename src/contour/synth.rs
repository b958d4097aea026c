//! Contour sets made from formulas: the bundled examples and the analytic test cases.
//! Every function returns curves in millimetres, already in skinning order.

use std::f64::consts::TAU;

pub use super::airfoil::naca4;
use super::{ContourSet, Curve, Location, Provenance};
use crate::geom::{LengthUnit, Point3};

/// A curve of points in millimetres with no exact definition and no place in a file.
pub fn curve(name: String, closed: bool, points: Vec<Point3>) -> Curve {
    Curve {
        name,
        closed,
        points,
        spline: None,
        origin: Location::File,
        provenance: Provenance::Unstated,
    }
}

/// The ITTC Wigley hull `y = (B/2)(1 − (2x/L)²)(1 − (z/T)²)`, `|x| ≤ L/2`, `−T ≤ z ≤ 0`
/// (Wigley 1934; research/data.md §2), as `stations` port half-sections of `points` points
/// each, keel to waterline. Lengths in millimetres. The end stations degenerate to the
/// centreline (y = 0).
pub fn wigley(length: f64, beam: f64, draft: f64, stations: usize, points: usize) -> ContourSet {
    let curves = (0..stations)
        .map(|s| {
            let x = -length / 2.0 + length * s as f64 / (stations - 1) as f64;
            let xi = 2.0 * x / length;
            let pts = (0..points)
                .map(|k| {
                    let z = -draft + draft * k as f64 / (points - 1) as f64;
                    let zeta = z / draft;
                    Point3::new(x, beam / 2.0 * (1.0 - xi * xi) * (1.0 - zeta * zeta), z)
                })
                .collect();
            curve(format!("station {s}"), false, pts)
        })
        .collect();
    ContourSet {
        name: "wigley".into(),
        unit: LengthUnit::M,
        curves,
    }
}

/// A cone like [`elliptic_cone`] with non-uniform input spacing: the parameter of point k
/// is `2πk/n + warp·sin(2πk/n)`, so points crowd on one side.
#[allow(clippy::too_many_arguments)] // the cone's parameters, as in `elliptic_cone`, plus the warp
pub fn elliptic_cone_warped(
    a: f64,
    b: f64,
    height: f64,
    taper: f64,
    levels: usize,
    points: &[usize],
    rotate: f64,
    warp: f64,
) -> ContourSet {
    let curves = (0..levels)
        .map(|l| {
            let t = l as f64 / (levels - 1) as f64;
            let s = 1.0 - (1.0 - taper) * t;
            let n = points[l % points.len()];
            let pts = (0..n)
                .map(|k| {
                    let u = TAU * k as f64 / n as f64;
                    let th = u + warp * u.sin() + rotate * l as f64;
                    Point3::new(a * s * th.cos(), b * s * th.sin(), height * t)
                })
                .collect();
            curve(format!("level {l}"), true, pts)
        })
        .collect();
    ContourSet {
        name: "cone".into(),
        unit: LengthUnit::Mm,
        curves,
    }
}

/// Two or more curves on the tangent developable of a helix of radius `r` and pitch
/// `2π·c`: `x(s, v) = h(s) + v·h'(s)/|h'(s)|`, one open curve per `v`, `points` points over
/// `turns` turns. The rulings are the helix tangents; K ≡ 0.
pub fn helix_tangent_developable(r: f64, c: f64, vs: &[f64], turns: f64, points: usize) -> ContourSet {
    let curves = vs
        .iter()
        .map(|&v| {
            let pts = (0..points)
                .map(|k| {
                    let s = TAU * turns * k as f64 / (points - 1) as f64;
                    let h = crate::geom::Vec3::new(r * s.cos(), r * s.sin(), c * s);
                    let d = crate::geom::Vec3::new(-r * s.sin(), r * s.cos(), c).normalize();
                    Point3(h + d * v)
                })
                .collect();
            curve(format!("v {v}"), false, pts)
        })
        .collect();
    ContourSet {
        name: "helix_tangent_developable".into(),
        unit: LengthUnit::Mm,
        curves,
    }
}

/// A sphere of `radius` cut by horizontal planes at the given latitudes (radians): a
/// doubly curved zone, K = 1/r², as closed circles of `points` points.
pub fn sphere_zone(radius: f64, latitudes: &[f64], points: usize) -> ContourSet {
    let curves = latitudes
        .iter()
        .enumerate()
        .map(|(l, &phi)| {
            let pts = (0..points)
                .map(|k| {
                    let th = TAU * k as f64 / points as f64;
                    Point3::new(
                        radius * phi.cos() * th.cos(),
                        radius * phi.cos() * th.sin(),
                        radius * phi.sin(),
                    )
                })
                .collect();
            curve(format!("latitude {l}"), true, pts)
        })
        .collect();
    ContourSet {
        name: "sphere_zone".into(),
        unit: LengthUnit::Mm,
        curves,
    }
}

/// An elliptic cone cut by `levels` horizontal planes: ellipse semi-axes `(a, b)` at `z = 0`,
/// shrinking linearly to `taper·(a, b)` at `z = height`. Each level is closed with `points`
/// points at equal parameter steps, the start rotated by `rotate` radians per level (so that
/// equal-index pairing twists the rulings). Developable: K ≡ 0.
pub fn elliptic_cone(
    a: f64,
    b: f64,
    height: f64,
    taper: f64,
    levels: usize,
    points: &[usize],
    rotate: f64,
) -> ContourSet {
    elliptic_cone_warped(a, b, height, taper, levels, points, rotate, 0.0)
}

/// A hard-chine plywood skiff's longitudinal lines (sheer, chine, keel) at `stations`
/// stations: half-breadths and heights in millimetres, x from transom to bow. The lines are
/// smooth closed-form curves chosen to look like a small flat-bottomed boat.
pub fn skiff_lines(length: f64, stations: usize) -> Vec<(String, Vec<Point3>)> {
    let xs: Vec<f64> = (0..stations)
        .map(|s| length * s as f64 / (stations - 1) as f64)
        .collect();
    let line = |f: &dyn Fn(f64) -> (f64, f64)| -> Vec<Point3> {
        xs.iter()
            .map(|&x| {
                let u = x / length;
                let (y, z) = f(u);
                Point3::new(x, y, z)
            })
            .collect()
    };
    // beam profile: full at 45 % of the length, a narrower transom aft, a stem forward
    let beam = |u: f64, half: f64, transom: f64| {
        if u < 0.45 {
            transom + (half - transom) * (1.0 - ((0.45 - u) / 0.45).powi(2))
        } else {
            half * (1.0 - ((u - 0.45) / 0.55).powf(2.2))
        }
    };
    vec![
        (
            "sheer".into(),
            line(&|u| {
                (
                    beam(u, 650.0, 480.0) + 2.0 * (1.0 - u),
                    620.0 + 260.0 * (u - 0.45).powi(2) * 2.0,
                )
            }),
        ),
        (
            "chine".into(),
            line(&|u| {
                (
                    beam(u, 520.0, 400.0) + 1.0 * (1.0 - u),
                    160.0 + 500.0 * (u - 0.5).powi(4) * 4.0 + 240.0 * u.powi(4),
                )
            }),
        ),
        (
            "keel".into(),
            line(&|u| {
                (
                    1.0 + 2.0 * (1.0 - u),
                    40.0 + 260.0 * (u - 0.45).powi(2) + 320.0 * u.powi(5),
                )
            }),
        ),
    ]
}

/// A circular cylinder of `radius` about the z axis cut by `levels` planes that tilt more
/// with height (`z = h·l + tilt·l·x`): closed, non-parallel sections of a developable surface.
pub fn oblique_cylinder(radius: f64, spacing: f64, tilt: f64, levels: usize, points: usize) -> ContourSet {
    let curves = (0..levels)
        .map(|l| {
            let lf = l as f64;
            let pts = (0..points)
                .map(|k| {
                    let th = TAU * k as f64 / points as f64;
                    let (x, y) = (radius * th.cos(), radius * th.sin());
                    Point3::new(x, y, spacing * lf + tilt * lf * x)
                })
                .collect();
            curve(format!("cut {l}"), true, pts)
        })
        .collect();
    ContourSet {
        name: "oblique_cylinder".into(),
        unit: LengthUnit::Mm,
        curves,
    }
}

/// A duct from a circle of `radius` to a rounded square of half-width `radius` (superellipse
/// exponent rising from 2 to `square_exp`), over `levels` levels `length` apart.
pub fn duct(radius: f64, length: f64, square_exp: f64, levels: usize, points: usize) -> ContourSet {
    let curves = (0..levels)
        .map(|l| {
            let t = l as f64 / (levels - 1) as f64;
            let e = 2.0 + (square_exp - 2.0) * t;
            let pts = (0..points)
                .map(|k| {
                    let th = TAU * k as f64 / points as f64;
                    let (c, s) = (th.cos(), th.sin());
                    let r = radius / (c.abs().powf(e) + s.abs().powf(e)).powf(1.0 / e);
                    Point3::new(r * c, r * s, length * t)
                })
                .collect();
            curve(format!("level {l}"), true, pts)
        })
        .collect();
    ContourSet {
        name: "duct".into(),
        unit: LengthUnit::Mm,
        curves,
    }
}

/// A cone over a section with a corner: `levels` sections in the planes `z = spacing·l`, each
/// the base section scaled by `(apex + z)/apex` about the z axis (a general cone with its
/// apex at `z = −apex`, so developable), its corners on one straight crease line through the
/// apex. Open: a V of two parabolic arms `y = 0.6|x| + 0.003x²`, `|x| ≤ 100` (a 62° turn at
/// the keel). Closed: a teardrop, the arc of a circle of radius 100 through ±(180° − 40°)
/// closed by its two tangents, which meet at a corner turning by 80°. `points` per section
/// (odd, for the open V to have its corner).
pub fn creased_cone(closed: bool, levels: usize, spacing: f64, apex: f64, points: usize) -> ContourSet {
    let base: Vec<(f64, f64)> = if closed {
        // the corner at (R / cos β, 0); tangent points at angles ±β; the arc between them
        let (r, beta) = (100.0, 40f64.to_radians());
        let tip = (r / beta.cos(), 0.0);
        let (arc, side) = (points * 3 / 4, points - points * 3 / 4);
        let on_arc = |t: f64| {
            let a = beta + t * (TAU - 2.0 * beta);
            (r * a.cos(), r * a.sin())
        };
        let mut pts = vec![tip];
        let (s0, s1) = (on_arc(0.0), on_arc(1.0));
        // tip → first tangent point, the arc, last tangent point → tip
        pts.extend((1..side / 2).map(|k| {
            let f = k as f64 / (side / 2) as f64;
            (tip.0 + f * (s0.0 - tip.0), tip.1 + f * (s0.1 - tip.1))
        }));
        pts.extend((0..=arc).map(|k| on_arc(k as f64 / arc as f64)));
        let back = side - side / 2;
        pts.extend((1..back).map(|k| {
            let f = k as f64 / back as f64;
            (s1.0 + f * (tip.0 - s1.0), s1.1 + f * (tip.1 - s1.1))
        }));
        pts
    } else {
        (0..points)
            .map(|k| {
                let x = -100.0 + 200.0 * k as f64 / (points - 1) as f64;
                (x, 0.6 * x.abs() + 0.003 * x * x)
            })
            .collect()
    };
    let curves = (0..levels)
        .map(|l| {
            let z = spacing * l as f64;
            let s = (apex + z) / apex;
            let pts = base.iter().map(|&(x, y)| Point3::new(s * x, s * y, z)).collect();
            curve(format!("section {l}"), closed, pts)
        })
        .collect();
    ContourSet {
        name: if closed { "creased_cone_closed" } else { "creased_cone" }.into(),
        unit: LengthUnit::Mm,
        curves,
    }
}
