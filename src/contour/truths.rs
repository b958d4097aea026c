//! Surfaces with a known answer, cut into sections and sampled the way real files are: the
//! ground truths of the skinning's property tests and of `cargo bench --bench truths`.
//!
//! Each [`Truth`] is a contour file (canonical JSON, millimetres) as a user would drop it in,
//! with the true surface's ∫∫|K| dA between its first and last sections. The developable
//! families (K = 0) are cones over random closed and open base curves with the apex anywhere
//! beyond the sections, generalized cylinders cut by non-parallel planes, tangent developables
//! of helices and of perturbed helices, and untwisted tapered swept wings with dihedral (whose
//! sections are homothetic, so the wing is a cone). The curved ones are sphere zones through
//! latitude circles (∫∫|K| = 2π(z₁ − z₀)/R) and saddles z = (x² − y²)/2a through sections
//! x = const (integrated numerically).
//!
//! Every section is sampled on its own: uniform, cosine-clustered or warped in its parameter,
//! 0.3× to 3× a base count, a closed curve from a random start and either way round, with an
//! exact duplicate point here and there and, on open curves, a point a hair's breadth from an
//! end (a trailing edge that a file clusters).

use std::f64::consts::{PI, TAU};

use crate::geom::{Point2, Point3, SplitMix64, Vec3};

/// A family of generated surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// A cone over a random closed or open base curve.
    Cone,
    /// A generalized cylinder cut by non-parallel planes.
    Cylinder,
    /// The tangent developable of a helix or a perturbed helix.
    TangentDevelopable,
    /// An untwisted tapered swept wing with dihedral over one airfoil (a cone).
    Wing,
    /// A sphere zone through latitude circles.
    SphereZone,
    /// A saddle z = (x² − y²)/2a through sections x = const.
    Saddle,
}

impl Family {
    /// Every family, developable ones first.
    pub const ALL: [Family; 6] = [
        Family::Cone,
        Family::Cylinder,
        Family::TangentDevelopable,
        Family::Wing,
        Family::SphereZone,
        Family::Saddle,
    ];

    /// Whether its surfaces have K = 0.
    pub fn developable(self) -> bool {
        !matches!(self, Family::SphereZone | Family::Saddle)
    }

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Family::Cone => "cone",
            Family::Cylinder => "cylinder",
            Family::TangentDevelopable => "tangent developable",
            Family::Wing => "wing",
            Family::SphereZone => "sphere zone",
            Family::Saddle => "saddle",
        }
    }
}

/// One generated case.
#[derive(Clone, Debug)]
pub struct Truth {
    /// Its family.
    pub family: Family,
    /// Its seed.
    pub seed: u64,
    /// The contours as a canonical JSON contour file in millimetres.
    pub json: String,
    /// ∫∫|K| dA of the true surface between the first and the last section (0 when developable).
    pub abs_curvature: f64,
    /// What was drawn, for a failure's message.
    pub description: String,
}

/// A section's exact curve: a point for each parameter in [0, 1] (periodic when closed).
type Section = Box<dyn Fn(f64) -> Point3>;

/// The case of `family` drawn from `seed`. A wing takes its airfoil (unit chord, Selig order,
/// as a `.dat` file gives it) from `airfoils` when that is not empty, else a random NACA
/// 4-digit section.
pub fn truth(family: Family, seed: u64, airfoils: &[Vec<Point2>]) -> Truth {
    let mut rng = SplitMix64::new(seed ^ (family as u64).wrapping_mul(0x2545_F491_4F6C_DD1D));
    let (sections, closed, abs_curvature, description) = match family {
        Family::Cone => cone(&mut rng),
        Family::Cylinder => cylinder(&mut rng),
        Family::TangentDevelopable => tangent_developable(&mut rng),
        Family::Wing => wing(&mut rng, airfoils),
        Family::SphereZone => sphere_zone(&mut rng),
        Family::Saddle => saddle(&mut rng),
    };
    let base = 16 + rng.below(40);
    let curves: Vec<String> = sections
        .iter()
        .enumerate()
        .map(|(l, f)| {
            let pts = sample(&mut rng, f, closed, base);
            let coords: Vec<String> = pts
                .iter()
                .map(|p| {
                    let [x, y, z] = p.to_array();
                    format!("[{x:.9},{y:.9},{z:.9}]")
                })
                .collect();
            format!(
                "{{\"name\":\"s{l}\",\"closed\":{closed},\"points\":[{}]}}",
                coords.join(",")
            )
        })
        .collect();
    let name = format!("{}-{seed}", family.name().replace(' ', "-"));
    Truth {
        family,
        seed,
        json: format!(
            "{{\"name\":\"{name}\",\"units\":\"mm\",\"curves\":[{}]}}",
            curves.join(",")
        ),
        abs_curvature,
        description,
    }
}

