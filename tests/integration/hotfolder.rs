//! The hot folder with the real binary: claim, process, commit, done/failed, duplicates,
//! crash recovery, safe names, poll mode, slow writers, `.part` renames, 300 files at once,
//! kill -9 and restart, SIGTERM with work in flight, timeouts, memory limits, config errors
//! and an unwritable out/. Every wait is bounded.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

pub(crate) fn flatloft() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flatloft"))
}

/// A running `flatloft watch`, killed when dropped.
pub(crate) struct Daemon(pub(crate) std::process::Child);

impl Daemon {
    pub(crate) fn start(dir: &Path, extra: &[&str]) -> Daemon {
        let child = flatloft()
            .arg("watch")
            .arg(dir)
            .args(extra)
            .env("FLATLOFT_LOG", "warn")
            .spawn()
            .unwrap();
        let d = Daemon(child);
        assert!(
            wait_for(Duration::from_secs(20), || dir.join("inbox").is_dir()),
            "the daemon made its folders"
        );
        // it scans after installing its watch; give it a moment to be watching
        std::thread::sleep(Duration::from_millis(200));
        d
    }

    pub(crate) fn signal(&self, sig: &str) {
        let st = Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(self.0.id().to_string())
            .status()
            .unwrap();
        assert!(st.success());
    }

    /// Wait for the exit (bounded); its status.
    pub(crate) fn wait(&mut self, limit: Duration) -> Option<std::process::ExitStatus> {
        let end = Instant::now() + limit;
        while Instant::now() < end {
            if let Some(st) = self.0.try_wait().unwrap() {
                return Some(st);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Poll `cond` until it holds or `limit` passes.
pub(crate) fn wait_for(limit: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + limit;
    while Instant::now() < end {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(25));
    }
    cond()
}

/// A copy of an example whose content differs (so it is its own job): a comment line for CSV,
/// an extra key for JSON.
fn distinct(src: &str, k: usize) -> Vec<u8> {
    let body = example(src);
    if src.ends_with(".json") {
        String::from_utf8(body)
            .unwrap()
            .replacen('{', &format!("{{\"_copy\": {k},"), 1)
            .into_bytes()
    } else {
        [format!("# copy {k}\n").into_bytes(), body].concat()
    }
}

/// Every committed job folder is complete: it has report.json and no temporary files.
pub(crate) fn assert_outputs_complete(root: &Path) {
    for j in names(&root.join("out")) {
        assert!(!j.starts_with('.'), "a temporary folder is visible in out/: {j}");
        let job = root.join("out").join(&j);
        let files = names(&job);
        assert!(files.contains(&"report.json".to_string()), "{j}: {files:?}");
        assert!(files.iter().all(|f| !f.starts_with('.')), "{j}: {files:?}");
    }
}

/// The live (not zombie) worker processes started by service `pid`: they carry
/// FLATLOFT_SERVICE_PID=<pid> in their environment.
fn workers_of(pid: u32) -> Vec<u32> {
    let tag = format!("FLATLOFT_SERVICE_PID={pid}");
    let Ok(rd) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    rd.filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|p| {
            let dir = Path::new("/proc").join(p.to_string());
            let env = std::fs::read(dir.join("environ")).unwrap_or_default();
            let zombie = std::fs::read_to_string(dir.join("stat"))
                .ok()
                .and_then(|s| s.rsplit_once(')').map(|(_, r)| r.trim_start().starts_with('Z')))
                .unwrap_or(true);
            !zombie && env.split(|&b| b == 0).any(|kv| kv == tag.as_bytes())
        })
        .collect()
}

/// `flatloft watch ROOT --once --config CFG`, run to its end.
pub(crate) fn once_with(root: &Path, cfg: &Path) -> std::process::Output {
    flatloft()
        .arg("watch")
        .arg(root)
        .args(["--once", "--config"])
        .arg(cfg)
        .output()
        .unwrap()
}

/// A job of some seconds: 80 twisted closed sections of 600 points.
pub(crate) fn heavy_duct() -> String {
    let mut heavy = String::from("curve,x,y,z,closed\n");
    for c in 0..80 {
        let r = 200.0 + 50.0 * (c as f64 / 5.0).sin();
        for i in 0..600 {
            let t = std::f64::consts::TAU * i as f64 / 600.0 + 0.05 * c as f64;
            let (x, y) = (r * t.cos() * (1.0 + 0.2 * (3.0 * t).cos()), r * t.sin());
            heavy.push_str(&format!("{c},{x:.6},{y:.6},{:.1},1\n", c as f64 * 30.0));
        }
    }
    heavy
}

pub(crate) fn example(name: &str) -> Vec<u8> {
    std::fs::read(crate::common::root().join("watch/examples").join(name)).unwrap()
}

pub(crate) fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[test]
fn once_processes_good_and_bad_files_and_skips_partial_ones() {
    let d = tempfile::tempdir().unwrap();
    let inbox = d.path().join("inbox");
    std::fs::create_dir_all(&inbox).unwrap();
    std::fs::write(inbox.join("cone.json"), example("cone_ellipses.json")).unwrap();
    std::fs::write(inbox.join("bad.csv"), "curve,x,y\nA,0,0\n").unwrap();
    std::fs::write(inbox.join("upload.csv.part"), "curve,x,y,z\n").unwrap();
    std::fs::write(inbox.join(".hidden.json"), "{}").unwrap();
    let out = flatloft().arg("watch").arg(d.path()).arg("--once").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("1 done, 0 already done, 1 failed"));
    assert_eq!(names(&d.path().join("done")), ["cone.json"]);
    assert_eq!(names(&d.path().join("failed")), ["bad.csv", "bad.csv.error.json"]);
    assert!(
        names(&d.path().join("processing")).is_empty(),
        "{:?}",
        names(&d.path().join("processing"))
    );
    assert_eq!(names(&inbox), [".hidden.json", "upload.csv.part"]);
    let err: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.path().join("failed/bad.csv.error.json")).unwrap()).unwrap();
    assert_eq!(err["stage"], "read");
    assert!(err["message"].as_str().unwrap().contains("missing column 'z'"));
    let jobs = names(&d.path().join("out"));
    assert_eq!(jobs.len(), 1);
    let job = d.path().join("out").join(&jobs[0]);
    assert_eq!(
        names(&job),
        [
            "pattern-astm.dxf",
            "pattern.plt",
            "pattern.svg",
            "plates.dxf",
            "report.html",
            "report.json",
            "strain.png",
            "surface.obj"
        ]
    );
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(job.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["input"]["hash"].as_str().unwrap().len(), 64, "the content hash");
}

