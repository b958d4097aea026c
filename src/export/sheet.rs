//! The drawing every cutting file is written from: the pieces laid out on a sheet with their
//! outline, cut line (outline offset by the seam allowance), match marks, grain line, rulings
//! and label, all in sheet millimetres (x right, y up from the sheet's bottom edge). Writers
//! only translate this into their format, so every format shows the same geometry.

use super::layout::{self, Placed};
use super::profile::Profile;
use crate::flatten::strip::StripPiece;

/// A polyline in sheet millimetres.
pub type Polyline = Vec<[f64; 2]>;

/// One piece on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceDrawing {
    /// `piece-K`.
    pub id: String,
    /// Strip K (between curves K and K + 1).
    pub strip: usize,
    /// The piece's 2D mesh boundary, closed implicitly, counter-clockwise: the sew line when
    /// there is a seam allowance, the cut line otherwise.
    pub outline: Polyline,
    /// The cut line: `outline` offset outward by the seam allowance (equal to it when 0).
    pub cut: Polyline,
    /// Match marks (notches) along the seams shared with neighbouring pieces, from the
    /// outline into the piece.
    pub marks: Vec<[[f64; 2]; 2]>,
    /// The grain / long-axis direction line, inside the piece.
    pub grain: [[f64; 2]; 2],
    /// Rulings (bending or roll lines), thinned to the profile's spacing.
    pub rulings: Vec<[[f64; 2]; 2]>,
    /// Station and waterline lines (where the surface crosses the profile's planes), stations
    /// first, each by ascending level.
    pub sections: Vec<SectionLine>,
    /// Label baseline centre and cap height (the label fits inside the piece).
    pub label_at: [f64; 2],
    /// Where left-aligned texts (piece name, plate data) start: the left end of a line under
    /// the label, inside the piece.
    pub text_at: [f64; 2],
    /// The direction the label and texts run, radians from the sheet's x: 0, or along the
    /// grain (reading left to right or upwards) when the layout turned the piece across.
    pub label_angle: f64,
    /// The roomiest interior point the label, texts and grain line are placed around.
    pub centre: [f64; 2],
    /// Label cap height, mm.
    pub label_height: f64,
    /// How the piece's own plane maps onto the sheet.
    pub placement: Placed,
}

/// Which planes a section line comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SectionKind {
    /// x = const: a station, the frame line of a plate.
    Station,
    /// z = const: a waterline.
    Waterline,
}

/// A station or waterline marked on a piece.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionLine {
    /// Station or waterline.
    pub kind: SectionKind,
    /// The plane's coordinate, model mm.
    pub level: f64,
    /// The line on the piece (on the sheet once placed).
    pub points: Polyline,
}

/// The pieces laid out on a sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct Sheet {
    /// Sheet width, mm.
    pub width: f64,
    /// Sheet height, mm (as long as the layout needs).
    pub height: f64,
    /// In strip order.
    pub pieces: Vec<PieceDrawing>,
}

/// Why a sheet cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum SheetError {
    /// The seam allowance makes the cut line cross itself (a concave part too tight for it).
    #[error(
        "piece-{strip}: a seam allowance of {allowance_mm} mm makes the cut line cross itself {crossings} time(s); lower `seam_allowance_mm`"
    )]
    Allowance {
        /// The strip.
        strip: usize,
        /// The allowance asked for.
        allowance_mm: f64,
        /// Crossings found.
        crossings: usize,
    },
    /// A mark spacing so small against the seams' length that the marks would outweigh the file.
    #[error(
        "{count} match marks at `mark_spacing_mm` = {spacing_mm} mm along seams of {length_mm:.0} mm, over the limit of {limit} a cutting file; raise `mark_spacing_mm`, or 0 for none"
    )]
    Marks {
        /// Marks the spacing asks for.
        count: u64,
        /// The spacing.
        spacing_mm: f64,
        /// Length of every shared seam, mm.
        length_mm: f64,
        /// The limit.
        limit: u64,
    },
    /// A station or waterline spacing so small that it would mark thousands of lines.
    #[error("piece-{strip}: `{key}`: {source}; raise it, or 0 for none")]
    Sections {
        /// The strip.
        strip: usize,
        /// The profile key.
        key: &'static str,
        /// What the tracing found.
        source: crate::flatten::levels::LevelsError,
    },
}

/// Signed area of a closed polygon (positive counter-clockwise).
pub fn signed_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        / 2.0
}

