//! Every reader against small files with known answers.

use flatloft::contour::{Format, NoIncludes, ReadOptions, read_raw};
use flatloft::geom::{LengthUnit, Point3};

use crate::common::{read_bytes, read_str};

fn close(a: Point3, b: Point3) -> bool {
    a.distance(b) < 1e-9
}

#[test]
fn json_units_and_defaults() {
    let p = read_str(
        "dir/hull.json",
        r#"{"units": "in", "_note": "x", "curves": [
            {"name": "a", "points": [[0,0,0],[1,0,0],[2,0,0]]},
            {"points": [[0,1,0],[1,1,0],[2,1,0]]}]}"#,
    )
    .unwrap();
    assert_eq!(p.format, Format::Json);
    assert_eq!(p.set.name, "hull");
    assert_eq!(p.set.unit, LengthUnit::In);
    assert_eq!(p.set.curves[1].name, "C1");
    assert!(close(p.set.curves[0].points[2], Point3::new(50.8, 0.0, 0.0)));
    assert!(!p.set.closed());
}

#[test]
fn csv_points_closed_column_and_duplicate_warning() {
    let p = read_str(
        "a.csv",
        "curve,x,y,z,closed\nA,0,0,0,true\nA,1,0,0,true\nA,1,0,0,true\nA,0,1,0,true\nB,0,0,1,true\nB,1,0,1,true\nB,0,1,1,true\nB,0,0,1,true\n",
    )
    .unwrap();
    assert!(p.set.closed());
    assert_eq!(p.set.curves[0].points.len(), 3);
    assert_eq!(p.set.curves[1].points.len(), 3);
    let w: Vec<String> = p.warnings.iter().map(|w| w.to_string()).collect();
    assert!(w.iter().any(|w| w.contains("dropped 1 repeated")), "{w:?}");
    assert!(w.iter().any(|w| w.contains("repeated its first point")), "{w:?}");
}

#[test]
fn open_curve_listed_backwards_is_reversed_with_a_warning() {
    let p = read_str(
        "a.csv",
        "curve,x,y,z\nA,0,0,0\nA,1,0,0\nA,2,0,0\nB,2,1,0\nB,1,1,0\nB,0,1,0\n",
    )
    .unwrap();
    assert!(close(p.set.curves[1].points[0], Point3::new(0.0, 1.0, 0.0)));
    assert!(p.warnings.iter().any(|w| w.message.contains("reversed")));
}

#[test]
fn closed_curve_with_opposite_rotation_is_reversed_keeping_its_start() {
    let sq = |z: f64, rev: bool| {
        let mut pts = vec![(0., 0.), (1., 0.), (1., 1.), (0., 1.)];
        if rev {
            pts = vec![(0., 0.), (0., 1.), (1., 1.), (1., 0.)];
        }
        pts.iter()
            .map(|(x, y)| format!("[{x},{y},{z}]"))
            .collect::<Vec<_>>()
            .join(",")
    };
    let j = format!(
        r#"{{"curves": [{{"closed": true, "points": [{}]}}, {{"closed": true, "points": [{}]}}]}}"#,
        sq(0.0, false),
        sq(1.0, true)
    );
    let p = read_str("sq.json", &j).unwrap();
    let c = &p.set.curves[1];
    assert!(close(c.points[0], Point3::new(0., 0., 1.)));
    assert!(close(c.points[1], Point3::new(1., 0., 1.)));
}

#[test]
fn stations_named_columns_and_closure_from_geometry() {
    let mut s = String::from("level,y_cm,point,x_cm,z_cm\n");
    for l in 0..2 {
        for k in 0..12 {
            let t = std::f64::consts::TAU * k as f64 / 12.0;
            s.push_str(&format!(
                "{l},{},{k},{:.6},{:.6}\n",
                l * 5,
                10.0 * t.cos(),
                8.0 * t.sin()
            ));
        }
    }
    let p = read_str("torso.csv", &s).unwrap();
    assert_eq!(p.format, Format::Stations);
    assert_eq!(p.set.unit, LengthUnit::Cm);
    assert!(p.set.closed());
    assert_eq!(p.set.curves[0].name, "level 0");
    assert!(close(p.set.curves[1].points[0], Point3::new(100.0, 50.0, 0.0)));
    // Station table without cm suffix but with a directive.
    let p = read_str(
        "s.csv",
        "# flatloft: units=ft\nstation,x,y,z\n0,0,0,0\n0,0,1,1\n1,1,0,0\n1,1,1,1\n",
    )
    .unwrap();
    assert_eq!(p.set.unit, LengthUnit::Ft);
    assert!(!p.set.closed());
}

