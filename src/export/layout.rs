//! Placing pattern pieces on a sheet: each piece is turned so that its longest extent runs
//! along x (principal axis of its outline), then the pieces are packed in shelves of the
//! sheet's width, tallest first, with a spacing between them. Pure and deterministic.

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

/// Lay out pieces given by their outlines on a sheet `width` mm wide with `spacing` mm between
/// pieces and around the sheet's edge. Returns the placements (input order) and the sheet's
/// height. A piece wider than the sheet gets a shelf of its own.
pub fn layout(outlines: &[Vec<[f64; 2]>], width: f64, spacing: f64) -> (Vec<Placed>, f64) {
    pack(outlines, width, spacing, true)
}

/// [`layout`] without turning the pieces (their own x axis stays the sheet's).
pub fn layout_unturned(outlines: &[Vec<[f64; 2]>], width: f64, spacing: f64) -> (Vec<Placed>, f64) {
    pack(outlines, width, spacing, false)
}

fn pack(outlines: &[Vec<[f64; 2]>], width: f64, spacing: f64, turn: bool) -> (Vec<Placed>, f64) {
    // turn each piece and measure it
    let mut boxes: Vec<(usize, f64, [[f64; 2]; 2])> = outlines
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let a = if turn { principal_angle(o) } else { 0.0 };
            let (c, s) = (a.cos(), a.sin());
            let mut lo = [f64::INFINITY; 2];
            let mut hi = [f64::NEG_INFINITY; 2];
            for p in o {
                let q = [c * p[0] - s * p[1], s * p[0] + c * p[1]];
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
            (i, a, [lo, hi])
        })
        .collect();
    // tallest first (ties by input order), shelf packing
    boxes.sort_by(|a, b| {
        (b.2[1][1] - b.2[0][1])
            .total_cmp(&(a.2[1][1] - a.2[0][1]))
            .then(a.0.cmp(&b.0))
    });
    let mut placed = Vec::with_capacity(boxes.len());
    let (mut x, mut y, mut shelf_h) = (spacing, spacing, 0.0f64);
    for (i, a, [lo, hi]) in boxes {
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
        });
        x += w + spacing;
        shelf_h = shelf_h.max(h);
    }
    placed.sort_by_key(|p| p.index);
    (placed, y + shelf_h + spacing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_do_not_overlap_and_fit_the_sheet() {
        let rect = |w: f64, h: f64, turn: f64| -> Vec<[f64; 2]> {
            let (c, s) = (turn.cos(), turn.sin());
            [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
                .iter()
                .map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]])
                .collect()
        };
        let outlines = vec![
            rect(300.0, 50.0, 0.7),
            rect(200.0, 80.0, -0.3),
            rect(500.0, 40.0, 1.2),
            rect(100.0, 100.0, 0.0),
        ];
        let (placed, height) = layout(&outlines, 700.0, 10.0);
        assert!(height > 0.0);
        for (a, p) in placed.iter().enumerate() {
            assert!(p.bbox[0][0] >= 10.0 - 1e-9 && p.bbox[1][0] <= 690.0 + 1e-9, "{p:?}");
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
}
