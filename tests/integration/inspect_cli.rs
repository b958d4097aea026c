//! End-to-end tests of the real `flatloft inspect` binary.

use std::process::Command;

use crate::common::root;

fn flatloft() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flatloft"))
}

#[test]
fn inspect_text_and_json_on_examples() {
    let out = flatloft()
        .arg("inspect")
        .arg(root().join("watch/examples/cone_ellipses.json"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("json (extension .json and content)"), "{text}");
    assert!(text.contains("3 curves (closed), 114 points"), "{text}");
    let out = flatloft()
        .args(["inspect", "--json"])
        .arg(root().join("watch/examples/wigley_hull.dxf"))
        .arg(root().join("watch/examples/duct.obj"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v[0]["format"], "dxf");
    assert_eq!(v[0]["curves"].as_array().unwrap().len(), 11);
    assert_eq!(v[0]["order"], "by the numeric suffix of the layer name");
    assert_eq!(v[1]["curves"][0]["closed"], true);
    assert_eq!(v[1]["bbox"][1][2], 300.0);
}

#[test]
fn inspect_bad_file_exits_1_with_located_message_and_keeps_going() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "curve,x,y,z\nA,0,0,0\nA,1,oops,0\n").unwrap();
    let out = flatloft()
        .arg("inspect")
        .arg(&bad)
        .arg(root().join("watch/examples/duct.obj"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("bad.csv: line 3, column 3: 'oops' is not a number"),
        "{err}"
    );
    assert!(String::from_utf8(out.stdout).unwrap().contains("duct.obj: obj"));
    // the input is untouched
    assert!(bad.exists());
}

#[test]
fn inspect_overrides_and_help() {
    let out = flatloft().args(["inspect", "--help"]).output().unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8(out.stdout).unwrap().contains("--layer"));
    let out = flatloft()
        .args(["inspect", "--format", "stations", "--units", "ft"])
        .arg(root().join("watch/examples/wigley_stations.csv"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let t = String::from_utf8(out.stdout).unwrap();
    assert!(t.contains("given with --format") && t.contains("units ft"), "{t}");
    let out = flatloft().args(["inspect", "--format", "step", "x"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8(out.stderr)
            .unwrap()
            .contains("possible values: json, csv")
    );
}
