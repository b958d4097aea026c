//! DXF cutting files, written as R12 (AC1009) text directly rather than through the dxf crate,
//! whose R12 output carries code-100 subclass markers and zero handles that strict readers
//! reject, and drops LWPOLYLINE silently (../shared/research/formats-and-service.md §2).
//! Two layouts:
//!
//! - [`write_astm`]: ASTM D6673 / AAMA for apparel CAD, "Gerber-safe": empty HEADER, no
//!   TABLES, one BLOCK per piece plus an INSERT, 7-bit ASCII, POLYLINE/VERTEX/SEQEND. Layers:
//!   1 cut line and piece text, 2 turn points and 3 curve points (a POINT at every point of
//!   the cut line), 4 notches, 7 grain line, 8 internal lines (rulings when the profile asks,
//!   leaders), 14 sew line. A notch is a LINE that starts on the cut line and runs into the
//!   piece as deep as the notch (within the seam allowance), the form Gerber and Lectra
//!   writers use: it carries position, direction and depth in the geometry itself, where the
//!   ASTM POINT-with-angle form leaves the depth to each reader's notch table.
//! - [`write_plate`]: flat entities in millimetres for shipyard plate cutting and marking,
//!   layers CUT, MARK, BEND, PARTDATA; the marked plate id is stroked geometry (machines mark
//!   lines, not fonts), PARTDATA holds `KEY: VALUE` text for people.
//!
//! Numbers have 6 fixed decimals, lines end in CRLF, so the files are byte-stable.

use std::io::{self, Write};

use super::sheet::Sheet;
use crate::geom::Point2;

/// Group-code/value pairs.
struct Groups<W: Write> {
    w: W,
    /// Scratch for formatting numbers (one allocation per file, not per value).
    buf: String,
}

/// `s` in printable 7-bit ASCII: any other character becomes `_`.
fn ascii(s: &str) -> std::borrow::Cow<'_, str> {
    if s.bytes().all(|b| b.is_ascii_graphic() || b == b' ') {
        return s.into();
    }
    s.chars()
        .map(|c| if c.is_ascii_graphic() || c == ' ' { c } else { '_' })
        .collect::<String>()
        .into()
}

/// The longest string value of a DXF R12 group, bytes.
const R12_STRING_MAX: usize = 255;

/// `s` as the value of a TEXT entity that every reader shows as written: printable ASCII
/// ([`ascii`]), AutoCAD's control codes defused (`%%u`, `%%d`, … and `^J`, `^I`, … would
/// underline, turn into symbols or break the line), and cut to R12's 255 characters.
fn plain_text(s: &str) -> String {
    let mut t = ascii(s).replace('^', "_");
    while t.contains("%%") {
        t = t.replace("%%", "%_");
    }
    t.truncate(R12_STRING_MAX);
    t
}

impl<W: Write> Groups<W> {
    fn new(w: W) -> Self {
        Groups { w, buf: String::new() }
    }
    fn pair(&mut self, code: u16, value: &str) -> io::Result<()> {
        write!(self.w, "{code:>3}\r\n{}\r\n", ascii(value))
    }
    /// A real with 6 decimals; a value that rounds to zero is written `0.000000` (no `-0`).
    fn real(&mut self, code: u16, v: f64) -> io::Result<()> {
        use std::fmt::Write as _;
        self.buf.clear();
        let _ = write!(self.buf, "{v:.6}");
        let zero = self.buf.trim_start_matches('-').bytes().all(|b| b == b'0' || b == b'.');
        let s = if zero { "0.000000" } else { self.buf.as_str() };
        write!(self.w, "{code:>3}\r\n{s}\r\n")
    }
    fn int(&mut self, code: u16, v: i64) -> io::Result<()> {
        write!(self.w, "{code:>3}\r\n{v:>6}\r\n")
    }
    fn point(&mut self, base: u16, p: Point2) -> io::Result<()> {
        self.real(base, p.x())?;
        self.real(base + 10, p.y())?;
        self.real(base + 20, 0.0)
    }
    fn section(&mut self, name: &str) -> io::Result<()> {
        self.pair(0, "SECTION")?;
        self.pair(2, name)
    }
    fn end_section(&mut self) -> io::Result<()> {
        self.pair(0, "ENDSEC")
    }
    /// POLYLINE + VERTEX… + SEQEND, every part on `layer`.
    fn polyline(&mut self, layer: &str, pts: &[Point2], closed: bool) -> io::Result<()> {
        self.pair(0, "POLYLINE")?;
        self.pair(8, layer)?;
        self.int(66, 1)?;
        self.point(10, Point2::ORIGIN)?;
        self.int(70, if closed { 1 } else { 0 })?;
        for &p in pts {
            self.pair(0, "VERTEX")?;
            self.pair(8, layer)?;
            self.point(10, p)?;
        }
        self.pair(0, "SEQEND")?;
        self.pair(8, layer)
    }
    fn point_entity(&mut self, layer: &str, p: Point2) -> io::Result<()> {
        self.pair(0, "POINT")?;
        self.pair(8, layer)?;
        self.point(10, p)
    }
    fn line(&mut self, layer: &str, s: [Point2; 2]) -> io::Result<()> {
        self.pair(0, "LINE")?;
        self.pair(8, layer)?;
        self.point(10, s[0])?;
        self.point(11, s[1])
    }
    /// TEXT at `at`, `height` high, turned `angle` radians (group 50, in degrees, when not 0).
    fn text(&mut self, layer: &str, at: Point2, height: f64, angle: f64, value: &str) -> io::Result<()> {
        self.pair(0, "TEXT")?;
        self.pair(8, layer)?;
        self.point(10, at)?;
        self.real(40, height)?;
        self.pair(1, &plain_text(value))?;
        if angle != 0.0 {
            self.real(50, angle.to_degrees())?;
        }
        Ok(())
    }
    fn eof(&mut self) -> io::Result<()> {
        self.pair(0, "EOF")
    }
}