#[test]
fn the_same_content_twice_is_processed_once_and_crashes_are_recovered() {
    let d = tempfile::tempdir().unwrap();
    for sub in ["inbox", "processing"] {
        std::fs::create_dir_all(d.path().join(sub)).unwrap();
    }
    std::fs::write(d.path().join("inbox/a.csv"), example("oblique_cylinder.csv")).unwrap();
    // a crash left the same content half-done in processing/
    std::fs::write(d.path().join("processing/b.csv"), example("oblique_cylinder.csv")).unwrap();
    let out = flatloft().arg("watch").arg(d.path()).arg("--once").output().unwrap();
    assert!(out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("1 done, 1 already done, 0 failed"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(names(&d.path().join("done")), ["a.csv", "b.csv"]);
    assert_eq!(names(&d.path().join("out")).len(), 1, "one job folder for one content");
}

#[test]
fn odd_file_names_never_write_outside_out() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(d.path().join("inbox")).unwrap();
    let json = String::from_utf8(example("cone_ellipses.json"))
        .unwrap()
        .replace("\"name\": \"cone_ellipses\"", "\"name\": \"../../escape me/ü\"");
    std::fs::write(d.path().join("inbox/a ü b..json"), json).unwrap();
    let out = flatloft().arg("watch").arg(d.path()).arg("--once").output().unwrap();
    assert!(out.status.success());
    let jobs = names(&d.path().join("out"));
    assert_eq!(jobs.len(), 1);
    assert!(!jobs[0].contains('/') && !jobs[0].starts_with('.'), "{jobs:?}");
    assert_eq!(names(d.path()), ["done", "failed", "inbox", "out", "processing"]);
}

#[test]
fn poll_mode_takes_a_file_once_it_is_quiet() {
    let d = tempfile::tempdir().unwrap();
    let mut child = flatloft()
        .arg("watch")
        .arg(d.path())
        .args(["--mode", "poll", "--poll-ms", "50", "--quiet-ms", "300"])
        .spawn()
        .unwrap();
    let inbox = d.path().join("inbox");
    let deadline = Instant::now() + Duration::from_secs(20);
    while !inbox.is_dir() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    // a writer that closes and reopens: with no events, only the quiet time tells
    let data = example("wigley_stations.csv");
    let (first, rest) = data.split_at(data.len() / 2);
    std::fs::write(inbox.join("w.csv"), first).unwrap();
    std::thread::sleep(Duration::from_millis(150));
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(inbox.join("w.csv"))
        .unwrap();
    std::io::Write::write_all(&mut f, rest).unwrap();
    drop(f);
    let done = d.path().join("done/w.csv");
    while !done.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(done.exists(), "processed within the deadline");
    assert!(
        names(&d.path().join("failed")).is_empty(),
        "the half-written file was not read"
    );
}

#[test]
fn a_slow_writer_is_never_read_early() {
    let d = tempfile::tempdir().unwrap();
    let _daemon = Daemon::start(d.path(), &["--mode", "native", "--quiet-ms", "800"]);
    // the file grows over 2 seconds with the writer holding it open
    let data = example("skiff_offsets.csv");
    let path = d.path().join("inbox/slow.csv");
    let mut f = std::fs::File::create(&path).unwrap();
    for chunk in data.chunks(data.len() / 8 + 1) {
        std::io::Write::write_all(&mut f, chunk).unwrap();
        f.sync_data().unwrap();
        std::thread::sleep(Duration::from_millis(250));
        assert!(path.exists(), "taken while still being written");
    }
    drop(f);
    assert!(wait_for(Duration::from_secs(30), || d
        .path()
        .join("done/slow.csv")
        .exists()));
    assert!(
        names(&d.path().join("failed")).is_empty(),
        "{:?}",
        names(&d.path().join("failed"))
    );
}

#[test]
fn a_part_file_renamed_in_is_taken_once() {
    let d = tempfile::tempdir().unwrap();
    let _daemon = Daemon::start(d.path(), &["--mode", "native", "--quiet-ms", "5000"]);
    let part = d.path().join("inbox/w.csv.part");
    std::fs::write(&part, example("wigley_stations.csv")).unwrap();
    std::thread::sleep(Duration::from_millis(400));
    assert!(part.exists(), "a .part file is left alone");
    let t = Instant::now();
    std::fs::rename(&part, d.path().join("inbox/w.csv")).unwrap();
    assert!(wait_for(Duration::from_secs(30), || d
        .path()
        .join("done/w.csv")
        .exists()));
    // taken on the rename event, long before the 5 s quiet time
    assert!(t.elapsed() < Duration::from_secs(4), "{:?}", t.elapsed());
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(names(&d.path().join("done")), ["w.csv"]);
    assert_eq!(names(&d.path().join("out")).len(), 1, "once");
}

#[test]
fn three_hundred_files_at_once_none_lost_none_twice() {
    let d = tempfile::tempdir().unwrap();
    let staging = d.path().join("staging");
    std::fs::create_dir_all(&staging).unwrap();
    let (mut good, mut bad) = (Vec::new(), Vec::new());
    for k in 0..300 {
        let name = format!("{k:03}.csv");
        if k % 3 == 0 {
            std::fs::write(staging.join(&name), distinct("skiff_offsets.csv", k)).unwrap();
            good.push(name);
        } else {
            let junk = match k % 3 {
                1 => format!("curve,x,y,z\nA,0,0,{k}\n"),
                _ => format!("this is not a contour file {k}\n\u{0}\u{1}"),
            };
            std::fs::write(staging.join(&name), junk).unwrap();
            bad.push(name);
        }
    }
    let mut daemon = Daemon::start(d.path(), &["--quiet-ms", "300"]);
    // dropped at once: one rename each
    for e in std::fs::read_dir(&staging).unwrap() {
        let e = e.unwrap();
        std::fs::rename(e.path(), d.path().join("inbox").join(e.file_name())).unwrap();
    }
    let settled = wait_for(Duration::from_secs(240), || {
        names(&d.path().join("done")).len() + names(&d.path().join("failed")).len() / 2 == 300
    });
    daemon.signal("TERM");
    assert!(daemon.wait(Duration::from_secs(30)).is_some_and(|s| s.success()));
    assert!(settled, "all 300 settled");
    let done = names(&d.path().join("done"));
    let failed: Vec<String> = names(&d.path().join("failed"))
        .into_iter()
        .filter(|n| !n.ends_with(".error.json"))
        .collect();
    assert_eq!(done, good, "every good file done, once");
    assert_eq!(failed, bad, "every bad file failed");
    for b in &bad {
        let err: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.path().join("failed").join(format!("{b}.error.json"))).unwrap())
                .unwrap();
        assert_eq!(err["file"], b.as_str());
        assert!(err["message"].as_str().unwrap().contains(b.as_str()), "{err}");
        assert!(err["time"].as_str().unwrap().ends_with('Z'));
    }
    assert_eq!(
        names(&d.path().join("out")).len(),
        good.len(),
        "one job folder per good file"
    );
    assert_outputs_complete(d.path());
    assert!(names(&d.path().join("inbox")).is_empty());
}

