//! What a cutting file draws of one part, before and after the layout places it: its outline,
//! cut line, marks, rulings, section lines and text, in millimetres.

use super::layout::Placed;
use super::part::Part;
use crate::geom::{Point2, Vec2};

/// A polyline in sheet millimetres.
pub(crate) type Polyline = Vec<Point2>;

/// One piece on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceDrawing {
    /// The part's id, quantity and side.
    pub part: Part,
    /// Strip K (between curves K and K + 1).
    pub strip: usize,
    /// The piece's 2D mesh boundary, closed implicitly, counter-clockwise: the sew line when
    /// there is a seam allowance, the cut line otherwise.
    pub outline: Polyline,
    /// The cut line: `outline` offset outward by the seam allowance (equal to it when 0).
    pub cut: Polyline,
    /// Match marks (notches) along the seams shared with neighbouring pieces: each starts on
    /// the cut line and runs into the piece, no deeper than the seam allowance when there is
    /// one.
    pub marks: Vec<[Point2; 2]>,
    /// The grain / long-axis direction line, inside the piece.
    pub grain: [Point2; 2],
    /// Rulings (bending or roll lines), thinned to the profile's spacing.
    pub rulings: Vec<[Point2; 2]>,
    /// Station and waterline lines (where the surface crosses the profile's planes), stations
    /// first, each by ascending level.
    pub sections: Vec<SectionLine>,
    /// The part's text, as its format writes it: the marked id and the data lines, inside
    /// the outline and clear of the grain line and marks (see [`Sheet::warnings`](super::Sheet::warnings) for a part
    /// too small for it).
    pub texts: Vec<TextLine>,
    /// The rectangle the texts were fitted in (with its margin), counter-clockwise.
    pub text_box: [Point2; 4],
    /// From the texts to the part, when they stand beside it.
    pub leader: Option<[Point2; 2]>,
    /// The level of each station and waterline, written beside its line (where it fits).
    pub section_labels: Vec<TextLine>,
    /// How the piece's own plane maps onto the sheet.
    pub placement: Placed,
}

/// A line of text on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct TextLine {
    /// What it says.
    pub text: String,
    /// The left end of its baseline.
    pub at: Point2,
    /// Cap height, mm.
    pub height: f64,
    /// The direction it runs, radians from the sheet's x (reading left to right or upwards).
    pub angle: f64,
    /// Drawn as strokes of the built-in single-stroke font (machines mark and engrave
    /// geometry), rather than written as a text entity for the reader's own font.
    pub stroked: bool,
}

/// The width of a text entity's character in the reader's font, in cap heights: a bound over
/// the fonts readers substitute for R12's STANDARD style (txt, simplex, Arial), whose widest
/// capitals advance less than one cap height, so a box sized with it holds the text in any.
pub const TEXT_ADVANCE: f64 = 1.0;

/// How far below the baseline a line's glyphs may reach, in cap heights: the stroked font's
/// descenders reach 1/6, a reader's font's about 0.3.
pub(super) fn descent(stroked: bool) -> f64 {
    if stroked { 0.2 } else { 0.3 }
}

impl TextLine {
    /// The line's width on the sheet, mm.
    pub fn width(&self) -> f64 {
        if self.stroked {
            super::font::width(&self.text, self.height)
        } else {
            TEXT_ADVANCE * self.text.chars().count() as f64 * self.height
        }
    }

    /// The rectangle its glyphs lie in, from the descenders to the cap height,
    /// counter-clockwise.
    pub fn corners(&self) -> [Point2; 4] {
        let (w, lo, hi) = (self.width(), -descent(self.stroked) * self.height, self.height);
        [
            Vec2::new(0.0, lo),
            Vec2::new(w, lo),
            Vec2::new(w, hi),
            Vec2::new(0.0, hi),
        ]
        .map(|v| self.at + rotate(v, self.angle))
    }

    /// The stroked font's polylines of the line (for a stroked line).
    pub fn strokes(&self) -> Vec<Polyline> {
        let mut strokes = super::font::strokes(&self.text, self.at, self.height, super::font::Anchor::Start);
        if self.angle != 0.0 {
            let o = self.at;
            for p in strokes.iter_mut().flatten() {
                *p = o + rotate(*p - o, self.angle);
            }
        }
        strokes
    }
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

/// `v` turned by `a` radians.
pub(super) fn rotate(v: Vec2, a: f64) -> Vec2 {
    let (c, s) = (a.cos(), a.sin());
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}
