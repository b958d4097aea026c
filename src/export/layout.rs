//! Placing pattern pieces on a sheet: each piece is turned so that its longest extent runs
//! along x (principal axis of its outline) — or, when that is wider than the sheet, so that
//! its narrowest extent runs across the sheet (the minimum-width direction of its convex hull,
//! found by rotating calipers: Toussaint 1983, "Solving geometric problems with the rotating
//! calipers") — then the pieces are packed in shelves of the sheet's width, tallest first,
//! with a spacing between them. A piece wider than the sheet in every direction is placed on a
//! shelf of its own and marked as not fitting. Pure and deterministic.

/// A piece placed on the sheet: its outline and every 2D point it carries, in sheet
/// millimetres (x to the right, y up from the sheet's bottom edge).
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// The piece's index in the input order.
    pub index: usize,
    /// Rotation applied, radians.
    pub angle: f64,
    /// Offset applied after the rotation.
    pub offset: [f64; 2],
    /// Bounding box on the sheet: min and max corners.
    pub bbox: [[f64; 2]; 2],
    /// Direction of the piece's principal (long) axis on the sheet, radians from x: 0 when
    /// the layout turned the long axis onto x, ±π/2 or so when it turned the piece across.
    pub grain_angle: f64,
    /// The piece lies within the sheet's width (less the spacing at both edges).
    pub fits: bool,
}

impl Placed {
    /// Map a point of the piece's own plane onto the sheet.
    pub fn map(&self, p: [f64; 2]) -> [f64; 2] {
        let (c, s) = (self.angle.cos(), self.angle.sin());
        [
            c * p[0] - s * p[1] + self.offset[0],
            s * p[0] + c * p[1] + self.offset[1],
        ]
    }
}