#[test]
fn offsets_scale_direction_and_missing_values() {
    let t = "# flatloft: units=in scale=8 heights=down\naxis,name,A,B,C\nlength,station,0,1,2\nheights,sheer,1,1,1\n,chine,2,x,2\nwidths,sheer,3,4,3\n,chine,1,1,1\n";
    let p = read_str("boat.csv", t).unwrap();
    assert_eq!(p.format, Format::Offsets);
    let c = &p.set.curves;
    assert_eq!(c.len(), 2);
    assert_eq!(c[1].points.len(), 2);
    let inch = 25.4;
    assert!(close(c[0].points[1], Point3::new(8.0 * inch, 32.0 * inch, -8.0 * inch)));
}

#[test]
fn obj_lines_in_file_order() {
    let p = read_str(
        "d.obj",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nf 1 2 4\nl 1 2 3\nl 4 5 6\n",
    )
    .unwrap();
    assert_eq!(p.set.curves.len(), 2);
    assert!(p.warnings.iter().any(|w| w.message.contains("ignored 1 statement")));
}

#[test]
fn wing_sections_placed_with_twist_and_dihedral() {
    let j = r#"{"units": "m", "sections": [
        {"naca": "0012", "points": 21, "chord": 2.0, "le": [0, 0, 0]},
        {"naca": "0012", "points": 21, "chord": 1.0, "le": [0.5, 3, 0.1], "twist_deg": 10, "dihedral_deg": 0}]}"#;
    let p = read_str("w.json", j).unwrap();
    assert_eq!(p.format, Format::Wing);
    let root = &p.set.curves[0];
    // trailing edge at chord 2 m = 2000 mm, leading edge at the origin
    assert!((root.points[0].coord(0) - 2000.0).abs() < 1e-9);
    assert!(root.points.iter().any(|q| close(*q, Point3::ORIGIN)));
    // 10° nose-up twist about the leading edge: the upper trailing edge point (1, 0.00126)
    // of the unit chord goes down and aft
    let tip = &p.set.curves[1];
    let (c, s) = (10f64.to_radians().cos(), 10f64.to_radians().sin());
    let te = Point3::new(500.0 + 1000.0 * c + 1.26 * s, 3000.0, 100.0 - 1000.0 * s + 1.26 * c);
    assert!(close(tip.points[0], te), "{:?} vs {te:?}", tip.points[0]);
}

fn dxf_bytes(build: impl FnOnce(&mut dxf::Drawing)) -> Vec<u8> {
    let mut d = dxf::Drawing::new();
    d.header.version = dxf::enums::AcadVersion::R2000;
    build(&mut d);
    let mut buf = Vec::new();
    d.save(&mut buf).unwrap();
    buf
}

fn entity(layer: &str, t: dxf::entities::EntityType) -> dxf::entities::Entity {
    let mut e = dxf::entities::Entity::new(t);
    e.common.layer = layer.into();
    e
}

