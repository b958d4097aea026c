//! The service against hostile and unlucky files: names that only fit in characters, not in
//! bytes; links, folders, pipes and non-UTF-8 names in the inbox; an input that kills the
//! service each time (the crash ledger); and small inputs that would take gigabytes or
//! minutes, refused by limits known before the work (config ranges: hotfolder.rs). Every wait is
//! bounded; no test measures speed.

use std::os::unix::ffi::OsStrExt;
use std::path::Path;
use std::time::Duration;

use crate::adversarial;
use crate::hotfolder::{Daemon, example, flatloft, heavy_duct, names, wait_for};

fn once(root: &Path) -> std::process::Output {
    flatloft()
        .arg("watch")
        .arg(root)
        .arg("--once")
        .env("FLATLOFT_LOG", "info")
        .output()
        .unwrap()
}

fn error_report(failed: &Path, name: &str) -> serde_json::Value {
    let p = failed.join(format!("{name}.error.json"));
    let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    // every error report is the service's type, with nothing more and nothing less
    let typed: flatloft::report::ErrorReport =
        serde_json::from_slice(&bytes).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(!typed.file.is_empty(), "{}", p.display());
    serde_json::from_slice(&bytes).unwrap()
}

/// Every entry of `dir`, with its name's length in bytes.
fn lengths(dir: &Path) -> Vec<(String, usize)> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let n = e.unwrap().file_name();
            (n.to_string_lossy().to_string(), n.as_bytes().len())
        })
        .collect()
}

#[test]
fn names_that_fit_only_in_characters_never_stop_the_service() {
    let d = tempfile::tempdir().unwrap();
    let inbox = d.path().join("inbox");
    std::fs::create_dir_all(&inbox).unwrap();
    // a job name of 120 two-byte letters: 240 bytes before `-<id>` and the temporary prefix
    let cone = String::from_utf8(example("cone_ellipses.json")).unwrap();
    let zh = cone.replacen("\"cone_ellipses\"", &format!("\"{}\"", "ж".repeat(120)), 1);
    std::fs::write(inbox.join("zh.json"), zh).unwrap();
    // a failing input whose `.error.json` would pass 255 bytes
    let long_bad = format!("{}.csv", "b".repeat(246));
    std::fs::write(inbox.join(&long_bad), "curve,x,y\nA,0,0\n").unwrap();
    // a 255-byte name dropped twice: `done/<name>.1` would pass 255 bytes
    let full = format!("{}.csv", "c".repeat(251));
    assert_eq!(full.len(), 255);
    std::fs::write(inbox.join(&full), example("skiff_offsets.csv")).unwrap();
    let out = once(d.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::write(inbox.join(&full), example("skiff_offsets.csv")).unwrap();
    let out = once(d.path());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(names(&inbox).is_empty(), "{:?}", names(&inbox));
    for dir in ["done", "failed", "out"] {
        for (n, len) in lengths(&d.path().join(dir)) {
            assert!(len <= 255, "{dir}/{n}: {len} bytes");
        }
    }
    let done = names(&d.path().join("done"));
    assert_eq!(done.len(), 3, "{done:?}");
    assert!(done.iter().any(|n| n.ends_with(".1")), "{done:?}");
    let failed = names(&d.path().join("failed"));
    assert_eq!(failed.len(), 2, "{failed:?}");
    let report = failed.iter().find(|n| n.ends_with(".error.json")).unwrap();
    let err = error_report(&d.path().join("failed"), report.trim_end_matches(".error.json"));
    assert_eq!(
        err["file"],
        long_bad.as_str(),
        "the report names the file as it was dropped"
    );
    assert!(names(&d.path().join("out")).iter().any(|j| j.starts_with('ж')));
}

#[test]
fn links_folders_pipes_and_odd_names_go_to_failed_and_nothing_secret_leaks() {
    let d = tempfile::tempdir().unwrap();
    let inbox = d.path().join("hot/inbox");
    std::fs::create_dir_all(&inbox).unwrap();
    // a file the dropper may not read: a symlink or a hard link would make the service read it
    let secret = d.path().join("secret.csv");
    std::fs::write(&secret, "x,y,z\nTOPSECRET-42,0,0\n").unwrap();
    std::os::unix::fs::symlink(&secret, inbox.join("link.csv")).unwrap();
    std::os::unix::fs::symlink(d.path().join("nowhere.csv"), inbox.join("dangling.csv")).unwrap();
    std::fs::hard_link(&secret, inbox.join("hard.csv")).unwrap();
    std::fs::create_dir(inbox.join("folder.csv")).unwrap();
    let fifo = Path::new(&inbox).join("pipe.csv");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let odd = std::ffi::OsStr::from_bytes(b"odd\xff.csv");
    std::fs::write(inbox.join(odd), example("skiff_offsets.csv")).unwrap();
    std::fs::write(inbox.join("good.csv"), example("skiff_offsets.csv")).unwrap();
    // 3 GiB of nothing: refused by its size, told before a byte is read or hashed
    std::fs::File::create(inbox.join("huge.csv"))
        .unwrap()
        .set_len(3 << 30)
        .unwrap();
    let out = once(&d.path().join("hot"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // a folder stays (it may hold the airfoil files a wing JSON names) and is logged
    assert_eq!(names(&inbox), ["folder.csv"], "nothing else is left");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("not a job"),
        "the folder is logged"
    );
    assert_eq!(names(&d.path().join("hot/done")), ["good.csv"]);
    let failed = d.path().join("hot/failed");
    for (name, says) in [
        ("link.csv", "symbolic link"),
        ("dangling.csv", "symbolic link"),
        ("hard.csv", "2 hard links"),
        ("pipe.csv", "a named pipe"),
        ("odd\u{fffd}.csv", "not UTF-8"),
        ("huge.csv", "3221225472 bytes, over the limit"),
    ] {
        let err = error_report(&failed, name);
        let message = err["message"].as_str().unwrap();
        assert!(message.contains(says), "{name}: {message}");
        assert!(failed.join(name).symlink_metadata().is_ok(), "{name} is in failed/");
    }
    for e in std::fs::read_dir(&failed).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() && p.to_string_lossy().ends_with(".error.json") {
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(!text.contains("TOPSECRET"), "{}: {text}", p.display());
        }
    }
    assert_eq!(std::fs::read_to_string(&secret).unwrap(), "x,y,z\nTOPSECRET-42,0,0\n");
    // a stray alone, just made, is waited for by --once too
    let alone = d.path().join("alone");
    std::fs::create_dir_all(alone.join("inbox")).unwrap();
    std::os::unix::fs::symlink(&secret, alone.join("inbox/late.csv")).unwrap();
    let out = once(&alone);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        names(&alone.join("inbox")).is_empty(),
        "{:?}",
        names(&alone.join("inbox"))
    );
    assert_eq!(error_report(&alone.join("failed"), "late.csv")["stage"], "input");
}

