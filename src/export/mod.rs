//! Stage 5: writers. Every writer takes values and an `impl Write`; numbers are written with
//! fixed decimals so that outputs are byte-stable.

pub mod layout;
pub mod obj;
pub mod svg;

/// Options of the cutting files.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ExportOptions {
    /// Sheet width, mm: pieces are laid out in shelves of this width.
    pub sheet_width_mm: f64,
    /// Space between pieces and around the sheet, mm.
    pub spacing_mm: f64,
    /// Arc length between match marks along shared seams, mm (0: none).
    pub mark_spacing_mm: f64,
    /// Length of a match mark, mm.
    pub mark_length_mm: f64,
    /// Colours and strokes of the SVG.
    pub svg: svg::SvgStyle,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            sheet_width_mm: 1200.0,
            spacing_mm: 10.0,
            mark_spacing_mm: 100.0,
            mark_length_mm: 5.0,
            svg: svg::SvgStyle::default(),
        }
    }
}
