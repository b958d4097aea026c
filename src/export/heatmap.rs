//! strain.png: a heat map of each piece's signed strain, drawn with tiny-skia. Each triangle
//! is filled with the principal strain of larger magnitude (σ − 1 of its flattening's Jacobian,
//! see `flatten::metrics`), on a diverging ramp: compression blue, none white, stretch red,
//! symmetric about 0 and scaled to the job: its ends are a round number at or above the
//! strain that [`SCALE_QUANTILE`] of the pieces' area stays within, so that a few faces at a
//! fold do not wash the rest out (they are drawn at the ramp's ends, and the legend says so).
//! The pieces are in strip order, with a length scale bar under the legend. Outlines, ids and
//! the legend's text are stroked with the single-stroke font (tiny-skia draws no text).

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use super::font::{self, Anchor};
use super::sheet::Sheet;
use crate::flatten::StripPiece;
use crate::geom::Point2;

/// Largest image sides, pixels (a 1200-pixel-wide map shows every triangle of a piece on a
/// screen or an A4 print; each doubling of the side costs 4× the drawing and PNG time).
const MAX_WIDTH_PX: f64 = 1200.0;
const MAX_HEIGHT_PX: f64 = 1800.0;
/// Space around the drawing and height of the legend band, pixels.
const MARGIN_PX: f64 = 20.0;
const LEGEND_PX: f64 = 150.0;
/// Narrowest image, pixels: room for the legend's title, ramp and scale bar.
const MIN_WIDTH_PX: f64 = 420.0;
/// Cap height of the legend's text, pixels.
const LEGEND_TEXT_PX: f64 = 11.0;

/// Share of the pieces' flat area whose strain the ramp spans without saturating.
pub const SCALE_QUANTILE: f64 = 0.99;

/// ColorBrewer RdBu (5 classes), from −1 (blue) to +1 (red).
const RAMP: [(f64, [u8; 3]); 5] = [
    (-1.0, [33, 102, 172]),
    (-0.5, [103, 169, 207]),
    (0.0, [247, 247, 247]),
    (0.5, [239, 138, 98]),
    (1.0, [178, 24, 43]),
];

/// The ramp's colour at `t` ∈ [−1, 1] (clamped).
pub(super) fn ramp(t: f64) -> [u8; 3] {
    let t = if t.is_finite() { t.clamp(-1.0, 1.0) } else { 0.0 };
    let i = RAMP.iter().rposition(|(x, _)| *x <= t).unwrap_or(0).min(RAMP.len() - 2);
    let ((x0, c0), (x1, c1)) = (RAMP[i], RAMP[i + 1]);
    let f = (t - x0) / (x1 - x0);
    std::array::from_fn(|k| (c0[k] as f64 + f * (c1[k] as f64 - c0[k] as f64)).round() as u8)
}

/// The smallest of 1, 2, 2.5, 5 × 10ⁿ at or above `v` (the legend's end value).
pub(super) fn nice_ceiling(v: f64) -> f64 {
    let v = v.max(1e-9);
    let e = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&c| c >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * e)
}

/// Signed strain of each face: the principal strain of larger magnitude.
pub(super) fn face_strain(p: &StripPiece) -> Vec<f64> {
    p.flat
        .distortion
        .principal
        .iter()
        .map(|&[a, b]| if a.abs() >= b.abs() { a } else { b })
        .collect()
}

/// The ramp's end for a job: [`nice_ceiling`] of the magnitude that `SCALE_QUANTILE` of the
/// faces' area (weights) stays within.
pub(super) fn scale_end(strains: &[f64], weights: &[f64]) -> f64 {
    let mut by: Vec<(f64, f64)> = strains.iter().map(|s| s.abs()).zip(weights.iter().copied()).collect();
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = by.iter().map(|(_, w)| w.max(0.0)).sum();
    let mut seen = 0.0;
    let mut at = by.last().map_or(0.0, |b| b.0);
    for (s, w) in &by {
        seen += w.max(0.0);
        if seen >= SCALE_QUANTILE * total {
            at = *s;
            break;
        }
    }
    nice_ceiling(at)
}

