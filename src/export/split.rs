//! Pieces split to fit their roll or bed. A piece that no allowed turn fits across the sheet
//! is cut by straight lines into parts that do: the lines run along the direction the piece
//! is narrowest in (among the turns the profile allows), as few as the width needs and evenly
//! spaced, so the parts are few and alike. A band of the sheet's width less the seam
//! allowance on both sides holds each part; the parts are the piece's outline clipped to the
//! bands (i_overlay, exact on its integer grid), so that put back together they are the
//! piece. Each part's new edge gets the seam allowance (the weld gap's or the sewing's) and
//! butt-seam match marks at the same places along the line on both sides of it. The parts
//! keep the piece's grain, and their ids name it: `P7-a`, `P7-b`.

use super::drawing::{PieceDrawing, Polyline};
use super::label::contains;
use super::part::PartId;
use super::polygon::{distance_to_polygon, offset_outward, signed_area};
use crate::geom::{Point2, Vec2};

/// Bands tried beyond the fewest the width needs.
const MORE_BANDS: usize = 8;

/// A piece split into parts, for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitPiece {
    /// The piece.
    pub piece: PartId,
    /// Its parts, in the order of the bands across the piece.
    pub parts: Vec<PartId>,
    /// The piece's least extent across the sheet among its allowed turns, cut line included, mm.
    pub across_mm: f64,
    /// The room across the sheet (its width less the spacing at both edges), mm.
    pub room_mm: f64,
    /// The split lines, each as its two ends on the piece's own plane.
    pub lines: Vec<[Point2; 2]>,
}

/// How one piece is to be split: `across` is the unit direction (in the piece's own plane)
/// the sheet's width runs along at the piece's narrowest allowed turn, `room` the width a
/// part's cut line may take there, `allowance` the seam allowance, and the marks every
/// `mark_spacing` along a split, `mark_depth` deep (0: none).
pub(super) struct Cut {
    pub(super) across: Vec2,
    pub(super) room: f64,
    pub(super) allowance: f64,
    pub(super) mark_spacing: f64,
    pub(super) mark_depth: f64,
}

