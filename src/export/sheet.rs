//! The drawing every cutting file is written from: the pieces laid out on a sheet with their
//! outline, cut line (outline offset by the seam allowance), match marks, grain line, rulings
//! and label, all in sheet millimetres (x right, y up from the sheet's bottom edge). Writers
//! only translate this into their format, so every format shows the same geometry.

use super::drawing::{PieceDrawing, Polyline, SectionKind, SectionLine, TEXT_ADVANCE, TextLine, descent, rotate};
use super::label;
use super::layout::{self, Placed};
use super::part::{Part, PartFacts, PartId, Side};
use super::polygon::{distance_to_polygon, offset_outward, self_crossings, signed_area};
use super::profile::{Format, Method, Profile};
use super::split::{self, SplitPiece};
use crate::flatten::PieceId;
use crate::flatten::StripPiece;
use crate::geom::{Point2, Vec2};

/// The pieces laid out on a sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct Sheet {
    /// Sheet width, mm.
    pub width: f64,
    /// Sheet height, mm (as long as the layout needs).
    pub height: f64,
    /// In strip order.
    pub pieces: Vec<PieceDrawing>,
    /// What the drawing could not do as asked.
    pub warnings: Vec<SheetWarning>,
    /// The pieces split into parts to fit the sheet.
    pub splits: Vec<SplitPiece>,
}

/// Something a cutting file draws other than the profile asks, said in the report.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SheetWarning {
    /// The part is too small or too slender for its text at the profile's smallest height.
    #[error(
        "{id}: its text does not fit inside the part at `min_text_height_mm` = {min_mm} mm (inside, its smallest line would be {fits_mm:.2} mm high); it stands beside the part, with a leader to it, in {file}"
    )]
    TextBeside {
        /// The part.
        id: PartId,
        /// The profile's smallest text height.
        min_mm: f64,
        /// The largest height that fits inside.
        fits_mm: f64,
        /// The cutting file.
        file: String,
    },
    /// The nesting search could not be used: the parts are shelved.
    #[error("{file}: the parts could not be nested ({why}); they are laid out in shelves")]
    Shelved {
        /// The cutting file.
        file: String,
        /// Why.
        why: crate::nest::NestError,
    },
}

/// Why a sheet cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum SheetError {
    /// The seam allowance makes the cut line cross itself (a concave part too tight for it).
    #[error(
        "{id}: a seam allowance of {allowance_mm} mm makes the cut line cross itself {crossings} time(s); lower `seam_allowance_mm`"
    )]
    Allowance {
        /// The part.
        id: PieceId,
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
    #[error("{id}: `{key}`: {source}; raise it, or 0 for none")]
    Sections {
        /// The part.
        id: PieceId,
        /// The profile key.
        key: &'static str,
        /// What the tracing found.
        source: crate::flatten::LevelsError,
    },
}

/// Keep rulings whose midpoints lie at least `spacing` from the last one kept (in their order
/// along the strip); 0 keeps none.
fn thin_rulings(rulings: &[[Point2; 2]], spacing: f64) -> Vec<[Point2; 2]> {
    if spacing <= 0.0 {
        return Vec::new();
    }
    let mid = |r: &[Point2; 2]| Point2((r[0].0 + r[1].0) / 2.0);
    let mut out: Vec<[Point2; 2]> = Vec::new();
    for r in rulings {
        if out.last().is_none_or(|l| mid(l).distance(mid(r)) >= spacing) {
            out.push(*r);
        }
    }
    out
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
pub fn build_picture(pieces: &[StripPiece], profile: &Profile) -> Result<Sheet, SheetError> {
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
    build_ordered(pieces, &[], &wide, layout::Order::Input)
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
pub(super) const MAX_MARKS: u64 = 100_000;

/// Lay out the pieces for one profile. `facts` holds each piece's measured figures for its
/// plate data (index-aligned with `pieces`; empty outside a job).
pub fn build(pieces: &[StripPiece], facts: &[PartFacts], profile: &Profile) -> Result<Sheet, SheetError> {
    build_ordered(pieces, facts, profile, layout::Order::Tallest)
}

/// Which side each piece is for: when the whole design lies on one side of y = 0 and the
/// profile makes pairs, it is half of a symmetric whole and every piece is cut as a pair;
/// otherwise each piece's own extent in y says. The extents are those of the input points of
/// the piece's two curves (`facts`): the design, where the fitted curves and the surface
/// between them may overshoot a plane that a keel's offsets only reach. Outside a job, with
/// no facts, they are the piece's points on its curves.
fn sides(pieces: &[StripPiece], facts: &[PartFacts], pairs: bool) -> Vec<Side> {
    let spans: Vec<[f64; 2]> = pieces
        .iter()
        .enumerate()
        .map(|(i, p)| match facts.get(i) {
            Some(f) => f.y_range,
            None => p
                .mesh
                .positions
                .iter()
                .zip(&p.on_curve)
                .filter(|(_, c)| c.is_some())
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, (q, _)| {
                    [r[0].min(q.0.y), r[1].max(q.0.y)]
                }),
        })
        .collect();
    let whole = spans.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |r, s| {
        [r[0].min(s[0]), r[1].max(s[1])]
    });
    // on the plane to the precision of the numbers
    let tol = 1e-9 * whole[0].abs().max(whole[1].abs()).max(1.0);
    let side = |[lo, hi]: [f64; 2]| {
        if lo >= -tol {
            Side::Port
        } else if hi <= tol {
            Side::Starboard
        } else {
            Side::Centre
        }
    };
    let half = side(whole) != Side::Centre;
    spans
        .into_iter()
        .map(|s| if pairs && half { Side::Both } else { side(s) })
        .collect()
}