/// Perimeter of a closed polygon.
pub fn perimeter(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n).map(|i| dist(p[i], p[(i + 1) % n])).sum()
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Offset a counter-clockwise polygon outward by `d` ≥ 0: the boundary of its Minkowski sum
/// with a disk of radius `d`, with mitre joins, bevelled at corners sharper than 60° (where a
/// mitre would reach farther than 2d). i_overlay's outline (exact on its i64 grid) resolves
/// the overlaps that concave stretches of short edges produce, so the result is simple; a
/// notch narrower than 2d closes over. The outer contour is returned, counter-clockwise.
pub fn offset_outward(p: &[[f64; 2]], d: f64) -> Vec<[f64; 2]> {
    use i_overlay::mesh::float::outline::offset::OutlineOffset;
    use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};
    if d <= 0.0 || p.len() < 3 {
        return p.to_vec();
    }
    let style = OutlineStyle::new(d).line_join(LineJoin::Miter(std::f64::consts::FRAC_PI_3));
    let shapes = p.to_vec().outline_as::<i64>(&style);
    let mut outer = shapes
        .into_iter()
        .filter_map(|s| s.into_iter().next())
        .max_by(|a, b| signed_area(a).abs().total_cmp(&signed_area(b).abs()))
        .unwrap_or_else(|| p.to_vec());
    if signed_area(&outer) < 0.0 {
        outer.reverse();
    }
    // the outline bevels near-straight turns (two points a fraction of a millimetre apart
    // where a mitre has one): drop the points that lie on their neighbours' chord
    simplify_closed(&outer, OFFSET_TOLERANCE_MM)
}

/// Largest distance a point of an offset cut line may be dropped from (mm): well below a
/// cutting table's resolution.
pub const OFFSET_TOLERANCE_MM: f64 = 0.005;

/// Drop, in one pass, each vertex of a closed polygon that lies within `tol` of the chord
/// from the last kept vertex to the next one; corners and curvature stay.
fn simplify_closed(p: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let n = p.len();
    if n < 4 {
        return p.to_vec();
    }
    let mut kept = vec![p[0]];
    for i in 1..n {
        let (a, b) = (*kept.last().expect("non-empty"), p[(i + 1) % n]);
        if distance_to_segment(p[i], a, b) >= tol {
            kept.push(p[i]);
        }
    }
    if kept.len() < 3 { p.to_vec() } else { kept }
}