#[test]
fn a_folder_that_cannot_be_written_stops_the_service_naming_it_and_keeps_the_input() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let mut svc = flatloft()
        .arg("watch")
        .arg(root)
        .env("FLATLOFT_LOG", "error")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for(Duration::from_secs(20), || root.join("failed").is_dir()));
    std::thread::sleep(Duration::from_millis(200));
    // failed/ turns into a file under the running service: the next failing job cannot be
    // reported, which is the folder's fault, not the job's
    std::fs::remove_dir(root.join("failed")).unwrap();
    std::fs::write(root.join("failed"), "not a folder").unwrap();
    std::fs::write(root.join("inbox/bad.csv"), "curve,x,y\nA,0,0\n").unwrap();
    assert!(
        wait_for(Duration::from_secs(30), || svc.try_wait().unwrap().is_some()),
        "the service stops"
    );
    let out = svc.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("failed") && err.contains("bad.csv"), "{err}");
    assert!(
        err.lines().all(|l| l.matches("hot folder").count() <= 1),
        "said twice: {err}"
    );
    // the input is kept (in processing/, put back at the next start)
    let kept = std::fs::read_dir(root.join("processing"))
        .unwrap()
        .filter_map(|e| e.ok())
        .any(|e| e.path().join("bad.csv").exists());
    assert!(kept, "{:?}", names(&root.join("processing")));
    std::fs::remove_file(root.join("failed")).unwrap();
    let out = once(root);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(names(&root.join("failed")), ["bad.csv", "bad.csv.error.json"]);
}

