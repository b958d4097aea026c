//! The hot-folder service (`flatloft watch`): watches inbox/, takes each file once it is
//! complete, runs it in a bounded pool of worker processes (see [`super::worker`]) with a
//! timeout and a memory limit, and reports to systemd.
//!
//! - Completeness: a file is taken when its writer closed it or renamed it in (native events)
//!   and it has not changed for [`SETTLE`], or when its size and modification time have not
//!   changed for `quiet_ms` (any writer, any file system).
//! - Watching: inotify through notify, installed before the first scan so nothing slips in
//!   between; a rescan every `poll_ms` (the poll mode, and in auto mode the safety net for
//!   missed events); an event-queue overflow triggers a rescan; network file systems (NFS,
//!   SMB, …) are polled in auto mode.
//! - Shutdown (SIGTERM, SIGINT): no new jobs; running ones get `stop_timeout_s`, then are
//!   stopped and their inputs put back into the inbox; exit 0. SIGHUP re-reads the config.
//! - systemd: READY=1 after the first scan, STATUS= with the counts, WATCHDOG=1 at half the
//!   watchdog interval, RELOADING=1 and STOPPING=1.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant, SystemTime};

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::watch;
use tokio::task::JoinSet;

use super::config::{Config, WatchMode};
use super::fs::{InputPolicy, hash_input};
use super::guard::{self, resident_bytes};
use super::hotfolder::{self, Critical, Layout, Outcome};
use super::names::job_id;
use super::worker::{Reply, Request};

/// How long a closed or renamed-in file must stay unchanged before it is taken (at most
/// `quiet_ms`): a writer that closes and reopens the file within this time is not read early.
pub(super) const SETTLE: Duration = Duration::from_millis(250);

/// What the service keeps of its own memory limit for itself, bytes.
const SERVICE_RESERVE: u64 = 256 << 20;

/// Counts of what the service did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Jobs whose outputs were committed.
    pub done: usize,
    /// Inputs whose content was done before.
    pub duplicate: usize,
    /// Inputs moved to failed/.
    pub failed: usize,
    /// Inputs put back into the inbox at shutdown.
    pub requeued: usize,
}

/// An inbox file being watched until it is complete.
#[derive(Clone, Debug)]
struct Candidate {
    sig: (u64, Option<SystemTime>),
    since: Instant,
    closed: bool,
}

fn critical(path: &Path, e: impl std::fmt::Display) -> Critical {
    Critical {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Size and time of a regular file (a link is not followed: it is no candidate).
fn signature(p: &Path) -> Option<(u64, Option<SystemTime>)> {
    let m = std::fs::symlink_metadata(p).ok()?;
    m.is_file().then(|| (m.len(), m.modified().ok()))
}

/// File systems where inotify sees no changes made by other machines.
const NETWORK_FS: [&str; 12] = [
    "nfs",
    "nfs4",
    "cifs",
    "smb3",
    "smbfs",
    "9p",
    "afs",
    "ceph",
    "glusterfs",
    "fuse.glusterfs",
    "fuse.sshfs",
    "davfs",
];

/// The file system type of the mount holding `dir` (from /proc/mounts).
pub(super) fn fs_type(dir: &Path) -> Option<String> {
    let dir = std::fs::canonicalize(dir).ok()?;
    let mounts = std::fs::read_to_string("/proc/mounts").ok()?;
    mounts
        .lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            let (_, at, ty) = (f.next()?, f.next()?, f.next()?);
            let at = at.replace("\\040", " ");
            dir.starts_with(&at).then(|| (at.len(), ty.to_string()))
        })
        .max_by_key(|(n, _)| *n)
        .map(|(_, t)| t)
}

/// The mode to use for `dir`: auto becomes poll on a network file system.
pub(super) fn effective_mode(mode: WatchMode, dir: &Path) -> WatchMode {
    match mode {
        WatchMode::Auto if fs_type(dir).is_some_and(|t| NETWORK_FS.contains(&t.as_str())) => WatchMode::Poll,
        m => m,
    }
}