/// Distance from `x` to segment `a`–`b`.
fn distance_to_segment(x: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 {
        (((x[0] - a[0]) * ab[0] + (x[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(x, [a[0] + t * ab[0], a[1] + t * ab[1]])
}

/// Count properly crossing pairs of edges of a closed polygon.
pub fn self_crossings(p: &[[f64; 2]]) -> usize {
    let idx: Vec<u32> = (0..p.len() as u32).collect();
    crate::flatten::metrics::crossings(&idx, p)
}

/// Distance from `x` to the closed polygon `p`.
#[cfg(test)]
fn distance_to_polygon(x: [f64; 2], p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| distance_to_segment(x, p[i], p[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// The interior point of a piece farthest from its outline (among at most ~400 of its mesh
/// vertices, evenly chosen), and that distance: where the label and grain line go.
fn roomiest_point(uv: &[[f64; 2]], outline: &[[f64; 2]]) -> ([f64; 2], f64) {
    let step = (uv.len() / 400).max(1);
    let n = outline.len();
    let mut best = ([0.0, 0.0], -1.0);
    for &x in uv.iter().step_by(step) {
        // the distance to the outline, given up as soon as it cannot beat the best so far
        let mut d = f64::INFINITY;
        for i in 0..n {
            d = d.min(distance_to_segment(x, outline[i], outline[(i + 1) % n]));
            if d <= best.1 {
                break;
            }
        }
        if d > best.1 {
            best = (x, d);
        }
    }
    best
}

/// Keep rulings whose midpoints lie at least `spacing` from the last one kept (in their order
/// along the strip); 0 keeps none.
fn thin_rulings(rulings: &[[[f64; 2]; 2]], spacing: f64) -> Vec<[[f64; 2]; 2]> {
    if spacing <= 0.0 {
        return Vec::new();
    }
    let mid = |r: &[[f64; 2]; 2]| [(r[0][0] + r[1][0]) / 2.0, (r[0][1] + r[1][1]) / 2.0];
    let mut out: Vec<[[f64; 2]; 2]> = Vec::new();
    for r in rulings {
        if out.last().is_none_or(|l| dist(mid(l), mid(r)) >= spacing) {
            out.push(*r);
        }
    }
    out
}

/// Where each piece's label and grain line go, in its own plane: its roomiest interior point
/// and that point's distance from the outline (the same for every profile, so computed once).
pub fn anchors(pieces: &[StripPiece]) -> Vec<([f64; 2], f64)> {
    use rayon::prelude::*;
    pieces
        .par_iter()
        .map(|p| roomiest_point(&p.flat.uv, &outline_of(p)))
        .collect()
}

/// The piece's 2D boundary, counter-clockwise, in its own plane (mm).
fn outline_of(p: &StripPiece) -> Polyline {
    let uv = &p.flat.uv;
    let mut outline: Polyline = p.flat.disk.boundary.iter().map(|&v| uv[v as usize]).collect();
    if signed_area(&outline) < 0.0 {
        outline.reverse();
    }
    outline
}

/// [`build`] for a picture rather than a cutting file (the strain map; the report's pattern
/// when no SVG profile is chosen): the sheet is widened to the longest piece, so that no piece
/// is turned across it and the picture reads the long way, as a screen does.
pub fn build_picture(
    pieces: &[StripPiece],
    anchors: &[([f64; 2], f64)],
    profile: &Profile,
) -> Result<Sheet, SheetError> {
    let longest = pieces
        .iter()
        .map(|p| layout::long_extent(&outline_of(p)))
        .fold(0.0, f64::max);
    let mut wide = profile.clone();
    wide.sheet_width_mm = wide
        .sheet_width_mm
        .max(longest + 2.0 * (profile.spacing_mm + profile.seam_allowance_mm));
    // a picture has fewer pixels than a long job has marks: they are spaced to fit it
    wide.mark_spacing_mm = wide
        .mark_spacing_mm
        .max(shared_seams_length(pieces) / PICTURE_MARKS as f64);
    build(pieces, anchors, &wide)
}

/// Most match marks in a picture of the pieces.
const PICTURE_MARKS: u64 = MAX_MARKS / 10;

/// The 3D length of every seam that two pieces share, counted on both pieces (each gets its
/// own marks), mm.
fn shared_seams_length(pieces: &[StripPiece]) -> f64 {
    let count = pieces.len();
    pieces
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let k = p.strip as u32;
            let below = if i > 0 { p.seam_length_3d(k) } else { 0.0 };
            let above = if i + 1 < count { p.seam_length_3d(k + 1) } else { 0.0 };
            below + above
        })
        .sum()
}

/// Most match marks in one job's cutting file.
pub const MAX_MARKS: u64 = 100_000;

/// Lay out the pieces for one profile; `anchors` from [`anchors`] of the same pieces.
pub fn build(pieces: &[StripPiece], anchors: &[([f64; 2], f64)], profile: &Profile) -> Result<Sheet, SheetError> {
    let count = pieces.len();
    if profile.mark_spacing_mm > 0.0 {
        // counted before one is made: the marks' cost is known from the seams' length
        let length_mm = shared_seams_length(pieces);
        let marks = length_mm / profile.mark_spacing_mm;
        if marks.is_nan() || marks > MAX_MARKS as f64 {
            return Err(SheetError::Marks {
                count: marks.min(u64::MAX as f64) as u64,
                spacing_mm: profile.mark_spacing_mm,
                length_mm,
                limit: MAX_MARKS,
            });
        }
    }
    let mut drawn = Vec::with_capacity(count);
    for (i, p) in pieces.iter().enumerate() {
        let outline = outline_of(p);
        let cut = offset_outward(&outline, profile.seam_allowance_mm);
        let crossings = if profile.seam_allowance_mm > 0.0 {
            self_crossings(&cut)
        } else {
            0
        };
        if crossings > 0 {
            return Err(SheetError::Allowance {
                strip: p.strip,
                allowance_mm: profile.seam_allowance_mm,
                crossings,
            });
        }
        let k = p.strip as u32;
        let shared = [(i > 0).then_some(k), (i + 1 < count).then_some(k + 1)];
        let marks = if profile.mark_spacing_mm > 0.0 {
            shared
                .into_iter()
                .flatten()
                .flat_map(|c| p.match_marks(c, profile.mark_spacing_mm, profile.mark_length_mm))
                .collect()
        } else {
            Vec::new()
        };
        let mut sections = Vec::new();
        for (kind, axis, key, spacing) in [
            (
                SectionKind::Station,
                0,
                "station_spacing_mm",
                profile.station_spacing_mm,
            ),
            (
                SectionKind::Waterline,
                2,
                "waterline_spacing_mm",
                profile.waterline_spacing_mm,
            ),
        ] {
            let found = p.sections(axis, spacing).map_err(|source| SheetError::Sections {
                strip: p.strip,
                key,
                source,
            })?;
            sections.extend(found.into_iter().map(|s| SectionLine {
                kind,
                level: s.level,
                points: s.points,
            }));
        }
        drawn.push(PieceDrawing {
            id: format!("piece-{}", p.strip),
            strip: p.strip,
            outline,
            cut,
            marks,
            grain: [[0.0; 2]; 2],
            rulings: thin_rulings(&p.rulings, profile.ruling_spacing_mm),
            sections,
            label_at: [0.0; 2],
            text_at: [0.0; 2],
            label_angle: 0.0,
            centre: [0.0; 2],
            label_height: profile.text_height_mm,
            placement: Placed {
                index: i,
                angle: 0.0,
                offset: [0.0; 2],
                bbox: [[0.0; 2]; 2],
                grain_angle: 0.0,
                fits: true,
            },
        });
    }
    // lay out by the cut lines, then move everything onto the sheet
    let cuts: Vec<Polyline> = drawn.iter().map(|d| d.cut.clone()).collect();
    let (placed, height) = if profile.rotate_to_fit {
        layout::layout(&cuts, profile.sheet_width_mm, profile.spacing_mm)
    } else {
        layout::layout_unturned(&cuts, profile.sheet_width_mm, profile.spacing_mm)
    };
    let width = placed
        .iter()
        .map(|p| p.bbox[1][0] + profile.spacing_mm)
        .fold(profile.sheet_width_mm, f64::max);
    for ((d, at), &(c, r)) in drawn.iter_mut().zip(&placed).zip(anchors) {
        place(d, at);
        // label and grain line: around the roomiest interior point; the label horizontal on
        // the sheet, the grain line along the piece's principal (long) axis
        let c = at.map(c);
        let r = r.max(0.0);
        let h = profile
            .text_height_mm
            .min(0.4 * r)
            .min(1.6 * r / (super::font::width(&d.id, 1.0)).max(1e-9));
        d.label_height = h;
        // a piece turned across the sheet is labelled along its grain, reading upwards
        // (the grain folded into [0, π): between 45° and 135° it runs up the sheet)
        let folded = at.grain_angle.rem_euclid(std::f64::consts::PI);
        let turn = if (std::f64::consts::FRAC_PI_4..3.0 * std::f64::consts::FRAC_PI_4).contains(&folded) {
            folded
        } else {
            0.0
        };
        d.label_angle = turn;
        d.centre = c;
        d.label_at = d.at(0.0, 0.25 * h);
        let half = 0.9 * r;
        d.text_at = d.at(-half, -0.1 * r);
        let (dx, dy) = (at.grain_angle.cos(), at.grain_angle.sin());
        let mid = [c[0] + 0.1 * r * dy, c[1] - 0.1 * r * dx];
        d.grain = [
            [mid[0] - half * dx, mid[1] - half * dy],
            [mid[0] + half * dx, mid[1] + half * dy],
        ];
    }
    Ok(Sheet {
        width,
        height,
        pieces: drawn,
    })
}

impl PieceDrawing {
    /// The point `(dx, dy)` from the label's centre in the label's own frame (x along the
    /// text), on the sheet.
    pub fn at(&self, dx: f64, dy: f64) -> [f64; 2] {
        let (c, s) = (self.label_angle.cos(), self.label_angle.sin());
        [self.centre[0] + (c * dx - s * dy), self.centre[1] + (s * dx + c * dy)]
    }

    /// The point `dy` above `text_at` across the text's direction (negative: below): where
    /// a line of left-aligned text starts.
    pub fn from_text(&self, dy: f64) -> [f64; 2] {
        let (c, s) = (self.label_angle.cos(), self.label_angle.sin());
        [self.text_at[0] - s * dy, self.text_at[1] + c * dy]
    }

    /// How far the label's baseline lies above `text_at`, across the text's direction.
    pub fn label_above_text(&self) -> f64 {
        let (c, s) = (self.label_angle.cos(), self.label_angle.sin());
        (self.label_at[1] - self.text_at[1]) * c - (self.label_at[0] - self.text_at[0]) * s
    }

    /// The label's stroked glyphs (the piece id), centred on `label_at`, along `label_angle`.
    pub fn label_strokes(&self) -> Vec<Polyline> {
        let mut strokes = super::font::strokes(&self.id, self.label_at, self.label_height, super::font::Anchor::Middle);
        if self.label_angle != 0.0 {
            let (c, s) = (self.label_angle.cos(), self.label_angle.sin());
            let o = self.label_at;
            for p in strokes.iter_mut().flatten() {
                let (x, y) = (p[0] - o[0], p[1] - o[1]);
                *p = [o[0] + c * x - s * y, o[1] + s * x + c * y];
            }
        }
        strokes
    }
}

fn place(d: &mut PieceDrawing, at: &Placed) {
    d.placement = at.clone();
    let m = |v: &mut [f64; 2]| *v = at.map(*v);
    d.outline.iter_mut().for_each(m);
    d.cut.iter_mut().for_each(m);
    for l in &mut d.sections {
        l.points.iter_mut().for_each(m);
    }
    for s in d.marks.iter_mut().chain(d.rulings.iter_mut()) {
        s.iter_mut().for_each(m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsetting_a_square_adds_the_allowance_all_round() {
        let sq = [[0.0, 0.0], [100.0, 0.0], [100.0, 50.0], [0.0, 50.0]];
        let o = offset_outward(&sq, 10.0);
        // 90° corners: mitre length d√2 < 2d, so a mitre
        assert_eq!(o.len(), 4);
        assert!((signed_area(&o) - 120.0 * 70.0).abs() < 1e-9);
        assert_eq!(self_crossings(&o), 0);
    }

    #[test]
    fn offsetting_a_circle_grows_its_radius() {
        let n = 400;
        let circle: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let t = i as f64 / n as f64 * std::f64::consts::TAU;
                [50.0 * t.cos(), 50.0 * t.sin()]
            })
            .collect();
        let o = offset_outward(&circle, 5.0);
        let expected = perimeter(&circle) * 55.0 / 50.0;
        assert!((perimeter(&o) / expected - 1.0).abs() < 1e-4);
        // a concave ring offset inward-facing: the same circle clockwise as a hole is not our
        // case; a crescent's concave side stays simple for a small allowance
    }

    #[test]
    fn sharp_corners_are_bevelled() {
        let spike = [[0.0, 0.0], [100.0, 0.0], [0.0, 5.0]];
        let o = offset_outward(&spike, 2.0);
        assert!(o.iter().all(|p| p[0] < 104.0), "the 3° tip is bevelled: {o:?}");
        assert!(o.iter().any(|p| p[0] > 100.0));
        assert_eq!(self_crossings(&o), 0);
    }

    #[test]
    fn a_concave_stretch_of_short_edges_offsets_to_a_simple_outline() {
        // a 200 × 30 band whose lower side dents upward in a 6-wide, 8-deep notch drawn with
        // 0.5-long edges, offset by 10: vertex mitres would cross there; the outline must not
        let mut p: Vec<[f64; 2]> = Vec::new();
        for i in 0..=400 {
            let x = i as f64 * 0.5;
            let dent = if (97.0..=103.0).contains(&x) {
                8.0 * (1.0 - ((x - 100.0) / 3.0).powi(2))
            } else {
                0.0
            };
            p.push([x, dent]);
        }
        p.push([200.0, 30.0]);
        p.push([0.0, 30.0]);
        assert!(signed_area(&p) > 0.0);
        let o = offset_outward(&p, 10.0);
        assert_eq!(self_crossings(&o), 0);
        assert!(signed_area(&o) > signed_area(&p) + 0.8 * 10.0 * perimeter(&p));
        // every offset point is at least the allowance from the band (to the grid's precision)
        for &x in &o {
            assert!(distance_to_polygon(x, &p) > 10.0 - 1e-6, "{x:?}");
        }
    }

    #[test]
    fn rulings_are_thinned_to_the_spacing() {
        let r: Vec<[[f64; 2]; 2]> = (0..100).map(|i| [[i as f64, 0.0], [i as f64, 10.0]]).collect();
        let t = thin_rulings(&r, 10.0);
        assert_eq!(t.len(), 10);
        assert!(thin_rulings(&r, 0.0).is_empty());
    }
}
