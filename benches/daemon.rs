//! The hot-folder service, end to end with the real binary: `cargo bench --bench daemon`.
//!
//! - latency: drop-to-report time of a small file (the skiff), written and closed in the
//!   inbox, 10 times; target ≤ quiet_ms + 0.3 s;
//! - throughput: distinct copies of the bundled examples dropped at once, 2 workers; files/s
//!   (target ≥ 20), for all the examples and for the light ones (without the duct);
//! - memory: 1,000 small jobs through one service; the service's resident memory sampled as
//!   it goes (it should stay flat; every job runs in its own worker process).
//!
//! `FLATLOFT_BENCH_JOBS` changes the 1,000.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

const QUIET_MS: u64 = 500;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("watch/examples")
}

/// A copy of an example with distinct content (a comment line, or an extra JSON key).
fn distinct(name: &str, k: usize) -> Vec<u8> {
    let body = std::fs::read(examples().join(name)).unwrap();
    if name.ends_with(".json") {
        String::from_utf8(body)
            .unwrap()
            .replacen('{', &format!("{{\"_copy\": {k},"), 1)
            .into_bytes()
    } else if name.ends_with(".dxf") {
        // a DXF comment (group code 999) before the first section
        [format!("999\r\ncopy {k}\r\n").into_bytes(), body].concat()
    } else {
        [format!("# copy {k}\n").into_bytes(), body].concat()
    }
}

fn start(dir: &Path, workers: usize) -> Child {
    let c = Command::new(env!("CARGO_BIN_EXE_flatloft"))
        .arg("watch")
        .arg(dir)
        .args([
            "--mode",
            "native",
            "--quiet-ms",
            &QUIET_MS.to_string(),
            "--workers",
            &workers.to_string(),
        ])
        .env("FLATLOFT_LOG", "error")
        .spawn()
        .unwrap();
    let end = Instant::now() + Duration::from_secs(20);
    while !dir.join("inbox").is_dir() && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(300));
    c
}

fn stop(mut c: Child) {
    let _ = Command::new("kill").arg("-TERM").arg(c.id().to_string()).status();
    let _ = c.wait();
}

fn count(dir: &Path) -> usize {
    std::fs::read_dir(dir).map(|r| r.count()).unwrap_or(0)
}

fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn latency() {
    let d = tempfile::tempdir().unwrap();
    let c = start(d.path(), 2);
    let mut t = Vec::new();
    for k in 0..10 {
        let name = format!("s{k}.csv");
        let begin = Instant::now();
        std::fs::write(d.path().join("inbox").join(&name), distinct("skiff_offsets.csv", k)).unwrap();
        while count(&d.path().join("done")) <= k {
            std::thread::sleep(Duration::from_millis(2));
        }
        t.push(begin.elapsed());
    }
    stop(c);
    t.sort();
    println!(
        "latency  drop-to-report, skiff (closed by its writer): median {:.0} ms, max {:.0} ms (target ≤ quiet_ms {} + 300 = {} ms)",
        t[t.len() / 2].as_secs_f64() * 1e3,
        t[t.len() - 1].as_secs_f64() * 1e3,
        QUIET_MS,
        QUIET_MS + 300
    );
}

fn throughput(label: &str, names: &[&str], copies: usize) {
    let d = tempfile::tempdir().unwrap();
    let staging = d.path().join("staging");
    std::fs::create_dir_all(&staging).unwrap();
    std::fs::create_dir_all(d.path().join("inbox/airfoils")).unwrap();
    std::fs::copy(
        examples().join("airfoils/naca0012.dat"),
        d.path().join("inbox/airfoils/naca0012.dat"),
    )
    .unwrap();
    let mut n = 0;
    for k in 0..copies {
        for name in names {
            std::fs::write(staging.join(format!("{k:03}-{name}")), distinct(name, k)).unwrap();
            n += 1;
        }
    }
    let c = start(d.path(), 2);
    let begin = Instant::now();
    for e in std::fs::read_dir(&staging).unwrap() {
        let e = e.unwrap();
        std::fs::rename(e.path(), d.path().join("inbox").join(e.file_name())).unwrap();
    }
    while count(&d.path().join("done")) + count(&d.path().join("failed")) / 2 < n {
        std::thread::sleep(Duration::from_millis(10));
    }
    let secs = begin.elapsed().as_secs_f64();
    stop(c);
    println!(
        "throughput {label:<34} {n} files in {secs:.1} s = {:.1} files/s with 2 workers ({} failed)",
        n as f64 / secs,
        count(&d.path().join("failed")) / 2
    );
}

fn memory(jobs: usize) {
    let d = tempfile::tempdir().unwrap();
    let c = start(d.path(), 2);
    let pid = c.id();
    let mut samples = vec![(0, rss_kib(pid))];
    let batch = 50;
    let begin = Instant::now();
    for b in 0..jobs.div_ceil(batch) {
        for k in b * batch..((b + 1) * batch).min(jobs) {
            let tmp = d.path().join(format!("inbox/.{k}.part"));
            std::fs::write(&tmp, distinct("skiff_offsets.csv", k)).unwrap();
            std::fs::rename(&tmp, d.path().join(format!("inbox/{k:05}.csv"))).unwrap();
        }
        while count(&d.path().join("done")) < ((b + 1) * batch).min(jobs) {
            std::thread::sleep(Duration::from_millis(10));
        }
        samples.push(((b + 1) * batch, rss_kib(pid)));
    }
    let secs = begin.elapsed().as_secs_f64();
    stop(c);
    let pick: Vec<String> = samples
        .iter()
        .filter(|(n, _)| *n == 0 || n % (jobs / 5).max(batch) == 0 || *n == jobs)
        .map(|(n, kib)| format!("{n}: {:.1} MiB", *kib as f64 / 1024.0))
        .collect();
    println!(
        "memory   service RSS over {jobs} jobs ({:.1} jobs/s): {}",
        jobs as f64 / secs,
        pick.join(", ")
    );
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    latency();
    let all = [
        "cone_ellipses.json",
        "duct.obj",
        "naca0012_wing.json",
        "oblique_cylinder.csv",
        "skiff_offsets.csv",
        "wigley_hull.dxf",
        "wigley_stations.csv",
    ];
    throughput("(all 7 examples × 6)", &all, 6);
    let light: Vec<&str> = all.iter().copied().filter(|n| *n != "duct.obj").collect();
    throughput("(6 examples without the duct × 12)", &light, 12);
    let jobs = std::env::var("FLATLOFT_BENCH_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    memory(jobs);
}