#[test]
fn a_worker_never_outlives_its_service_even_a_stopped_one() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(d.path().join("inbox")).unwrap();
    let mut daemon = Daemon::start(d.path(), &["--workers", "1"]);
    std::fs::write(d.path().join("inbox/duct.obj"), example("duct.obj")).unwrap();
    let service = daemon.0.id();
    assert!(
        wait_for(Duration::from_secs(10), || !workers_of(service).is_empty()),
        "a worker started"
    );
    let worker = workers_of(service)[0];
    // a stopped worker cannot notice anything itself: the kernel ends it (the parent-death
    // signal; the orphaned process group rule would too)
    let sh = |sig: &str, pid: u32| {
        Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(pid.to_string())
            .status()
    };
    assert!(sh("STOP", worker).unwrap().success());
    daemon.signal("KILL");
    assert!(daemon.wait(Duration::from_secs(10)).is_some());
    let gone = wait_for(Duration::from_secs(2), || workers_of(service).is_empty());
    if !gone {
        let _ = sh("KILL", worker);
    }
    assert!(gone, "worker {worker} outlived its service {service}");
}

#[test]
fn kill_9_then_restart_loses_nothing_and_repeats_nothing() {
    for (round, wait_ms) in [300u64, 1200, 2500].into_iter().enumerate() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(d.path().join("inbox")).unwrap();
        let mut inputs = vec!["duct.obj".to_string()];
        std::fs::write(d.path().join("inbox/duct.obj"), example("duct.obj")).unwrap();
        for k in 0..6 {
            let name = format!("s{k}.csv");
            std::fs::write(d.path().join("inbox").join(&name), distinct("skiff_offsets.csv", k)).unwrap();
            inputs.push(name);
        }
        std::fs::write(d.path().join("inbox/bad.csv"), "curve,x\n").unwrap();
        inputs.push("bad.csv".into());
        inputs.sort();
        let mut first = Daemon::start(d.path(), &["--workers", "2"]);
        std::thread::sleep(Duration::from_millis(wait_ms));
        let service = first.0.id();
        first.signal("KILL");
        assert!(first.wait(Duration::from_secs(10)).is_some());
        // its workers die with it (not one goes on writing beside the next service)
        assert!(
            wait_for(Duration::from_secs(2), || workers_of(service).is_empty()),
            "round {round}: workers outlived their service: {:?}",
            workers_of(service)
        );
        // what was committed before the kill must not be processed again
        let committed_before: Vec<String> = names(&d.path().join("out"))
            .into_iter()
            .filter(|n| !n.starts_with('.'))
            .collect();
        let out = flatloft()
            .arg("watch")
            .arg(d.path())
            .arg("--once")
            .env("FLATLOFT_LOG", "warn")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "round {round}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut settled: Vec<String> = names(&d.path().join("done"));
        settled.extend(
            names(&d.path().join("failed"))
                .into_iter()
                .filter(|n| !n.ends_with(".error.json")),
        );
        settled.sort();
        assert_eq!(settled, inputs, "round {round}: every input in done/ or failed/");
        assert_outputs_complete(d.path());
        let jobs = names(&d.path().join("out"));
        assert_eq!(jobs.len(), 7, "round {round}: one job folder per good input: {jobs:?}");
        for c in committed_before {
            assert!(jobs.contains(&c), "round {round}: {c} kept");
        }
        assert!(names(&d.path().join("processing")).is_empty(), "round {round}");
    }
}

