//! Skinning speed: `cargo bench --bench skin` prints the median wall time of each case.
//!
//! - Series 60 (21 stations × 41 points; from ../shared/data when present, else the
//!   synthetic Wigley hull of the same size), joint correspondence: the whole `skin::skin`.
//! - Larger synthetic Wigley hulls, to show how the time grows with curves × points.
//!
//! `cargo bench --bench skin -- WORD` runs only the cases whose name contains WORD (for a
//! profiler).

use std::time::{Duration, Instant};

use flatloft::contour::{self, ContourSet, NoIncludes, ReadOptions, Source, synth};
use flatloft::skin::{self, SkinOptions};

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

/// Whether the case `name` is selected by the command line's filter (none: every case).
fn wanted(name: &str) -> bool {
    let filter: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    filter.is_empty() || filter.iter().any(|f| name.contains(f.as_str()))
}

fn time(name: &str, set: &ContourSet, runs: usize) {
    if !wanted(name) {
        return;
    }
    let mut t = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let start = Instant::now();
        let s = skin::skin(set, &SkinOptions::default()).expect("skins");
        t.push(start.elapsed());
        last = Some(s);
    }
    let s = last.expect("ran");
    let samples: usize = s.lattice.samples.iter().map(Vec::len).sum();
    println!(
        "{name:<48} {:>9.1} ms  ({} curves, {} input points, {} samples, {} patches, {} sweeps, energy {:.4}; peak RSS so far {})",
        median(t).as_secs_f64() * 1e3,
        set.curves.len(),
        set.point_count(),
        samples,
        s.chosen.paths.iter().map(|p| p.steps.len()).sum::<usize>(),
        s.iterations,
        s.energies.joint,
        peak_rss()
    );
}

/// The process's peak resident set (VmHWM), where the system reports it. Run one case alone
/// (a name filter) to read its own peak.
fn peak_rss() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .map(|l| l[6..].trim().to_string())
        })
        .unwrap_or_else(|| "n/a".into())
}

/// The joint descent with the full DP against the banded DP (half-width 6, doubled while the
/// optimum touches the band's edge) on every strip of `set`.
fn banded(name: &str, set: &ContourSet, base: SkinOptions) {
    if !wanted(name) {
        return;
    }
    let mut full = base;
    full.band = None;
    let mut band = base;
    band.band_min_nodes = 0;
    let (t0, a) = (Instant::now(), skin::skin(set, &full).expect("skins"));
    let tf = t0.elapsed();
    let (t1, b) = (Instant::now(), skin::skin(set, &band).expect("skins"));
    let tb = t1.elapsed();
    let differ = a
        .chosen
        .paths
        .iter()
        .zip(&b.chosen.paths)
        .filter(|(x, y)| x != y)
        .count();
    println!(
        "{name:<28} full DP {:>8.1} ms energy {:.6}   banded {:>8.1} ms energy {:.6} ({:+.3} %), {differ}/{} strips differ",
        tf.as_secs_f64() * 1e3,
        a.energies.joint,
        tb.as_secs_f64() * 1e3,
        b.energies.joint,
        (b.energies.joint / a.energies.joint - 1.0) * 100.0,
        a.chosen.paths.len()
    );
}

fn main() {
    let shared = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/series60_cb060_stations.csv");
    match std::fs::read(&shared) {
        Ok(bytes) => {
            let p = contour::read(
                &bytes,
                &Source::new("series60"),
                &ReadOptions::default(),
                &mut NoIncludes,
            )
            .expect("reads");
            time("Series 60 (21 x 41), joint", &p.set, 7);
            banded("Series 60", &p.set, SkinOptions::default());
        }
        Err(_) => println!("(../shared/data absent: Series 60 replaced by a synthetic Wigley hull 21 x 41)"),
    }
    time("Wigley 21 x 41, joint", &synth::wigley(6000.0, 600.0, 375.0, 21, 41), 7);
    time(
        "Wigley 50 x 200, joint",
        &synth::wigley(6000.0, 600.0, 375.0, 50, 200),
        3,
    );
    time(
        "Wigley 100 x 2000, joint",
        &synth::wigley(6000.0, 600.0, 375.0, 100, 2000),
        1,
    );
    banded(
        "Wigley 21 x 41",
        &synth::wigley(6000.0, 600.0, 375.0, 21, 41),
        SkinOptions::default(),
    );
    // a finely sampled hull (spacing 0.5 % of its size): larger strip lattices
    let mut fine = SkinOptions::default();
    fine.sampling.max_spacing.rel = 0.005;
    banded(
        "Wigley 12 x 400, fine",
        &synth::wigley(6000.0, 600.0, 375.0, 12, 400),
        fine,
    );
}