#[test]
fn dxf_lwpolyline_elevation_line_chains_and_suffix_order() {
    use dxf::entities::*;
    let bytes = dxf_bytes(|d| {
        d.header.default_drawing_units = dxf::enums::Units::Centimeters;
        // layer ST_2: an LWPOLYLINE at elevation 5
        let lw = LwPolyline {
            vertices: [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]
                .iter()
                .map(|&(x, y)| dxf::LwPolylineVertex {
                    x,
                    y,
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        let mut e = entity("ST_2", EntityType::LwPolyline(lw));
        e.common.elevation = 5.0;
        d.add_entity(e);
        // layer ST_1: a chain of two LINEs written out of order
        d.add_entity(entity(
            "ST_1",
            EntityType::Line(Line::new(
                dxf::Point::new(1.0, 0.0, 1.0),
                dxf::Point::new(2.0, 0.0, 1.0),
            )),
        ));
        d.add_entity(entity(
            "ST_1",
            EntityType::Line(Line::new(
                dxf::Point::new(0.0, 0.0, 1.0),
                dxf::Point::new(1.0, 0.0, 1.0),
            )),
        ));
    });
    let p = read_bytes("t.dxf", &bytes, &ReadOptions::default()).unwrap();
    assert_eq!(p.set.unit, LengthUnit::Cm);
    assert!(p.order.contains("numeric suffix"), "{}", p.order);
    assert_eq!(p.set.curves.len(), 2);
    assert_eq!(p.set.curves[0].points.len(), 3, "the chain of two lines has 3 points");
    assert!(close(p.set.curves[1].points[2], Point3::new(20.0, 0.0, 50.0)));
    // layer selection
    let only = read_bytes(
        "t.dxf",
        &bytes,
        &ReadOptions::default().with_layers(vec!["st_1".into()]),
    );
    assert!(only.is_err(), "one curve is too few");
}

#[test]
fn dxf_spline_with_control_points_is_exact() {
    use dxf::entities::*;
    let bytes = dxf_bytes(|d| {
        for (k, z) in [0.0, 10.0].iter().enumerate() {
            let s = Spline {
                degree_of_curve: 3,
                knot_values: vec![0., 0., 0., 0., 1., 2., 2., 2., 2.],
                control_points: (0..5)
                    .map(|i| dxf::Point::new(i as f64 * 10.0, ((i * 7) % 3) as f64, *z))
                    .collect(),
                ..Default::default()
            };
            d.add_entity(entity(&format!("S{k}"), EntityType::Spline(s)));
        }
    });
    let p = read_bytes("s.dxf", &bytes, &ReadOptions::default()).unwrap();
    let c = &p.set.curves[0];
    let sc = c.spline.as_ref().expect("exact spline kept");
    let sp = &sc.spline;
    assert_eq!(sc.params.len(), c.points.len());
    for (u, q) in sc.params.iter().zip(&c.points) {
        assert!(close(sp.eval(*u), *q), "each point carries its parameter");
    }
    // the smooth contour is the spline itself, between the points too; Catmull–Rom through
    // the same points is not
    use flatloft::skin::SmoothCurve;
    let exact = SmoothCurve::new(c, 0.5);
    let fallback = SmoothCurve::new(
        &flatloft::contour::Curve {
            spline: None,
            ..c.clone()
        },
        0.5,
    );
    let (mut worst_exact, mut worst_fallback) = (0.0f64, 0.0f64);
    for i in 0..c.points.len() - 1 {
        for s in [0.25, 0.5, 0.75] {
            let truth = sp.eval(sc.params[i] + s * (sc.params[i + 1] - sc.params[i]));
            let at = |curve: &SmoothCurve| curve.point(i as f64 + s).distance(truth);
            worst_exact = worst_exact.max(at(&exact));
            worst_fallback = worst_fallback.max(at(&fallback));
        }
    }
    assert!(worst_exact < 1e-9, "exact: {worst_exact}");
    assert!(worst_fallback > 1e-6, "fallback: {worst_fallback}");
    assert!(close(c.points[0], Point3::new(0.0, 0.0, 0.0)));
    assert!(close(*c.points.last().unwrap(), Point3::new(40.0, 1.0, 0.0)));
    // the samples lie on the spline and their chords are within the curve tolerance
    let samples = sp.sample(ReadOptions::DEFAULT_CURVE_TOLERANCE, 12, 1 << 20).unwrap();
    assert_eq!(samples.len(), c.points.len());
    for w in samples.windows(2) {
        let mid = sp.eval(0.5 * (w[0].0 + w[1].0));
        let d = flatloft::geom::distance_to_segment(mid, w[0].1, w[1].1);
        assert!(d <= ReadOptions::DEFAULT_CURVE_TOLERANCE * 1.01, "{d}");
    }
}

#[test]
fn raw_readers_keep_file_units() {
    let r = read_raw(
        Format::PointsCsv,
        b"curve,x,y,z\nA,1,2,3\n",
        &ReadOptions::default(),
        &mut NoIncludes,
    )
    .unwrap();
    assert_eq!(r.curves[0].points[0], Point3::new(1.0, 2.0, 3.0));
}

#[test]
fn lednicer_dat_through_wing_includes() {
    struct Mem;
    impl flatloft::contour::Includes for Mem {
        fn load(&mut self, name: &str) -> Result<Vec<u8>, flatloft::contour::IncludeError> {
            assert_eq!(name, "foil.dat");
            Ok(b"LEDNICER TEST\n3. 3.\n\n0 0\n0.5 0.06\n1.0 0.0\n\n0 0\n0.5 -0.06\n1.0 0.0\n".to_vec())
        }
    }
    let j = br#"{"sections": [{"airfoil": "foil.dat", "chord": 1, "le": [0,0,0]}, {"airfoil": "foil.dat", "chord": 1, "le": [0,1,0]}]}"#;
    let p = flatloft::contour::read(
        j,
        &flatloft::contour::Source::new("w.json"),
        &ReadOptions::default(),
        &mut Mem,
    )
    .unwrap();
    // TE-upper-LE-lower-TE with identical TE points: a closed section of 4 points
    assert!(p.set.closed());
    assert_eq!(p.set.curves[0].points.len(), 4);
}

#[test]
fn near_duplicate_points_of_a_mesh_cut_are_merged_with_a_warning() {
    // an octagon-like closed section (10 mm sides) whose cut put two points 0.1 mm apart
    // near (10, 0): they become one point at their midpoint, the warning names both
    let mut rows = String::from("curve,x,y,z\n");
    for z in [0.0, 10.0] {
        let pts = [
            (0.0, 0.0),
            (9.95, 0.0),
            (10.05, 0.0),
            (20.0, 0.0),
            (20.0, 10.0),
            (20.0, 20.0),
            (10.0, 20.0),
            (0.0, 20.0),
            (0.0, 10.0),
        ];
        for (x, y) in pts {
            rows.push_str(&format!("S{z},{x},{y},{z}\n"));
        }
    }
    let mut opts = ReadOptions::default();
    opts.closed = Some(true);
    opts.unit = Some(LengthUnit::Mm);
    let p = crate::common::read_bytes("cut.csv", rows.as_bytes(), &opts).unwrap();
    for c in &p.set.curves {
        assert_eq!(c.points.len(), 8, "{}", c.name);
        assert!(
            close(c.points[1], Point3::new(10.0, 0.0, c.points[1].0.z)),
            "{:?}",
            c.points[1]
        );
    }
    let merged: Vec<&str> = p
        .warnings
        .iter()
        .map(|w| w.message.as_str())
        .filter(|m| m.contains("merged 1 run(s)"))
        .collect();
    assert_eq!(merged.len(), 2, "{:?}", p.warnings);
    assert!(merged[0].contains("points 1/2 (0.100 mm)"), "{merged:?}");
    // an open curve keeps its end points where they are
    let open =
        "curve,x,y,z\nA,0,0,0\nA,0.05,0,0\nA,10,0,0\nA,20,0,0\nA,30,0,0\nB,0,0,10\nB,10,0,10\nB,20,0,10\nB,30,0,10\n";
    let mut o = ReadOptions::default();
    o.closed = Some(false);
    o.unit = Some(LengthUnit::Mm);
    let q = crate::common::read_bytes("open.csv", open.as_bytes(), &o).unwrap();
    assert_eq!(q.set.curves[0].points.len(), 4);
    assert!(close(q.set.curves[0].points[0], Point3::new(0.0, 0.0, 0.0)));
    // a run of three points 0.03 mm apart becomes one point, at their centroid; a run across
    // a closed curve's first point keeps the curve starting there
    let mut rows = String::from("curve,x,y,z\n");
    for z in [0.0, 10.0] {
        for (x, y) in [
            (0.0, 0.0),
            (10.0, 0.0),
            (20.0, 0.0),
            (20.0, 9.97),
            (20.0, 10.0),
            (20.0, 10.03),
            (20.0, 20.0),
            (10.0, 20.0),
            (0.0, 20.0),
            (0.0, 10.0),
            (0.0, 0.02),
        ] {
            rows.push_str(&format!("S{z},{x},{y},{z}\n"));
        }
    }
    let r = crate::common::read_bytes("runs.csv", rows.as_bytes(), &opts).unwrap();
    for c in &r.set.curves {
        assert_eq!(c.points.len(), 8, "{}: {:?}", c.name, c.points);
        assert!(
            close(c.points[0], Point3::new(0.0, 0.01, c.points[0].0.z)),
            "{:?}",
            c.points[0]
        );
        assert!(
            c.points.iter().any(|p| close(*p, Point3::new(20.0, 10.0, p.0.z))),
            "{:?}",
            c.points
        );
    }
}