/// Parameters of `n` samples, increasing: uniform, cosine-clustered (open) or warped, in
/// [0, 1) on a closed curve and from 0 to 1 on an open one.
fn parameters(rng: &mut SplitMix64, closed: bool, n: usize) -> Vec<f64> {
    let rule = rng.below(3);
    let a = rng.range(0.3, 0.85);
    let m = 1 + rng.below(2);
    let phase = rng.unit();
    let u = |k: usize| {
        if closed {
            k as f64 / n as f64
        } else {
            k as f64 / (n - 1) as f64
        }
    };
    let f: Box<dyn Fn(f64) -> f64> = match (rule, closed) {
        (0, _) => Box::new(|u| u),
        (1, false) => Box::new(|u: f64| 0.5 * (1.0 - (PI * u).cos())),
        // both warps have a derivative 1 + a cos(..) > 0 and keep the ends, so they stay
        // increasing within [0, 1]
        (_, true) => Box::new(move |u: f64| {
            u + a * ((TAU * m as f64 * (u + phase)).sin() - (TAU * m as f64 * phase).sin()) / (TAU * m as f64)
        }),
        (_, false) => Box::new(move |u: f64| u + a * (PI * m as f64 * u).sin() / (PI * m as f64)),
    };
    (0..n).map(|k| f(u(k))).collect()
}

/// The points of one section: `base` × 0.3–3 of them, from a random start and either way
/// round when closed, with an exact duplicate now and then and, when open, a near-duplicate
/// of an end point.
fn sample(rng: &mut SplitMix64, f: &Section, closed: bool, base: usize) -> Vec<Point3> {
    let n = ((base as f64 * 3f64.powf(rng.range(-1.0, 1.0))).round() as usize).max(8);
    let params = parameters(rng, closed, n);
    let mut pts: Vec<Point3> = params.iter().map(|&u| f(u)).collect();
    if closed {
        pts.rotate_left(rng.below(n));
        if rng.below(2) == 1 {
            pts.reverse();
        }
    }
    if rng.below(3) == 0 {
        let k = rng.below(pts.len());
        pts.insert(k, pts[k]);
    }
    if !closed && rng.below(3) == 0 {
        // a trailing edge's clustered point: 1e-4 of the way to its neighbour
        let end = pts.len() - 1;
        let (a, b) = (pts[end], pts[end - 1]);
        pts.insert(end, a.lerp(b, 1e-4));
    }
    pts
}

/// A smooth random closed curve in the plane z = 0, star-shaped about the origin, radius `r`.
fn closed_base(rng: &mut SplitMix64, r: f64) -> impl Fn(f64) -> (f64, f64) + 'static {
    let terms: Vec<(f64, f64, f64)> = (2..5)
        .map(|k| (k as f64, rng.range(0.0, 0.18) / k as f64, rng.range(0.0, TAU)))
        .collect();
    let (ax, ay) = (rng.range(0.6, 1.0), rng.range(0.6, 1.0));
    move |u: f64| {
        let th = TAU * u;
        let rho = r * (1.0 + terms.iter().map(|(k, a, p)| a * (k * th + p).cos()).sum::<f64>());
        (ax * rho * th.cos(), ay * rho * th.sin())
    }
}

/// A smooth random open curve in the plane z = 0 spanning about `r` along x.
fn open_base(rng: &mut SplitMix64, r: f64) -> impl Fn(f64) -> (f64, f64) + 'static {
    let (amp, waves, phase) = (rng.range(0.1, 0.5) * r, rng.range(0.3, 1.2), rng.range(0.0, TAU));
    move |u: f64| (r * (u - 0.5) * 2.0, amp * (PI * waves * u + phase).sin())
}

/// Heights in (0, top) of `count` sections, ascending, no two closer than a fifth of the mean gap.
fn levels(rng: &mut SplitMix64, count: usize, top: f64) -> Vec<f64> {
    let gap = top / count as f64;
    (0..count)
        .map(|l| gap * (l as f64 + 0.5 + rng.range(-0.4, 0.4)))
        .collect()
}