/// The texts a format writes on each part: a marked title (the id) and data lines, the data
/// lines `ratio` times the title's height.
struct Block {
    title: Option<String>,
    lines: Vec<String>,
    ratio: f64,
}

/// A line of a text block at cap height 1: its text, the left end of its baseline in the
/// block's frame, its height and whether it is stroked.
type Row = (String, Vec2, f64, bool);

/// A block's lines and its half extents with the margin.
type Shape = (Vec<Row>, Vec2);

/// How far a text block keeps from the outline, the grain line and the marks, in cap heights.
const TEXT_PAD: f64 = 0.25;

/// Lines of data text below a title, in cap heights of the title.
const DATA_RATIO: f64 = 0.4;

/// Share of its chord the grain line spans, centred on the chord.
const GRAIN_SHARE: f64 = 0.6;

impl Block {
    fn of(format: Format, part: &Part, sections: &[SectionLine], profile: &Profile) -> Block {
        match format {
            Format::DxfAstm => Block {
                title: None,
                lines: part.garment_text(),
                ratio: 1.0,
            },
            Format::DxfPlate => {
                let mut lines = part.plate_data();
                for (kind, key, axis, spacing) in [
                    (SectionKind::Station, "STATIONS", "x", profile.station_spacing_mm),
                    (SectionKind::Waterline, "WATERLINES", "z", profile.waterline_spacing_mm),
                ] {
                    let mut levels: Vec<f64> = sections.iter().filter(|l| l.kind == kind).map(|l| l.level).collect();
                    levels.dedup();
                    if !levels.is_empty() {
                        lines.push(format!("{key}: {}", super::part::levels(axis, &levels, spacing)));
                    }
                }
                Block {
                    title: Some(part.id.to_string()),
                    lines,
                    ratio: DATA_RATIO,
                }
            }
            Format::Svg | Format::Hpgl => Block {
                title: Some(part.id.to_string()),
                lines: Vec::new(),
                ratio: 1.0,
            },
        }
    }

    /// The lines at cap height 1 in the block's frame (x along the text, the block centred on
    /// the origin), as (text, left end of the baseline, height, stroked), with the data lines
    /// in `columns` columns under the title (filled down, then across); and the block's half
    /// extents with its margin.
    fn layout(&self, columns: usize) -> Shape {
        let mut rows = Vec::new();
        let r = self.ratio;
        let (mut top, mut width) = (0.0f64, 0.0f64);
        if let Some(t) = &self.title {
            let base = top - 1.0;
            rows.push((t.clone(), Vec2::new(0.0, base), 1.0, true));
            width = super::font::width(t, 1.0);
            top = base - descent(true) - if self.lines.is_empty() { 0.0 } else { 0.4 * r };
        }
        let per_column = self.lines.len().div_ceil(columns.max(1)).max(1);
        let gap = 2.0 * r;
        let (mut x, mut bottom) = (0.0f64, top);
        for column in self.lines.chunks(per_column) {
            let mut cursor = top;
            let mut w = 0.0f64;
            for l in column {
                let base = cursor - r;
                rows.push((l.clone(), Vec2::new(x, base), r, false));
                w = w.max(TEXT_ADVANCE * l.chars().count() as f64 * r);
                cursor = base - 2.0 * descent(false) * r;
            }
            bottom = bottom.min(cursor);
            width = width.max(x + w);
            x += w + gap;
        }
        let height = -bottom;
        let rows = rows
            .into_iter()
            .map(|(t, at, h, stroked)| (t, Vec2::new(at.x - width / 2.0, at.y + height / 2.0), h, stroked))
            .collect();
        (rows, Vec2::new(width / 2.0 + TEXT_PAD, height / 2.0 + TEXT_PAD))
    }
}

