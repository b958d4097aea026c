//! deploy/: the systemd unit passes `systemd-analyze verify` without a warning (a misspelt
//! key is only a warning there, so any output fails) and `systemd-analyze security` below
//! exposure 0.5; the template unit of deploy/instance.sh (a hot folder per machine) differs
//! from it only per instance and verifies too; the sample config is valid (see also the
//! config unit tests).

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
    let text = std::fs::read_to_string(root().join("deploy/flatloft.service")).unwrap();
    write_unit(dir, "flatloft.service", &text, extra)
}

fn write_unit(dir: &std::path::Path, name: &str, text: &str, extra: &str) -> std::path::PathBuf {
    let text = text
        .replace("/usr/local/bin/flatloft", env!("CARGO_BIN_EXE_flatloft"))
        .replace("[Install]", &format!("{extra}[Install]"));
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `systemd-analyze verify` of `unit` passes and says nothing about it.
fn assert_verifies(unit: &std::path::Path, name: &str) {
    let out = Command::new("systemd-analyze")
        .args(["verify", "--man=no"])
        .arg(unit)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains(name)).collect();
    assert!(out.status.success() && warnings.is_empty(), "{err}");
}

#[test]
fn the_unit_verifies_without_warnings_and_is_hardened() {
    if !analyze() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let u = unit(d.path(), "");
    assert_verifies(&u, "flatloft.service");
    let out = Command::new("systemd-analyze")
        .args(["security", "--offline=yes", "--threshold=5"])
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
    let cfg = flatloft::daemon::Config::load(&root().join("deploy/flatloft.toml")).unwrap();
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

/// deploy/instance.sh's template unit (one more hot folder per machine, flatloft@NAME) is
/// flatloft.service with only the folder and config made per instance, and an instance of it
/// verifies as cleanly.
#[test]
fn the_template_unit_for_more_hot_folders_keeps_the_hardening() {
    let out = Command::new("bash")
        .arg(root().join("deploy/instance.sh"))
        .arg("--print-unit")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let template = String::from_utf8(out.stdout).unwrap();
    let plain = std::fs::read_to_string(root().join("deploy/flatloft.service")).unwrap();
    let changed: Vec<(&str, &str)> = plain.lines().zip(template.lines()).filter(|(a, b)| a != b).collect();
    assert_eq!(plain.lines().count(), template.lines().count());
    for (a, b) in &changed {
        assert!(b.contains("%i"), "{a} -> {b}");
        assert!(
            !a.starts_with("ExecStart") || b.ends_with("--config /etc/flatloft/%i.toml"),
            "{b}"
        );
    }
    for key in ["ExecStart=", "ReadWritePaths=", "RequiresMountsFor="] {
        assert!(changed.iter().any(|(a, _)| a.starts_with(key)), "{key} is per instance");
    }
    if !analyze() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    write_unit(d.path(), "flatloft@.service", &template, "");
    assert_verifies(&d.path().join("flatloft@laser.service"), "flatloft@");
}

/// deploy/install.sh builds as the user and installs as root: run with stand-ins for sudo,
/// cargo and the install commands (each logs how it was called and as whom), the build goes
/// through `sudo -u $SUDO_USER` when the script runs as root, every install step runs as
/// root, and as root without a sudo user it refuses before doing anything.
#[test]
fn install_sh_builds_as_the_user_and_installs_as_root() {
    let d = tempfile::tempdir().unwrap();
    let bin = d.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let log = d.path().join("log");
    for tool in [
        "sudo",
        "cargo",
        "install",
        "systemd-sysusers",
        "systemd-tmpfiles",
        "systemctl",
    ] {
        let p = bin.join(tool);
        std::fs::write(
            &p,
            format!("#!/bin/sh\necho \"{tool} uid=$(id -u) $*\" >> {}\n", log.display()),
        )
        .unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let root_user = Command::new("id").arg("-u").output().unwrap().stdout == b"0\n";
    let run = |sudo_user: Option<&str>| {
        let _ = std::fs::remove_file(&log);
        let mut c = Command::new("bash");
        c.arg(root().join("deploy/install.sh"))
            .env("PATH", &path)
            .env_remove("SUDO_USER");
        if let Some(u) = sudo_user {
            c.env("SUDO_USER", u);
        }
        let out = c.output().unwrap();
        (out.status.code(), std::fs::read_to_string(&log).unwrap_or_default())
    };
    if root_user {
        let (code, calls) = run(Some("builder"));
        assert_eq!(code, Some(0), "{calls}");
        let lines: Vec<&str> = calls.lines().collect();
        assert_eq!(
            lines[0], "sudo uid=0 -u builder -H bash -lc cargo build --release --locked",
            "the build first, as the user: {calls}"
        );
        assert!(!calls.contains("\ncargo "), "no build as root: {calls}");
        assert!(lines[1..].iter().all(|l| l.contains("uid=0")), "{calls}");
        assert!(
            calls.contains("install uid=0 -Dm755 target/release/flatloft /usr/local/bin/flatloft"),
            "{calls}"
        );
        assert!(calls.contains("systemctl uid=0 enable --now flatloft"), "{calls}");
        let (code, calls) = run(None);
        assert_eq!(code, Some(2));
        assert!(calls.is_empty(), "nothing done: {calls}");
    } else {
        let (code, calls) = run(None);
        assert_eq!(code, Some(0), "{calls}");
        let lines: Vec<&str> = calls.lines().collect();
        assert!(
            lines[0].starts_with("cargo uid=") && lines[0].ends_with("build --release --locked"),
            "{calls}"
        );
        assert!(
            lines[1..].iter().all(|l| l.starts_with("sudo ")),
            "every install step through sudo: {calls}"
        );
    }
}
