//! The hot folder: inputs dropped into `inbox/` are claimed by renaming them into
//! `processing/`, processed, their outputs committed under `out/<job>-<hash>/` by renaming a
//! finished temporary folder (so a reader never sees half a job), and the input moved to
//! `done/` — or to `failed/` with `<file>.error.json` saying the stage and the message.
//!
//! The claim by rename makes several daemons on one folder take each file once; a crash
//! leaves the input in `processing/`, which the next start puts back into `inbox/`; the
//! content hash in the output folder's name makes a repeated input a no-op.

use std::ffi::OsStr;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use crate::contour::{ContentHash, Source};
use crate::pipeline::{self, Clock, PipelineConfig};
use crate::report::ErrorReport;

use super::fs::{FsIncludes, InputError, InputPolicy, hash_input, kind_of, read_input};
use super::names::{ERROR_SUFFIX, NAME_MAX, cut_bytes, fitted, free_name};

/// The folders under the hot folder's root.
#[derive(Clone, Debug)]
pub(super) struct Layout {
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
    pub(super) fn open(root: &Path) -> Layout {
        Layout {
            inbox: root.join("inbox"),
            processing: root.join("processing"),
            out: root.join("out"),
            done: root.join("done"),
            failed: root.join("failed"),
        }
    }

    /// The layout under `root`, created if missing.
    pub(super) fn create(root: &Path) -> Result<Layout, Critical> {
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

    /// The crash ledger: one file per content id of an input that was being processed when
    /// its service died, holding how many times that happened (made when first needed,
    /// removed when empty).
    fn crashes(&self) -> PathBuf {
        self.processing.join(".crashes")
    }
}

/// Names that are not (yet) jobs: hidden files, partial uploads, editor files.
pub(super) fn ignored(name: &str) -> bool {
    name.starts_with('.')
        || name.starts_with('~')
        || [".part", ".tmp", ".swp", ERROR_SUFFIX]
            .iter()
            .any(|s| name.ends_with(s))
}

/// What happened to one input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Outcome {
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

/// A critical error: the hot folder itself cannot be used (out/ unwritable, the disk full, a
/// folder gone). The service stops with every input safe, and systemd restarts it. A job's own
/// failure is never critical: it goes to failed/.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error, serde::Serialize, serde::Deserialize)]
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

/// Whether an I/O error is the folder's (the service stops, inputs safe) rather than the
/// job's (the job fails, the service goes on). Only errors that a job's own name or content
/// can cause are the job's; an unknown error is taken as the folder's, since stopping keeps
/// every input, and an input that keeps stopping the service is failed by the crash ledger.
pub(super) fn is_folder_error(e: &std::io::Error) -> bool {
    use std::io::ErrorKind as K;
    !matches!(
        e.kind(),
        K::InvalidFilename | K::InvalidInput | K::InvalidData | K::FileTooLarge
    )
}

struct WallClock(std::time::Instant);

impl Clock for WallClock {
    fn now_ms(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64() * 1e3
    }
}

/// This daemon's claim folder under `processing/`: `<host>-<pid>`, so that daemons sharing a
/// folder never take back each other's work.
pub(super) fn claim_dir(l: &Layout) -> PathBuf {
    l.processing.join(format!("{}-{}", host(), std::process::id()))
}

/// This machine's name, as a file-name part (at most 64 bytes, no separators).
fn host() -> String {
    let h = fs::read_to_string("/etc/hostname").unwrap_or_default();
    let h: String = h.trim().chars().map(|c| if c == '/' { '_' } else { c }).collect();
    if h.is_empty() {
        "host".into()
    } else {
        cut_bytes(&h, 64).to_string()
    }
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

/// A file name as text (a claimed name is always UTF-8: other names are refused as strays).
fn name_of(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Add one to the crash count of content `id`; the new count.
fn bump_crashes(l: &Layout, id: &str) -> u32 {
    let dir = l.crashes();
    let _ = fs::create_dir_all(&dir);
    let path = dir.join(id);
    let n = fs::read_to_string(&path)
        .ok()
        .and_then(|s| s.trim().parse::<u32>().ok())
        .unwrap_or(0)
        .saturating_add(1);
    // written beside and renamed: a crash while writing leaves the old count
    let tmp = dir.join(format!(".{id}-{}", std::process::id()));
    if fs::write(&tmp, format!("{n}\n"))
        .and_then(|_| fs::rename(&tmp, &path))
        .is_err()
    {
        let _ = fs::remove_file(&tmp);
    }
    n
}

/// Forget the crash count of content `id` (its job reached done/ or failed/).
fn forget_crashes(l: &Layout, id: &str) {
    if !id.is_empty() && fs::remove_file(l.crashes().join(id)).is_ok() {
        let _ = fs::remove_dir(l.crashes());
    }
}

/// What [`requeue`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Requeued {
    /// Put back into the inbox.
    pub back: usize,
    /// Moved to failed/: they were being processed each of the last `max_crashes` times the
    /// service died.
    pub poisoned: usize,
}

/// Put back into the inbox what dead daemons left in `processing/`: claim folders of this
/// host whose process is gone, files directly in `processing/`, and claim folders of other
/// hosts untouched for `stale` (a shared folder whose other daemon died). An input found there
/// for the `max_crashes`-th time goes to failed/ instead (stage `crash`): it was being
/// processed every time the service died, so it is taken to be what kills it (a poison pill),
/// and it is never retried in a loop. `limit` bounds the bytes hashed to know the content.
pub(super) fn requeue(l: &Layout, stale: Duration, max_crashes: u32, limit: usize) -> Result<Requeued, Critical> {
    let mut r = Requeued::default();
    let me = host();
    let mut orphans = Vec::new();
    for e in fs::read_dir(&l.processing).map_err(|e| critical(&l.processing, e))? {
        let e = e.map_err(|e| critical(&l.processing, e))?;
        let path = e.path();
        let name = name_of(&path);
        if name.starts_with('.') {
            continue; // the crash ledger, a ledger entry being written
        }
        if !e.file_type().is_ok_and(|t| t.is_dir()) {
            orphans.push(path);
            continue;
        }
        let dead = match name.rsplit_once('-') {
            Some((h, pid)) if h == me => !alive(pid),
            _ => fs::symlink_metadata(&path)
                .and_then(|m| m.modified())
                .is_ok_and(|t| t.elapsed().is_ok_and(|a| a > stale)),
        };
        if !dead || path == claim_dir(l) {
            continue;
        }
        orphans.extend(
            fs::read_dir(&path)
                .map_err(|er| critical(&path, er))?
                .filter_map(|f| f.ok())
                .map(|f| f.path()),
        );
        orphans.push(path); // removed once emptied
    }
    for path in orphans {
        if path.is_dir() && path.parent() == Some(l.processing.as_path()) {
            let _ = fs::remove_dir(&path);
            continue;
        }
        let name = name_of(&path);
        let id = hash_input(&path, InputPolicy::dropped(limit))
            .map(|h| h.job_id())
            .unwrap_or_default();
        let crashes = if id.is_empty() { 0 } else { bump_crashes(l, &id) };
        if crashes >= max_crashes {
            let message = format!(
                "{name}: crashed the service {crashes} times (it was being processed each time the service died); not retried. Please report it with this file"
            );
            fail(l, &path, &name, None, "crash", &message)?;
            forget_crashes(l, &id);
            r.poisoned += 1;
        } else {
            move_to(&path, &l.inbox, &name)?;
            r.back += 1;
        }
    }
    Ok(r)
}

/// What the inbox holds: the files that may become jobs, and the entries that never can.
#[derive(Debug, Default)]
pub(super) struct Inbox {
    /// Regular files with UTF-8 names that are not ignored, sorted by name.
    pub files: Vec<PathBuf>,
    /// Everything else that is not ignored and is not a folder: links, pipes, devices, names
    /// that are not UTF-8. Each with what is wrong and its age (by its own time stamp).
    pub strays: Vec<Stray>,
    /// Folders: never jobs, and never moved, since they hold the files that dropped inputs
    /// name (a wing JSON's `airfoils/…`).
    pub folders: Vec<PathBuf>,
}

/// An inbox entry that can never be a job.
#[derive(Debug, Clone)]
pub(super) struct Stray {
    /// Where it is.
    pub path: PathBuf,
    /// What is wrong, in words.
    pub problem: String,
    /// How long since it last changed.
    pub age: Duration,
}

/// Look at the inbox without following any link.
pub(super) fn scan_inbox(l: &Layout) -> Result<Inbox, Critical> {
    let mut inbox = Inbox::default();
    for e in fs::read_dir(&l.inbox).map_err(|e| critical(&l.inbox, e))? {
        let Ok(e) = e else { continue };
        let os = e.file_name();
        let name = os.to_string_lossy();
        if ignored(&name) {
            continue;
        }
        let Ok(meta) = fs::symlink_metadata(e.path()) else {
            continue; // gone meanwhile
        };
        if meta.file_type().is_dir() && os.to_str().is_some() {
            inbox.folders.push(e.path());
            continue;
        }
        let problem = if os.to_str().is_none() {
            Some(format!(
                "{name}: the file name is not UTF-8 text (shown with \u{fffd}); rename it and drop it again"
            ))
        } else if meta.file_type().is_symlink() {
            Some(InputError::Symlink { file: name.to_string() }.to_string())
        } else if !meta.file_type().is_file() {
            let kind = kind_of(meta.file_type());
            Some(
                InputError::NotAFile {
                    file: name.to_string(),
                    kind,
                }
                .to_string(),
            )
        } else {
            None
        };
        match problem {
            None => inbox.files.push(e.path()),
            Some(problem) => inbox.strays.push(Stray {
                path: e.path(),
                problem,
                age: meta.modified().ok().and_then(|t| t.elapsed().ok()).unwrap_or_default(),
            }),
        }
    }
    inbox.files.sort();
    inbox.folders.sort();
    inbox.strays.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(inbox)
}

/// Move a stray entry of the inbox to failed/ with its error report (stage `input`). A stray
/// that cannot be moved stays where it is and the caller logs it.
pub(super) fn refuse_stray(l: &Layout, stray: &Stray) -> Result<Outcome, Critical> {
    let name = name_of(&stray.path);
    fail(l, &stray.path, &name, None, "input", &stray.problem)
}

/// Write `files` into a temporary folder beside `target`, fsync them, then rename the folder
/// to `target` (report.json is the last file written). A temporary folder left by an error is
/// removed.
fn commit(target: &Path, files: &[(String, Vec<u8>)]) -> std::io::Result<()> {
    let parent = target.parent().unwrap_or(Path::new("."));
    // .tmp-<host>-<pid>-<job>: a later start removes it only if that process is gone
    let prefix = format!(".tmp-{}-{}-", host(), std::process::id());
    let tmp = parent.join(fitted(&format!("{prefix}{}", name_of(target)), "", 0));
    if tmp.exists() {
        fs::remove_dir_all(&tmp)?;
    }
    let written = (|| {
        fs::create_dir_all(&tmp)?;
        for (name, bytes) in files {
            let mut f = fs::File::create(tmp.join(name))?;
            f.write_all(bytes)?;
            f.sync_all()?;
        }
        fs::File::open(&tmp)?.sync_all()?;
        fs::rename(&tmp, target)
    })();
    if written.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    written?;
    // the rename itself is durable once the parent folder is
    fs::File::open(parent)?.sync_all()
}

/// Claim an inbox file by renaming it into this daemon's claim folder. `None` when it is gone
/// (another daemon took it, or its writer removed it).
pub(super) fn claim(l: &Layout, input: &Path) -> Result<Option<PathBuf>, Critical> {
    let mine = claim_dir(l);
    fs::create_dir_all(&mine).map_err(|e| critical(&mine, e))?;
    let claimed = free_name(&mine, &name_of(input), 0);
    match fs::rename(input, &claimed) {
        Ok(()) => Ok(Some(claimed)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) if is_folder_error(&e) => Err(critical(&l.inbox, format!("cannot claim {}: {e}", name_of(input)))),
        Err(e) => {
            tracing::warn!(file = %input.display(), error = %e, "cannot claim");
            Ok(None)
        }
    }
}

/// Process a claimed input: read it, skip it when its content was done before (unless
/// `skip_duplicates` is off), run the pipeline, commit the outputs, move the input on. A panic
/// in the pipeline fails the job (stage `internal`), never the caller.
pub(super) fn run_claimed(
    l: &Layout,
    claimed: &Path,
    cfg: &PipelineConfig,
    skip_duplicates: bool,
) -> Result<Outcome, Critical> {
    let name = name_of(claimed);
    let policy = InputPolicy::dropped(cfg.read.limits.max_file_bytes);
    let bytes = match read_input(claimed, policy) {
        Ok(b) => b,
        Err(e) => return fail(l, claimed, &name, None, "read", &e.named(&name).to_string()),
    };
    let hash = ContentHash::of(&bytes);
    let short = hash.job_id();
    // the same content was done before: not processed twice
    if skip_duplicates && let Some(existing) = committed_with_hash(&l.out, &short) {
        move_to(claimed, &l.done, &name)?;
        forget_crashes(l, &short);
        return Ok(Outcome::Duplicate(existing));
    }
    // includes (airfoil files of a wing JSON) resolve beside the file as it was dropped
    let mut includes = FsIncludes::new(l.inbox.clone(), policy);
    let mut clock = WallClock(std::time::Instant::now());
    let mut cfg = cfg.clone();
    cfg.export.created = super::creation_stamp();
    let cfg = &cfg;
    let span = tracing::info_span!("job", file = name.as_str(), hash = short.as_str());
    let _g = span.enter();
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pipeline::process(&bytes, &Source::new(name.clone()), &mut includes, cfg, &mut clock)
    }));
    match run {
        Ok(Ok(out)) => {
            let folder = format!("{}-{short}", cut_bytes(&out.job, super::names::JOB_NAME_MAX));
            let mut target = l.out.join(&folder);
            if !skip_duplicates && target.exists() {
                target = free_name(&l.out, &folder, 0);
            }
            match commit(&target, &out.files) {
                Ok(()) => {}
                Err(e) if is_folder_error(&e) => {
                    return Err(critical(&l.out, format!("cannot write the outputs of {name}: {e}")));
                }
                Err(e) => {
                    let message = format!("{name}: the outputs cannot be written: {e}");
                    return fail(l, claimed, &name, Some(hash), "write", &message);
                }
            }
            move_to(claimed, &l.done, &name)?;
            forget_crashes(l, &short);
            let t = &out.report.timings_ms;
            tracing::info!(out = %target.display(), timings_ms = ?t, total_ms = t.values().sum::<f64>(), "done");
            Ok(Outcome::Done(target))
        }
        Ok(Err(e)) => fail(l, claimed, &name, Some(hash), e.stage(), &e.to_string()),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            let message = format!("{name}: internal error: {what} (please report it with the input file)");
            fail(l, claimed, &name, Some(hash), "internal", &message)
        }
    }
}

