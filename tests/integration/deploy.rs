//! deploy/: the systemd unit passes `systemd-analyze verify` without a warning (a misspelt
//! key is only a warning there, so any output fails) and `systemd-analyze security` below
//! exposure 2.0; the sample config is valid (see also the config unit tests).

use std::process::Command;

use crate::common::root;

fn analyze() -> bool {
    let ok = Command::new("systemd-analyze")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "systemd-analyze missing under CI (.ci/run installs systemd)"
        );
        eprintln!("SKIPPED deploy checks: systemd-analyze is not installed (apt-get install systemd)");
    }
    ok
}

/// The unit with ExecStart pointing at the built binary (verify needs it to exist).
fn unit(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join("deploy/flatloft.service"))
        .unwrap()
        .replace("/usr/local/bin/flatloft", env!("CARGO_BIN_EXE_flatloft"))
        .replace("[Install]", &format!("{extra}[Install]"));
    let p = dir.join("flatloft.service");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn the_unit_verifies_without_warnings_and_is_hardened() {
    if !analyze() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let u = unit(d.path(), "");
    let out = Command::new("systemd-analyze")
        .args(["verify", "--man=no"])
        .arg(&u)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("flatloft.service")).collect();
    assert!(out.status.success() && warnings.is_empty(), "{err}");
    let out = Command::new("systemd-analyze")
        .args(["security", "--offline=yes", "--threshold=20"])
        .arg(&u)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("Overall exposure level"), "{text}");
}

#[test]
fn a_misspelt_key_is_caught() {
    if !analyze() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let u = unit(d.path(), "[Service]\nProtectSytem=strict\n\n");
    let out = Command::new("systemd-analyze")
        .args(["verify", "--man=no"])
        .arg(&u)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("Unknown key") || err.contains("ProtectSytem"),
        "the check would see it: {err}"
    );
}

#[test]
fn the_sample_config_and_snippets_are_consistent() {
    let cfg = flatloft::daemon::config::Config::load(&root().join("deploy/flatloft.toml")).unwrap();
    let unit = std::fs::read_to_string(root().join("deploy/flatloft.service")).unwrap();
    let dir = cfg.watch.dir.display().to_string();
    assert!(
        unit.contains(&format!("ReadWritePaths={dir}")),
        "the unit may write the hot folder"
    );
    let tmpfiles = std::fs::read_to_string(root().join("deploy/flatloft.tmpfiles")).unwrap();
    for sub in ["inbox", "processing", "out", "done", "failed"] {
        assert!(tmpfiles.contains(&format!("{dir}/{sub}")), "{sub}");
    }
    let stop: u64 = unit
        .lines()
        .find_map(|l| l.strip_prefix("TimeoutStopSec="))
        .and_then(|v| v.trim_end_matches('s').parse().ok())
        .unwrap();
    assert!(cfg.jobs.stop_timeout_s < stop as f64, "jobs stop before systemd kills");
}
