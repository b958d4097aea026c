//! Placing pattern pieces on a sheet: each piece is turned so that its longest extent runs
//! along x (principal axis of its outline) — or, when that is wider than the sheet, so that
//! its narrowest extent runs across the sheet (the minimum-width direction of its convex hull,
//! found by rotating calipers: Toussaint 1983, "Solving geometric problems with the rotating
//! calipers") — then the pieces are packed in shelves of the sheet's width, tallest first,
//! with a spacing between them. A piece wider than the sheet in every direction is placed on a
//! shelf of its own and marked as not fitting. Pure and deterministic.
//!
//! [`nested`] lays the pieces out with the `nest` stage's search instead: each piece's grain
//! (its principal axis) along the roll, turned only as the profile allows, the roll as short
//! as a fixed budget of collision evaluations finds. Pieces that fit no allowed turn follow it
//! on shelves, marked as not fitting.

use super::profile::NestRules;
use crate::geom::{Point2, Vec2, convex_hull, distance_to_segment_2d};
use crate::nest::{self, Instance, Item, NestOptions, Rotations};

/// A piece placed on the sheet: its outline and every 2D point it carries, in sheet
/// millimetres (x to the right, y up from the sheet's bottom edge).
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// The piece's index in the input order.
    pub index: usize,
    /// Rotation applied, radians.
    pub angle: f64,
    /// Offset applied after the rotation.
    pub offset: Vec2,
    /// Bounding box on the sheet: min and max corners.
    pub bbox: [Point2; 2],
    /// Direction of the piece's principal (long) axis on the sheet, radians from x: 0 when
    /// the layout turned the long axis onto x, ±π/2 or so when it turned the piece across.
    pub grain_angle: f64,
    /// The piece lies within the sheet's width (less the spacing at both edges).
    pub fits: bool,
}

impl Placed {
    /// Map a point of the piece's own plane onto the sheet.
    pub fn map(&self, p: Point2) -> Point2 {
        turn(p, self.angle) + self.offset
    }
}

/// `p` turned by `a` about the origin.
fn turn(p: Point2, a: f64) -> Point2 {
    let (c, s) = (a.cos(), a.sin());
    Point2::new(c * p.x() - s * p.y(), s * p.x() + c * p.y())
}

/// Angle that turns the principal axis of `pts` onto x.
fn principal_angle(pts: &[Point2]) -> f64 {
    let n = pts.len().max(1) as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.x()).sum::<f64>() / n,
        pts.iter().map(|p| p.y()).sum::<f64>() / n,
    );
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in pts {
        let (dx, dy) = (p.x() - mx, p.y() - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    -0.5 * (2.0 * sxy).atan2(sxx - syy)
}

/// The rotation that makes the narrowest extent of `pts` run along x, and that extent. The
/// minimum width of a convex polygon is attained with one of its edges on a supporting line
/// (rotating calipers), so each hull edge is tried in turn: O(h²) for a hull of h points,
/// which for a pattern piece's outline is a few hundred.
fn narrowest(pts: &[Point2]) -> Option<(f64, f64)> {
    let h = convex_hull(pts);
    let n = h.len();
    if n < 3 {
        return None;
    }
    let mut best: Option<(f64, f64)> = None;
    for i in 0..n {
        let (a, b) = (h[i], h[(i + 1) % n]);
        let d = b - a;
        let (dx, dy) = (d.x, d.y);
        let len = dx.hypot(dy);
        if len == 0.0 {
            continue;
        }
        let width = h.iter().map(|&q| (q - a).perp_dot(d).abs() / len).fold(0.0, f64::max);
        if best.is_none_or(|(_, w)| width < w) {
            // turn the edge onto y: its normal, the width direction, is then x
            best = Some((std::f64::consts::FRAC_PI_2 - dy.atan2(dx), width));
        }
    }
    best
}

/// Bounding box of `pts` turned by `a`.
fn turned_box(pts: &[Point2], a: f64) -> [Point2; 2] {
    let far = Point2::new(f64::INFINITY, f64::INFINITY);
    pts.iter().fold([far, Point2(-far.0)], |[lo, hi], &p| {
        let q = turn(p, a);
        [lo.min(q), hi.max(q)]
    })
}

/// Wrap an angle into (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// The longest extent of `pts`: its length along its principal axis.
pub(super) fn long_extent(pts: &[Point2]) -> f64 {
    let b = turned_box(pts, principal_angle(pts));
    b[1].x() - b[0].x()
}

/// The order pieces are shelved in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Order {
    /// Tallest first (ties by input order): the shelves waste least.
    Tallest,
    /// Input order (strip order), the first shelf at the top: a picture reads in the order of
    /// the strips.
    Input,
}