/// Settle a claimed input whose worker was stopped before it finished: if its outputs were
/// committed it goes to done/; if the daemon is stopping it goes back to the inbox; otherwise
/// to failed/ with `stage` (`timeout`, `memory`, `crash`) and `message`. `limit` bounds the
/// bytes hashed.
pub(super) fn settle_stopped(
    l: &Layout,
    claimed: &Path,
    stopping: bool,
    stage: &str,
    message: &str,
    limit: usize,
) -> Result<Outcome, Critical> {
    if claimed.symlink_metadata().is_err() {
        return Ok(Outcome::Taken); // the worker moved it on before it was stopped
    }
    let name = name_of(claimed);
    let hash = hash_input(claimed, InputPolicy::dropped(limit)).ok();
    if let Some(h) = hash
        && let Some(existing) = committed_with_hash(&l.out, &h.job_id())
    {
        move_to(claimed, &l.done, &name)?;
        forget_crashes(l, &h.job_id());
        return Ok(Outcome::Done(existing));
    }
    if stopping {
        move_to(claimed, &l.inbox, &name)?;
        return Ok(Outcome::Requeued);
    }
    fail(l, claimed, &name, hash, stage, message)
}

/// Remove temporary output folders killed workers left in out/ (`.tmp-<host>-<pid>-…`; never
/// visible as jobs, since a job folder appears only by the final rename): those of this
/// host whose process is gone, and other hosts' untouched for `stale` (a daemon sharing the
/// folder may be writing its own right now).
pub(super) fn clean_temporaries(l: &Layout, stale: Duration) -> usize {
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
                    && fs::symlink_metadata(e.path())
                        .and_then(|m| m.modified())
                        .is_ok_and(|t| t.elapsed().is_ok_and(|a| a > stale))
            }
        })
        .filter(|e| fs::remove_dir_all(e.path()).is_ok())
        .count()
}

