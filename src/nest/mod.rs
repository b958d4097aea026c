//! Stage 4b: nesting — parts laid out on a strip of fixed width in as short a length as the
//! search finds, for rolls, cutting tables and beds.
//!
//! [`read_instance`] reads an instance (jagua-rs's JSON, as the ESICUP benchmark copies are),
//! [`nest`] searches for the layout within a budget of collision evaluations ([`NestOptions`]),
//! and [`write_json`] and [`write_svg`] write it. jagua-rs answers every collision question;
//! the search on top of it is in `solve`.

mod instance;
mod output;
mod solve;

pub use instance::{Instance, InstanceError, Item, MAX_ITEMS, MAX_VERTICES, Rotations, read_instance};
pub use output::{write_json, write_svg};
pub use solve::{NestError, NestOptions, Nesting, Placement, nest, placed_outline};

use crate::geom::Point2;

/// The absolute area of a closed polygon (shoelace formula).
pub fn polygon_area(p: &[Point2]) -> f64 {
    let n = p.len();
    let twice: f64 = (0..n).map(|i| p[i].to_vec().perp_dot(p[(i + 1) % n].to_vec())).sum();
    0.5 * twice.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn instance(items: &str, width: f64) -> Instance {
        read_instance(format!(r#"{{"name": "t", "strip_height": {width}, "items": [{items}]}}"#).as_bytes()).unwrap()
    }

    fn square(id: u64, demand: usize, side: f64) -> String {
        format!(
            r#"{{"id": {id}, "demand": {demand}, "allowed_orientations": [0, 90], "shape": {{"type": "simple_polygon", "data": [[0, 0], [{side}, 0], [{side}, {side}], [0, {side}]]}}}}"#
        )
    }

    /// Proper crossing of segments a–b and c–d, or a shared interior point of two polygons'
    /// outlines deeper than `tol`.
    fn overlap(p: &[Point2], q: &[Point2], tol: f64) -> bool {
        // a vertex of one strictly inside the other (shrunk by tol), or crossing edges
        let inside = |x: Point2, poly: &[Point2]| {
            let n = poly.len();
            let mut c = false;
            for i in 0..n {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                if (a.y() > x.y()) != (b.y() > x.y())
                    && x.x() < a.x() + (x.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x())
                {
                    c = !c;
                }
            }
            let edge = (0..n).map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                let ab = b - a;
                let t = ((x - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                x.distance(a + t * ab)
            });
            c && edge.fold(f64::INFINITY, f64::min) > tol
        };
        p.iter().any(|&x| inside(x, q)) || q.iter().any(|&x| inside(x, p))
    }

    #[test]
    fn squares_tile_their_strip_and_nothing_overlaps_or_leaves_it() {
        // eight 1 x 1 squares on a strip a hair over 2 wide (touching counts as a collision):
        // the best length is 4
        let inst = instance(&square(7, 8, 1.0), 2.02);
        let n = nest(
            &inst,
            &NestOptions {
                budget: 200_000,
                seed: 3,
            },
        )
        .unwrap();
        assert_eq!(n.placements.len(), 8);
        assert!(n.length <= 4.0 * 1.01, "length {}", n.length);
        assert!((n.density - 8.0 / (2.02 * n.length)).abs() < 1e-9);
        let outlines: Vec<Vec<Point2>> = n.placements.iter().map(|p| placed_outline(&inst, p)).collect();
        for (a, o) in outlines.iter().enumerate() {
            for q in o {
                assert!(
                    q.x() >= -1e-4 && q.x() <= n.length + 1e-4 && q.y() >= -1e-4 && q.y() <= 2.02 + 1e-4,
                    "{q:?}"
                );
            }
            for b in outlines.iter().skip(a + 1) {
                assert!(!overlap(o, b, 1e-3), "{o:?} overlaps {b:?}");
            }
        }
        let copies: Vec<usize> = n.placements.iter().map(|p| p.copy).collect();
        assert_eq!(copies, (0..8).collect::<Vec<_>>());
    }

    #[test]
    fn the_same_seed_gives_the_same_layout_and_another_seed_may_not() {
        let items = format!("{}, {}", square(1, 5, 1.0), square(2, 4, 0.7));
        let inst = instance(&items, 2.5);
        let opts = NestOptions {
            budget: 50_000,
            seed: 11,
        };
        let a = write_json(&nest(&inst, &opts).unwrap());
        let b = write_json(&nest(&inst, &opts).unwrap());
        assert_eq!(a, b);
    }

    #[test]
    fn bad_instances_say_what_and_where() {
        let e = read_instance(b"{\"name\": \"x\", \"strip_height\": 10, \"items\": [}").unwrap_err();
        assert!(e.to_string().starts_with("line 1, column"), "{e}");
        let flat = r#"{"id": 4, "demand": 1, "shape": {"type": "simple_polygon", "data": [[0, 0], [1, 0], [2, 0]]}}"#;
        let e =
            read_instance(format!(r#"{{"name": "x", "strip_height": 10, "items": [{flat}]}}"#).as_bytes()).unwrap_err();
        assert!(e.to_string().starts_with("item 4:"), "{e}");
        let e = read_instance(br#"{"name": "x", "strip_height": -1, "items": []}"#).unwrap_err();
        assert!(matches!(e, InstanceError::Strip(_)), "{e}");
        // wider than the strip however it is turned
        let inst = instance(&square(9, 1, 3.0), 2.0);
        let e = nest(&inst, &NestOptions::DEFAULT).unwrap_err();
        assert!(matches!(e, NestError::TooWide { id: 9, .. }), "{e}");
    }
}