#[test]
fn sigterm_with_work_in_flight_exits_0_and_puts_work_back() {
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("flatloft.toml");
    // a grace far shorter than the heavy duct's seconds
    std::fs::write(&cfg, "[jobs]\nstop_timeout_s = 0.05\nworkers = 2\n").unwrap();
    let root = d.path().join("hot");
    let mut daemon = Daemon::start(&root, &["--config", cfg.to_str().unwrap()]);
    std::fs::write(root.join("inbox/duct.csv"), heavy_duct()).unwrap();
    std::fs::write(root.join("inbox/skiff.csv"), example("skiff_offsets.csv")).unwrap();
    assert!(wait_for(Duration::from_secs(20), || root
        .join("done/skiff.csv")
        .exists()));
    assert!(
        root.join("processing").read_dir().unwrap().next().is_some(),
        "the duct is being processed"
    );
    let t = Instant::now();
    daemon.signal("TERM");
    let st = daemon
        .wait(Duration::from_secs(15))
        .expect("exits within the stop timeout");
    assert!(st.success(), "{st}");
    assert!(t.elapsed() < Duration::from_secs(8), "{:?}", t.elapsed());
    // the unfinished job went back to the inbox, nothing is half-written
    assert_eq!(names(&root.join("inbox")), ["duct.csv"]);
    assert_eq!(names(&root.join("done")), ["skiff.csv"]);
    assert_outputs_complete(&root);
    assert_eq!(names(&root.join("out")).len(), 1);
}

