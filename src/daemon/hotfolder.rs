//! The hot folder: inputs dropped into `inbox/` are claimed by renaming them into
//! `processing/`, processed, their outputs committed under `out/<job>-<hash>/` by renaming a
//! finished temporary folder (so a reader never sees half a job), and the input moved to
//! `done/` — or to `failed/` with `<file>.error.json` saying the stage and the message.
//!
//! The claim by rename makes several daemons on one folder take each file once; a crash
//! leaves the input in `processing/`, which the next start puts back into `inbox/`; the
//! content hash in the output folder's name makes a repeated input a no-op.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use crate::contour::Source;
use crate::pipeline::{self, Clock, PipelineConfig};

use super::fs::{FsIncludes, read_limited};

/// The folders under the hot folder's root.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Users drop files here.
    pub inbox: PathBuf,
    /// Claimed files being processed.
    pub processing: PathBuf,
    /// Committed outputs, one folder per job.
    pub out: PathBuf,
    /// Inputs whose outputs are committed.
    pub done: PathBuf,
    /// Inputs that failed, with their error reports.
    pub failed: PathBuf,
}

impl Layout {
    /// The layout under `root` (nothing is created).
    pub fn open(root: &Path) -> Layout {
        Layout {
            inbox: root.join("inbox"),
            processing: root.join("processing"),
            out: root.join("out"),
            done: root.join("done"),
            failed: root.join("failed"),
        }
    }

    /// The layout under `root`, created if missing.
    pub fn create(root: &Path) -> Result<Layout, Critical> {
        let l = Layout::open(root);
        for d in [&l.inbox, &l.processing, &l.out, &l.done, &l.failed] {
            let made = fs::create_dir_all(d).and_then(|_| {
                if d.is_dir() {
                    Ok(())
                } else {
                    Err(std::io::Error::other("it is not a folder"))
                }
            });
            made.map_err(|e| critical(d, format!("cannot create or use this folder: {e}")))?;
        }
        Ok(l)
    }
}

/// Names that are not (yet) jobs: hidden files, partial uploads, editor files.
pub fn ignored(name: &str) -> bool {
    name.starts_with('.')
        || name.starts_with('~')
        || [".part", ".tmp", ".swp", ".error.json"]
            .iter()
            .any(|s| name.ends_with(s))
}

/// What happened to one input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Processed; outputs committed in this folder.
    Done(PathBuf),
    /// Its content was processed before; outputs already in this folder.
    Duplicate(PathBuf),
    /// Failed in a stage; the error report is beside the input in `failed/`.
    Failed(String),
    /// Another daemon claimed it first (or it vanished).
    Taken,
    /// Put back into the inbox (the daemon stopped before the job finished).
    Requeued,
}

/// A critical error: the hot folder itself cannot be used (exit non-zero, let systemd restart).
#[derive(Debug, thiserror::Error)]
#[error("hot folder {path}: {message}")]
pub struct Critical {
    /// The folder or file.
    pub path: String,
    /// What failed.
    pub message: String,
}

