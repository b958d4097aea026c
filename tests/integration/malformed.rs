//! The catalogue of malformed inputs: each gives its own specific error, naming the place.

use flatloft::contour::{ErrorKind, Format, Limits, Location, ReadOptions};

use crate::common::{fmt, read_bytes};

/// (case name, file name, content, options, check on the kind, expected text in the message)
type Case = (
    &'static str,
    &'static str,
    Vec<u8>,
    ReadOptions,
    fn(&ErrorKind) -> bool,
    &'static str,
);

fn two_lines_json(extra: &str) -> Vec<u8> {
    format!(r#"{{"curves": [{{"points": [[0,0,0],[1,0,0]]}}, {{"points": [[0,1,0],[1,1,0]]}}]{extra}}}"#).into_bytes()
}

fn cases() -> Vec<Case> {
    let d = ReadOptions::default;
    let mut v: Vec<Case> = vec![
        ("empty json", "a.json", b"   ".to_vec(), d(), |k| matches!(k, ErrorKind::Empty), "no data"),
        ("json syntax", "a.json", b"{\"curves\": [\n  {\"points\": [[0,0,0],}]}".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 2"),
        ("json unknown unit", "a.json", br#"{"units": "furlong", "curves": []}"#.to_vec(), d(), |k| matches!(k, ErrorKind::UnknownUnit(_)), "accepted: mm, cm, m, in, ft"),
        ("json 2-coordinate point", "a.json", b"{\"curves\": [\n{\"points\": [[0,0]]}]}".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 2"),
        ("json misspelt key", "a.json", br#"{"curves": [{"closd": true, "points": [[0,0,0],[1,0,0]]}, {"points": [[0,1,0],[1,1,0]]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "unknown key 'closd'"),
        ("one curve", "a.json", br#"{"curves": [{"points": [[0,0,0],[1,0,0]]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::TooFewCurves { count: 1 }), "at least 2 curves"),
        ("zero-length curve", "a.json", br#"{"curves": [{"points": [[1,1,1],[1,1,1],[1,1,1]]}, {"points": [[0,1,0],[1,1,0]]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::ZeroLength), "curve 0 'C0'"),
        ("closed curve of 2 points", "a.json", br#"{"curves": [{"closed": true, "points": [[0,0,0],[1,0,0]]}, {"closed": true, "points": [[0,1,0],[1,1,0],[0,2,0]]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::TooFewPoints { distinct: 2 }), "closed curve at least 3"),
        ("open and closed mixed", "a.json", br#"{"curves": [{"closed": true, "points": [[0,0,0],[1,0,0],[0,1,0]]}, {"points": [[0,1,0],[1,1,0]]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::MixedClosure { open: 1, closed: 1 }), "must be open or all closed"),
        ("figure-eight", "a.json", br#"{"curves": [{"closed": true, "points": [[0,0,0],[1,1,0],[1,0,0],[0,1,0]]}, {"closed": true, "points": [[0,0,1],[1,0,1],[1,1,1],[0,1,1]]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::SelfIntersection { .. }), "self-intersecting"),
        ("spike folding back", "a.csv", b"curve,x,y,z\nA,0,0,0\nA,2,0,0\nA,1,0,0\nB,0,1,0\nB,1,1,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::SelfIntersection { .. }), "line 2"),
        ("csv NaN", "a.csv", b"curve,x,y,z\nA,0,0,0\nA,NaN,0,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::NonFinite(_)), "line 3, column 2"),
        ("csv inf", "a.csv", b"curve,x,y,z\nA,0,0,0\nA,0,inf,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::NonFinite(_)), "line 3, column 3"),
        ("csv not a number", "a.csv", b"curve,x,y,z\nA,0,0,zero\n".to_vec(), d(), |k| matches!(k, ErrorKind::NotANumber { .. }), "line 2, column 4"),
        ("csv missing z", "a.csv", b"curve,x,y\nA,0,0\n".to_vec(), fmt(Format::PointsCsv), |k| matches!(k, ErrorKind::MissingColumn { .. }), "missing column 'z'"),
        ("csv mixed units", "a.csv", b"curve,x_mm,y_in,z_mm\n".to_vec(), d(), |k| matches!(k, ErrorKind::MixedUnits { .. }), "mixed units: mm and in"),
        ("csv header unit vs directive", "a.csv", b"# flatloft: units=m\ncurve,x_mm,y_mm,z_mm\nA,0,0,0\nA,1,0,0\nB,0,1,0\nB,1,1,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::MixedUnits { .. }), "mixed units"),
        ("csv non-contiguous curve", "a.csv", b"curve,x,y,z\nA,0,0,0\nB,0,1,0\nA,1,0,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 4"),
        ("csv closed changes", "a.csv", b"curve,x,y,z,closed\nA,0,0,0,1\nA,1,0,0,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "same on every row"),
        ("csv short row", "a.csv", b"curve,x,y,z\nA,0,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 2"),
        ("stations point order", "a.csv", b"station,point,x,y,z\n0,1,0,0,0\n0,0,1,0,0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "does not increase"),
        ("offsets bad eighths", "a.csv", b"axis,name,1,2\nlength,station,0,1\nheights,sheer,1-13-0,1-0-0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 3, column 3"),
        ("offsets garbage value", "a.csv", b"axis,name,1,2\nlength,station,0,1\nheights,sheer,one,1\n".to_vec(), d(), |k| matches!(k, ErrorKind::NotANumber { .. }), "feet-inches-eighths"),
        ("offsets no station row", "a.csv", b"axis,name,1,2\nheights,sheer,1,1\n,chine,2,2\n".to_vec(), fmt(Format::Offsets), |k| matches!(k, ErrorKind::Syntax(_)), "length,station"),
        ("offsets widths only", "a.csv", b"axis,name,1,2\nlength,station,0,1\nheights,sheer,1,1\nwidths,sheer,1,1\n,chine,2,2\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 5"),
        ("offsets unknown label", "a.csv", b"axis,name,1,2\nlength,station,0,1\ndepth,sheer,1,1\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "unknown row label 'depth'"),
        ("dxf garbage", "a.dxf", b"0\nSECTION\n2\nENTITIES\n0\nPOLYLINE\n10\nnot-a-number\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "not a readable DXF"),
        ("dxf without curves", "a.dxf", b"0\nSECTION\n2\nENTITIES\n0\nCIRCLE\n8\n0\n10\n0\n20\n0\n30\n0\n40\n1\n0\nENDSEC\n0\nEOF\n".to_vec(), d(), |k| matches!(k, ErrorKind::NothingSelected(_)), "1 CIRCLE"),
        ("obj index out of range", "a.obj", b"v 0 0 0\nv 1 0 0\nl 1 2 3\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 3"),
        ("obj without lines", "a.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "no 'l' polyline"),
        ("obj bad vertex", "a.obj", b"v 0 0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "line 1"),
        ("wing missing airfoil file", "w.json", br#"{"sections": [{"airfoil": "nope.dat", "chord": 1, "le": [0,0,0]}, {"naca": "0012", "chord": 1, "le": [0,1,0]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::Include { .. }), "cannot read 'nope.dat'"),
        ("wing airfoil and naca", "w.json", br#"{"sections": [{"airfoil": "a.dat", "naca": "0012", "chord": 1, "le": [0,0,0]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "exactly one of"),
        ("wing negative chord", "w.json", br#"{"sections": [{"naca": "0012", "chord": -1, "le": [0,0,0]}]}"#.to_vec(), d(), |k| matches!(k, ErrorKind::Syntax(_)), "section 0"),
        ("airfoil alone", "foil.dat", b"NACA\n1 0\n0 0\n1 0\n".to_vec(), d(), |k| matches!(k, ErrorKind::Unsupported(_)), "wing JSON"),
        ("unknown format", "contours", b"hello world\n".to_vec(), d(), |k| matches!(k, ErrorKind::UnknownFormat { .. }), "--format"),
        ("not UTF-8", "a.csv", b"curve,x,y,z\nA,0,0,0\n\xff\xfe,1,1,1\n".to_vec(), d(), |k| matches!(k, ErrorKind::NotText(_)), "line 3"),
        ("file too large", "a.json", two_lines_json(""), d().with_limits(Limits { max_file_bytes: 16, max_points: 100 }), |k| matches!(k, ErrorKind::FileTooLarge { .. }), "--max-file-bytes"),
        ("too many points", "a.json", two_lines_json(""), d().with_limits(Limits { max_file_bytes: 1 << 20, max_points: 3 }), |k| matches!(k, ErrorKind::TooManyPoints { count: 4, limit: 3 }), "--max-points"),
    ];
    v.push((
        "json trailing garbage",
        "a.json",
        two_lines_json(", \"x\": 1"),
        d(),
        |k| matches!(k, ErrorKind::Syntax(_)),
        "unknown key 'x'",
    ));
    v
}

#[test]
fn catalogue_of_malformed_inputs() {
    let all = cases();
    assert!(all.len() >= 20, "the catalogue must keep at least 20 cases");
    let mut failures = Vec::new();
    for (name, file, body, opts, check, text) in &all {
        match read_bytes(file, body, opts) {
            Ok(_) => failures.push(format!("{name}: accepted")),
            Err(e) => {
                let msg = e.to_string();
                if !check(&e.kind) {
                    failures.push(format!("{name}: wrong kind {:?} ({msg})", e.kind));
                } else if !msg.contains(text) {
                    failures.push(format!("{name}: message '{msg}' lacks '{text}'"));
                } else if !msg.starts_with(file) {
                    failures.push(format!("{name}: message '{msg}' does not start with the file name"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn located_errors_name_lines_for_line_formats() {
    let e = read_bytes("a.csv", b"curve,x,y,z\nA,0,0,0\nA,1,x,0\n", &ReadOptions::default()).unwrap_err();
    assert_eq!(e.at, Location::LineCol(3, 3));
}
