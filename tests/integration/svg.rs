//! pattern.svg: sized in mm with a matching viewBox, every piece drawn once with its outline
//! closed, every point on the sheet, deterministic (rendering: see exports.rs).

fn pattern(file: &str) -> String {
    let out = crate::common::process_example(file);
    let (_, svg) = out
        .files
        .iter()
        .find(|(n, _)| n == "pattern.svg")
        .expect("pattern.svg written");
    String::from_utf8(svg.clone()).unwrap()
}

fn attr<'a>(svg: &'a str, name: &str) -> &'a str {
    let i = svg.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    &svg[i..i + svg[i..].find('"').unwrap()]
}

#[test]
fn svg_is_sized_in_mm_and_draws_each_piece() {
    let svg = pattern("skiff_offsets.csv");
    let (w, h) = (attr(&svg, "width"), attr(&svg, "height"));
    assert!(w.ends_with("mm") && h.ends_with("mm"));
    let vb = attr(&svg, "viewBox");
    assert_eq!(vb, format!("0 0 {} {}", &w[..w.len() - 2], &h[..h.len() - 2]));
    assert_eq!(svg.matches("<polygon ").count(), 2, "two pieces between three lines");
    assert!(
        svg.contains(r##"stroke="#ff0000""##) && svg.contains("<polyline "),
        "cut outlines and match marks"
    );
    assert!(!svg.contains("fill=\"#"), "no fills");
    // every point lies on the sheet
    let (wv, hv): (f64, f64) = (w[..w.len() - 2].parse().unwrap(), h[..h.len() - 2].parse().unwrap());
    for chunk in svg.split("points=\"").skip(1) {
        for xy in chunk[..chunk.find('"').unwrap()].split(' ') {
            let (x, y) = xy.split_once(',').unwrap();
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!(
                (0.0..=wv).contains(&x) && (0.0..=hv).contains(&y),
                "{x},{y} outside {wv}x{hv}"
            );
        }
    }
    assert_eq!(svg, pattern("skiff_offsets.csv"), "byte-identical on a second run");
}
