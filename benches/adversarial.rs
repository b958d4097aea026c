//! Small inputs that would take gigabytes or minutes: `cargo bench --bench adversarial`.
//!
//! Each input is generated, then `flatloft run` (or `inspect`) on it is timed with its peak
//! resident memory (VmHWM, sampled every 5 ms). The target: every one refused with an error
//! naming its limit, or finished, within 5 s and 1 GiB. A run is stopped at 60 s and capped at
//! 8 GiB of address space whatever the binary does, so an older binary can be measured too:
//! `FLATLOFT_BIN=/path/to/flatloft cargo bench --bench adversarial` prints its table.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[path = "../tests/integration/adversarial.rs"]
mod adversarial;
use adversarial::*;

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("watch/examples")
}

/// Peak resident memory of a process so far, bytes (VmHWM).
fn peak(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

/// Run `bin command file` under the hard caps; (seconds, peak bytes, exit code, last stderr line).
fn measure(bin: &Path, command: &str, file: &Path, out: &Path) -> (f64, u64, Option<i32>, String) {
    let err_path = out.with_extension("stderr");
    let mut cmd = Command::new("prlimit");
    cmd.arg(format!("--as={}", 8u64 << 30)).arg(bin).arg(command).arg(file);
    if command == "run" {
        cmd.arg("--out").arg(out);
    }
    let started = Instant::now();
    let mut child = cmd
        .env("FLATLOFT_LOG", "error")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap();
    let mut hwm = 0;
    // prlimit execs the binary in its own process, so the pid is the binary's
    let status = loop {
        if let Some(p) = peak(child.id()) {
            hwm = hwm.max(p);
        }
        if let Some(st) = child.try_wait().unwrap() {
            break st.code();
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let secs = started.elapsed().as_secs_f64();
    let err = std::fs::read_to_string(&err_path).unwrap_or_default();
    let last = err
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .to_string();
    (secs, hwm, status, last)
}

fn main() {
    let bin = std::env::var_os("FLATLOFT_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_flatloft")));
    let dir = std::env::temp_dir().join(format!("flatloft-adversarial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cone = std::fs::read(examples().join("cone_ellipses.json")).unwrap();
    let cases: Vec<(&str, &str, &str, Vec<u8>)> = vec![
        ("cone x 1e6 (match marks)", "run", "cone6.json", scaled_cone(&cone, 1e6)),
        (
            "cone x 1e10 (coordinates)",
            "run",
            "cone10.json",
            scaled_cone(&cone, 1e10),
        ),
        ("coordinates 1e80", "inspect", "big80.json", big_coordinates("1e80")),
        ("coordinates 1e300", "inspect", "big300.json", big_coordinates("1e300")),
        ("LWPOLYLINE bulge bomb, 1 MB", "run", "bulges.dxf", bulge_bomb()),
        ("zigzag, 2 x 60k points", "inspect", "zigzag.csv", zigzag()),
        ("noisy, 2 x 30k points", "run", "noisy.csv", noisy(2, 30_000, 0.3)),
        (
            "noisy, 2 x 250k points (at the point limit)",
            "run",
            "noisy500k.csv",
            noisy(2, 250_000, 0.3),
        ),
        ("noisy, 2 x 500k points", "run", "noisy1m.csv", noisy(2, 500_000, 0.3)),
        ("wavy sections, 2 x 6k points", "run", "wavy.csv", wavy()),
        (
            "cone, z 600 -> 2.0000000001",
            "run",
            "mutant.json",
            mutant(&String::from_utf8_lossy(&cone)),
        ),
    ];
    println!("binary: {}", bin.display());
    println!(
        "{:<44} {:>8} {:>9} {:>5}  outcome",
        "input", "time s", "peak MiB", "exit"
    );
    let mut worst = (0.0f64, 0u64);
    let mut report = |name: &str, (secs, hwm, code, last): (f64, u64, Option<i32>, String)| {
        worst = (worst.0.max(secs), worst.1.max(hwm));
        let code = code.map(|c| c.to_string()).unwrap_or_else(|| "kill".into());
        let last: String = last.chars().take(110).collect();
        println!(
            "{name:<44} {secs:>8.2} {:>9.0} {code:>5}  {last}",
            hwm as f64 / 1048576.0
        );
    };
    for (name, command, file, body) in &cases {
        let path = dir.join(file);
        std::fs::write(&path, body).unwrap();
        report(name, measure(&bin, command, &path, &dir.join("out")));
    }
    // a sparse file of 3 GiB: its size is told before a byte is read
    let huge = dir.join("huge.csv");
    std::fs::File::create(&huge).unwrap().set_len(3 << 30).unwrap();
    report("sparse file, 3 GiB", measure(&bin, "run", &huge, &dir.join("out")));
    println!(
        "worst: {:.2} s, {:.0} MiB (target: each within 5 s and 1024 MiB)",
        worst.0,
        worst.1 as f64 / 1048576.0
    );
    let _ = std::fs::remove_dir_all(&dir);
}
