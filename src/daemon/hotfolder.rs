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
    /// The layout under `root`, created if missing.
    pub fn create(root: &Path) -> std::io::Result<Layout> {
        let l = Layout {
            inbox: root.join("inbox"),
            processing: root.join("processing"),
            out: root.join("out"),
            done: root.join("done"),
            failed: root.join("failed"),
        };
        for d in [&l.inbox, &l.processing, &l.out, &l.done, &l.failed] {
            fs::create_dir_all(d)?;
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
    /// Another daemon claimed it first.
    Taken,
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
            Some((h, pid)) if h == me => !Path::new("/proc").join(pid).exists(),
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
    let tmp = parent.join(format!(
        ".tmp-{}-{}",
        target.file_name().and_then(|n| n.to_str()).unwrap_or("job"),
        std::process::id()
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
    fs::rename(&tmp, target)
}

/// Claim and process one input file of the inbox.
pub fn process_one(l: &Layout, input: &Path, cfg: &PipelineConfig) -> Result<Outcome, Critical> {
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let mine = claim_dir(l);
    fs::create_dir_all(&mine).map_err(|e| critical(&mine, e))?;
    let claimed = mine.join(&name);
    if fs::rename(input, &claimed).is_err() {
        return Ok(Outcome::Taken); // gone: another daemon claimed it
    }
    let bytes = match read_limited(&claimed, cfg.read.limits.max_file_bytes) {
        Ok(b) => b,
        Err(e) => return fail(l, &claimed, &name, "", "read", &e.to_string()),
    };
    let hash = blake3::hash(&bytes).to_hex().to_string();
    let short = &hash[..12];
    // the same content was done before: not processed twice
    if let Some(existing) = committed_with_hash(&l.out, short) {
        move_to(&claimed, &l.done, &name)?;
        return Ok(Outcome::Duplicate(existing));
    }
    // includes (airfoil files of a wing JSON) resolve beside the file as it was dropped
    let mut includes = FsIncludes::new(l.inbox.clone(), cfg.read.limits.max_file_bytes);
    let mut clock = WallClock(std::time::Instant::now());
    let span = tracing::info_span!("job", file = name.as_str(), hash = short);
    let _g = span.enter();
    match pipeline::process(&bytes, &Source::new(name.clone()), &mut includes, cfg, &mut clock) {
        Ok(out) => {
            let target = l.out.join(format!("{}-{short}", out.job));
            let files = out.files; // the report records the content hash itself
            commit(&target, &files).map_err(|e| critical(&l.out, e))?;
            move_to(&claimed, &l.done, &name)?;
            tracing::info!(out = %target.display(), "done");
            Ok(Outcome::Done(target))
        }
        Err(e) => fail(l, &claimed, &name, &hash, e.stage(), &e.to_string()),
    }
}

/// A committed job folder of `out/` for content hash `short` (its name ends in `-<short>`),
/// whatever the input file was called.
fn committed_with_hash(out: &Path, short: &str) -> Option<PathBuf> {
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

fn fail(l: &Layout, claimed: &Path, name: &str, hash: &str, stage: &str, message: &str) -> Result<Outcome, Critical> {
    let dest = free_name(&l.failed, name);
    fs::rename(claimed, &dest).map_err(|e| critical(claimed, e))?;
    let time = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let report = serde_json::json!({
        "file": name,
        "hash": if hash.is_empty() { serde_json::Value::Null } else { format!("blake3:{hash}").into() },
        "stage": stage,
        "message": message,
        "time_unix": time,
    });
    let err_path = PathBuf::from(format!("{}.error.json", dest.display()));
    fs::write(&err_path, serde_json::to_vec_pretty(&report).unwrap_or_default()).map_err(|e| critical(&err_path, e))?;
    tracing::warn!(stage, message, "failed");
    Ok(Outcome::Failed(message.to_string()))
}

/// Process everything in the inbox once.
pub fn drain(l: &Layout, cfg: &PipelineConfig) -> Result<Vec<(PathBuf, Outcome)>, Critical> {
    let mut out = Vec::new();
    for f in waiting(l)? {
        let o = process_one(l, &f, cfg)?;
        out.push((f, o));
    }
    Ok(out)
}

/// Poll the inbox every `poll`, taking a file once its size and modification time have not
/// changed for `quiet` (a slow writer is never read early). Runs until `stop()` says so.
pub fn poll(
    l: &Layout,
    cfg: &PipelineConfig,
    poll: Duration,
    quiet: Duration,
    stop: impl Fn() -> bool,
) -> Result<(), Critical> {
    let mut seen: std::collections::BTreeMap<PathBuf, (u64, Option<SystemTime>, std::time::Instant)> =
        Default::default();
    while !stop() {
        if !l.inbox.is_dir() {
            return Err(critical(&l.inbox, "the inbox vanished"));
        }
        let now = std::time::Instant::now();
        let files = waiting(l)?;
        seen.retain(|p, _| files.contains(p));
        for f in files {
            let Ok(meta) = fs::metadata(&f) else {
                continue;
            };
            let sig = (meta.len(), meta.modified().ok());
            match seen.get(&f) {
                Some(&(len, mtime, since)) if (len, mtime) == sig => {
                    if now.duration_since(since) >= quiet {
                        seen.remove(&f);
                        process_one(l, &f, cfg)?;
                    }
                }
                _ => {
                    seen.insert(f.clone(), (sig.0, sig.1, now));
                }
            }
        }
        std::thread::sleep(poll);
    }
    Ok(())
}