/// `count` ≥ 2 values from `a` to `b`, evenly spaced.
fn evenly(count: usize, a: f64, b: f64) -> Vec<f64> {
    (0..count)
        .map(|l| a + (b - a) * l as f64 / (count - 1) as f64)
        .collect()
}

type Drawn = (Vec<Section>, bool, f64, String);

fn cone(rng: &mut SplitMix64) -> Drawn {
    let r = rng.range(100.0, 800.0);
    let closed = rng.below(2) == 0;
    let count = 2 + rng.below(4);
    let apex = Vec3::new(
        rng.range(-1.5, 1.5) * r,
        rng.range(-1.5, 1.5) * r,
        rng.range(0.8, 3.0) * r,
    );
    // sections between the base (t = 0) and 80 % of the way to the apex
    let ts = levels(rng, count, 0.8);
    let base: std::rc::Rc<dyn Fn(f64) -> (f64, f64)> = if closed {
        std::rc::Rc::new(closed_base(rng, r))
    } else {
        std::rc::Rc::new(open_base(rng, r))
    };
    let sections = ts
        .iter()
        .map(|&t| {
            let b = base.clone();
            Box::new(move |u: f64| {
                let (x, y) = b(u);
                let p = Vec3::new(x, y, 0.0);
                Point3(p + (apex - p) * t)
            }) as Section
        })
        .collect();
    let what = format!("cone, {count} {} sections, base {r:.0} mm, apex {apex:?}", kind(closed));
    (sections, closed, 0.0, what)
}

fn kind(closed: bool) -> &'static str {
    if closed { "closed" } else { "open" }
}

fn cylinder(rng: &mut SplitMix64) -> Drawn {
    let r = rng.range(100.0, 800.0);
    let closed = rng.below(2) == 0;
    let count = 2 + rng.below(4);
    let d = Vec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 1.0);
    let base: std::rc::Rc<dyn Fn(f64) -> (f64, f64)> = if closed {
        std::rc::Rc::new(closed_base(rng, r))
    } else {
        std::rc::Rc::new(open_base(rng, r))
    };
    // planes z = h + a x + b y with tilts small enough that no two meet over the base
    // (|a x + b y| ≤ 0.25 · 1.6 r < half of the smallest gap 1.2 r)
    let hs: Vec<f64> = (0..count).map(|l| 1.2 * r * l as f64).collect();
    let sections = hs
        .iter()
        .map(|&h| {
            let (a, b) = (rng.range(-0.25, 0.25), rng.range(-0.25, 0.25));
            let base = base.clone();
            Box::new(move |u: f64| {
                let (x, y) = base(u);
                // the line (x, y, 0) + λ d meets z = h + a x' + b y'
                let lambda = (h + a * x + b * y) / (1.0 - a * d.x - b * d.y);
                Point3::new(x + lambda * d.x, y + lambda * d.y, lambda)
            }) as Section
        })
        .collect();
    let what = format!(
        "generalized cylinder, {count} {} sections, base {r:.0} mm, axis {d:?}",
        kind(closed)
    );
    (sections, closed, 0.0, what)
}

fn tangent_developable(rng: &mut SplitMix64) -> Drawn {
    let r = rng.range(150.0, 600.0);
    let pitch = rng.range(0.1, 0.6) * r;
    let span = rng.range(0.8, 1.8);
    let wobble = rng.range(0.0, 0.15) * r;
    let count = 2 + rng.below(4);
    // c(s) = (r cos s, r sin s, pitch s + wobble s³/3); its unit tangent by differentiation
    let c = move |s: f64| Vec3::new(r * s.cos(), r * s.sin(), pitch * s + wobble * s.powi(3) / 3.0);
    let dc = move |s: f64| Vec3::new(-r * s.sin(), r * s.cos(), pitch + wobble * s * s).normalize();
    // rulings from 0.3 r to 1.2 r beyond the curve (off the edge of regression)
    let vs = levels(rng, count, 0.9 * r);
    let sections = vs
        .iter()
        .map(|&v| {
            let v = v + 0.3 * r;
            Box::new(move |u: f64| {
                let s = (u - 0.5) * span;
                Point3(c(s) + dc(s) * v)
            }) as Section
        })
        .collect();
    let what = format!(
        "tangent developable of a helix (radius {r:.0}, pitch {pitch:.0}, wobble {wobble:.0}), {count} sections"
    );
    (sections, false, 0.0, what)
}