/// Angle that turns the principal axis of `pts` onto x.
fn principal_angle(pts: &[[f64; 2]]) -> f64 {
    let n = pts.len().max(1) as f64;
    let (mx, my) = (
        pts.iter().map(|p| p[0]).sum::<f64>() / n,
        pts.iter().map(|p| p[1]).sum::<f64>() / n,
    );
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in pts {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    -0.5 * (2.0 * sxy).atan2(sxx - syy)
}

/// Convex hull of `pts`, counter-clockwise, without collinear points (Andrew's monotone chain).
fn convex_hull(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = pts.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let push = |h: &mut Vec<[f64; 2]>, q: [f64; 2]| {
        while h.len() >= 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
            h.pop();
        }
        h.push(q);
    };
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    for &q in &p {
        push(&mut lower, q);
    }
    for &q in p.iter().rev() {
        push(&mut upper, q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The rotation that makes the narrowest extent of `pts` run along x, and that extent. The
/// minimum width of a convex polygon is attained with one of its edges on a supporting line
/// (rotating calipers), so each hull edge is tried in turn: O(h²) for a hull of h points,
/// which for a pattern piece's outline is a few hundred.
fn narrowest(pts: &[[f64; 2]]) -> Option<(f64, f64)> {
    let h = convex_hull(pts);
    let n = h.len();
    if n < 3 {
        return None;
    }
    let mut best: Option<(f64, f64)> = None;
    for i in 0..n {
        let (a, b) = (h[i], h[(i + 1) % n]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if len == 0.0 {
            continue;
        }
        let width = h
            .iter()
            .map(|q| ((q[0] - a[0]) * dy - (q[1] - a[1]) * dx).abs() / len)
            .fold(0.0, f64::max);
        if best.is_none_or(|(_, w)| width < w) {
            // turn the edge onto y: its normal, the width direction, is then x
            best = Some((std::f64::consts::FRAC_PI_2 - dy.atan2(dx), width));
        }
    }
    best
}

/// Bounding box of `pts` turned by `a`.
fn turned_box(pts: &[[f64; 2]], a: f64) -> [[f64; 2]; 2] {
    let (c, s) = (a.cos(), a.sin());
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in pts {
        let q = [c * p[0] - s * p[1], s * p[0] + c * p[1]];
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    [lo, hi]
}

/// Wrap an angle into (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// The longest extent of `pts`: its length along its principal axis.
pub(super) fn long_extent(pts: &[[f64; 2]]) -> f64 {
    let b = turned_box(pts, principal_angle(pts));
    b[1][0] - b[0][0]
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
    outlines: &[Vec<[f64; 2]>],
    width: f64,
    spacing: f64,
    turn: bool,
    order: Order,
) -> (Vec<Placed>, f64) {
    pack(outlines, width, spacing, turn, order)
}

fn pack(outlines: &[Vec<[f64; 2]>], width: f64, spacing: f64, turn: bool, order: Order) -> (Vec<Placed>, f64) {
    // room across the sheet, with a hair of slack for the rounding of turned coordinates
    let room = width - 2.0 * spacing + 1e-9 * width.abs().max(1.0);
    // turn each piece and measure it
    let mut boxes: Vec<(usize, f64, [[f64; 2]; 2], f64)> = outlines
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let long = principal_angle(o);
            let mut a = if turn { long } else { 0.0 };
            let mut bbox = turned_box(o, a);
            if turn
                && bbox[1][0] - bbox[0][0] > room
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
                if b[1][0] - b[0][0] < bbox[1][0] - bbox[0][0] {
                    (a, bbox) = (across, b);
                }
            }
            (i, a, bbox, wrap(a - long))
        })
        .collect();
    // shelf packing, tallest first (ties by input order) unless the input's order is kept
    if order == Order::Tallest {
        boxes.sort_by(|a, b| {
            (b.2[1][1] - b.2[0][1])
                .total_cmp(&(a.2[1][1] - a.2[0][1]))
                .then(a.0.cmp(&b.0))
        });
    }
    let mut placed = Vec::with_capacity(boxes.len());
    let (mut x, mut y, mut shelf_h) = (spacing, spacing, 0.0f64);
    for (i, a, [lo, hi], grain_angle) in boxes {
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        if x > spacing && x + w + spacing > width {
            x = spacing;
            y += shelf_h + spacing;
            shelf_h = 0.0;
        }
        let offset = [x - lo[0], y - lo[1]];
        placed.push(Placed {
            index: i,
            angle: a,
            offset,
            bbox: [[x, y], [x + w, y + h]],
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
            let dy = height - p.bbox[1][1] - p.bbox[0][1];
            p.offset[1] += dy;
            p.bbox[0][1] += dy;
            p.bbox[1][1] += dy;
        }
    }
    (placed, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(w: f64, h: f64, turn: f64) -> Vec<[f64; 2]> {
        let (c, s) = (turn.cos(), turn.sin());
        [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
            .iter()
            .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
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
            assert!(p.bbox[0][0] >= 10.0 - 1e-9 && p.bbox[1][0] <= 690.0 + 1e-9, "{p:?}");
            assert!(p.fits && p.grain_angle.abs() < 1e-9, "long axis along x: {p:?}");
            for q in placed.iter().skip(a + 1) {
                let apart = p.bbox[1][0] <= q.bbox[0][0]
                    || q.bbox[1][0] <= p.bbox[0][0]
                    || p.bbox[1][1] <= q.bbox[0][1]
                    || q.bbox[1][1] <= p.bbox[0][1];
                assert!(apart, "{p:?} overlaps {q:?}");
            }
            // the mapped outline lies in the box
            for pt in &outlines[p.index] {
                let m = p.map(*pt);
                assert!(
                    m[0] >= p.bbox[0][0] - 1e-9
                        && m[0] <= p.bbox[1][0] + 1e-9
                        && m[1] >= p.bbox[0][1] - 1e-9
                        && m[1] <= p.bbox[1][1] + 1e-9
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
            assert!((b[1][0] - b[0][0] - 40.0).abs() < 1e-9, "{turn}: {b:?}");
        }
        // a triangle's minimum width is its smallest altitude: 3-4-5 has altitudes 4, 3, 2.4
        let (_, w) = narrowest(&[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [1.0, 1.0]]).unwrap();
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
        assert!((long.bbox[1][0] - long.bbox[0][0] - 300.0).abs() < 1e-6, "{long:?}");
        assert!(
            (long.grain_angle.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "{long:?}"
        );
        assert!(placed[1].fits && placed[1].grain_angle.abs() < 1e-9);
        // 1200 mm at its narrowest: no turn fits; it is laid across as narrow as it goes
        let wide = &placed[2];
        assert!(!wide.fits, "{wide:?}");
        assert!((wide.bbox[1][0] - wide.bbox[0][0] - 1200.0).abs() < 1e-6, "{wide:?}");
        // unturned layouts never turn, and say so when a piece does not fit
        let (placed, _) = layout(&outlines, 1000.0, 10.0, false, Order::Tallest);
        assert!(placed.iter().all(|p| p.angle == 0.0));
        assert_eq!(placed.iter().map(|p| p.fits).collect::<Vec<_>>(), [false, true, false]);
    }
}
