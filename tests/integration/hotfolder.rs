//! The hot folder with the real binary: claim, process, commit, done/failed, duplicates,
//! crash recovery, safe names, poll mode.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn flatloft() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flatloft"))
}

fn example(name: &str) -> Vec<u8> {
    std::fs::read(crate::common::root().join("watch/examples").join(name)).unwrap()
}

fn names(dir: &Path) -> Vec<String> {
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
    assert!(String::from_utf8_lossy(&out.stdout).contains("2 file(s): 1 done, 0 already done, 1 failed"));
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
        String::from_utf8_lossy(&out.stdout).contains("2 file(s): 1 done, 1 already done, 0 failed"),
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
        .args(["--poll-ms", "50", "--quiet-ms", "300"])
        .spawn()
        .unwrap();
    let inbox = d.path().join("inbox");
    let deadline = Instant::now() + Duration::from_secs(20);
    while !inbox.is_dir() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    // a slow writer: the file grows for a while; it must not be read early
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
        // distinct contents: a comment line makes each file its own job
        let mut body = example(src);
        if src.ends_with(".csv") {
            body = [format!("# copy {k}\n").into_bytes(), body].concat();
        } else {
            body = String::from_utf8(body)
                .unwrap()
                .replacen("{", &format!("{{\"_copy\": {k},"), 1)
                .into_bytes();
        }
        std::fs::write(d.path().join("inbox").join(format!("{k:02}-{src}")), body).unwrap();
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