/// Lay out pieces given by their outlines on a sheet `width` mm wide with `spacing` mm between
/// pieces and around the sheet's edge, each turned so its long axis runs along the sheet when
/// `turn` (else their own x axis stays the sheet's). Returns the placements (input order) and
/// the sheet's height. A piece wider than the sheet gets a shelf of its own.
pub(super) fn layout(
    outlines: &[Vec<Point2>],
    width: f64,
    spacing: f64,
    turn: bool,
    order: Order,
) -> (Vec<Placed>, f64) {
    pack(outlines, width, spacing, turn, order)
}

fn pack(outlines: &[Vec<Point2>], width: f64, spacing: f64, turn: bool, order: Order) -> (Vec<Placed>, f64) {
    // room across the sheet, with a hair of slack for the rounding of turned coordinates
    let room = width - 2.0 * spacing + 1e-9 * width.abs().max(1.0);
    // turn each piece and measure it
    let mut boxes: Vec<(usize, f64, [Point2; 2], f64)> = outlines
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let long = principal_angle(o);
            let mut a = if turn { long } else { 0.0 };
            let mut bbox = turned_box(o, a);
            if turn
                && bbox[1].x() - bbox[0].x() > room
                && let Some((across, _)) = narrowest(o)
            {
                // of the two turns that give this extent (half a turn apart), the one
                // nearer the long-axis-along-x pose
                let across = if wrap(across - long).abs() > std::f64::consts::FRAC_PI_2 {
                    wrap(across + std::f64::consts::PI)
                } else {
                    across
                };
                let b = turned_box(o, across);
                if b[1].x() - b[0].x() < bbox[1].x() - bbox[0].x() {
                    (a, bbox) = (across, b);
                }
            }
            (i, a, bbox, wrap(a - long))
        })
        .collect();
    // shelf packing, tallest first (ties by input order) unless the input's order is kept
    if order == Order::Tallest {
        boxes.sort_by(|a, b| {
            (b.2[1].y() - b.2[0].y())
                .total_cmp(&(a.2[1].y() - a.2[0].y()))
                .then(a.0.cmp(&b.0))
        });
    }
    let mut placed = Vec::with_capacity(boxes.len());
    let (mut x, mut y, mut shelf_h) = (spacing, spacing, 0.0f64);
    for (i, a, [lo, hi], grain_angle) in boxes {
        let (w, h) = (hi.x() - lo.x(), hi.y() - lo.y());
        if x > spacing && x + w + spacing > width {
            x = spacing;
            y += shelf_h + spacing;
            shelf_h = 0.0;
        }
        let offset = Vec2::new(x - lo.x(), y - lo.y());
        placed.push(Placed {
            index: i,
            angle: a,
            offset,
            bbox: [Point2::new(x, y), Point2::new(x + w, y + h)],
            grain_angle,
            fits: w <= room,
        });
        x += w + spacing;
        shelf_h = shelf_h.max(h);
    }
    placed.sort_by_key(|p| p.index);
    let height = y + shelf_h + spacing;
    if order == Order::Input {
        // in reading order the first shelf is the top one: the shelves are mirrored top to
        // bottom (the pieces themselves are not)
        for p in &mut placed {
            let dy = Vec2::new(0.0, height - p.bbox[1].y() - p.bbox[0].y());
            p.offset += dy;
            p.bbox = p.bbox.map(|q| q + dy);
        }
    }
    (placed, height)
}

/// Closed polygon `p` with as few of its vertices as keep every dropped one within `tol` of
/// the outline that is left (Douglas and Peucker 1973, "Algorithms for the reduction of the
/// number of points required to represent a digitized line or its caricature", run on the
/// two halves between the vertex farthest from the first and the first).
fn simplified(p: &[Point2], tol: f64) -> Vec<Point2> {
    fn keep(p: &[Point2], lo: usize, hi: usize, tol: f64, out: &mut Vec<bool>) {
        let (a, b) = (p[lo], p[hi % p.len()]);
        let far = (lo + 1..hi)
            .map(|i| (i, distance_to_segment_2d(p[i], a, b)))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((i, d)) = far
            && d > tol
        {
            out[i] = true;
            keep(p, lo, i, tol, out);
            keep(p, i, hi, tol, out);
        }
    }
    let n = p.len();
    if n < 4 {
        return p.to_vec();
    }
    let far = (1..n)
        .max_by(|&i, &j| p[i].distance(p[0]).total_cmp(&p[j].distance(p[0])))
        .unwrap_or(1);
    let mut kept = vec![false; n];
    kept[0] = true;
    kept[far] = true;
    keep(p, 0, far, tol, &mut kept);
    keep(p, far, n, tol, &mut kept);
    let out: Vec<Point2> = (0..n).filter(|&i| kept[i]).map(|i| p[i]).collect();
    if out.len() < 3 { p.to_vec() } else { out }
}