#[test]
fn a_job_over_its_time_or_memory_limit_fails_and_the_daemon_goes_on() {
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("flatloft.toml");
    // the heavy job takes far longer than the timeout, the skiff (nested on four profiles)
    // a quarter second
    std::fs::write(&cfg, "[jobs]\ntimeout_s = 3\n").unwrap();
    let root = d.path().join("t");
    std::fs::create_dir_all(root.join("inbox")).unwrap();
    std::fs::write(root.join("inbox/duct.csv"), heavy_duct()).unwrap();
    std::fs::write(root.join("inbox/skiff.csv"), example("skiff_offsets.csv")).unwrap();
    let out = once_with(&root, &cfg);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(names(&root.join("done")), ["skiff.csv"]);
    let err: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("failed/duct.csv.error.json")).unwrap()).unwrap();
    assert_eq!(err["stage"], "timeout", "{err}");
    // memory
    std::fs::write(&cfg, "[jobs]\nmax_memory_mb = 1\n").unwrap();
    let root = d.path().join("m");
    std::fs::create_dir_all(root.join("inbox")).unwrap();
    std::fs::write(root.join("inbox/duct.obj"), example("duct.obj")).unwrap();
    let out = once_with(&root, &cfg);
    assert!(out.status.success());
    let err: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("failed/duct.obj.error.json")).unwrap()).unwrap();
    assert_eq!(err["stage"], "memory", "{err}");
    assert_outputs_complete(&root);
}