fn notify_systemd(states: &[sd_notify::NotifyState]) {
    if let Err(e) = sd_notify::notify(states) {
        tracing::debug!(error = %e, "sd_notify");
    }
}

/// What a worker task returns.
struct Finished {
    claimed: PathBuf,
    hash: String,
    result: Result<Outcome, Critical>,
}

/// What every worker of this service is started with.
#[derive(Clone)]
struct Launch {
    exe: PathBuf,
    layout: Layout,
    root: PathBuf,
    hard_stop: watch::Receiver<bool>,
    cores: usize,
    /// The service's own memory limit (its cgroup's), bytes.
    memory_max: Option<u64>,
}

impl Launch {
    /// The task that runs `claimed` in a worker while `running` others run: the cores are
    /// shared among the jobs in flight (`RAYON_NUM_THREADS`), so a lone job uses them all
    /// and busy workers do not oversubscribe the machine with spinning threads.
    fn job(
        &self,
        claimed: PathBuf,
        hash: String,
        config: Config,
        running: usize,
    ) -> impl Future<Output = Finished> + use<> {
        let threads = (self.cores / (running + 1)).max(1);
        work(self.clone(), claimed, hash, config, threads)
    }
}

/// Run one claimed job in a worker process (with `threads` threads), stopping it on timeout,
/// memory or a hard stop.
async fn work(launch: Launch, claimed: PathBuf, hash: String, config: Config, threads: usize) -> Finished {
    let Launch {
        exe,
        layout,
        root,
        mut hard_stop,
        memory_max,
        ..
    } = launch;
    // both checked against their ranges with the configuration
    let timeout = Duration::try_from_secs_f64(config.jobs.timeout_s).unwrap_or(Duration::MAX);
    let max_mem = guard::worker_limit(config.jobs.max_memory_mb, config.workers(), memory_max, SERVICE_RESERVE);
    let limit = config.jobs.max_file_bytes;
    let request = Request {
        root,
        claimed: claimed.clone(),
        config,
    };
    let done = |result| Finished {
        claimed: claimed.clone(),
        hash: hash.clone(),
        result,
    };
    let mut line = serde_json::to_vec(&request).unwrap_or_default();
    line.push(b'\n');
    let mut cmd = tokio::process::Command::new(&exe);
    let log = (request.config.log.level.clone(), request.config.log.format);
    cmd.arg("__job")
        .env(super::worker::SERVICE_PID, std::process::id().to_string())
        // the service's own setting wins
        .env(
            "RAYON_NUM_THREADS",
            std::env::var("RAYON_NUM_THREADS").unwrap_or(threads.to_string()),
        )
        // the filter the service itself runs with: FLATLOFT_LOG, else RUST_LOG, else the config
        .env(
            "FLATLOFT_LOG",
            std::env::var("FLATLOFT_LOG")
                .or_else(|_| std::env::var("RUST_LOG"))
                .unwrap_or(log.0),
        )
        .env(
            "FLATLOFT_LOG_FORMAT",
            match log.1 {
                super::config::LogFormat::Json => "json",
                super::config::LogFormat::Text => "text",
            },
        )
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .kill_on_drop(true)
        // its own process group: a Ctrl-C in the terminal reaches the service, which decides
        .process_group(0);
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => {
            let r = hotfolder::settle_stopped(
                &layout,
                &claimed,
                false,
                "crash",
                &format!("cannot start a worker: {e}"),
                limit,
            );
            return done(r);
        }
    };
    let pid = child.id().unwrap_or(0);
    let mut stdin = child.stdin.take();
    if let Some(s) = stdin.as_mut() {
        let _ = s.write_all(&line).await;
        let _ = s.flush().await;
    }
    let mut stdout = child.stdout.take();
    let started = Instant::now();
    let mut probe = tokio::time::interval(guard::PROBE);
    let stopped = loop {
        tokio::select! {
            status = child.wait() => {
                let mut out = String::new();
                if let Some(o) = stdout.as_mut() {
                    let _ = o.read_to_string(&mut out).await;
                }
                drop(stdin);
                let reply: Option<Reply> = out.lines().last().and_then(|l| serde_json::from_str(l).ok());
                let result = match reply {
                    Some(Reply::Done(p)) => Ok(Outcome::Done(p.into())),
                    Some(Reply::Duplicate(p)) => Ok(Outcome::Duplicate(p.into())),
                    Some(Reply::Failed(m)) => Ok(Outcome::Failed(m)),
                    Some(Reply::Taken) => Ok(Outcome::Taken),
                    Some(Reply::Critical(c)) => Err(c),
                    None => {
                        let why = match status {
                            Ok(s) => format!("the worker ended without a result ({s})"),
                            Err(e) => format!("the worker was lost: {e}"),
                        };
                        hotfolder::settle_stopped(&layout, &claimed, false, "crash", &why, limit)
                    }
                };
                return done(result);
            }
            _ = tokio::time::sleep(timeout.saturating_sub(started.elapsed())) => {
                break ("timeout", guard::over_time(timeout), false);
            }
            _ = probe.tick() => {
                if let Some(rss) = resident_bytes(pid) && rss > max_mem {
                    break ("memory", guard::over_memory(rss, max_mem), false);
                }
            }
            Ok(()) = hard_stop.changed() => {
                if *hard_stop.borrow() {
                    break ("stopped", "the service stopped before the job finished".to_string(), true);
                }
            }
        }
    };
    let (stage, message, stopping) = stopped;
    let _ = child.kill().await;
    tracing::warn!(file = %claimed.display(), stage, "worker stopped");
    done(hotfolder::settle_stopped(
        &layout, &claimed, stopping, stage, &message, limit,
    ))
}

