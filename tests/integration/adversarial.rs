//! Generators of adversarial inputs, shared by the hardening tests and
//! `benches/adversarial.rs` (which includes this file by path): each is small, and each would
//! take gigabytes or minutes without the limit that refuses it.

/// The cone example `cone` (its JSON) scaled by `k`: its seams grow with it, and so would the
/// match marks along them.
pub(crate) fn scaled_cone(cone: &[u8], k: f64) -> Vec<u8> {
    let mut j: serde_json::Value = serde_json::from_slice(cone).unwrap();
    for c in j["curves"].as_array_mut().unwrap() {
        for p in c["points"].as_array_mut().unwrap() {
            for v in p.as_array_mut().unwrap() {
                *v = (v.as_f64().unwrap() * k).into();
            }
        }
    }
    serde_json::to_vec(&j).unwrap()
}

/// Two triangles with coordinates `v`, whose squares overflow from about 1e154.
pub(crate) fn big_coordinates(v: &str) -> Vec<u8> {
    format!(r#"{{"curves":[{{"points":[[0,0,0],[{v},0,0],[0,{v},0]]}},{{"points":[[0,0,1],[{v},0,1],[0,{v},1]]}}]}}"#)
        .into_bytes()
}

/// Two LWPOLYLINEs of 20,000 vertices whose every segment is a near half circle of a metre:
/// sampled within the curve tolerance, over 15 million points from 1 MB.
pub(crate) fn bulge_bomb() -> Vec<u8> {
    let mut dxf = String::from("0\nSECTION\n2\nENTITIES\n");
    for k in 0..2 {
        dxf.push_str(&format!(
            "0\nLWPOLYLINE\n5\n{:X}\n8\n0\n90\n20000\n70\n0\n38\n{}\n",
            100 + k,
            k * 100
        ));
        for i in 0..20000 {
            dxf.push_str(&format!("10\n{}\n20\n0\n42\n0.99\n", i * 1000));
        }
    }
    dxf.push_str("0\nENDSEC\n0\nEOF\n");
    dxf.into_bytes()
}

/// Two open curves of 60,000 points each whose every segment spans the whole x range.
pub(crate) fn zigzag() -> Vec<u8> {
    let mut s = String::from("curve,x,y,z,closed\n");
    for c in 0..2 {
        for i in 0..60_000 {
            s.push_str(&format!(
                "{c},{},{:.2},{},0\n",
                (i % 2) * 1000,
                i as f64 * 0.01,
                c * 100_000
            ));
        }
    }
    s.into_bytes()
}

/// Closed curves of `n` points each with noise of ±`noise` mm (a deterministic hash, no
/// random generator).
pub(crate) fn noisy(curves: usize, n: usize, noise: f64) -> Vec<u8> {
    let mut s = String::from("curve,x,y,z\n");
    let jitter = |k: usize| {
        let h = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17);
        (h % 10_000) as f64 / 10_000.0 * 2.0 - 1.0
    };
    for c in 0..curves {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let r = 500.0 + noise * jitter(c * n + i);
            s.push_str(&format!(
                "{c},{:.4},{:.4},{:.4}\n",
                r * a.cos(),
                r * a.sin(),
                c as f64 * 300.0 + noise * jitter(7 * (c * n + i) + 3)
            ));
        }
    }
    s.into_bytes()
}

/// Two closed sections of 6,000 points with 150 waves each: over 10,000 samples a curve.
pub(crate) fn wavy() -> Vec<u8> {
    let mut s = String::from("curve,x,y,z\n");
    for c in 0..2 {
        for i in 0..6000 {
            let a = std::f64::consts::TAU * i as f64 / 6000.0;
            let r = 500.0 + 3.0 * (150.0 * a + c as f64).sin();
            s.push_str(&format!("{c},{:.4},{:.4},{}\n", r * a.cos(), r * a.sin(), c * 300));
        }
    }
    s.into_bytes()
}

/// The cone example (its JSON text) with one height moved next to another section's: a
/// one-value change that makes a strip degenerate.
pub(crate) fn mutant(cone: &str) -> Vec<u8> {
    cone.replacen("600.000000]", "2.0000000001]", 1).into_bytes()
}
