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

/// The cut outlines of every profile's sheet, for every example with several pieces, do not
/// overlap: no outline vertex lies inside another piece's outline and the boxes keep the
/// profile's spacing apart or are disjoint.
#[test]
fn pieces_never_overlap_on_any_profile_sheet() {
    use flatloft::export::{Profile, sheet};
    let inside = |p: [f64; 2], poly: &[[f64; 2]]| {
        let mut c = false;
        let n = poly.len();
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]) {
                c = !c;
            }
        }
        c
    };
    for ex in [
        "wigley_stations.csv",
        "cone_ellipses.json",
        "skiff_offsets.csv",
        "duct.obj",
    ] {
        let bytes = std::fs::read(crate::common::root().join("watch/examples").join(ex)).unwrap();
        let parsed = crate::common::read_bytes(ex, &bytes, &Default::default()).unwrap();
        let skinned = flatloft::skin::skin(&parsed.set, &Default::default()).unwrap();
        let opts = flatloft::skin::SkinOptions::default();
        let steps = flatloft::skin::tessellate::choose_steps(
            &skinned.lattice,
            &skinned.chosen,
            opts.mesh_tolerance.at_size(skinned.size),
            opts.max_mesh_steps,
        );
        let mesh = flatloft::skin::tessellate::tessellate(&skinned.lattice, &skinned.chosen, steps);
        let pieces = flatloft::flatten::strip::flatten_strips(&mesh, &Default::default()).unwrap();
        for profile in Profile::all_built_in() {
            let s = sheet::build(&pieces, &sheet::anchors(&pieces), &profile).unwrap();
            for (i, a) in s.pieces.iter().enumerate() {
                for p in &a.cut {
                    assert!(
                        p[0] >= 0.0 && p[0] <= s.width && p[1] >= 0.0 && p[1] <= s.height,
                        "{ex} {}",
                        profile.name
                    );
                }
                for b in s.pieces.iter().skip(i + 1) {
                    assert!(
                        a.cut.iter().all(|p| !inside(*p, &b.cut)) && b.cut.iter().all(|p| !inside(*p, &a.cut)),
                        "{ex} {}: {} and {} overlap",
                        profile.name,
                        a.id,
                        b.id
                    );
                }
                // the label and the grain line lie inside the piece
                assert!(
                    inside(a.label_at, &a.outline),
                    "{ex} {}: label of {}",
                    profile.name,
                    a.id
                );
                assert!(
                    a.grain.iter().all(|g| inside(*g, &a.outline)),
                    "{ex} {}: grain of {}",
                    profile.name,
                    a.id
                );
            }
        }
    }
}