/// A NACA 4-digit section's point at signed parameter τ ∈ [0, 2]: the upper surface from the
/// trailing edge (τ = 0) to the nose (τ = 1), then the lower one back; x = (1 − cos πξ)/2
/// along each surface, so the nose is round at every τ step. A closed trailing edge uses
/// −0.1036x⁴ in the thickness.
fn naca(m: f64, p: f64, t: f64, closed_te: bool, tau: f64) -> Point2 {
    let upper = tau < 1.0;
    let xi = if upper { 1.0 - tau } else { tau - 1.0 };
    let x = 0.5 * (1.0 - (PI * xi).cos());
    let a4 = if closed_te { -0.1036 } else { -0.1015 };
    let yt = 5.0 * t * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3) + a4 * x.powi(4));
    let (yc, dyc) = if x < p {
        (m / (p * p) * (2.0 * p * x - x * x), 2.0 * m / (p * p) * (p - x))
    } else {
        let q = (1.0 - p) * (1.0 - p);
        (m / q * ((1.0 - 2.0 * p) + 2.0 * p * x - x * x), 2.0 * m / q * (p - x))
    };
    let th = dyc.atan();
    let s = if upper { 1.0 } else { -1.0 };
    Point2::new(x - s * yt * th.sin(), yc + s * yt * th.cos())
}

/// The point at parameter u ∈ [0, 1] of the polyline through `pts` by arc length.
fn along(pts: &[Point2], cum: &[f64], u: f64) -> Point2 {
    let s = u.clamp(0.0, 1.0) * cum[cum.len() - 1];
    let i = cum.partition_point(|&c| c <= s).clamp(1, pts.len() - 1);
    let t = (s - cum[i - 1]) / (cum[i] - cum[i - 1]).max(f64::MIN_POSITIVE);
    pts[i - 1].lerp(pts[i], t.clamp(0.0, 1.0))
}

fn wing(rng: &mut SplitMix64, airfoils: &[Vec<Point2>]) -> Drawn {
    let root = rng.range(400.0, 2000.0);
    let taper = rng.range(0.3, 1.0);
    let semi = rng.range(1.0, 3.0) * root;
    let sweep = rng.range(0.0, 40f64.to_radians());
    let dihedral = rng.range(-5f64.to_radians(), 10f64.to_radians());
    let count = 2 + rng.below(3);
    // a trailing edge closed to a point makes the section a closed curve with a corner there
    let (foil, closed): (std::rc::Rc<dyn Fn(f64) -> Point2>, bool) = if airfoils.is_empty() {
        let (m, p, t) = (rng.range(0.0, 0.06), rng.range(0.2, 0.6), rng.range(0.06, 0.2));
        let closed = rng.below(2) == 0;
        (std::rc::Rc::new(move |u| naca(m, p, t, closed, 2.0 * u)), closed)
    } else {
        let pts = airfoils[rng.below(airfoils.len())].clone();
        let closed = pts.first() == pts.last();
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            cum.push(cum[cum.len() - 1] + w[0].distance(w[1]));
        }
        (std::rc::Rc::new(move |u| along(&pts, &cum, u)), closed)
    };
    let etas = levels(rng, count, 1.0);
    let (cd, sd) = (dihedral.cos(), dihedral.sin());
    let sections = etas
        .iter()
        .map(|&eta| {
            let chord = root * (1.0 - (1.0 - taper) * eta);
            let y = eta * semi;
            let le = Vec3::new(y * sweep.tan(), y * cd, y * sd);
            let foil = foil.clone();
            Box::new(move |u: f64| {
                let q = foil(u);
                // chord along x; thickness normal to the dihedral's plane
                Point3(le + Vec3::new(q.x() * chord, -q.y() * chord * sd, q.y() * chord * cd))
            }) as Section
        })
        .collect();
    let what = format!(
        "wing over {}, {count} sections, root chord {root:.0}, taper {taper:.2}, sweep {:.0}°, dihedral {:.1}°",
        if airfoils.is_empty() {
            "a NACA 4-digit section"
        } else {
            "a .dat section"
        },
        sweep.to_degrees(),
        dihedral.to_degrees()
    );
    (sections, closed, 0.0, what)
}