/// Most columns a part's data lines are set in: a slender part holds its text better in a
/// wide, low block.
const MAX_COLUMNS: usize = 3;

/// An angle folded so that text along it reads left to right or upwards: (−π/2, π/2].
fn readable(a: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut a = a.rem_euclid(pi);
    if a > pi / 2.0 + 1e-12 {
        a -= pi;
    }
    a
}

/// The grain line: the middle of the chord along the grain through the centre of the largest
/// square (turned with the grain) inside the outline; and that centre, the part's roomiest
/// point.
fn grain_line(outline: &[Point2], angle: f64, tolerance: f64) -> Option<([Point2; 2], Point2)> {
    let pole = label::largest_box(outline, &[], Vec2::ONE, angle, tolerance, f64::INFINITY, &[])?;
    let [a, b] = label::chord(outline, pole.centre, angle)?;
    let (m, d) = (Point2((a.0 + b.0) / 2.0), b - a);
    let k = GRAIN_SHARE / 2.0;
    Some(([m - k * d, m + k * d], pole.centre))
}

/// Place a part's text block: as large as fits inside the outline (its title up to the
/// profile's text height) and clear of `obstacles`, along the sheet's x or along the grain and
/// in one to [`MAX_COLUMNS`] columns, whichever holds the larger text; beside the part, with a
/// leader, when its smallest line would be lower than the profile's smallest text height.
#[allow(clippy::type_complexity)]
fn place_texts(
    d: &PieceDrawing,
    block: &Block,
    obstacles: &[[Point2; 2]],
    grain_angle: f64,
    pole: Point2,
    profile: &Profile,
) -> (Vec<TextLine>, [Point2; 4], Option<[Point2; 2]>, Option<f64>) {
    let (max_h, min_h) = (profile.text_height_mm, profile.min_text_height());
    let tolerance = 0.01 * min_h;
    let mut angles = vec![0.0];
    let along = readable(grain_angle);
    if along != 0.0 {
        angles.push(along);
    }
    // every direction and column count, the one that holds the largest text; the first to
    // reach the largest height (horizontal, one column, before the others) ends the search
    let columns = if block.lines.len() > 1 {
        MAX_COLUMNS.min(block.lines.len())
    } else {
        1
    };
    let shapes: Vec<Shape> = (1..=columns).map(|c| block.layout(c)).collect();
    let mut best: Option<(f64, &Shape, label::BoxFit)> = None;
    'search: for &a in &angles {
        for shape in &shapes {
            let Some(f) = label::largest_box(&d.outline, obstacles, shape.1, a, tolerance, max_h, &[pole]) else {
                continue;
            };
            if best.is_none_or(|(_, _, b)| f.scale.min(max_h) > b.scale.min(max_h)) {
                best = Some((a, shape, f));
            }
            if f.scale >= max_h {
                break 'search;
            }
        }
    }
    // the smallest line's height at scale 1: the data lines' under a title
    let smallest = if block.lines.is_empty() {
        1.0
    } else {
        block.ratio.min(1.0)
    };
    let fits = best.map_or(0.0, |(_, _, f)| f.scale * smallest);
    let (rows, half) = best.map_or_else(|| block.layout(1), |(_, shape, _)| shape.clone());
    let (angle, centre, h, leader, beside) = match best {
        Some((a, _, f)) if f.scale * smallest >= min_h => (a, f.centre, f.scale.min(max_h), None, None),
        _ => {
            // beside the part: right of its cut line's box, at the smallest height
            let (lo, hi) = bbox(&d.cut);
            let h = min_h / smallest;
            let centre = Point2::new(hi.x() + half.x * h, (lo.y() + hi.y()) / 2.0);
            (
                0.0,
                centre,
                h,
                Some([Point2::new(hi.x(), centre.y()), pole]),
                Some(fits),
            )
        }
    };
    let texts = rows
        .into_iter()
        .map(|(text, at, k, stroked)| TextLine {
            text,
            at: centre + rotate(at * h, angle),
            height: k * h,
            angle,
            stroked,
        })
        .collect();
    let corners = label::corners(centre, half * h, angle);
    (texts, corners, leader, beside)
}