/// Check that out/ and failed/ can be written (a probe file is created and removed in each).
pub(super) fn check_writable(l: &Layout) -> Result<(), Critical> {
    for dir in [&l.out, &l.failed] {
        let probe = dir.join(format!(".probe-{}", std::process::id()));
        fs::write(&probe, b"").map_err(|e| critical(dir, format!("cannot write: {e}")))?;
        let _ = fs::remove_file(&probe);
    }
    Ok(())
}

/// A committed job folder of `out/` for content id `short` (its name ends in `-<short>`),
/// whatever the input file was called.
pub(super) fn committed_with_hash(out: &Path, short: &str) -> Option<PathBuf> {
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
    let to = free_name(dir, name, 0);
    fs::rename(from, &to).map_err(|e| critical(dir, format!("cannot move {name} here: {e}")))
}

/// The longest message an error report carries, in bytes: a message may quote the input,
/// and the report is readable by more people than the input was.
pub(super) const MESSAGE_MAX: usize = 2000;

/// Move a claimed (or stray) input to failed/ and write its error report beside it: `file`,
/// `hash` (BLAKE3, when its content was read), `stage`, `message` (at most [`MESSAGE_MAX`]
/// bytes), `time`. The names are fitted so that `<input>.error.json` fits too.
pub(super) fn fail(
    l: &Layout,
    claimed: &Path,
    name: &str,
    hash: Option<ContentHash>,
    stage: &str,
    message: &str,
) -> Result<Outcome, Critical> {
    let dest = free_name(&l.failed, name, ERROR_SUFFIX.len());
    let secs = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let message = if message.len() > MESSAGE_MAX {
        format!("{} […]", cut_bytes(message, MESSAGE_MAX))
    } else {
        message.to_string()
    };
    let report = ErrorReport {
        file: name.into(),
        failed_as: dest.file_name().map(|n| n.to_string_lossy().to_string()),
        hash: hash.map(|h| format!("blake3:{}", h.hex())),
        stage: stage.into(),
        message,
        time: iso8601(secs),
        time_unix: secs,
    };
    // the error report first, then the input: a failed input always has its report
    let mut err_name = dest.file_name().unwrap_or(OsStr::new("input")).to_os_string();
    err_name.push(ERROR_SUFFIX);
    debug_assert!(err_name.len() <= NAME_MAX);
    let err_path = l.failed.join(err_name);
    fs::write(&err_path, serde_json::to_vec_pretty(&report).unwrap_or_default())
        .map_err(|e| critical(&l.failed, format!("cannot write the error report of {name}: {e}")))?;
    fs::rename(claimed, &dest).map_err(|e| critical(&l.failed, format!("cannot move {name} here: {e}")))?;
    if let Some(h) = hash {
        forget_crashes(l, &h.job_id());
    }
    tracing::warn!(file = name, stage, message = report.message, "failed");
    Ok(Outcome::Failed(report.message))
}

/// UTC date and time of a Unix time, `YYYY-MM-DDTHH:MM:SSZ`.
pub(super) fn iso8601(secs: u64) -> String {
    let rem = secs % 86_400;
    let (y, m, d) = super::civil((secs / 86_400) as i64);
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