/// The narrowest turn of `piece` across the roll (the nest's y) among `angles` (degrees; any
/// angle when `None`), radians, and that extent.
fn narrowest_allowed(piece: &[Point2], angles: Option<&[f64]>) -> (f64, f64) {
    match angles {
        Some(a) => a
            .iter()
            .map(|&d| {
                let b = turned_box(piece, d.to_radians());
                (d.to_radians(), b[1].y() - b[0].y())
            })
            .fold((0.0, f64::INFINITY), |m, c| if c.1 < m.1 { c } else { m }),
        // narrowest turns the narrowest extent onto x; a quarter turn more puts it across
        None => narrowest(piece).map_or((0.0, f64::INFINITY), |(a, w)| {
            (wrap(a + std::f64::consts::FRAC_PI_2), w)
        }),
    }
}

/// The most the nesting search's outlines stray from the pieces', given the spacing.
/// Most vertices of one outline in the search. The engine's inscribed-circle surrogates cost
/// about the vertices times the piece's length over its width per circle, so a long, finely
/// cut piece would cost without bound; past this the outline is simplified further, and the
/// spacing the search keeps grows with it.
const MAX_SEARCH_VERTICES: usize = 256;

/// `outline` simplified within `slack`, or within the least doubling of it (from a
/// millionth of the outline's size when `slack` is 0) that leaves at most
/// [`MAX_SEARCH_VERTICES`]; and the tolerance used.
fn within_budget(outline: &[Point2], slack: f64) -> (Vec<Point2>, f64) {
    let size = outline.iter().map(|p| p.distance(outline[0])).fold(0.0, f64::max);
    let mut tol = slack;
    loop {
        let s = simplified(outline, tol);
        if s.len() <= MAX_SEARCH_VERTICES || tol >= size {
            return (s, tol);
        }
        tol = if tol > 0.0 { 2.0 * tol } else { 1e-6 * size };
    }
}

fn max_slack(spacing: f64) -> f64 {
    spacing / 20.0
}

/// The room across a roll `width` wide for one piece's cut line, `spacing` from both edges,
/// nested or shelved.
pub(super) fn room(width: f64, spacing: f64, nest: bool) -> f64 {
    let room = width - 2.0 * spacing;
    if nest {
        (room - 2.0 * max_slack(spacing)) * (1.0 - 1e-5)
    } else {
        room
    }
}

/// The angle that turns a piece's grain onto x: the principal axis of its outline.
pub(super) fn grain(outline: &[Point2]) -> f64 {
    principal_angle(outline)
}

/// The direction in the piece's own plane (unit) that the sheet's width runs along when the
/// piece is turned as narrow across the sheet as the layout allows: `rules` when it nests
/// (`grain` turns the piece's grain onto x), any turn when it shelves with `turn`, none
/// otherwise.
pub(super) fn across(outline: &[Point2], grain: f64, rules: Option<&NestRules>, turn: bool) -> Vec2 {
    let angle = match rules {
        Some(r) => {
            let along: Vec<Point2> = outline.iter().map(|&p| self::turn(p, grain)).collect();
            // the nest's y is the sheet's width
            let (best, _) = narrowest_allowed(&along, r.angles().as_deref());
            grain + best - std::f64::consts::FRAC_PI_2
        }
        None if turn => narrowest(outline).map_or(0.0, |(a, _)| a),
        None => 0.0,
    };
    self::turn(Point2::new(1.0, 0.0), -angle).to_vec()
}