fn bbox(p: &[Point2]) -> (Point2, Point2) {
    let far = Point2::new(f64::INFINITY, f64::INFINITY);
    p.iter()
        .fold((far, Point2(-far.0)), |(lo, hi), &q| (lo.min(q), hi.max(q)))
}

/// The level of a station or waterline beside its line, at the line's middle, as large as
/// fits inside the outline (up to half the profile's text height) and clear of the line and
/// of `avoid` (the text block's edges); none where even the smallest height does not fit.
fn section_label(l: &SectionLine, outline: &[Point2], avoid: &[[Point2; 2]], profile: &Profile) -> Option<TextLine> {
    let pts = &l.points;
    if pts.len() < 2 {
        return None;
    }
    let total: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
    let mut left = total / 2.0;
    let (mut mid, mut dir) = (pts[0], 0.0);
    for w in pts.windows(2) {
        let l = w[0].distance(w[1]);
        if l >= left && l > 0.0 {
            let d = w[1] - w[0];
            mid = w[0] + left / l * d;
            dir = d.y.atan2(d.x);
            break;
        }
        left -= l;
    }
    let text = match l.kind {
        SectionKind::Station => format!("X={}", super::part::mm(l.level)),
        SectionKind::Waterline => format!("Z={}", super::part::mm(l.level)),
    };
    let angle = readable(dir);
    let width = super::font::width(&text, 1.0);
    let half = Vec2::new(width / 2.0 + TEXT_PAD, 0.6 + TEXT_PAD);
    let h0 = 0.5 * profile.text_height_mm;
    let line: Vec<[Point2; 2]> = pts
        .windows(2)
        .map(|w| [w[0], w[1]])
        .chain(avoid.iter().copied())
        .collect();
    // above the line in the text's frame, then below
    [1.0, -1.0].into_iter().find_map(|side| {
        let centre = mid + rotate(Vec2::new(0.0, side * (half.y + 0.05) * h0), angle);
        let h = label::box_scale_at(outline, &line, half, angle, centre).min(h0);
        (h >= profile.min_text_height()).then(|| {
            // the glyph box (−0.2 to 1 cap heights) centred on the box's centre
            TextLine {
                text: text.clone(),
                at: centre + rotate(Vec2::new(-width / 2.0 * h, -0.4 * h), angle),
                height: h,
                angle,
                stroked: true,
            }
        })
    })
}