/// The round length at or below a quarter of `width_mm` for the scale bar, mm, and its label.
fn scale_bar(width_mm: f64) -> (f64, String) {
    let target = (width_mm / 4.0).max(1e-9);
    let e = 10f64.powf(target.log10().floor());
    let l = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&l| l <= target)
        .unwrap_or(e);
    let label = if l >= 1000.0 {
        format!("{} M", super::part::mm(l / 1000.0))
    } else {
        format!("{} MM", super::part::mm(l))
    };
    (l, label)
}

/// Format a strain as a percentage for the legend: 3 significant digits, signed.
fn percent(v: f64) -> String {
    let p = v * 100.0;
    if p == 0.0 {
        return "0%".into();
    }
    let decimals = (2 - p.abs().log10().floor() as i32).clamp(0, 8) as usize;
    let s = format!("{p:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if p > 0.0 { format!("+{s}%") } else { format!("{s}%") }
}

/// PNG of an opaque pixmap as 8-bit RGB with fast compression (the map is mostly flat colour,
/// so this costs little size and most of the time of the default settings).
fn encode_rgb(pm: &Pixmap) -> Result<Vec<u8>, png::EncodingError> {
    let rgb: Vec<u8> = pm
        .pixels()
        .iter()
        .flat_map(|p| [p.red(), p.green(), p.blue()])
        .collect();
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, pm.width(), pm.height());
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    enc.write_header()?.write_image_data(&rgb)?;
    Ok(out)
}

