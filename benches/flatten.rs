//! Flattening speed: `cargo bench --bench flatten` prints median wall times, and the fastest
//! run (on a shared machine the load only ever adds time).
//!
//! - The unit-sphere band between latitudes 20° and 30° over 90° of longitude as a 241 × 33
//!   grid (7,953 vertices), L2 objective. libigl's ARAP on the same band, measured on this
//!   machine by `scripts/peer_compare.py`, needs about 5 s and 1,075 iterations.
//! - Series 60 end to end (`pipeline::process`: read, skin, flatten, write in memory), when
//!   ../shared/data is present.

use std::time::{Duration, Instant};

use flatloft::contour::{NoIncludes, Source};
use flatloft::flatten::{self, FlattenOptions, TriMesh};
use flatloft::geom::Point3;
use flatloft::pipeline::{self, PipelineConfig};

fn band(nu: usize, nv: usize) -> TriMesh {
    let (lat0, lat1, lon) = (20f64.to_radians(), 30f64.to_radians(), 90f64.to_radians());
    let mut positions = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let (u, v) = (i as f64 / (nu - 1) as f64, j as f64 / (nv - 1) as f64);
            let (lo, la) = (u * lon, lat0 + v * (lat1 - lat0));
            positions.push(Point3::new(la.cos() * lo.cos(), la.cos() * lo.sin(), la.sin()));
        }
    }
    let mut faces = Vec::new();
    for i in 0..nu - 1 {
        for j in 0..nv - 1 {
            let q = [i * nv + j, (i + 1) * nv + j, (i + 1) * nv + j + 1, i * nv + j + 1].map(|x| x as u32);
            if (i + j) % 2 == 0 {
                faces.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]);
            } else {
                faces.extend([[q[0], q[1], q[3]], [q[1], q[2], q[3]]]);
            }
        }
    }
    TriMesh { positions, faces }
}

fn median(mut v: Vec<Duration>) -> f64 {
    v.sort();
    v[v.len() / 2].as_secs_f64() * 1e3
}

fn fastest(v: &[Duration]) -> f64 {
    v.iter().min().map_or(f64::NAN, |d| d.as_secs_f64() * 1e3)
}

fn main() {
    let m = band(241, 33);
    let mut t = Vec::new();
    let mut last = None;
    for _ in 0..5 {
        let s = Instant::now();
        last = Some(flatten::flatten(&m, None, &FlattenOptions::default()).expect("flattens"));
        t.push(s.elapsed());
    }
    let f = last.expect("ran");
    println!(
        "sphere band 241 x 33 ({} vertices), l2        {:>8.1} ms, fastest {:.1}  ({} iterations, max strain {:.5} %, rms {:.5} %)",
        m.positions.len(),
        median(t.clone()),
        fastest(&t),
        f.iterations,
        f.distortion.max_abs * 100.0,
        f.distortion.rms * 100.0
    );
    let shared = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/series60_cb060_stations.csv");
    match std::fs::read(&shared) {
        Ok(bytes) => {
            struct Wall(Instant);
            impl flatloft::pipeline::Clock for Wall {
                fn now_ms(&mut self) -> f64 {
                    self.0.elapsed().as_secs_f64() * 1e3
                }
            }
            let mut t = Vec::new();
            let mut stages: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
            for _ in 0..5 {
                let s = Instant::now();
                let out = pipeline::process(
                    &bytes,
                    &Source::new("s60.csv"),
                    &mut NoIncludes,
                    &PipelineConfig::default(),
                    &mut Wall(Instant::now()),
                )
                .expect("processes");
                t.push(s.elapsed());
                for (k, v) in out.report.timings_ms {
                    stages.entry(k).or_default().push(v);
                }
            }
            let med = |mut v: Vec<f64>| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            let parts: Vec<String> = stages.into_iter().map(|(k, v)| format!("{k} {:.0}", med(v))).collect();
            println!(
                "Series 60 end to end (read, skin, flatten, write)  {:>8.1} ms, fastest {:.1}  (median ms per stage: {})",
                median(t.clone()),
                fastest(&t),
                parts.join(", ")
            );
        }
        Err(_) => println!("(../shared/data absent: Series 60 end to end skipped)"),
    }
}