/// The stretches of `line` at least `gap` from the closed polygon `outline` (at its ends, where
/// it meets the edge, and wherever it runs along or near it), each with two points or more.
fn clear_of_edge(line: &[Point2], outline: &[Point2], gap: f64) -> Vec<Polyline> {
    let d = |p: Point2| distance_to_polygon(p, outline);
    // the point between `a` (clear) and `b` (not) where the distance is `gap`, by bisection
    let crossing = |a: Point2, b: Point2| {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..40 {
            let t = 0.5 * (lo + hi);
            if d(a + t * (b - a)) >= gap {
                lo = t;
            } else {
                hi = t;
            }
        }
        a + lo * (b - a)
    };
    let mut line = line.to_vec();
    line.dedup();
    let clear: Vec<bool> = line
        .iter()
        .map(|&p| {
            let at = d(p);
            at >= gap && at > 0.0
        })
        .collect();
    let mut out = Vec::new();
    let mut run: Polyline = Vec::new();
    for i in 0..line.len() {
        if clear[i] {
            if run.is_empty() && i > 0 {
                run.push(crossing(line[i], line[i - 1]));
            }
            run.push(line[i]);
        } else if !run.is_empty() {
            run.push(crossing(line[i - 1], line[i]));
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out.into_iter()
        .map(|mut r| {
            r.dedup();
            r
        })
        .filter(|r| r.len() >= 2)
        .collect()
}

/// Where a match mark meets the cut line: the mark's start on the outline moved back along its
/// direction, outward, to the first crossing of the cut line (the outline itself when there is
/// no seam allowance).
fn on_cut(mark: [Point2; 2], cut: &[Point2]) -> (Point2, Vec2) {
    let [p, q] = mark;
    let len = p.distance(q).max(f64::MIN_POSITIVE);
    let inward = (q - p) / len;
    let back = -inward;
    let (t_hit, _) = label::ray_distances(cut, p, back);
    let t = if t_hit.is_finite() { t_hit } else { 0.0 };
    (p + t * back, inward)
}

/// [`build`], with the layout's order of pieces chosen.
fn build_ordered(
    pieces: &[StripPiece],
    facts: &[PartFacts],
    profile: &Profile,
    order: layout::Order,
) -> Result<Sheet, SheetError> {
    let count = pieces.len();
    check_marks(pieces, profile)?;
    let sides = sides(pieces, facts, profile.pairs);
    let mut drawn = Vec::with_capacity(count);
    for (i, p) in pieces.iter().enumerate() {
        drawn.push(draw(p, i, count, sides[i], facts.get(i), profile)?);
    }
    let nest = order == layout::Order::Tallest && profile.nest.method == Method::Nest;
    let mut grains: Vec<f64> = drawn.iter().map(|d| layout::grain(&d.cut)).collect();
    let mut splits = Vec::new();
    if order == layout::Order::Tallest {
        (drawn, grains, splits) = split_to_fit(drawn, grains, profile, nest);
    }
    // lay out by the cut lines, then move everything onto the sheet
    let cuts: Vec<Polyline> = drawn.iter().map(|d| d.cut.clone()).collect();
    let mut warnings = Vec::new();
    let (placed, height) = if nest {
        let (placed, height, failed) = layout::nested(
            &cuts,
            &grains,
            profile.sheet_width_mm,
            profile.spacing_mm,
            &profile.nest,
        );
        if let Some(why) = failed {
            warnings.push(SheetWarning::Shelved {
                file: profile.file.clone(),
                why,
            });
        }
        (placed, height)
    } else {
        layout::layout(
            &cuts,
            profile.sheet_width_mm,
            profile.spacing_mm,
            profile.rotate_to_fit,
            order,
        )
    };
    let width = placed
        .iter()
        .map(|p| p.bbox[1].x() + profile.spacing_mm)
        .fold(profile.sheet_width_mm, f64::max);
    for (d, at) in drawn.iter_mut().zip(&placed) {
        dress(d, at, profile, &mut warnings);
    }
    Ok(Sheet {
        width,
        height,
        pieces: drawn,
        warnings,
        splits,
    })
}

/// Every piece that no allowed turn fits across the sheet split into parts that fit (see
/// `split`), with the grain of each part (its piece's) and the splits made.
fn split_to_fit(
    drawn: Vec<PieceDrawing>,
    grains: Vec<f64>,
    profile: &Profile,
    nest: bool,
) -> (Vec<PieceDrawing>, Vec<f64>, Vec<SplitPiece>) {
    let room = layout::room(profile.sheet_width_mm, profile.spacing_mm, nest);
    let depth = if profile.seam_allowance_mm > 0.0 {
        profile.mark_length_mm.min(profile.seam_allowance_mm)
    } else {
        profile.mark_length_mm
    };
    let (mut parts, mut part_grains, mut splits) = (Vec::new(), Vec::new(), Vec::new());
    for (d, g) in drawn.into_iter().zip(grains) {
        let cut = split::Cut {
            across: layout::across(&d.cut, g, nest.then_some(&profile.nest), profile.rotate_to_fit),
            room,
            allowance: profile.seam_allowance_mm,
            mark_spacing: profile.mark_spacing_mm,
            mark_depth: depth,
        };
        match split::split(&d, &cut) {
            Some((split_parts, made)) => {
                part_grains.extend(std::iter::repeat_n(g, split_parts.len()));
                parts.extend(split_parts);
                splits.push(made);
            }
            None => {
                parts.push(d);
                part_grains.push(g);
            }
        }
    }
    (parts, part_grains, splits)
}

/// Refuses a profile whose match marks would pass [`MAX_MARKS`] on these pieces: counted
/// before one is made, from the seams' length.
fn check_marks(pieces: &[StripPiece], profile: &Profile) -> Result<(), SheetError> {
    if profile.mark_spacing_mm > 0.0 {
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
    Ok(())
}

/// Piece `p` (the `i`-th of `count`) drawn for `profile`, not yet placed: its outline, cut
/// line, notches, station and waterline lines and rulings.
fn draw(
    p: &StripPiece,
    i: usize,
    count: usize,
    side: Side,
    facts: Option<&PartFacts>,
    profile: &Profile,
) -> Result<PieceDrawing, SheetError> {
    let outline = outline_of(p);
    let cut = offset_outward(&outline, profile.seam_allowance_mm);
    let crossings = if profile.seam_allowance_mm > 0.0 {
        self_crossings(&cut)
    } else {
        0
    };
    if crossings > 0 {
        return Err(SheetError::Allowance {
            id: p.id(),
            allowance_mm: profile.seam_allowance_mm,
            crossings,
        });
    }
    let k = p.strip as u32;
    let shared = [(i > 0).then_some(k), (i + 1 < count).then_some(k + 1)];
    // a notch starts on the cut line and reaches no deeper than the sew line
    let depth = if profile.seam_allowance_mm > 0.0 {
        profile.mark_length_mm.min(profile.seam_allowance_mm)
    } else {
        profile.mark_length_mm
    };
    let marks = if profile.mark_spacing_mm > 0.0 {
        shared
            .into_iter()
            .flatten()
            .flat_map(|c| p.match_marks(c, profile.mark_spacing_mm, profile.mark_length_mm))
            .map(|m| {
                let (at, inward) = on_cut(m, &cut);
                [at, at + depth * inward]
            })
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
            id: p.id(),
            key,
            source,
        })?;
        // marking lines stop short of the edge (and a plane through a seam marks none),
        // so that the marker never crosses the cut and each line lies inside its part
        for s in found {
            sections.extend(
                clear_of_edge(&s.points, &outline, profile.mark_gap_mm)
                    .into_iter()
                    .map(|points| SectionLine {
                        kind,
                        level: s.level,
                        points,
                    }),
            );
        }
    }
    Ok(PieceDrawing {
        part: Part {
            id: PartId::whole(p.id()),
            quantity: profile.quantity.saturating_mul(side.multiplicity()),
            side,
            facts: facts.cloned(),
        },
        strip: p.strip,
        outline,
        cut,
        marks,
        grain: [Point2::ORIGIN; 2],
        rulings: thin_rulings(&p.rulings, profile.ruling_spacing_mm),
        sections,
        texts: Vec::new(),
        text_box: [Point2::ORIGIN; 4],
        leader: None,
        section_labels: Vec::new(),
        placement: Placed {
            index: i,
            angle: 0.0,
            offset: Vec2::ZERO,
            bbox: [Point2::ORIGIN; 2],
            grain_angle: 0.0,
            fits: true,
        },
    })
}

/// The placed piece `d` (at `at`) dressed: its grain line, its text as large as fits clear
/// of the lines drawn on it, and its section labels; a text set beside the part is a
/// warning.
fn dress(d: &mut PieceDrawing, at: &Placed, profile: &Profile, warnings: &mut Vec<SheetWarning>) {
    place(d, at);
    // the roomiest point to a hundredth of the part's size (it only centres the grain line
    // and seeds the text's search)
    let (lo, hi) = bbox(&d.outline);
    let size = (hi.x() - lo.x()).min(hi.y() - lo.y());
    let (grain, pole) =
        grain_line(&d.outline, at.grain_angle, 0.01 * size).unwrap_or(([d.outline[0]; 2], d.outline[0]));
    d.grain = grain;
    let block = Block::of(profile.format, &d.part, &d.sections, profile);
    // clear of every line drawn on the part where that leaves room enough, else clear of
    // the grain line and notches only (text over a marked line stays legible, if less so),
    // else of the notches alone
    let required: Vec<[Point2; 2]> = std::iter::once(d.grain).chain(d.marks.iter().copied()).collect();
    let lines: Vec<[Point2; 2]> = required
        .iter()
        .copied()
        .chain(d.rulings.iter().copied())
        .chain(
            d.sections
                .iter()
                .flat_map(|l| l.points.windows(2).map(|w| [w[0], w[1]])),
        )
        .collect();
    let mut placed = place_texts(d, &block, &lines, at.grain_angle, pole, profile);
    if placed.3.is_some() && lines.len() > required.len() {
        placed = place_texts(d, &block, &required, at.grain_angle, pole, profile);
    }
    if placed.3.is_some() {
        // a slender part: the text may run over its grain line, as pattern makers write it
        placed = place_texts(d, &block, &d.marks, at.grain_angle, pole, profile);
    }
    let (texts, text_box, leader, beside) = placed;
    if let Some(fits_mm) = beside {
        warnings.push(SheetWarning::TextBeside {
            id: d.part.id,
            min_mm: profile.min_text_height(),
            fits_mm,
            file: profile.file.clone(),
        });
    }
    let around: Vec<[Point2; 2]> = (0..4).map(|k| [text_box[k], text_box[(k + 1) % 4]]).collect();
    d.section_labels = d
        .sections
        .iter()
        .filter_map(|l| section_label(l, &d.outline, &around, profile))
        .collect();
    (d.texts, d.text_box, d.leader) = (texts, text_box, leader);
}

impl PieceDrawing {
    /// The part's id.
    pub fn id(&self) -> PartId {
        self.part.id
    }

    /// The strokes of every stroked text on the part: its marked id and the levels of its
    /// marked lines.
    pub fn strokes(&self) -> Vec<Polyline> {
        self.texts
            .iter()
            .chain(&self.section_labels)
            .filter(|t| t.stroked)
            .flat_map(TextLine::strokes)
            .collect()
    }

    /// The texts written as text entities (the data lines).
    pub fn entity_texts(&self) -> impl Iterator<Item = &TextLine> {
        self.texts.iter().filter(|t| !t.stroked)
    }
}

fn place(d: &mut PieceDrawing, at: &Placed) {
    d.placement = at.clone();
    let m = |v: &mut Point2| *v = at.map(*v);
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
    use super::super::polygon::perimeter;
    use super::*;

    #[test]
    fn offsetting_a_square_adds_the_allowance_all_round() {
        let sq = [[0.0, 0.0], [100.0, 0.0], [100.0, 50.0], [0.0, 50.0]].map(Point2::from);
        let o = offset_outward(&sq, 10.0);
        // 90° corners: mitre length d√2 < 2d, so a mitre
        assert_eq!(o.len(), 4);
        assert!((signed_area(&o) - 120.0 * 70.0).abs() < 1e-9);
        assert_eq!(self_crossings(&o), 0);
    }

    #[test]
    fn offsetting_a_circle_grows_its_radius() {
        let n = 400;
        let circle: Vec<Point2> = (0..n)
            .map(|i| {
                let t = i as f64 / n as f64 * std::f64::consts::TAU;
                Point2::new(50.0 * t.cos(), 50.0 * t.sin())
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
        let spike = [[0.0, 0.0], [100.0, 0.0], [0.0, 5.0]].map(Point2::from);
        let o = offset_outward(&spike, 2.0);
        assert!(o.iter().all(|p| p.x() < 104.0), "the 3° tip is bevelled: {o:?}");
        assert!(o.iter().any(|p| p.x() > 100.0));
        assert_eq!(self_crossings(&o), 0);
    }

    #[test]
    fn a_concave_stretch_of_short_edges_offsets_to_a_simple_outline() {
        // a 200 × 30 band whose lower side dents upward in a 6-wide, 8-deep notch drawn with
        // 0.5-long edges, offset by 10: vertex mitres would cross there; the outline must not
        let mut p: Vec<Point2> = Vec::new();
        for i in 0..=400 {
            let x = i as f64 * 0.5;
            let dent = if (97.0..=103.0).contains(&x) {
                8.0 * (1.0 - ((x - 100.0) / 3.0).powi(2))
            } else {
                0.0
            };
            p.push(Point2::new(x, dent));
        }
        p.push(Point2::new(200.0, 30.0));
        p.push(Point2::new(0.0, 30.0));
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
        let r: Vec<[Point2; 2]> = (0..100)
            .map(|i| [Point2::new(i as f64, 0.0), Point2::new(i as f64, 10.0)])
            .collect();
        let t = thin_rulings(&r, 10.0);
        assert_eq!(t.len(), 10);
        assert!(thin_rulings(&r, 0.0).is_empty());
    }
}