fn critical(path: &Path, e: impl std::fmt::Display) -> Critical {
    Critical {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

struct WallClock(std::time::Instant);

impl Clock for WallClock {
    fn now_ms(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64() * 1e3
    }
}

/// A free name for `name` in `dir` (`name`, then `name.1`, `name.2`, …).
fn free_name(dir: &Path, name: &str) -> PathBuf {
    let mut p = dir.join(name);
    let mut k = 1;
    while p.exists() {
        p = dir.join(format!("{name}.{k}"));
        k += 1;
    }
    p
}

/// This daemon's claim folder under `processing/`: `<host>-<pid>`, so that daemons sharing a
/// folder never take back each other's work.
pub fn claim_dir(l: &Layout) -> PathBuf {
    l.processing.join(format!("{}-{}", host(), std::process::id()))
}

fn host() -> String {
    fs::read_to_string("/etc/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "host".into())
}

/// Whether process `pid` (decimal) of this host still runs. A zombie — dead, but not yet
/// reaped by its new parent, which in a container may never happen — counts as gone
/// (proc(5): the state field of /proc/<pid>/stat, after the parenthesised name).
fn alive(pid: &str) -> bool {
    if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return false;
    }
    match fs::read_to_string(Path::new("/proc").join(pid).join("stat")) {
        Ok(stat) => stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.trim_start().chars().next())
            .is_some_and(|state| !matches!(state, 'Z' | 'X' | 'x')),
        Err(_) => false,
    }
}

/// Put back into the inbox what dead daemons left in `processing/`: claim folders of this
/// host whose process is gone, files directly in `processing/`, and claim folders of other
/// hosts untouched for `stale` (a shared folder whose other daemon died).
pub fn requeue(l: &Layout, stale: Duration) -> Result<usize, Critical> {
    let mut n = 0;
    let me = host();
    for e in fs::read_dir(&l.processing).map_err(|e| critical(&l.processing, e))? {
        let e = e.map_err(|e| critical(&l.processing, e))?;
        let path = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if path.is_file() {
            fs::rename(&path, free_name(&l.inbox, &name)).map_err(|er| critical(&path, er))?;
            n += 1;
            continue;
        }
        let dead = match name.rsplit_once('-') {
            Some((h, pid)) if h == me => !alive(pid),
            _ => fs::metadata(&path)
                .and_then(|m| m.modified())
                .is_ok_and(|t| t.elapsed().is_ok_and(|a| a > stale)),
        };
        if !dead || path == claim_dir(l) {
            continue;
        }
        for f in fs::read_dir(&path)
            .map_err(|er| critical(&path, er))?
            .filter_map(|f| f.ok())
        {
            let fname = f.file_name().to_string_lossy().to_string();
            fs::rename(f.path(), free_name(&l.inbox, &fname)).map_err(|er| critical(&f.path(), er))?;
            n += 1;
        }
        let _ = fs::remove_dir(&path);
    }
    Ok(n)
}

/// The job files waiting in the inbox, sorted by name.
pub fn waiting(l: &Layout) -> Result<Vec<PathBuf>, Critical> {
    let mut v: Vec<PathBuf> = fs::read_dir(&l.inbox)
        .map_err(|e| critical(&l.inbox, e))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter(|e| !ignored(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .collect();
    v.sort();
    Ok(v)
}

/// Write `files` into a temporary folder beside `target`, fsync them, then rename the folder
/// to `target` (report.json is the last file written).
fn commit(target: &Path, files: &[(String, Vec<u8>)]) -> std::io::Result<()> {
    let parent = target.parent().unwrap_or(Path::new("."));
    // .tmp-<host>-<pid>-<job>: a later start removes it only if that process is gone
    let tmp = parent.join(format!(
        ".tmp-{}-{}-{}",
        host(),
        std::process::id(),
        target.file_name().and_then(|n| n.to_str()).unwrap_or("job"),
    ));
    if tmp.exists() {
        fs::remove_dir_all(&tmp)?;
    }
    fs::create_dir_all(&tmp)?;
    for (name, bytes) in files {
        let mut f = fs::File::create(tmp.join(name))?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::File::open(&tmp)?.sync_all()?;
    fs::rename(&tmp, target)?;
    // the rename itself is durable once the parent folder is
    fs::File::open(parent)?.sync_all()
}

/// Claim an inbox file by renaming it into this daemon's claim folder. `None` when it is gone
/// (another daemon took it, or its writer removed it).
pub fn claim(l: &Layout, input: &Path) -> Result<Option<PathBuf>, Critical> {
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let mine = claim_dir(l);
    fs::create_dir_all(&mine).map_err(|e| critical(&mine, e))?;
    let claimed = free_name(&mine, &name);
    Ok(fs::rename(input, &claimed).is_ok().then_some(claimed))
}

/// The name an input had in the inbox (its claimed copy may carry a `.N` suffix).
fn original_name(claimed: &Path) -> String {
    claimed
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Process a claimed input: read it, skip it when its content was done before (unless
/// `skip_duplicates` is off), run the pipeline, commit the outputs, move the input on. A panic
/// in the pipeline fails the job (stage `internal`), never the caller.
pub fn run_claimed(
    l: &Layout,
    claimed: &Path,
    cfg: &PipelineConfig,
    skip_duplicates: bool,
) -> Result<Outcome, Critical> {
    let name = original_name(claimed);
    let bytes = match read_limited(claimed, cfg.read.limits.max_file_bytes) {
        Ok(b) => b,
        Err(e) => return fail(l, claimed, &name, "", "read", &e.to_string()),
    };
    let hash = blake3::hash(&bytes).to_hex().to_string();
    let short = &hash[..12];
    // the same content was done before: not processed twice
    if skip_duplicates && let Some(existing) = committed_with_hash(&l.out, short) {
        move_to(claimed, &l.done, &name)?;
        return Ok(Outcome::Duplicate(existing));
    }
    // includes (airfoil files of a wing JSON) resolve beside the file as it was dropped
    let mut includes = FsIncludes::new(l.inbox.clone(), cfg.read.limits.max_file_bytes);
    let mut clock = WallClock(std::time::Instant::now());
    let span = tracing::info_span!("job", file = name.as_str(), hash = short);
    let _g = span.enter();
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pipeline::process(&bytes, &Source::new(name.clone()), &mut includes, cfg, &mut clock)
    }));
    match run {
        Ok(Ok(out)) => {
            let mut target = l.out.join(format!("{}-{short}", out.job));
            if !skip_duplicates && target.exists() {
                target = free_name(&l.out, &format!("{}-{short}", out.job));
            }
            commit(&target, &out.files).map_err(|e| critical(&l.out, e))?;
            move_to(claimed, &l.done, &name)?;
            let t = &out.report.timings_ms;
            tracing::info!(out = %target.display(), timings_ms = ?t, total_ms = t.values().sum::<f64>(), "done");
            Ok(Outcome::Done(target))
        }
        Ok(Err(e)) => fail(l, claimed, &name, &hash, e.stage(), &e.to_string()),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            let message = format!("{name}: internal error: {what} (please report it with the input file)");
            fail(l, claimed, &name, &hash, "internal", &message)
        }
    }
}

/// Settle a claimed input whose worker was stopped before it finished: if its outputs were
/// committed it goes to done/; if the daemon is stopping it goes back to the inbox; otherwise
/// to failed/ with `stage` (`timeout`, `memory`, `crash`) and `message`.
pub fn settle_stopped(
    l: &Layout,
    claimed: &Path,
    stopping: bool,
    stage: &str,
    message: &str,
) -> Result<Outcome, Critical> {
    let name = original_name(claimed);
    let hash = fs::read(claimed)
        .map(|b| blake3::hash(&b).to_hex().to_string())
        .unwrap_or_default();
    if !claimed.exists() {
        return Ok(Outcome::Taken); // the worker moved it on before it was stopped
    }
    if hash.len() >= 12
        && let Some(existing) = committed_with_hash(&l.out, &hash[..12])
    {
        move_to(claimed, &l.done, &name)?;
        return Ok(Outcome::Done(existing));
    }
    if stopping {
        move_to(claimed, &l.inbox, &name)?;
        return Ok(Outcome::Requeued);
    }
    fail(l, claimed, &name, &hash, stage, message)
}

/// Remove temporary output folders killed workers left in out/ (`.tmp-<host>-<pid>-…`; never
/// visible as jobs, since a job folder appears only by the final rename): those of this
/// host whose process is gone, and other hosts' untouched for `stale` (a daemon sharing the
/// folder may be writing its own right now).
pub fn clean_temporaries(l: &Layout, stale: Duration) -> usize {
    let Ok(rd) = fs::read_dir(&l.out) else {
        return 0;
    };
    let me = format!(".tmp-{}-", host());
    rd.filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            if let Some(rest) = name.strip_prefix(&me) {
                let pid = rest.split('-').next().unwrap_or("");
                !pid.is_empty() && !alive(pid)
            } else {
                name.starts_with(".tmp-")
                    && fs::metadata(e.path())
                        .and_then(|m| m.modified())
                        .is_ok_and(|t| t.elapsed().is_ok_and(|a| a > stale))
            }
        })
        .filter(|e| fs::remove_dir_all(e.path()).is_ok())
        .count()
}