#[test]
fn an_input_that_kills_the_service_twice_goes_to_failed_not_round_again() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    std::fs::create_dir_all(root.join("inbox")).unwrap();
    std::fs::write(root.join("inbox/duct.csv"), heavy_duct()).unwrap();
    // the service dies (kill -9) twice while the job is in processing/
    for _ in 0..2 {
        let mut svc = Daemon::start(root, &[]);
        let claimed = || {
            std::fs::read_dir(root.join("processing")).is_ok_and(|rd| {
                rd.filter_map(|e| e.ok())
                    .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                    .any(|e| e.path().join("duct.csv").exists())
            })
        };
        assert!(wait_for(Duration::from_secs(30), claimed), "the job was claimed");
        svc.0.kill().unwrap();
        svc.0.wait().unwrap();
    }
    let out = once(root);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(names(&root.join("inbox")).is_empty());
    assert!(names(&root.join("done")).is_empty());
    let err = error_report(&root.join("failed"), "duct.csv");
    assert_eq!(err["stage"], "crash", "{err}");
    assert!(
        err["message"].as_str().unwrap().contains("crashed the service 2 times"),
        "{err}"
    );
    // the ledger forgets it: dropped again, it is tried again (once more than it failed)
    let ledger = root.join("processing/.crashes");
    assert!(!ledger.exists() || names(&ledger).is_empty(), "{:?}", names(&ledger));
}

/// `flatloft run` on one generated input; its exit status and stderr.
fn run(dir: &Path, name: &str, body: &[u8], extra: &[&str]) -> (Option<i32>, String) {
    let input = dir.join(name);
    std::fs::write(&input, body).unwrap();
    let out = flatloft()
        .arg("run")
        .arg(&input)
        .arg("--out")
        .arg(dir.join("out"))
        .args(extra)
        .env("FLATLOFT_LOG", "error")
        .output()
        .unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).to_string())
}

#[test]
fn small_inputs_that_would_take_gigabytes_are_refused_by_their_limits() {
    let d = tempfile::tempdir().unwrap();
    // a 5 KB cone a million times too large: 32 million match marks
    let cone = example("cone_ellipses.json");
    let (code, err) = run(d.path(), "cone.json", &adversarial::scaled_cone(&cone, 1e6), &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("match marks") && err.contains("mark_spacing_mm"), "{err}");
    // ten billion times: past the coordinate limit
    let (code, err) = run(d.path(), "cone10.json", &adversarial::scaled_cone(&cone, 1e10), &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("1e12 mm"), "{err}");
    // coordinates whose squares overflow: refused, not "all points coincide", no panic
    for v in ["1e80", "1e300"] {
        let (code, err) = run(d.path(), "big.json", &adversarial::big_coordinates(v), &[]);
        assert_eq!(code, Some(1), "{err}");
        assert!(err.contains("1e12 mm") && !err.contains("coincide"), "{err}");
    }
    // a DXF of tight bulges: counted against the point limit as they are sampled
    let (code, err) = run(
        d.path(),
        "bulges.dxf",
        &adversarial::bulge_bomb(),
        &["--max-points", "200000"],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("over the limit of 200000") && err.contains("--max-points"),
        "{err}"
    );
    // a 3 GiB sparse file: refused by its size before a byte is read
    let big = d.path().join("huge.csv");
    std::fs::File::create(&big).unwrap().set_len(3 << 30).unwrap();
    let out = flatloft()
        .arg("run")
        .arg(&big)
        .arg("--out")
        .arg(d.path().join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(&format!("{} bytes", 3u64 << 30)), "{err}");
    // two closed curves of 60,000 points each, every segment spanning the whole x range: the
    // self-intersection and coincidence tests see each segment's neighbours only
    let out = flatloft()
        .args(["inspect"])
        .arg({
            let p = d.path().join("zigzag.csv");
            std::fs::write(&p, adversarial::zigzag()).unwrap();
            p
        })
        .output()
        .unwrap();
    // each curve is simple (its self-intersection test ran through), and the two coincide
    // within half a percent of their length
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("coincide"), "{err}");
    // densely wavy sections: more lattice nodes than a strip may have, refused before assembly
    for (name, body) in [
        ("wavy.csv", adversarial::wavy()),
        ("noisy.csv", adversarial::noisy(2, 30_000, 0.3)),
    ] {
        let (code, err) = run(d.path(), name, &body, &[]);
        assert_eq!(code, Some(1), "{name}: {err}");
        assert!(
            err.contains("lattice nodes") && err.contains("--max-strip-nodes"),
            "{name}: {err}"
        );
    }
    // a height moved next to another section's: a degenerate strip, refused or done, no panic
    let mutant = adversarial::mutant(std::str::from_utf8(&cone).unwrap());
    let (code, err) = run(d.path(), "mutant.json", &mutant, &[]);
    assert!(matches!(code, Some(0 | 1)) && !err.contains("panicked"), "{err}");
}