/// The running service's state.
struct State {
    layout: Layout,
    root: PathBuf,
    config: Config,
    config_path: Option<PathBuf>,
    workers: usize,
    candidates: BTreeMap<PathBuf, Candidate>,
    /// Content hashes of the jobs running now.
    inflight: std::collections::BTreeSet<String>,
    /// Claimed inputs whose content is being processed by another job: they wait for it, and
    /// then find its outputs (one job per content, even when dropped twice at once).
    deferred: Vec<(PathBuf, String)>,
    /// Stray inbox entries that could not be moved to failed/, logged once each.
    stuck: std::collections::BTreeSet<PathBuf>,
    /// Folders in the inbox, logged once each.
    folders: std::collections::BTreeSet<PathBuf>,
    /// Stray entries at the last scan not yet quiet (`--once` waits for them too).
    young_strays: usize,
    summary: Summary,
}

impl State {
    /// Look at the inbox: new files become candidates (at most `jobs.queue`), vanished ones go.
    fn scan(&mut self) -> Result<(), Critical> {
        let inbox = hotfolder::scan_inbox(&self.layout)?;
        let quiet = Duration::from_millis(self.config.watch.quiet_ms);
        // what can never be a job is moved to failed/ once it is quiet, never left unseen
        self.stuck.retain(|p| inbox.strays.iter().any(|s| &s.path == p));
        self.young_strays = inbox.strays.iter().filter(|s| s.age < quiet).count();
        for stray in inbox.strays.iter().filter(|s| s.age >= quiet) {
            match hotfolder::refuse_stray(&self.layout, stray) {
                Ok(o) => self.record(&o),
                Err(e) => {
                    if self.stuck.insert(stray.path.clone()) {
                        tracing::error!(file = %stray.path.display(), problem = stray.problem, error = %e, "cannot move a stray inbox entry to failed/");
                    }
                }
            }
        }
        // a folder is not a job; it is said once, so that a folder dropped by mistake is seen
        self.folders.retain(|p| inbox.folders.binary_search(p).is_ok());
        for f in &inbox.folders {
            if self.folders.insert(f.clone()) {
                tracing::info!(folder = %f.display(), "a folder in the inbox is not a job: it is left for the files inputs name in it (a wing's airfoils); drop files, not folders, to run them");
            }
        }
        let files = inbox.files;
        self.candidates.retain(|p, _| files.binary_search(p).is_ok());
        for f in files {
            if self.candidates.len() >= self.config.jobs.queue {
                break;
            }
            self.touch(&f, false);
        }
        Ok(())
    }

