//! strain.png: a heat map of each piece's signed strain, drawn with tiny-skia. Each triangle
//! is filled with the principal strain of larger magnitude (σ − 1 of its flattening's Jacobian,
//! see `flatten::metrics`), on a diverging ramp: compression blue, none white, stretch red,
//! symmetric about 0 and scaled to a round number above the largest magnitude. Outlines, ids
//! and the legend's numbers are stroked with the single-stroke font (tiny-skia draws no text).

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use super::font::{self, Anchor};
use super::sheet::Sheet;
use crate::flatten::strip::StripPiece;

/// Largest image sides, pixels (a 1200-pixel-wide map shows every triangle of a piece on a
/// screen or an A4 print; each doubling of the side costs 4× the drawing and PNG time).
const MAX_WIDTH_PX: f64 = 1200.0;
const MAX_HEIGHT_PX: f64 = 1800.0;
/// Space around the drawing and height of the legend band, pixels.
const MARGIN_PX: f64 = 20.0;
const LEGEND_PX: f64 = 110.0;

/// ColorBrewer RdBu (5 classes), from −1 (blue) to +1 (red).
const RAMP: [(f64, [u8; 3]); 5] = [
    (-1.0, [33, 102, 172]),
    (-0.5, [103, 169, 207]),
    (0.0, [247, 247, 247]),
    (0.5, [239, 138, 98]),
    (1.0, [178, 24, 43]),
];

/// The ramp's colour at `t` ∈ [−1, 1] (clamped).
pub fn ramp(t: f64) -> [u8; 3] {
    let t = if t.is_finite() { t.clamp(-1.0, 1.0) } else { 0.0 };
    let i = RAMP.iter().rposition(|(x, _)| *x <= t).unwrap_or(0).min(RAMP.len() - 2);
    let ((x0, c0), (x1, c1)) = (RAMP[i], RAMP[i + 1]);
    let f = (t - x0) / (x1 - x0);
    std::array::from_fn(|k| (c0[k] as f64 + f * (c1[k] as f64 - c0[k] as f64)).round() as u8)
}

/// The smallest of 1, 2, 2.5, 5 × 10ⁿ at or above `v` (the legend's end value).
pub fn nice_ceiling(v: f64) -> f64 {
    let v = v.max(1e-9);
    let e = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&c| c >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * e)
}

/// Signed strain of each face: the principal strain of larger magnitude.
pub fn face_strain(p: &StripPiece) -> Vec<f64> {
    p.flat
        .distortion
        .principal
        .iter()
        .map(|&[a, b]| if a.abs() >= b.abs() { a } else { b })
        .collect()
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

/// Render the heat map of `pieces` laid out as `sheet` (which must come from the same pieces).
/// Returns the PNG bytes and the ramp's end value (the strain drawn full red or blue).
pub fn render(pieces: &[StripPiece], sheet: &Sheet) -> Result<(Vec<u8>, f64), String> {
    let strains: Vec<Vec<f64>> = pieces.iter().map(face_strain).collect();
    let max = strains.iter().flatten().fold(0.0f64, |m, s| m.max(s.abs()));
    let end = nice_ceiling(max);
    let k = (MAX_WIDTH_PX - 2.0 * MARGIN_PX) / sheet.width;
    let k = k
        .min((MAX_HEIGHT_PX - 2.0 * MARGIN_PX - LEGEND_PX) / sheet.height)
        .min(4.0);
    let (w_px, map_h) = (sheet.width * k + 2.0 * MARGIN_PX, sheet.height * k);
    let h_px = map_h + 2.0 * MARGIN_PX + LEGEND_PX;
    let mut pm = Pixmap::new(w_px.ceil().max(420.0) as u32, h_px.ceil() as u32)
        .ok_or_else(|| format!("cannot make a {w_px:.0} × {h_px:.0} pixel image"))?;
    pm.fill(Color::WHITE);
    let px = |p: [f64; 2]| ((MARGIN_PX + k * p[0]) as f32, (MARGIN_PX + map_h - k * p[1]) as f32);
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
    let mut ink = Paint::default();
    ink.set_color_rgba8(0, 0, 0, 255);
    let line = |pm: &mut Pixmap, pts: &[(f32, f32)], closed: bool, width: f32| {
        let mut pb = PathBuilder::new();
        for (j, &(x, y)) in pts.iter().enumerate() {
            if j == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
        }
        if closed {
            pb.close();
        }
        if let Some(path) = pb.finish() {
            let st = Stroke {
                width,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &ink, &st, Transform::identity(), None);
        }
    };
    // text in pixel space (y down): draw the font's y-up strokes flipped
    let text = |pm: &mut Pixmap, s: &str, at: (f64, f64), h: f64, anchor: Anchor| {
        for st in font::strokes(s, [at.0, -at.1], h, anchor) {
            let pts: Vec<(f32, f32)> = st.iter().map(|p| (p[0] as f32, -p[1] as f32)).collect();
            line(pm, &pts, false, (h / 9.0).max(1.0) as f32);
        }
    };
    for d in &sheet.pieces {
        let pts: Vec<(f32, f32)> = d.outline.iter().map(|&p| px(p)).collect();
        line(&mut pm, &pts, true, 1.5);
        let b = &d.text_box;
        let (x, y) = px([(b[0][0] + b[2][0]) / 2.0, (b[0][1] + b[2][1]) / 2.0]);
        let h = d.texts.first().map_or(0.0, |t| t.height * k).clamp(8.0, 24.0);
        text(&mut pm, &d.id().to_string(), (x as f64, y as f64), h, Anchor::Middle);
    }
    // legend: a colour bar with five labelled ticks
    let (bar_x, bar_w) = (MARGIN_PX + 30.0, (w_px - 2.0 * MARGIN_PX - 60.0).min(600.0));
    let bar_y = MARGIN_PX + map_h + 40.0;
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
    for i in 0..5 {
        let f = i as f64 / 4.0;
        let x = bar_x + bar_w * f;
        line(
            &mut pm,
            &[(x as f32, (bar_y + 18.0) as f32), (x as f32, (bar_y + 24.0) as f32)],
            false,
            1.0,
        );
        let v = end * (2.0 * f - 1.0);
        text(&mut pm, &percent(v), (x, bar_y + 40.0), 11.0, Anchor::Middle);
    }
    text(
        &mut pm,
        "SIGNED STRAIN: COMPRESSION BLUE, STRETCH RED",
        (MARGIN_PX, bar_y - 12.0),
        11.0,
        Anchor::Start,
    );
    let png = encode_rgb(&pm).map_err(|e| e.to_string())?;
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
}