#[test]
fn run_keeps_inputs_with_one_job_name_apart_and_has_the_workers_limits() {
    let d = tempfile::tempdir().unwrap();
    let a = d.path().join("a");
    let b = d.path().join("b");
    for dir in [&a, &b] {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("cone.json"), example("cone_ellipses.json")).unwrap();
    }
    let out = flatloft()
        .arg("run")
        .arg(a.join("cone.json"))
        .arg(b.join("cone.json"))
        .arg("--out")
        .arg(d.path().join("out"))
        .args(["--profile", "laser-svg"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(names(&d.path().join("out")), ["cone_ellipses", "cone_ellipses-2"]);
    assert!(err.contains("also"), "{err}");
    // the report names the file, not the path it was given by
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.path().join("out/cone_ellipses/report.json")).unwrap()).unwrap();
    assert_eq!(report["input"]["file"], "cone.json");
    // the time limit stops the process, naming the input and the flag
    let (code, err) = run(d.path(), "duct.csv", heavy_duct().as_bytes(), &["--timeout-s", "0.3"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("duct.csv") && err.contains("--timeout-s"), "{err}");
    let out = flatloft()
        .args(["run", "x.json", "--timeout-s", "1e20"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn logs_have_no_colour_off_a_terminal_and_rust_log_sets_the_level() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("cone.json");
    std::fs::write(&input, example("cone_ellipses.json")).unwrap();
    let run = |level: &str| {
        let out = flatloft()
            .arg("run")
            .arg(&input)
            .arg("--out")
            .arg(d.path().join("out"))
            .args(["--profile", "laser-svg"])
            .env_remove("FLATLOFT_LOG")
            .env("RUST_LOG", level)
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    let info = run("info");
    assert!(info.contains("INFO") && !info.contains('\u{1b}'), "{info}");
    let warn = run("warn");
    assert!(!warn.contains("INFO"), "{warn}");
}

/// `run --log-format json` writes one JSON object per line, and off a terminal a line per
/// stage says when each ended; on a terminal (a pseudo-terminal from `script`) a progress bar
/// names the stage running instead, and `--no-progress` turns it off.
#[test]
fn run_logs_json_and_a_line_per_stage_off_a_terminal_and_a_progress_bar_on_one() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("cone.json");
    std::fs::write(&input, example("cone_ellipses.json")).unwrap();
    let out = flatloft()
        .arg("run")
        .arg(&input)
        .arg("--out")
        .arg(d.path().join("out"))
        .args(["--profile", "laser-svg", "--log-format", "json"])
        .env_remove("FLATLOFT_LOG")
        .env_remove("RUST_LOG")
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<serde_json::Value> = stderr
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}")))
        .collect();
    let stages: Vec<&str> = lines
        .iter()
        .filter(|l| l["fields"]["message"] == "stage done")
        .filter_map(|l| l["fields"]["stage"].as_str())
        .collect();
    assert_eq!(stages, flatloft::pipeline::STAGES, "{stderr}");
    if std::process::Command::new("script").arg("--version").output().is_err() {
        eprintln!("SKIPPED the progress bar half: `script` (util-linux) is not installed");
        return;
    }
    let bin = env!("CARGO_BIN_EXE_flatloft");
    let on_tty = |extra: &str| {
        let cmd = format!(
            "{bin} run {} --out {} --profile laser-svg {extra}",
            input.display(),
            d.path().join("tty").display()
        );
        let out = std::process::Command::new("script")
            .args(["-qec", &cmd, "/dev/null"])
            .env("FLATLOFT_LOG", "warn")
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    let shown = on_tty("");
    assert!(shown.contains("cone.json [") && shown.contains("outputs"), "{shown}");
    let plain = on_tty("--no-progress");
    assert!(!plain.contains("cone.json ["), "{plain}");
}