/// The parts of `d` that fit `cut.room` across, or `None` when it fits as it is or the room
/// is no wider than the seam allowance on both sides.
pub(super) fn split(d: &PieceDrawing, cut: &Cut) -> Option<(Vec<PieceDrawing>, SplitPiece)> {
    let n = cut.across.normalize_or_zero();
    if n == Vec2::ZERO {
        return None;
    }
    let t = n.perp();
    let along = |p: Point2| p.to_vec().dot(n);
    let range = |ps: &[Point2]| {
        ps.iter()
            .map(|&p| along(p))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    let (cut_lo, cut_hi) = range(&d.cut);
    if cut_hi - cut_lo <= cut.room {
        return None;
    }
    // each part's outline may take the room less its allowance at both edges; a hair less
    // keeps the rounding of the turned coordinates inside
    let usable = (cut.room - 2.0 * cut.allowance) * (1.0 - 1e-6);
    let (lo, hi) = range(&d.outline);
    let room_left = usable > 0.0 && hi > lo;
    if !room_left {
        return None;
    }
    // the outline's extent along the lines, with room to spare, bounds each band's rectangle
    let (s_lo, s_hi) = d
        .outline
        .iter()
        .map(|p| p.to_vec().dot(t))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let margin = (s_hi - s_lo).max(hi - lo);
    let point = |a: f64, s: f64| Point2(n * a + t * s);
    // as few bands as the width needs; one more while a mitred corner of a part's cut line
    // still reaches past the room
    let first = ((hi - lo) / usable).ceil().max(2.0) as usize;
    let (bands, levels, parts) = (first..first + MORE_BANDS).find_map(|bands| {
        let step = (hi - lo) / bands as f64;
        let levels: Vec<f64> = (0..=bands).map(|j| lo + j as f64 * step).collect();
        let mut parts = Vec::new();
        for j in 0..bands {
            // the first and last bands reach past the outline, so that no edge of it lies on them
            let a = if j == 0 { levels[0] - margin } else { levels[j] };
            let b = if j + 1 == bands {
                levels[bands] + margin
            } else {
                levels[j + 1]
            };
            let band = [
                point(a, s_lo - margin),
                point(b, s_lo - margin),
                point(b, s_hi + margin),
                point(a, s_hi + margin),
            ];
            for outline in clip(&d.outline, &band) {
                let cut_line = offset_outward(&outline, cut.allowance);
                let (l, h) = range(&cut_line);
                if h - l > cut.room {
                    return None;
                }
                parts.push((j, outline, cut_line));
            }
        }
        Some((bands, levels, parts))
    })?;
    let step = (hi - lo) / bands as f64;
    let lines: Vec<[Point2; 2]> = levels[1..bands]
        .iter()
        .map(|&c| [point(c, s_lo), point(c, s_hi)])
        .collect();
    let mut drawn = Vec::with_capacity(parts.len());
    let mut ids = Vec::with_capacity(parts.len());
    for (k, (j, outline, cut_line)) in parts.into_iter().enumerate() {
        let id = d.part.id.part(k);
        let (below, above) = (levels[j], levels[j + 1]);
        let mut p = d.clone();
        p.part.id = id;
        if let Some(f) = &mut p.part.facts {
            f.area_mm2 = signed_area(&outline).abs();
        }
        let inside = |q: Point2| along(q) >= below - 1e-9 * step && along(q) <= above + 1e-9 * step;
        p.cut = cut_line;
        // the piece's own notches that lie in this part, and the split's butt-seam marks
        p.marks
            .retain(|m| inside(m[0]) && inside(m[1]) && distance_to_polygon(m[0], &p.cut) <= 1e-2 * step);
        for (c, outward, first) in [(below, -n, j > 0), (above, n, j + 1 < bands)] {
            if first {
                p.marks.extend(seam_marks(&outline, c, n, t, outward, cut));
            }
        }
        p.rulings = p
            .rulings
            .iter()
            .filter_map(|r| clip_segment(*r, n, below, above))
            .filter(|r| contains(&outline, Point2((r[0].0 + r[1].0) / 2.0)))
            .collect();
        for s in &mut p.sections {
            s.points = clip_polyline(&s.points, n, below, above, &outline);
        }
        p.sections.retain(|s| s.points.len() >= 2);
        p.outline = outline;
        ids.push(id);
        drawn.push(p);
    }
    let report = SplitPiece {
        piece: d.part.id,
        parts: ids,
        across_mm: cut_hi - cut_lo,
        room_mm: cut.room,
        lines,
    };
    Some((drawn, report))
}

/// `outline` ∩ `band`, each component counter-clockwise.
fn clip(outline: &[Point2], band: &[Point2; 4]) -> Vec<Polyline> {
    use i_overlay::core::fill_rule::FillRule;
    use i_overlay::core::overlay_rule::OverlayRule;
    use i_overlay::float::single::SingleFloatOverlay;
    let subject: Vec<[f64; 2]> = outline.iter().map(|p| p.to_array()).collect();
    let clip: Vec<[f64; 2]> = band.iter().map(|p| p.to_array()).collect();
    let shapes = subject.overlay_as::<i64>(&clip, OverlayRule::Intersect, FillRule::EvenOdd);
    shapes
        .into_iter()
        .filter_map(|s| s.into_iter().next())
        .map(|c| {
            let mut p: Polyline = c.into_iter().map(Point2::from).collect();
            if signed_area(&p) < 0.0 {
                p.reverse();
            }
            p
        })
        .filter(|p| p.len() >= 3 && signed_area(p) > 0.0)
        .collect()
}

/// Butt-seam marks on the part's edge along the split line `x · n = c`: at every multiple of
/// the mark spacing along the line (or the middle of an edge shorter than it), so the two
/// parts of a split get them at the same places; each starts on the cut line, outside the
/// edge by the allowance, and runs `mark_depth` into the part.
fn seam_marks(outline: &[Point2], c: f64, n: Vec2, t: Vec2, outward: Vec2, cut: &Cut) -> Vec<[Point2; 2]> {
    if cut.mark_depth <= 0.0 || cut.mark_spacing <= 0.0 {
        return Vec::new();
    }
    let tol = 1e-7 * (1.0 + c.abs());
    let on = |p: Point2| (p.to_vec().dot(n) - c).abs() <= tol;
    // the part's edges on the line, joined where they meet (a vertex of the outline on the
    // line splits an edge on one side only)
    let m = outline.len();
    let mut runs: Vec<(f64, f64)> = (0..m)
        .map(|i| (outline[i], outline[(i + 1) % m]))
        .filter(|&(a, b)| on(a) && on(b))
        .map(|(a, b)| {
            let (sa, sb) = (a.to_vec().dot(t), b.to_vec().dot(t));
            (sa.min(sb), sa.max(sb))
        })
        .collect();
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut joined: Vec<(f64, f64)> = Vec::new();
    for r in runs {
        match joined.last_mut() {
            Some(last) if r.0 <= last.1 + tol => last.1 = last.1.max(r.1),
            _ => joined.push(r),
        }
    }
    let mut marks = Vec::new();
    for (s0, s1) in joined {
        let first = (s0 / cut.mark_spacing).ceil() as i64;
        let last = (s1 / cut.mark_spacing).floor() as i64;
        let at: Vec<f64> = if first > last {
            vec![(s0 + s1) / 2.0]
        } else {
            (first..=last).map(|k| k as f64 * cut.mark_spacing).collect()
        };
        for s in at {
            let base = Point2(n * c + t * s) + outward * cut.allowance;
            marks.push([base, base - outward * cut.mark_depth]);
        }
    }
    marks
}

/// Segment `r` clipped to the slab `lo ≤ x · n ≤ hi`, or `None` when none of it lies there.
fn clip_segment(r: [Point2; 2], n: Vec2, lo: f64, hi: f64) -> Option<[Point2; 2]> {
    let (a, b) = (r[0].to_vec().dot(n), r[1].to_vec().dot(n));
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = b - a;
    if d.abs() < 1e-300 {
        return (a >= lo && a <= hi).then_some(r);
    }
    let (u, v) = ((lo - a) / d, (hi - a) / d);
    let (u, v) = (u.min(v), u.max(v));
    t0 = t0.max(u);
    t1 = t1.min(v);
    (t1 > t0).then(|| [r[0] + (r[1] - r[0]) * t0, r[0] + (r[1] - r[0]) * t1])
}

/// The longest run of polyline `line` inside the slab `lo ≤ x · n ≤ hi` and inside `part`.
fn clip_polyline(line: &[Point2], n: Vec2, lo: f64, hi: f64, part: &[Point2]) -> Polyline {
    let mut runs: Vec<Polyline> = Vec::new();
    let mut run: Polyline = Vec::new();
    for w in line.windows(2) {
        match clip_segment([w[0], w[1]], n, lo, hi) {
            Some(s) if contains(part, Point2((s[0].0 + s[1].0) / 2.0)) => {
                if run.last() != Some(&s[0]) {
                    if run.len() >= 2 {
                        runs.push(std::mem::take(&mut run));
                    }
                    run = vec![s[0]];
                }
                run.push(s[1]);
            }
            _ => {
                if run.len() >= 2 {
                    runs.push(std::mem::take(&mut run));
                }
                run.clear();
            }
        }
    }
    if run.len() >= 2 {
        runs.push(run);
    }
    runs.into_iter()
        .max_by(|a, b| length(a).total_cmp(&length(b)))
        .unwrap_or_default()
}

fn length(p: &[Point2]) -> f64 {
    p.windows(2).map(|w| w[0].distance(w[1])).sum()
}