    /// Note that `path` was seen (or had an event); `closed`: its writer closed it or renamed it in.
    fn touch(&mut self, path: &Path, closed: bool) {
        let Some(sig) = signature(path) else {
            self.candidates.remove(path);
            return;
        };
        let now = Instant::now();
        let queue_full = self.candidates.len() >= self.config.jobs.queue;
        match self.candidates.get_mut(path) {
            Some(c) => {
                if c.sig != sig {
                    c.sig = sig;
                    c.since = now;
                }
                c.closed |= closed;
            }
            None if !queue_full => {
                // a file already unchanged for quiet_ms by its time stamp is ready at once
                let quiet = Duration::from_millis(self.config.watch.quiet_ms);
                let age = sig
                    .1
                    .and_then(|m| SystemTime::now().duration_since(m).ok())
                    .unwrap_or_default();
                let since = now.checked_sub(age.min(quiet)).unwrap_or(now);
                self.candidates
                    .insert(path.to_path_buf(), Candidate { sig, since, closed });
            }
            None => {}
        }
    }

    /// Candidates complete now, oldest first.
    fn ready(&mut self) -> Vec<PathBuf> {
        let quiet = Duration::from_millis(self.config.watch.quiet_ms);
        let paths: Vec<PathBuf> = self.candidates.keys().cloned().collect();
        for p in &paths {
            self.touch(p, false);
        }
        let mut r: Vec<(Instant, PathBuf)> = self
            .candidates
            .iter()
            .filter(|(_, c)| {
                let still = c.since.elapsed();
                still >= quiet || (c.closed && still >= SETTLE.min(quiet))
            })
            .map(|(p, c)| (c.since, p.clone()))
            .collect();
        r.sort();
        r.into_iter().map(|(_, p)| p).collect()
    }

    fn record(&mut self, o: &Outcome) {
        match o {
            Outcome::Done(_) => self.summary.done += 1,
            Outcome::Duplicate(_) => self.summary.duplicate += 1,
            Outcome::Failed(_) => self.summary.failed += 1,
            Outcome::Requeued => self.summary.requeued += 1,
            Outcome::Taken => {}
        }
    }

    fn status(&self, running: usize) -> String {
        let s = &self.summary;
        format!(
            "watching {}: {} done, {} duplicate, {} failed, {running} running, {} waiting",
            self.root.display(),
            s.done,
            s.duplicate,
            s.failed,
            self.candidates.len()
        )
    }

    /// SIGHUP: re-read the config file; keep the old one if the new one is wrong.
    fn reload(&mut self) {
        let Some(path) = self.config_path.clone() else {
            tracing::info!("SIGHUP: no config file to re-read (started without --config)");
            return;
        };
        notify_systemd(&[sd_notify::NotifyState::Reloading]);
        match Config::load(&path).and_then(|c| c.pipeline().map(|_| c)) {
            Ok(mut c) => {
                if c.watch.dir != self.config.watch.dir || c.watch.mode != self.config.watch.mode {
                    tracing::warn!("watch.dir and watch.mode take effect at the next start");
                    c.watch.dir = self.config.watch.dir.clone();
                    c.watch.mode = self.config.watch.mode;
                }
                self.workers = c.workers();
                self.config = c;
                tracing::info!(config = %path.display(), "configuration re-read");
            }
            Err(e) => tracing::error!(error = %e, "configuration not re-read; keeping the one in force"),
        }
        notify_systemd(&[sd_notify::NotifyState::Ready]);
    }
}