fn sphere_zone(rng: &mut SplitMix64) -> Drawn {
    let r = rng.range(200.0, 1000.0);
    let count = 3 + rng.below(3);
    let (z0, z1) = (rng.range(-0.8, -0.1) * r, rng.range(0.1, 0.8) * r);
    let sections = evenly(count, z0, z1)
        .iter()
        .map(|&z| {
            let rho = (r * r - z * z).sqrt();
            Box::new(move |u: f64| Point3::new(rho * (TAU * u).cos(), rho * (TAU * u).sin(), z)) as Section
        })
        .collect();
    let what = format!("sphere zone, radius {r:.0}, z {z0:.0} to {z1:.0}, {count} circles");
    (sections, true, TAU * (z1 - z0) / r, what)
}

fn saddle(rng: &mut SplitMix64) -> Drawn {
    let a = rng.range(300.0, 1500.0);
    let w = rng.range(0.3, 1.0) * a;
    let count = 3 + rng.below(3);
    let (x0, x1) = (rng.range(-0.8, -0.2) * a, rng.range(0.2, 0.8) * a);
    let sections = evenly(count, x0, x1)
        .iter()
        .map(|&x| {
            Box::new(move |u: f64| {
                let y = w * (2.0 * u - 1.0);
                Point3::new(x, y, (x * x - y * y) / (2.0 * a))
            }) as Section
        })
        .collect();
    // |K| dA = (1/a²)(1 + (x² + y²)/a²)^(−3/2) dx dy; in units of a its integral over
    // [0, X] × [0, Y] is atan(XY / √(1 + X² + Y²)), odd in X and in Y
    let total = 2.0 * (saddle_quadrant(x1 / a, w / a) - saddle_quadrant(x0 / a, w / a));
    let what = format!("saddle z = (x² − y²)/2a, a {a:.0}, |y| ≤ {w:.0}, x {x0:.0} to {x1:.0}, {count} sections");
    (sections, false, total, what)
}

/// ∫₀ˣ∫₀ʸ (1 + ξ² + η²)^(−3/2) dη dξ = atan(XY / √(1 + X² + Y²)).
fn saddle_quadrant(x: f64, y: f64) -> f64 {
    (x * y / (1.0 + x * x + y * y).sqrt()).atan()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contour::{ContourError, NoIncludes, Parsed, ReadOptions, Source};

    fn read(t: &Truth) -> Result<Parsed, ContourError> {
        crate::contour::read(
            t.json.as_bytes(),
            &Source::new("truth.json"),
            &ReadOptions::default(),
            &mut NoIncludes,
        )
    }

    #[test]
    fn every_family_reads_back_as_a_valid_contour_file() {
        for family in Family::ALL {
            for seed in 0..20 {
                let t = truth(family, seed, &[]);
                let parsed = read(&t).unwrap_or_else(|e| panic!("{}: {e}", t.description));
                assert!(parsed.set.curves.len() >= 2, "{}", t.description);
            }
        }
    }

    #[test]
    fn the_saddle_s_curvature_is_its_integral() {
        for seed in 0..5 {
            let t = truth(Family::Saddle, seed, &[]);
            // the same integral by the midpoint rule over the rectangle the sections span
            let parsed = read(&t).expect("reads");
            let b = parsed.set.bbox();
            let (lo, hi) = (b.min.to_array(), b.max.to_array());
            // on a section z = (x² − y²)/2a, so two of its points give a
            let c = &parsed.set.curves[0];
            let (p, q) = (c.points[0], c.points[c.points.len() / 2]);
            let a = (q.to_array()[1].powi(2) - p.to_array()[1].powi(2)) / (2.0 * (p.to_array()[2] - q.to_array()[2]));
            let steps = 600;
            let (hx, hy) = ((hi[0] - lo[0]) / steps as f64, (hi[1] - lo[1]) / steps as f64);
            let mut sum = 0.0;
            for i in 0..steps {
                for j in 0..steps {
                    let (x, y) = (lo[0] + (i as f64 + 0.5) * hx, lo[1] + (j as f64 + 0.5) * hy);
                    sum += (1.0 + (x * x + y * y) / (a * a)).powf(-1.5) / (a * a) * hx * hy;
                }
            }
            assert!(
                (sum / t.abs_curvature - 1.0).abs() < 1e-3,
                "{} vs {}",
                sum,
                t.abs_curvature
            );
        }
    }
}