/// Check that out/ can be written (a probe file is created and removed).
pub fn check_writable(l: &Layout) -> Result<(), Critical> {
    let probe = l.out.join(format!(".probe-{}", std::process::id()));
    fs::write(&probe, b"").map_err(|e| critical(&l.out, format!("cannot write: {e}")))?;
    let _ = fs::remove_file(&probe);
    Ok(())
}

/// A committed job folder of `out/` for content hash `short` (its name ends in `-<short>`),
/// whatever the input file was called.
pub fn committed_with_hash(out: &Path, short: &str) -> Option<PathBuf> {
    let suffix = format!("-{short}");
    fs::read_dir(out)
        .ok()?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| {
            p.file_name().is_some_and(|n| n.to_string_lossy().ends_with(&suffix)) && p.join("report.json").exists()
        })
}

fn move_to(from: &Path, dir: &Path, name: &str) -> Result<(), Critical> {
    fs::rename(from, free_name(dir, name)).map_err(|e| critical(from, e))
}

pub fn fail(
    l: &Layout,
    claimed: &Path,
    name: &str,
    hash: &str,
    stage: &str,
    message: &str,
) -> Result<Outcome, Critical> {
    let dest = free_name(&l.failed, name);
    let secs = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let report = serde_json::json!({
        "file": name,
        "hash": if hash.is_empty() { serde_json::Value::Null } else { format!("blake3:{hash}").into() },
        "stage": stage,
        "message": message,
        "time": iso8601(secs),
        "time_unix": secs,
    });
    // the error report first, then the input: a failed input always has its report
    let err_path = PathBuf::from(format!("{}.error.json", dest.display()));
    fs::write(&err_path, serde_json::to_vec_pretty(&report).unwrap_or_default()).map_err(|e| critical(&err_path, e))?;
    fs::rename(claimed, &dest).map_err(|e| critical(claimed, e))?;
    tracing::warn!(stage, message, "failed");
    Ok(Outcome::Failed(message.to_string()))
}

/// UTC date and time of a Unix time, `YYYY-MM-DDTHH:MM:SSZ` (days to civil date after
/// H. Hinnant, "chrono-Compatible Low-Level Date Algorithms").
pub fn iso8601(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_nonsense_pids_are_not() {
        assert!(alive(&std::process::id().to_string()));
        for pid in ["", "x1", "-1", "999999999"] {
            assert!(!alive(pid), "{pid:?}");
        }
    }

    #[test]
    fn iso8601_dates() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601(1_797_151_061), "2026-12-13T08:37:41Z");
    }

    #[test]
    fn partial_and_hidden_names_are_ignored() {
        for n in [".x.json", "x.part", "x.tmp", "~x.csv", ".x.swp", "x.csv.error.json"] {
            assert!(ignored(n), "{n}");
        }
        assert!(!ignored("hull stations (v2).csv"));
    }
}
