//! Property tests: every reader, on arbitrary bytes and on mutated valid files, returns a
//! model or an error and never panics; a returned model satisfies its invariants. And the
//! whole pipeline on bundled examples with numbers changed never panics.

use proptest::prelude::*;

use flatloft::contour::{self, Format, NoIncludes, ReadOptions, Source};

fn check(bytes: &[u8], format: Option<Format>, name: &str) {
    let mut opts = ReadOptions::default();
    opts.format = format;
    if let Ok(p) = contour::read(bytes, &Source::new(name), &opts, &mut NoIncludes) {
        assert_eq!(p.set.check_invariants(), Ok(()));
    }
}

const SEEDS: &[(&str, &[u8])] = &[
    ("a.json", br#"{"units":"cm","curves":[{"closed":true,"points":[[0,0,0],[1,0,0],[0,1,0]]},{"closed":true,"points":[[0,0,1],[1,0,1],[0,1,1]]}]}"#),
    ("a.csv", b"curve,x,y,z,closed\nA,0,0,0,0\nA,1,0,0,0\nB,0,1,0,0\nB,1,1,0,0\n"),
    ("s.csv", b"level,y_cm,point,x_cm,z_cm\n0,0,0,1,0\n0,0,1,0,1\n0,0,2,-1,0\n0,0,3,0,-1\n1,1,0,1,0\n1,1,1,0,1\n1,1,2,-1,0\n1,1,3,0,-1\n"),
    ("o.csv", b"axis,name,a,b\nlength,station,0-0-0,1-0-0\nheights,sheer,1-2-3,1-2-4\n,chine,0-1-0,0-1-1\nwidths,sheer,2-0-0,2-1-0\n,chine,1-0-0,1-0-1\n"),
    ("a.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nl 1 2\nl 3 4\n"),
    ("w.json", br#"{"sections":[{"naca":"2412","points":9,"chord":1,"le":[0,0,0]},{"naca":"0012","points":9,"chord":0.5,"le":[0,1,0],"twist_deg":3}]}"#),
    ("a.dxf", b"0\nSECTION\n2\nENTITIES\n0\nLINE\n8\nA1\n10\n0\n20\n0\n30\n0\n11\n1\n21\n0\n31\n0\n0\nLINE\n8\nA2\n10\n0\n20\n1\n30\n0\n11\n1\n21\n1\n31\n0\n0\nENDSEC\n0\nEOF\n"),
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600), f in 0usize..8) {
        let format = <Format as clap::ValueEnum>::value_variants().get(f).copied();
        check(&bytes, format, "fuzz.bin");
    }

    #[test]
    fn mutated_valid_files_never_panic(seed in 0usize..7, edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..8)) {
        let (name, base) = SEEDS[seed];
        let mut bytes = base.to_vec();
        for (i, b, op) in edits {
            if bytes.is_empty() { break; }
            let k = i.index(bytes.len());
            match op {
                0 => bytes[k] = b,
                1 => { bytes.remove(k); }
                _ => bytes.insert(k, b"0123456789.-,e \n#x"[b as usize % 18]),
            }
        }
        check(&bytes, None, name);
    }

    #[test]
    fn seeds_parse(seed in 0usize..7) {
        let (name, base) = SEEDS[seed];
        let r = contour::read(base, &Source::new(name), &ReadOptions::default(), &mut NoIncludes);
        prop_assert!(r.is_ok(), "{name}: {:?}", r.err());
    }
}

/// The spans of `text` that are decimal numbers (a digit run with its sign, point and
/// exponent), as byte ranges.
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let mut s = i;
            if s > 0 && b[s - 1] == b'-' {
                s -= 1;
            }
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_digit() || b"._eE+-".contains(&b[e])) {
                e += 1;
            }
            if text[s..e].parse::<f64>().is_ok() {
                out.push(s..e);
            }
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

/// Bundled examples small enough to run whole a few dozen times.
const WHOLE: [&str; 4] = [
    "cone_ellipses.json",
    "skiff_offsets.csv",
    "wigley_stations.csv",
    "oblique_cylinder.csv",
];

/// Values a mutated number takes: near-coincident, zero, tiny, huge, negative, off by a hair.
const VALUES: [&str; 9] = [
    "2.0000000001",
    "0",
    "1e-9",
    "-600",
    "1e6",
    "1e11",
    "0.5",
    "600.0000001",
    "-0.0",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, .. ProptestConfig::default() })]

    /// One or two numbers of a bundled example changed: the whole pipeline (read, skin,
    /// flatten, check, every cutting file) returns outputs or an error, never a panic, and
    /// ends.
    #[test]
    fn mutated_examples_run_whole_without_panic(
        file in 0usize..WHOLE.len(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0usize..VALUES.len(), any::<bool>()), 1..3),
    ) {
        let name = WHOLE[file];
        let mut text = String::from_utf8(crate::hotfolder::example(name)).unwrap();
        for (at, v, scale) in edits {
            let spans = numbers(&text);
            let span = spans[at.index(spans.len())].clone();
            let value = if scale {
                // the same number, relatively perturbed
                let x: f64 = text[span.clone()].parse().unwrap();
                format!("{}", x * (1.0 + 1e-9) + 1e-12)
            } else {
                VALUES[v].to_string()
            };
            text.replace_range(span, &value);
        }
        // through the binary, as a user runs it: a job's time and memory are guarded there
        // (an in-process run has no guard, and one mutant's runaway would take the test
        // process down instead of failing its job)
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join(name.rsplit('/').next().unwrap_or(name));
        std::fs::write(&input, &text).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_flatloft"))
            .args(["run", "--max-memory-mb", "4096", "--timeout-s", "120", "--out"])
            .arg(dir.path().join("out"))
            .arg(&input)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        prop_assert!(
            !err.contains("panicked") && o.status.code() != Some(101),
            "{name} panicked, mutated to:\n{text}\n{err}"
        );
        if err.contains("limit") {
            // a guard stopped the job: not a panic, but a cost the stages' own limits missed
            println!("notice: {name}: {}\nmutated to:\n{text}", err.lines().rfind(|l| l.contains("limit")).unwrap_or(""));
        }
    }
}