/// Each piece of `outlines` with its grain (`grains`) along x, centred on its box (the
/// engine works in f32): its grain angle, its centre, the turned outline; the outline the
/// search uses, simplified within `slack` or as far as its vertex budget needs; and the
/// largest tolerance used, which the search's spacing grows by.
#[allow(clippy::type_complexity)]
fn search_outlines(
    outlines: &[Vec<Point2>],
    grains: &[f64],
    slack: f64,
) -> (Vec<(f64, Point2, Vec<Point2>)>, Vec<(Vec<Point2>, f64)>, f64) {
    let turned: Vec<(f64, Point2, Vec<Point2>)> = outlines
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let long = grains[i];
            let [lo, hi] = turned_box(o, long);
            let centre = Point2((lo.0 + hi.0) / 2.0);
            (
                long,
                centre,
                o.iter().map(|&p| Point2(turn(p, long).0 - centre.0)).collect(),
            )
        })
        .collect();
    let searched: Vec<(Vec<Point2>, f64)> = turned.iter().map(|t| within_budget(&t.2, slack)).collect();
    let slack = searched.iter().map(|s| s.1).fold(slack, f64::max);
    (turned, searched, slack)
}

/// Lay out pieces given by their outlines on a roll `width` mm wide, `spacing` mm between
/// pieces and from the roll's edges, nested by `rules`, each with its grain turned onto x by
/// `grains`. Returns the placements (input order),
/// the length of roll used, and why the search could not be used when it could not (the
/// pieces are then shelved).
pub(super) fn nested(
    outlines: &[Vec<Point2>],
    grains: &[f64],
    width: f64,
    spacing: f64,
    rules: &NestRules,
) -> (Vec<Placed>, f64, Option<nest::NestError>) {
    let room = width - 2.0 * spacing;
    let angles = rules.angles();
    // the search works on outlines simplified to within `slack` of the pieces (a cut line has
    // hundreds of points, each a cost in every collision test); the spacing it keeps grows by
    // twice that, so that the pieces themselves keep theirs (and it is never more than a
    // small share of the smallest piece, which it would distort)
    let smallest = outlines
        .iter()
        .map(|o| {
            let [lo, hi] = turned_box(o, 0.0);
            lo.distance(hi)
        })
        .fold(f64::INFINITY, f64::min);
    let slack = max_slack(spacing).min(1e-3 * smallest);
    let (turned, searched, slack) = search_outlines(outlines, grains, slack);
    let mut poses = Vec::with_capacity(outlines.len());
    let (mut fitting, mut wide) = (Vec::new(), Vec::new());
    for (i, ((long, centre, _), (grain_along, _))) in turned.into_iter().zip(searched).enumerate() {
        let (best, across) = narrowest_allowed(&grain_along, angles.as_deref());
        // the search keeps the simplified outline spacing + 2 slack from the edges of a strip
        // 2 slack wider (a hair less for the engine's single precision)
        if across <= (room - 2.0 * slack) * (1.0 - 1e-5) && grain_along.len() >= 3 {
            fitting.push(i);
        } else {
            wide.push((i, best));
        }
        poses.push((long, centre, grain_along));
    }
    let rotations = match angles {
        Some(a) => Rotations::Discrete(a),
        None => Rotations::Continuous,
    };
    // the strip is wider by the slack at both edges, where the search keeps it
    let instance = Instance {
        name: "sheet".into(),
        strip_width: width + 2.0 * slack,
        spacing: spacing + 2.0 * slack,
        items: fitting
            .iter()
            .map(|&i| Item {
                id: i as u64,
                demand: 1,
                polygon: poses[i].2.clone(),
                rotations: rotations.clone(),
                mirror: false,
            })
            .collect(),
    };
    let opts = NestOptions {
        budget: rules.budget,
        seed: rules.seed,
    };
    let nesting = if fitting.is_empty() {
        Ok(None)
    } else {
        nest::nest(&instance, &opts).map(Some)
    };
    let (nesting, failure) = match nesting {
        Ok(n) => (n, None),
        Err(e) => (None, Some(e)),
    };
    let Some(nesting) = nesting else {
        let (placed, height) = pack(outlines, width, spacing, true, Order::Tallest);
        return (placed, height, failure);
    };
    let mut placed = Vec::with_capacity(outlines.len());
    for at in &nesting.placements {
        let i = at.item as usize;
        let (long, centre, _) = &poses[i];
        let turned = at.rotation_deg.to_radians();
        // the roll's length (nest's x) is the sheet's y: a quarter turn, then across from the
        // sheet's far edge, so that nothing is mirrored
        let to_sheet = |q: Point2| Point2::new(width + slack - q.y(), q.x() - slack);
        let offset = to_sheet(at.map(Point2(-centre.0))).to_vec();
        let angle = long + turned + std::f64::consts::FRAC_PI_2;
        let bbox = turned_box(&outlines[i], angle).map(|q| q + offset);
        placed.push(Placed {
            index: i,
            angle,
            offset,
            bbox,
            grain_angle: wrap(turned + std::f64::consts::FRAC_PI_2),
            fits: true,
        });
    }
    let mut height = placed.iter().map(|p| p.bbox[1].y() + spacing).fold(spacing, f64::max);
    // the pieces no allowed turn fits follow on rows of their own, each at its narrowest
    // allowed turn
    for (i, turned) in wide {
        let (long, _, _) = &poses[i];
        let angle = long + turned + std::f64::consts::FRAC_PI_2;
        let [lo, hi] = turned_box(&outlines[i], angle);
        let offset = Vec2::new(spacing - lo.x(), height - lo.y());
        placed.push(Placed {
            index: i,
            angle,
            offset,
            bbox: [lo + offset, hi + offset],
            grain_angle: wrap(turned + std::f64::consts::FRAC_PI_2),
            fits: false,
        });
        height += hi.y() - lo.y() + spacing;
    }
    placed.sort_by_key(|p| p.index);
    (placed, height, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::profile::Turns;

    fn rect(w: f64, h: f64, a: f64) -> Vec<Point2> {
        [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
            .into_iter()
            .map(|p| turn(Point2::from(p), a))
            .collect()
    }

    #[test]
    fn pieces_do_not_overlap_and_fit_the_sheet() {
        let outlines = vec![
            rect(300.0, 50.0, 0.7),
            rect(200.0, 80.0, -0.3),
            rect(500.0, 40.0, 1.2),
            rect(100.0, 100.0, 0.0),
        ];
        let (placed, height) = layout(&outlines, 700.0, 10.0, true, Order::Tallest);
        assert!(height > 0.0);
        for (a, p) in placed.iter().enumerate() {
            assert!(p.bbox[0].x() >= 10.0 - 1e-9 && p.bbox[1].x() <= 690.0 + 1e-9, "{p:?}");
            assert!(p.fits && p.grain_angle.abs() < 1e-9, "long axis along x: {p:?}");
            for q in placed.iter().skip(a + 1) {
                let apart = p.bbox[1].x() <= q.bbox[0].x()
                    || q.bbox[1].x() <= p.bbox[0].x()
                    || p.bbox[1].y() <= q.bbox[0].y()
                    || q.bbox[1].y() <= p.bbox[0].y();
                assert!(apart, "{p:?} overlaps {q:?}");
            }
            // the mapped outline lies in the box
            for pt in &outlines[p.index] {
                let m = p.map(*pt);
                assert!(
                    m.x() >= p.bbox[0].x() - 1e-9
                        && m.x() <= p.bbox[1].x() + 1e-9
                        && m.y() >= p.bbox[0].y() - 1e-9
                        && m.y() <= p.bbox[1].y() + 1e-9
                );
            }
        }
    }

    #[test]
    fn the_narrowest_extent_of_a_turned_rectangle_is_its_short_side() {
        for turn in [0.0, 0.3, 1.2, -2.5] {
            let (a, w) = narrowest(&rect(300.0, 40.0, turn)).unwrap();
            assert!((w - 40.0).abs() < 1e-9, "{turn}: {w}");
            let b = turned_box(&rect(300.0, 40.0, turn), a);
            assert!((b[1].x() - b[0].x() - 40.0).abs() < 1e-9, "{turn}: {b:?}");
        }
        // a triangle's minimum width is its smallest altitude: 3-4-5 has altitudes 4, 3, 2.4
        let (_, w) = narrowest(&[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [1.0, 1.0]].map(Point2::from)).unwrap();
        assert!((w - 2.4).abs() < 1e-12, "{w}");
    }

    #[test]
    fn a_piece_longer_than_the_sheet_is_turned_across_it_and_one_too_wide_is_marked() {
        // 1500 x 300 on a 1000 mm sheet: turned so that its 300 mm run across
        let outlines = vec![
            rect(1500.0, 300.0, 0.4),
            rect(200.0, 50.0, 0.0),
            rect(1500.0, 1200.0, 0.1),
        ];
        let (placed, _) = layout(&outlines, 1000.0, 10.0, true, Order::Tallest);
        let long = &placed[0];
        assert!(long.fits, "{long:?}");
        assert!((long.bbox[1].x() - long.bbox[0].x() - 300.0).abs() < 1e-6, "{long:?}");
        assert!(
            (long.grain_angle.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "{long:?}"
        );
        assert!(placed[1].fits && placed[1].grain_angle.abs() < 1e-9);
        // 1200 mm at its narrowest: no turn fits; it is laid across as narrow as it goes
        let wide = &placed[2];
        assert!(!wide.fits, "{wide:?}");
        assert!((wide.bbox[1].x() - wide.bbox[0].x() - 1200.0).abs() < 1e-6, "{wide:?}");
        // unturned layouts never turn, and say so when a piece does not fit
        let (placed, _) = layout(&outlines, 1000.0, 10.0, false, Order::Tallest);
        assert!(placed.iter().all(|p| p.angle == 0.0));
        assert_eq!(placed.iter().map(|p| p.fits).collect::<Vec<_>>(), [false, true, false]);
    }

    /// Least distance from `x` to the segments of closed `poly`.
    fn to_outline(x: Point2, poly: &[Point2]) -> f64 {
        (0..poly.len())
            .map(|i| distance_to_segment_2d(x, poly[i], poly[(i + 1) % poly.len()]))
            .fold(f64::INFINITY, f64::min)
    }

    /// Random L-shaped and rectangular pieces, turned at random: the nested layout keeps the
    /// spacing between pieces (sampled along every edge) and from the roll's edges, and turns
    /// every grain only as the rules allow.
    #[test]
    fn nested_pieces_keep_their_spacing_and_their_grain() {
        let mut state = 7u64;
        let mut next = || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..6 {
            let outlines: Vec<Vec<Point2>> = (0..5 + case)
                .map(|_| {
                    let (w, h) = (100.0 + 500.0 * next(), 40.0 + 150.0 * next());
                    let notch = 0.3 + 0.4 * next();
                    let a = std::f64::consts::TAU * next();
                    let l = [
                        [0.0, 0.0],
                        [w, 0.0],
                        [w, h],
                        [notch * w, h],
                        [notch * w, h / 2.0],
                        [0.0, h / 2.0],
                    ];
                    l.into_iter().map(|p| turn(Point2::from(p), a)).collect()
                })
                .collect();
            let rules = NestRules {
                rotations: if case % 2 == 0 { Turns::Half } else { Turns::Any },
                tolerance_deg: 2.0,
                budget: 100_000,
                ..NestRules::default()
            };
            let (width, spacing) = (800.0, 10.0);
            let grains: Vec<f64> = outlines.iter().map(|o| grain(o)).collect();
            let (placed, height, failed) = nested(&outlines, &grains, width, spacing, &rules);
            assert!(failed.is_none(), "{failed:?}");
            let sheet: Vec<Vec<Point2>> = placed
                .iter()
                .map(|p| outlines[p.index].iter().map(|&q| p.map(q)).collect())
                .collect();
            for (p, o) in placed.iter().zip(&sheet) {
                assert!(p.fits);
                for q in o {
                    assert!(
                        q.x() >= spacing - 1e-3 && q.x() <= width - spacing + 1e-3,
                        "{case}: {q:?}"
                    );
                    assert!(
                        q.y() >= spacing - 1e-3 && q.y() <= height - spacing + 1e-3,
                        "{case}: {q:?}"
                    );
                }
                if rules.rotations == Turns::Half {
                    // the grain along the roll (the sheet's y), either way, within the tilt
                    let d = (p.grain_angle - std::f64::consts::FRAC_PI_2).rem_euclid(std::f64::consts::PI);
                    let off = d.min(std::f64::consts::PI - d);
                    assert!(off <= 2f64.to_radians() + 1e-6, "{case}: grain {}", p.grain_angle);
                }
            }
            for (i, a) in sheet.iter().enumerate() {
                for b in &sheet[i + 1..] {
                    // every edge sampled: no point of one inside the other or nearer than the spacing
                    for (x, y) in [(a, b), (b, a)] {
                        for k in 0..x.len() {
                            let (p, q) = (x[k], x[(k + 1) % x.len()]);
                            for t in 0..=20 {
                                let m = p + (t as f64 / 20.0) * (q - p);
                                assert!(!crate::export::label::contains(y, m), "{case}: overlap at {m:?}");
                                assert!(to_outline(m, y) >= spacing * 0.99 - 1e-3, "{case}: {m:?} too near");
                            }
                        }
                    }
                }
            }
        }
    }
}