/// The heat map could not be drawn.
#[derive(Debug, thiserror::Error)]
pub(super) enum HeatmapError {
    /// The picture's size is not one tiny-skia can allocate.
    #[error("cannot make a {width:.0} × {height:.0} pixel image")]
    Size {
        /// Pixels across.
        width: f64,
        /// Pixels down.
        height: f64,
    },
    /// Encoding the PNG failed.
    #[error(transparent)]
    Png(#[from] png::EncodingError),
}

/// A polyline stroked in black, `width` pixels wide.
fn line(pm: &mut Pixmap, pts: &[(f32, f32)], closed: bool, width: f32) {
    let mut pb = PathBuilder::new();
    for (j, &(x, y)) in pts.iter().enumerate() {
        if j == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
    }
    if closed {
        pb.close();
    }
    if let Some(path) = pb.finish() {
        let mut ink = Paint::default();
        ink.set_color_rgba8(0, 0, 0, 255);
        let st = Stroke {
            width,
            ..Stroke::default()
        };
        pm.stroke_path(&path, &ink, &st, Transform::identity(), None);
    }
}

/// Text in pixel space (y down): the font's y-up strokes, flipped.
fn text(pm: &mut Pixmap, s: &str, at: (f64, f64), h: f64, anchor: Anchor) {
    for st in font::strokes(s, Point2::new(at.0, -at.1), h, anchor) {
        let pts: Vec<(f32, f32)> = st.iter().map(|p| (p.x() as f32, -p.y() as f32)).collect();
        line(pm, &pts, false, (h / 9.0).max(1.0) as f32);
    }
}

/// The legend below the map (whose bottom is at `top`), each part within `room` pixels: the
/// title, the colour bar from −`end` to `end` with as many labelled ticks (5 or 3) as fit
/// apart (the ends marked `<`/`>` when `saturated`), and a length scale bar at `k` pixels
/// per millimetre.
fn legend(pm: &mut Pixmap, top: f64, room: f64, k: f64, end: f64, saturated: bool) {
    let mut fill = Paint {
        anti_alias: false,
        ..Paint::default()
    };
    let mut y = top + 20.0;
    let title = ["SIGNED STRAIN", "BLUE COMPRESSION, RED STRETCH"];
    let joined = title.join(": ");
    if font::width(&joined, LEGEND_TEXT_PX) <= room {
        text(pm, &joined, (MARGIN_PX, y), LEGEND_TEXT_PX, Anchor::Start);
    } else {
        for t in title {
            text(pm, t, (MARGIN_PX, y), LEGEND_TEXT_PX, Anchor::Start);
            y += 1.8 * LEGEND_TEXT_PX;
        }
        y -= 1.8 * LEGEND_TEXT_PX;
    }
    let (bar_x, bar_w) = (MARGIN_PX + 30.0, (room - 60.0).min(600.0));
    let bar_y = y + 12.0;
    let steps = 200;
    for i in 0..steps {
        let t = -1.0 + 2.0 * (i as f64 + 0.5) / steps as f64;
        let [r, g, b] = ramp(t);
        fill.set_color_rgba8(r, g, b, 255);
        let x0 = bar_x + bar_w * i as f64 / steps as f64;
        if let Some(rect) = Rect::from_xywh(x0 as f32, bar_y as f32, (bar_w / steps as f64 + 1.0) as f32, 18.0) {
            pm.fill_rect(rect, &fill, Transform::identity(), None);
        }
    }
    let label = |v: f64| {
        let p = percent(v);
        if saturated && v.abs() >= end {
            format!("{}{p}", if v < 0.0 { "<" } else { ">" })
        } else {
            p
        }
    };
    let widest = [-end, end]
        .map(|v| font::width(&label(v), LEGEND_TEXT_PX))
        .into_iter()
        .fold(0.0, f64::max);
    let ticks = if bar_w / 4.0 >= widest + LEGEND_TEXT_PX { 5 } else { 3 };
    for i in 0..ticks {
        let f = i as f64 / (ticks - 1) as f64;
        let x = bar_x + bar_w * f;
        line(
            pm,
            &[(x as f32, (bar_y + 18.0) as f32), (x as f32, (bar_y + 24.0) as f32)],
            false,
            1.0,
        );
        text(
            pm,
            &label(end * (2.0 * f - 1.0)),
            (x, bar_y + 40.0),
            LEGEND_TEXT_PX,
            Anchor::Middle,
        );
    }
    let (length, what) = scale_bar(room / k);
    let (sx, sy, sw) = (bar_x, bar_y + 66.0, length * k);
    for seg in [
        [(sx, sy), (sx + sw, sy)],
        [(sx, sy - 5.0), (sx, sy + 5.0)],
        [(sx + sw, sy - 5.0), (sx + sw, sy + 5.0)],
    ] {
        line(pm, &seg.map(|(x, y)| (x as f32, y as f32)), false, 1.5);
    }
    text(
        pm,
        &what,
        (sx + sw + 10.0, sy + LEGEND_TEXT_PX / 2.0),
        LEGEND_TEXT_PX,
        Anchor::Start,
    );
}

/// Render the heat map of `pieces` laid out as `sheet` (which must come from the same pieces).
/// Returns the PNG bytes and the ramp's end value (the strain drawn full red or blue).
pub(super) fn render(pieces: &[StripPiece], sheet: &Sheet) -> Result<(Vec<u8>, f64), HeatmapError> {
    let strains: Vec<Vec<f64>> = pieces.iter().map(face_strain).collect();
    let areas: Vec<f64> = pieces
        .iter()
        .flat_map(|p| {
            p.mesh
                .faces
                .iter()
                .map(|t| crate::flatten::signed_area_2d(&p.flat.uv, t).abs())
        })
        .collect();
    let all: Vec<f64> = strains.iter().flatten().copied().collect();
    let end = scale_end(&all, &areas);
    let saturated = all.iter().any(|s| s.abs() > end);
    let k = (MAX_WIDTH_PX - 2.0 * MARGIN_PX) / sheet.width;
    let k = k
        .min((MAX_HEIGHT_PX - 2.0 * MARGIN_PX - LEGEND_PX) / sheet.height)
        .min(4.0);
    let map_h = sheet.height * k;
    let w_px = (sheet.width * k + 2.0 * MARGIN_PX).max(MIN_WIDTH_PX).ceil();
    let h_px = map_h + 2.0 * MARGIN_PX + LEGEND_PX;
    let mut pm = Pixmap::new(w_px as u32, h_px.ceil() as u32).ok_or(HeatmapError::Size {
        width: w_px,
        height: h_px,
    })?;
    pm.fill(Color::WHITE);
    let px = |p: Point2| ((MARGIN_PX + k * p.x()) as f32, (MARGIN_PX + map_h - k * p.y()) as f32);
    let mut fill = Paint {
        anti_alias: false,
        ..Paint::default()
    };
    // the faces of one colour are filled as one path (the faces do not overlap): a fill per
    // face spent more on setting up the fill than on its pixels
    let mut by_colour: std::collections::BTreeMap<[u8; 3], PathBuilder> = Default::default();
    for ((p, d), s) in pieces.iter().zip(&sheet.pieces).zip(&strains) {
        for (f, tri) in p.mesh.faces.iter().enumerate() {
            let pb = by_colour.entry(ramp(s[f] / end)).or_default();
            for (j, &v) in tri.iter().enumerate() {
                let (x, y) = px(d.placement.map(p.flat.uv[v as usize]));
                if j == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
            }
            pb.close();
        }
    }
    for ([r, g, b], pb) in by_colour {
        fill.set_color_rgba8(r, g, b, 255);
        if let Some(path) = pb.finish() {
            pm.fill_path(&path, &fill, FillRule::Winding, Transform::identity(), None);
        }
    }
    for d in &sheet.pieces {
        let pts: Vec<(f32, f32)> = d.outline.iter().map(|&p| px(p)).collect();
        line(&mut pm, &pts, true, 1.5);
        let b = &d.text_box;
        let (x, y) = px(Point2((b[0].0 + b[2].0) / 2.0));
        let h = d.texts.first().map_or(0.0, |t| t.height * k).clamp(8.0, 24.0);
        text(&mut pm, &d.id().to_string(), (x as f64, y as f64), h, Anchor::Middle);
    }
    legend(&mut pm, MARGIN_PX + map_h, w_px - 2.0 * MARGIN_PX, k, end, saturated);
    let png = encode_rgb(&pm)?;
    Ok((png, end))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_is_blue_white_red() {
        assert_eq!(ramp(-1.0), [33, 102, 172]);
        assert_eq!(ramp(0.0), [247, 247, 247]);
        assert_eq!(ramp(1.0), [178, 24, 43]);
        assert_eq!(ramp(7.0), ramp(1.0));
        assert_eq!(ramp(f64::NAN), ramp(0.0));
    }

    #[test]
    fn legend_ends_are_round_numbers() {
        assert_eq!(nice_ceiling(0.0023), 0.0025);
        assert_eq!(nice_ceiling(0.003), 0.005);
        assert!((nice_ceiling(0.011) - 0.02).abs() < 1e-15);
        assert_eq!(nice_ceiling(1.0), 1.0);
        assert_eq!(percent(0.0025), "+0.25%");
        assert_eq!(percent(-0.0125), "-1.25%");
        assert_eq!(percent(0.05), "+5%");
        assert_eq!(percent(0.0), "0%");
        assert_eq!(percent(2.5e-7), "+0.000025%");
    }

    #[test]
    fn the_scale_follows_the_bulk_of_the_area_not_an_outlier() {
        // 99.5 % of the area within 1 %, one tiny face at 20 %
        let s = [0.01, -0.008, 0.005, 0.2];
        let w = [50.0, 30.0, 19.5, 0.5];
        assert_eq!(scale_end(&s, &w), 0.01);
        // the outlier carrying 2 % of the area sets the scale
        assert_eq!(scale_end(&s, &[50.0, 30.0, 18.0, 2.0]), 0.2);
        assert_eq!(scale_bar(1300.0), (200.0, "200 MM".into()));
        assert_eq!(scale_bar(9000.0), (2000.0, "2 M".into()));
    }
}