/// What the garment file says about the job.
#[derive(Clone, Debug)]
pub(super) struct Style {
    /// `Style Name:` (the job).
    pub name: String,
    /// The tool, for `Author:`.
    pub author: String,
    /// `Creation Date:` and `Creation Time:`, given by the caller (the core reads no clock):
    /// `dd-mm-yyyy` and `hh:mm:ss`.
    pub created: Option<(String, String)>,
}

/// A point of the cut line where it turns by more than this (radians) is a turn point (layer
/// 2); the others are curve points (layer 3). A cut line is a polygon through points of a
/// smooth curve except at the corners where seams meet ends, and an offset's mitres and
/// bevels: at the sampling the flattening uses, the smooth stretches turn by a few degrees
/// per point, the corners by tens.
pub(super) const TURN_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// How far the closed polygon turns at each of its points, radians.
fn turning(p: &[Point2]) -> Vec<f64> {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b, c) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
            let (u, v) = (b - a, c - b);
            u.perp_dot(v).atan2(u.dot(v)).abs()
        })
        .collect()
}

/// Block name of a piece: `[A-Z0-9_]`, at most 20 characters (Gerber's limit).
fn block_name(id: &str) -> String {
    let mut s: String = id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    s.truncate(20);
    s
}

/// Garment DXF (ASTM D6673 / AAMA, Gerber-safe R12).
pub(super) fn write_astm(w: impl Write, sheet: &Sheet, style: &Style) -> io::Result<()> {
    let mut g = Groups::new(w);
    g.section("HEADER")?;
    g.end_section()?;
    g.section("BLOCKS")?;
    for p in &sheet.pieces {
        let name = block_name(&p.id().to_string());
        g.pair(0, "BLOCK")?;
        g.pair(8, "1")?;
        g.pair(2, &name)?;
        g.int(70, 0)?;
        g.point(10, Point2::ORIGIN)?;
        g.pair(3, &name)?;
        let sewn = p.cut != p.outline;
        g.polyline("1", &p.cut, true)?;
        if sewn {
            g.polyline("14", &p.outline, true)?;
        }
        for (&q, &turn) in p.cut.iter().zip(&turning(&p.cut)) {
            g.point_entity(if turn > TURN_ANGLE { "2" } else { "3" }, q)?;
        }
        for m in &p.marks {
            g.line("4", *m)?;
        }
        g.line("7", p.grain)?;
        for r in &p.rulings {
            g.line("8", *r)?;
        }
        for l in &p.sections {
            g.polyline("8", &l.points, false)?;
        }
        for t in p.entity_texts() {
            g.text("1", t.at, t.height, t.angle, &t.text)?;
        }
        if let Some(l) = p.leader {
            g.line("8", l)?;
        }
        g.pair(0, "ENDBLK")?;
        g.pair(8, "1")?;
    }
    g.end_section()?;
    g.section("ENTITIES")?;
    let top = sheet.height + 10.0;
    let mut lines = vec![format!("Style Name: {}", style.name)];
    if let Some((date, time)) = &style.created {
        lines.push(format!("Creation Date: {date}"));
        lines.push(format!("Creation Time: {time}"));
    }
    lines.extend([
        format!("Author: {}", style.author),
        "Sample Size: 1".to_string(),
        "Grade Rule Table: ".to_string(),
        "Units: METRIC".to_string(),
        "ASTM/D13 Proposal 1 Version: D6673-10".to_string(),
    ]);
    for (i, t) in lines.iter().enumerate() {
        g.text(
            "1",
            Point2::new(10.0, top + 8.0 * (lines.len() - i) as f64),
            5.0,
            0.0,
            t,
        )?;
    }
    for p in &sheet.pieces {
        g.pair(0, "INSERT")?;
        g.pair(8, "1")?;
        g.pair(2, &block_name(&p.id().to_string()))?;
        g.point(10, Point2::ORIGIN)?;
    }
    g.end_section()?;
    g.eof()
}