#[test]
fn config_errors_and_an_unwritable_out_exit_non_zero_clearly() {
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("bad.toml");
    for (text, key) in [
        ("[watch]\nquiet_ms = -5\n", "quiet_ms"),
        ("[jobs]\nworkerz = 2\n", "workerz"),
        ("[output]\nprofiles = [\"dxf-for-my-cutter\"]\n", "dxf-for-my-cutter"),
        ("[log]\nlevel = \"loud=?=\"\n", "log.level"),
        // values that would overflow a duration or a byte count later
        ("[jobs]\ntimeout_s = 1e20\n", "jobs.timeout_s"),
        ("[jobs]\nmax_memory_mb = 17592186044416\n", "jobs.max_memory_mb"),
        ("[jobs]\nstop_timeout_s = -1\n", "jobs.stop_timeout_s"),
        ("[jobs]\nmax_crashes = 0\n", "jobs.max_crashes"),
        ("[watch]\npoll_ms = 1\n", "watch.poll_ms"),
        ("[jobs]\nworkers = 100000\n", "jobs.workers"),
    ] {
        std::fs::write(&cfg, text).unwrap();
        for mode in ["--once", "--check"] {
            let out = flatloft()
                .arg("watch")
                .arg(d.path().join("h"))
                .args([mode, "--config"])
                .arg(&cfg)
                .output()
                .unwrap();
            assert_eq!(out.status.code(), Some(2), "{text}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(key) && err.contains("bad.toml"), "{text}: {err}");
        }
    }
    std::fs::write(&cfg, "[output]\nprofiles = [\"laser-svg\"]\n").unwrap();
    let out = flatloft()
        .arg("watch")
        .arg(d.path().join("h"))
        .args(["--check", "--config"])
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("profiles laser-svg"));
    assert!(!d.path().join("h").exists(), "nothing created for a bad config");
    // out/ is not a writable folder
    let root = d.path().join("r");
    std::fs::create_dir_all(root.join("inbox")).unwrap();
    std::fs::write(root.join("out"), "not a folder").unwrap();
    std::fs::write(root.join("inbox/a.csv"), example("skiff_offsets.csv")).unwrap();
    let out = flatloft().arg("watch").arg(&root).arg("--once").output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("out"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(names(&root.join("inbox")), ["a.csv"], "the input is not moved");
}

#[test]
fn very_long_names_stay_inside_out() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(d.path().join("inbox")).unwrap();
    let long = format!("{}.csv", "ü-..-".repeat(40));
    assert!(long.len() < 255);
    std::fs::write(d.path().join("inbox").join(&long), example("skiff_offsets.csv")).unwrap();
    let out = flatloft().arg("watch").arg(d.path()).arg("--once").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(names(&d.path().join("done")), [long]);
    let jobs = names(&d.path().join("out"));
    assert_eq!(jobs.len(), 1);
    assert!(
        !jobs[0].contains('/') && !jobs[0].starts_with('.') && jobs[0].chars().count() <= 140,
        "{jobs:?}"
    );
}

#[test]
fn two_daemons_on_one_folder_do_each_job_once() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(d.path().join("inbox")).unwrap();
    let files = [
        "cone_ellipses.json",
        "oblique_cylinder.csv",
        "wigley_stations.csv",
        "skiff_offsets.csv",
    ];
    for k in 0..12 {
        let src = files[k % files.len()];
        std::fs::write(d.path().join("inbox").join(format!("{k:02}-{src}")), distinct(src, k)).unwrap();
    }
    let a = flatloft().arg("watch").arg(d.path()).arg("--once").spawn().unwrap();
    let b = flatloft().arg("watch").arg(d.path()).arg("--once").spawn().unwrap();
    for mut c in [a, b] {
        assert!(c.wait().unwrap().success());
    }
    assert_eq!(names(&d.path().join("done")).len(), 12, "every input once in done/");
    assert_eq!(names(&d.path().join("out")).len(), 12, "every job once in out/");
    assert!(names(&d.path().join("failed")).is_empty());
}

