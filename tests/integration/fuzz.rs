//! Property tests: every reader, on arbitrary bytes and on mutated valid files, returns a
//! model or an error and never panics; a returned model satisfies its invariants.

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
        let format = Format::ALL.get(f).copied();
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