const PLATE_LAYERS: [(&str, i64); 4] = [("CUT", 1), ("MARK", 3), ("BEND", 5), ("PARTDATA", 7)];

/// Shipyard plate DXF (R12, flat entities, mm).
pub(super) fn write_plate(w: impl Write, sheet: &Sheet) -> io::Result<()> {
    let mut g = Groups::new(w);
    let (lo, hi) = (Point2::ORIGIN, Point2::new(sheet.width, sheet.height));
    g.section("HEADER")?;
    g.pair(9, "$ACADVER")?;
    g.pair(1, "AC1009")?;
    g.pair(9, "$INSBASE")?;
    g.point(10, lo)?;
    for (var, p) in [("$EXTMIN", lo), ("$EXTMAX", hi), ("$LIMMIN", lo), ("$LIMMAX", hi)] {
        g.pair(9, var)?;
        g.real(10, p.x())?;
        g.real(20, p.y())?;
        if var.starts_with("$EXT") {
            g.real(30, 0.0)?;
        }
    }
    g.pair(9, "$INSUNITS")?;
    g.int(70, 4)?;
    g.end_section()?;
    g.section("TABLES")?;
    g.pair(0, "TABLE")?;
    g.pair(2, "LTYPE")?;
    g.int(70, 1)?;
    g.pair(0, "LTYPE")?;
    g.pair(2, "CONTINUOUS")?;
    g.int(70, 0)?;
    g.pair(3, "Solid line")?;
    g.int(72, 65)?;
    g.int(73, 0)?;
    g.real(40, 0.0)?;
    g.pair(0, "ENDTAB")?;
    g.pair(0, "TABLE")?;
    g.pair(2, "LAYER")?;
    g.int(70, PLATE_LAYERS.len() as i64 + 1)?;
    for (name, color) in [("0", 7)].into_iter().chain(PLATE_LAYERS) {
        g.pair(0, "LAYER")?;
        g.pair(2, name)?;
        g.int(70, 0)?;
        g.int(62, color)?;
        g.pair(6, "CONTINUOUS")?;
    }
    g.pair(0, "ENDTAB")?;
    g.end_section()?;
    g.section("ENTITIES")?;
    for p in &sheet.pieces {
        for r in &p.rulings {
            g.line("BEND", *r)?;
        }
        for m in &p.marks {
            g.line("MARK", *m)?;
        }
        for s in &p.strokes() {
            g.polyline("MARK", s, false)?;
        }
        g.line("MARK", p.grain)?;
        for l in &p.sections {
            g.polyline("MARK", &l.points, false)?;
        }
        for t in p.entity_texts() {
            g.text("PARTDATA", t.at, t.height, t.angle, &t.text)?;
        }
        if let Some(l) = p.leader {
            g.line("PARTDATA", l)?;
        }
        g.polyline("CUT", &p.cut, true)?;
    }
    g.end_section()?;
    g.eof()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_values_are_plain_and_fit_r12() {
        assert_eq!(plain_text("hull%%u^Jx"), "hull%_u_Jx");
        assert_eq!(plain_text("%%%"), "%_%");
        assert_eq!(plain_text("ж"), "_");
        assert_eq!(plain_text(&"a".repeat(2015)).len(), 255);
    }

    #[test]
    fn values_are_ascii_and_numbers_fixed() {
        assert_eq!(ascii("Piece Name: Ärmel-1"), "Piece Name: _rmel-1");
        let mut g = Groups::new(Vec::new());
        for v in [-0.0000001, 12.5, -3.25] {
            g.real(10, v).unwrap();
        }
        assert_eq!(
            String::from_utf8(g.w).unwrap(),
            " 10\r\n0.000000\r\n 10\r\n12.500000\r\n 10\r\n-3.250000\r\n"
        );
        assert_eq!(block_name("piece-12 long name that goes on"), "PIECE_12_LONG_NAME_T");
    }
}