/// Run the service until a signal (or, with `once`, until the inbox is empty). `config` has
/// been checked; `config_path` is re-read on SIGHUP.
pub fn run(config: Config, config_path: Option<PathBuf>, once: bool) -> Result<Summary, Critical> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| critical(Path::new("tokio"), e))?;
    rt.block_on(serve(config, config_path, once))
}

async fn serve(config: Config, config_path: Option<PathBuf>, once: bool) -> Result<Summary, Critical> {
    let root = config.watch.dir.clone();
    let layout = Layout::create(&root)?;
    hotfolder::check_writable(&layout)?;
    let stale = Duration::from_secs(config.watch.stale_claim_s);
    let cleaned = hotfolder::clean_temporaries(&layout, stale);
    if cleaned > 0 {
        tracing::warn!(
            folders = cleaned,
            "removed unfinished output folders an earlier run left in out/"
        );
    }
    let left = hotfolder::requeue(&layout, stale, config.jobs.max_crashes, config.jobs.max_file_bytes)?;
    if left.back > 0 {
        tracing::warn!(
            files = left.back,
            "put back into the inbox what an earlier run left in processing/"
        );
    }
    if left.poisoned > 0 {
        tracing::error!(
            files = left.poisoned,
            max_crashes = config.jobs.max_crashes,
            "moved to failed/ inputs that were being processed each time the service died"
        );
    }
    let exe = std::env::current_exe().map_err(|e| critical(Path::new("flatloft"), e))?;
    let mode = effective_mode(config.watch.mode, &layout.inbox);
    // install the watch before the first scan, so nothing slips in between
    let (tx, mut events) = tokio::sync::mpsc::unbounded_channel::<notify::Result<notify::Event>>();
    let _watcher = match mode {
        WatchMode::Poll => None,
        _ => {
            use notify::Watcher;
            let made = notify::RecommendedWatcher::new(
                move |e| {
                    let _ = tx.send(e);
                },
                notify::Config::default(),
            )
            .and_then(|mut w| w.watch(&layout.inbox, notify::RecursiveMode::NonRecursive).map(|_| w));
            match made {
                Ok(w) => Some(w),
                Err(e) => {
                    tracing::warn!(error = %e, "native file events unavailable; polling");
                    None
                }
            }
        }
    };
    // the workers together stay under the service's own memory limit (the unit's MemoryMax)
    let memory_max = guard::cgroup_memory_max();
    let max_memory = guard::worker_limit(config.jobs.max_memory_mb, config.workers(), memory_max, SERVICE_RESERVE);
    if max_memory < config.jobs.max_memory_mb << 20 {
        tracing::info!(
            max_memory_mb = max_memory >> 20,
            "each worker's memory limit is its share of the service's own limit"
        );
    }
    let poll_every = Duration::from_millis(config.watch.poll_ms);
    let tick_ms = config.watch.poll_ms.min(config.watch.quiet_ms / 4).clamp(10, 100);
    let mut state = State {
        workers: config.workers(),
        layout: layout.clone(),
        root: root.clone(),
        config,
        config_path,
        candidates: BTreeMap::new(),
        inflight: Default::default(),
        deferred: Vec::new(),
        stuck: Default::default(),
        folders: Default::default(),
        young_strays: 0,
        summary: Summary::default(),
    };
    state.scan()?;
    tracing::info!(
        dir = %root.display(),
        mode = ?mode,
        native = _watcher.is_some(),
        workers = state.workers,
        "watching"
    );
    notify_systemd(&[
        sd_notify::NotifyState::Ready,
        sd_notify::NotifyState::Status(&state.status(0)),
    ]);
    let mut term = signal(SignalKind::terminate()).map_err(|e| critical(Path::new("SIGTERM"), e))?;
    let mut int = signal(SignalKind::interrupt()).map_err(|e| critical(Path::new("SIGINT"), e))?;
    let mut hup = signal(SignalKind::hangup()).map_err(|e| critical(Path::new("SIGHUP"), e))?;
    let watchdog = sd_notify::watchdog_enabled().map(|d| d / 2);
    let mut watchdog_tick = tokio::time::interval(watchdog.unwrap_or(Duration::from_secs(3600)));
    let (stop_tx, stop_rx) = watch::channel(false);
    let launch = Launch {
        exe,
        layout: layout.clone(),
        root: root.clone(),
        hard_stop: stop_rx,
        cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        memory_max,
    };
    let mut running: JoinSet<Finished> = JoinSet::new();
    let mut tick = tokio::time::interval(Duration::from_millis(tick_ms));
    let mut last_scan = Instant::now();
    let mut last_status = String::new();
    let mut failure: Option<Critical> = None;
    loop {
        tokio::select! {
            _ = term.recv() => { tracing::info!("SIGTERM: stopping"); break; }
            _ = int.recv() => { tracing::info!("SIGINT: stopping"); break; }
            _ = hup.recv() => state.reload(),
            Some(ev) = events.recv() => match ev {
                Ok(ev) if ev.need_rescan() => {
                    tracing::warn!("file events overflowed; rescanning the inbox");
                    if let Err(e) = state.scan() { failure = Some(e); break; }
                }
                Ok(ev) => {
                    use notify::event::{AccessKind, AccessMode, EventKind, ModifyKind, RenameMode};
                    let closed = matches!(
                        ev.kind,
                        EventKind::Access(AccessKind::Close(AccessMode::Write))
                            | EventKind::Modify(ModifyKind::Name(RenameMode::To | RenameMode::Both))
                    );
                    for p in ev.paths {
                        let name = p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
                        if p.parent() == Some(layout.inbox.as_path()) && !hotfolder::ignored(&name) {
                            state.touch(&p, closed);
                        }
                    }
                }
                Err(e) => tracing::warn!(error = %e, "file event error; rescanning"),
            },
            Some(joined) = running.join_next(), if !running.is_empty() => {
                match joined {
                    Ok(f) => match f.result {
                        Ok(o) => {
                            tracing::debug!(file = %f.claimed.display(), outcome = ?o, "job finished");
                            state.inflight.remove(&f.hash);
                            state.record(&o);
                            // a worker is free: look for the next job now, not at the next tick
                            tick.reset_immediately();
                        }
                        Err(e) => { failure = Some(e); break; }
                    },
                    Err(e) => tracing::error!(error = %e, "a worker task failed"),
                }
            }
            _ = watchdog_tick.tick(), if watchdog.is_some() => notify_systemd(&[sd_notify::NotifyState::Watchdog]),
            _ = tick.tick() => {
                if !layout.inbox.is_dir() {
                    failure = Some(critical(&layout.inbox, "the inbox vanished"));
                    break;
                }
                // rescan: every poll_ms when polling (or as auto mode's safety net), every
                // 10 × poll_ms with native events, every tick for --once
                let every = if mode == WatchMode::Native && _watcher.is_some() { poll_every * 10 } else { poll_every };
                if once || last_scan.elapsed() >= every {
                    if let Err(e) = state.scan() { failure = Some(e); break; }
                    // what a worker killed meanwhile (timeout, memory) or a predecessor's
                    // dying worker left in out/
                    hotfolder::clean_temporaries(&layout, Duration::from_secs(state.config.watch.stale_claim_s));
                    last_scan = Instant::now();
                }
                // claimed inputs that waited for the same content go first
                let mut waiting = std::mem::take(&mut state.deferred);
                waiting.retain(|(claimed, hash)| {
                    if running.len() >= state.workers || state.inflight.contains(hash) {
                        return true;
                    }
                    state.inflight.insert(hash.clone());
                    running.spawn(launch.job(claimed.clone(), hash.clone(), state.config.clone(), running.len()));
                    false
                });
                state.deferred = waiting;
                for path in state.ready() {
                    if running.len() >= state.workers {
                        break;
                    }
                    state.candidates.remove(&path);
                    match hotfolder::claim(&layout, &path) {
                        Ok(Some(claimed)) => {
                            // streamed and bounded, off the event loop's thread
                            let policy = InputPolicy::dropped(state.config.jobs.max_file_bytes);
                            let hash = tokio::task::block_in_place(|| hash_input(&claimed, policy))
                                .map(|h| job_id(&h))
                                .unwrap_or_default();
                            if state.config.watch.skip_duplicates && !hash.is_empty() && state.inflight.contains(&hash) {
                                state.deferred.push((claimed, hash));
                                continue;
                            }
                            state.inflight.insert(hash.clone());
                            running.spawn(launch.job(claimed, hash, state.config.clone(), running.len()));
                        }
                        Ok(None) => {}
                        Err(e) => { failure = Some(e); break; }
                    }
                }
                if failure.is_some() {
                    break;
                }
                if once
                    && running.is_empty()
                    && state.candidates.is_empty()
                    && state.deferred.is_empty()
                    && state.young_strays == 0
                {
                    break;
                }
            }
        }
        let status = state.status(running.len());
        if status != last_status {
            notify_systemd(&[sd_notify::NotifyState::Status(&status)]);
            last_status = status;
        }
    }
    // stop: no new jobs; the running ones get stop_timeout_s, then are stopped and put back
    notify_systemd(&[sd_notify::NotifyState::Stopping]);
    for (claimed, _) in std::mem::take(&mut state.deferred) {
        match hotfolder::settle_stopped(
            &layout,
            &claimed,
            true,
            "stopped",
            "the service stopped",
            state.config.jobs.max_file_bytes,
        ) {
            Ok(o) => state.record(&o),
            Err(e) => failure = failure.or(Some(e)),
        }
    }
    let grace = Duration::from_secs_f64(state.config.jobs.stop_timeout_s);
    if !running.is_empty() {
        tracing::info!(
            running = running.len(),
            grace_s = grace.as_secs(),
            "waiting for running jobs"
        );
    }
    let deadline = tokio::time::sleep(grace);
    tokio::pin!(deadline);
    let mut signalled = false;
    while !running.is_empty() {
        tokio::select! {
            Some(joined) = running.join_next() => {
                if let Ok(f) = joined {
                    match f.result {
                        Ok(o) => state.record(&o),
                        Err(e) => failure = failure.or(Some(e)),
                    }
                }
            }
            _ = &mut deadline, if !signalled => {
                tracing::warn!(running = running.len(), "stop timeout: putting unfinished jobs back");
                let _ = stop_tx.send(true);
                signalled = true;
            }
        }
    }
    let _ = std::fs::remove_dir(hotfolder::claim_dir(&layout));
    hotfolder::clean_temporaries(&layout, Duration::from_secs(state.config.watch.stale_claim_s));
    match failure {
        Some(e) => Err(e),
        None => Ok(state.summary),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_file_system_has_a_type() {
        assert!(fs_type(Path::new("/")).is_some());
        assert_eq!(effective_mode(WatchMode::Native, Path::new("/")), WatchMode::Native);
    }

    #[test]
    fn worker_replies_round_trip() {
        let c = Critical {
            path: "out".into(),
            message: "no".into(),
        };
        for r in [Reply::Done("out/x".into()), Reply::Taken, Reply::Critical(c)] {
            let s = serde_json::to_string(&r).unwrap();
            assert_eq!(serde_json::from_str::<Reply>(&s).unwrap(), r);
        }
    }
}