/// One hot folder per cutting machine: each folder's config names its profiles, one of them
/// a user's own profile from `profiles_dir`, and each job writes exactly those files with
/// that profile's settings.
#[test]
fn each_hot_folder_writes_its_own_profiles_and_user_profiles_work() {
    let d = tempfile::tempdir().unwrap();
    let profiles = d.path().join("profiles");
    std::fs::create_dir_all(&profiles).unwrap();
    // a user's profile: a narrow vinyl cutter driven by SVG, green cut lines
    std::fs::write(
        profiles.join("vinyl.toml"),
        "name = \"vinyl\"\nformat = \"svg\"\nfile = \"vinyl.svg\"\nsheet_width_mm = 600.0\n\
         spacing_mm = 4.0\n[colors]\ncut = \"#00aa00\"\nmark = \"#0000ff\"\nengrave = \"#000000\"\n",
    )
    .unwrap();
    let folders = [
        ("laser", "profiles = [\"laser-svg\"]".to_string(), vec!["pattern.svg"]),
        (
            "yard",
            format!(
                "profiles = [\"vinyl\", \"shipyard-plate\"]\nprofiles_dir = \"{}\"",
                profiles.display()
            ),
            vec!["plates.dxf", "vinyl.svg"],
        ),
    ];
    for (name, output, files) in &folders {
        let root = d.path().join(name);
        std::fs::create_dir_all(root.join("inbox")).unwrap();
        std::fs::write(root.join("inbox/skiff.csv"), example("skiff_offsets.csv")).unwrap();
        let cfg = d.path().join(format!("{name}.toml"));
        std::fs::write(&cfg, format!("[output]\n{output}\n")).unwrap();
        let out = once_with(&root, &cfg);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let jobs = names(&root.join("out"));
        assert_eq!(jobs.len(), 1, "{name}");
        let job = root.join("out").join(&jobs[0]);
        let mut expect: Vec<&str> = files.clone();
        expect.extend(["report.html", "report.json", "strain.png", "surface.obj"]);
        expect.sort();
        assert_eq!(names(&job), expect, "{name}");
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(job.join("report.json")).unwrap()).unwrap();
        let written: Vec<(String, String)> = report["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|o| !o["profile"].is_null())
            .map(|o| {
                (
                    o["file"].as_str().unwrap().into(),
                    o["profile"].as_str().unwrap().into(),
                )
            })
            .collect();
        assert_eq!(written.len(), files.len(), "{name}: {written:?}");
        if *name == "yard" {
            assert!(written.contains(&("vinyl.svg".into(), "vinyl".into())), "{written:?}");
            let svg = std::fs::read_to_string(job.join("vinyl.svg")).unwrap();
            assert!(
                svg.contains("#00aa00") && !svg.contains("#ff0000"),
                "the user's cut colour"
            );
            let width: f64 = svg
                .split("width=\"")
                .nth(1)
                .and_then(|r| r.split("mm\"").next())
                .and_then(|w| w.parse().ok())
                .unwrap();
            assert!(width <= 600.0 + 1e-9, "the user's sheet width: {width} mm");
        }
    }
}

#[test]
fn systemd_hears_ready_status_watchdog_reload_and_stopping() {
    use std::os::unix::net::UnixDatagram;
    let d = tempfile::tempdir().unwrap();
    let sock_path = d.path().join("notify.sock");
    let sock = UnixDatagram::bind(&sock_path).unwrap();
    sock.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
    let cfg = d.path().join("flatloft.toml");
    std::fs::write(&cfg, "[log]\nformat = \"json\"\nlevel = \"info\"\n").unwrap();
    let root = d.path().join("hot");
    let child = flatloft()
        .arg("watch")
        .arg(&root)
        .arg("--config")
        .arg(&cfg)
        .env("NOTIFY_SOCKET", &sock_path)
        .env("WATCHDOG_USEC", "400000")
        .env_remove("FLATLOFT_LOG")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut seen = String::new();
    let recv_until = |what: &str, seen: &mut String| {
        let end = Instant::now() + Duration::from_secs(20);
        let mut buf = [0u8; 4096];
        while !seen.contains(what) && Instant::now() < end {
            if let Ok(n) = sock.recv(&mut buf) {
                seen.push_str(&String::from_utf8_lossy(&buf[..n]));
                seen.push('\n');
            }
        }
        seen.contains(what)
    };
    assert!(recv_until("READY=1", &mut seen), "{seen}");
    assert!(seen.contains("STATUS=watching"), "{seen}");
    std::fs::write(root.join("inbox/s.csv"), example("skiff_offsets.csv")).unwrap();
    assert!(recv_until("1 done", &mut seen), "STATUS counts the job: {seen}");
    assert!(recv_until("WATCHDOG=1", &mut seen), "{seen}");
    let kill = |sig: &str| {
        Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(child.id().to_string())
            .status()
            .unwrap()
    };
    kill("HUP");
    assert!(recv_until("RELOADING=1", &mut seen), "{seen}");
    kill("TERM");
    assert!(recv_until("STOPPING=1", &mut seen), "{seen}");
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    // JSON log lines, as configured
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(!lines.is_empty());
    for l in lines {
        let v: serde_json::Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l}"));
        assert!(v.get("level").is_some(), "{l}");
    }
}
