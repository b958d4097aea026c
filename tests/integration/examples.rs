//! The bundled examples in watch/examples: each reads, and each is what the generator writes.

use std::collections::BTreeMap;

use flatloft::contour::{Format, ReadOptions};

use crate::common::{read_path, root};

#[test]
fn every_bundled_example_reads_with_its_format() {
    let expect: BTreeMap<&str, (Format, usize, bool)> = [
        ("wigley_hull.dxf", (Format::Dxf, 11, false)),
        ("cone_ellipses.json", (Format::Json, 3, true)),
        ("skiff_offsets.csv", (Format::Offsets, 3, false)),
        ("wigley_stations.csv", (Format::Stations, 9, false)),
        ("oblique_cylinder.csv", (Format::PointsCsv, 3, true)),
        ("naca0012_wing.json", (Format::Wing, 2, false)),
        ("duct.obj", (Format::Obj, 4, true)),
    ]
    .into_iter()
    .collect();
    let dir = root().join("watch/examples");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if !path.is_file() {
            continue;
        }
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let (format, curves, closed) = expect
            .get(name.as_str())
            .unwrap_or_else(|| panic!("{name} is not in the expected list"));
        let p = read_path(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (p.format, p.set.curves.len(), p.set.closed()),
            (*format, *curves, *closed),
            "{name}"
        );
        seen += 1;
    }
    assert_eq!(seen, expect.len(), "one example per format");
    let formats: std::collections::BTreeSet<String> = expect.values().map(|v| v.0.to_string()).collect();
    assert_eq!(
        formats.len(),
        <Format as clap::ValueEnum>::value_variants().len(),
        "every format has an example"
    );
}

#[test]
fn bundled_examples_are_current() {
    let tmp = tempfile::tempdir().unwrap();
    // in the profile the tests were built in, whose build of the example `cargo test` made
    let profile: &[&str] = if cfg!(debug_assertions) { &[] } else { &["--release"] };
    let status = std::process::Command::new(env!("CARGO"))
        .args(["run", "-q"])
        .args(profile)
        .args(["--example", "make_examples", "--"])
        .arg(tmp.path())
        .current_dir(root())
        .status()
        .unwrap();
    assert!(status.success());
    let mut n = 0;
    for entry in walk(tmp.path()) {
        let rel = entry.strip_prefix(tmp.path()).unwrap();
        let want = std::fs::read(&entry).unwrap();
        let have = std::fs::read(root().join("watch/examples").join(rel)).unwrap_or_default();
        assert!(
            want == have,
            "watch/examples/{} is stale: run `cargo run --example make_examples`",
            rel.display()
        );
        n += 1;
    }
    assert!(n >= 7);
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out.sort();
    out
}
