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

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant, SystemTime};

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::signal::unix::{SignalKind, signal};
use tokio::sync::watch;
use tokio::task::JoinSet;

use super::config::{Config, WatchMode};
use super::debounce::{Candidates, Rules, Signature};
use super::fs::{InputPolicy, hash_input};
use super::guard::{self, resident_bytes};
use super::hotfolder::{self, Critical, Layout, Outcome};
use super::worker::{Reply, Request};
use crate::contour::ContentHash;

/// How long a closed or renamed-in file must stay unchanged before it is taken (at most
/// `quiet_ms`): a writer that closes and reopens the file within this time is not read early.
pub(super) const SETTLE: Duration = Duration::from_millis(250);

/// The service's clocks: monotonic for waiting, and the wall clock for the age of a file's
/// time stamp. Injected, so that the readiness rules can be driven by a test.
pub(super) trait Clock: Send + Sync {
    /// Now, monotonic.
    fn now(&self) -> Instant;
    /// Now, by the wall clock.
    fn wall(&self) -> SystemTime;
}

/// The system's clocks.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct SystemClock;

impl Clock for SystemClock {
    fn now(&self) -> Instant {
        Instant::now()
    }
    fn wall(&self) -> SystemTime {
        SystemTime::now()
    }
}

/// What tells the service to stop or to re-read its configuration (the signals, in
/// production).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Control {
    /// Stop (SIGTERM, SIGINT): no new jobs; running ones get `stop_timeout_s`.
    Stop(&'static str),
    /// Re-read the configuration file (SIGHUP).
    Reload,
}

/// What the service is told from outside: file events and controls.
#[derive(Debug)]
pub(super) struct Inputs {
    /// File events on the inbox (none when it is polled).
    pub events: tokio::sync::mpsc::UnboundedReceiver<notify::Result<notify::Event>>,
    /// Whether the events come from a native watcher (then rescans are ten times rarer).
    pub native: bool,
    /// Stop and reload.
    pub control: tokio::sync::mpsc::UnboundedReceiver<Control>,
}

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

fn critical(path: &Path, e: impl std::fmt::Display) -> Critical {
    Critical {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Size and time of a regular file (a link is not followed: it is no candidate).
fn signature(p: &Path) -> Option<Signature> {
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
    hash: Option<ContentHash>,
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
        hash: Option<ContentHash>,
        config: Config,
        running: usize,
    ) -> impl Future<Output = Finished> + use<> {
        let threads = (self.cores / (running + 1)).max(1);
        work(self.clone(), claimed, hash, config, threads)
    }
}

/// The command that starts a worker with `threads` threads and the service's logging.
fn worker_command(exe: &Path, threads: usize, log: &super::config::Log) -> tokio::process::Command {
    let mut cmd = tokio::process::Command::new(exe);
    let log = (log.level.clone(), log.format);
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
    cmd
}

/// Run one claimed job in a worker process (with `threads` threads), stopping it on timeout,
/// memory or a hard stop.
async fn work(launch: Launch, claimed: PathBuf, hash: Option<ContentHash>, config: Config, threads: usize) -> Finished {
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
        hash,
        result,
    };
    let mut line = serde_json::to_vec(&request).unwrap_or_default();
    line.push(b'\n');
    let mut cmd = worker_command(&exe, threads, &request.config.log);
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
    clock: std::sync::Arc<dyn Clock>,
    candidates: Candidates,
    /// Content hashes of the jobs running now.
    inflight: std::collections::HashSet<ContentHash>,
    /// Claimed inputs whose content is being processed by another job: they wait for it, and
    /// then find its outputs (one job per content, even when dropped twice at once).
    deferred: Vec<(PathBuf, Option<ContentHash>)>,
    /// Stray inbox entries that could not be moved to failed/, logged once each.
    stuck: std::collections::BTreeSet<PathBuf>,
    /// Folders in the inbox, logged once each.
    folders: std::collections::BTreeSet<PathBuf>,
    /// Stray entries at the last scan not yet quiet (`--once` waits for them too).
    young_strays: usize,
    summary: Summary,
}

/// The readiness rules of `config`.
fn rules(config: &Config) -> Rules {
    Rules {
        quiet: Duration::from_millis(config.watch.quiet_ms),
        settle: SETTLE,
        queue: config.jobs.queue,
    }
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
        self.candidates.retain(&inbox.files);
        for f in &inbox.files {
            if self.candidates.is_full() {
                break;
            }
            self.touch(f, false);
        }
        Ok(())
    }

    /// Note that `path` was seen (or had an event); `closed`: its writer closed it or renamed it in.
    fn touch(&mut self, path: &Path, closed: bool) {
        let sig = signature(path);
        let age = sig
            .and_then(|s| s.1)
            .and_then(|m| self.clock.wall().duration_since(m).ok())
            .unwrap_or_default();
        self.candidates.touch(path, sig, age, closed, self.clock.now());
    }

    /// Candidates complete now, longest unchanged first.
    fn ready(&mut self) -> Vec<PathBuf> {
        for p in self.candidates.paths() {
            self.touch(&p, false);
        }
        self.candidates.ready(self.clock.now())
    }

    /// A file event on the inbox.
    fn on_event(&mut self, ev: notify::Event) {
        use notify::event::{AccessKind, AccessMode, EventKind, ModifyKind, RenameMode};
        let closed = matches!(
            ev.kind,
            EventKind::Access(AccessKind::Close(AccessMode::Write))
                | EventKind::Modify(ModifyKind::Name(RenameMode::To | RenameMode::Both))
        );
        for p in ev.paths {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            if p.parent() == Some(self.layout.inbox.as_path()) && !hotfolder::ignored(&name) {
                self.touch(&p, closed);
            }
        }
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
                self.candidates.set_rules(rules(&c));
                self.config = c;
                tracing::info!(config = %path.display(), "configuration re-read");
            }
            Err(e) => tracing::error!(error = %e, "configuration not re-read; keeping the one in force"),
        }
        notify_systemd(&[sd_notify::NotifyState::Ready]);
    }
}

/// The jobs in flight: inputs being hashed (off the event loop, in blocking threads) and
/// inputs being run by workers. Together they stay within `workers`.
struct Pool {
    launch: Launch,
    hashing: JoinSet<(PathBuf, Option<ContentHash>)>,
    running: JoinSet<Finished>,
}

impl Pool {
    fn busy(&self) -> usize {
        self.hashing.len() + self.running.len()
    }

    /// Hash the claimed input `claimed` in a blocking thread; it is started when the hash
    /// is in ([`Pool::start`]).
    fn hash(&mut self, claimed: PathBuf, limit: usize) {
        self.hashing.spawn_blocking(move || {
            let hash = hash_input(&claimed, InputPolicy::dropped(limit)).ok();
            (claimed, hash)
        });
    }

    /// Start `claimed` unless its content is being processed (then it waits in `deferred`).
    fn start(&mut self, state: &mut State, claimed: PathBuf, hash: Option<ContentHash>) {
        if let Some(h) = hash {
            if state.config.watch.skip_duplicates && state.inflight.contains(&h) {
                state.deferred.push((claimed, hash));
                return;
            }
            state.inflight.insert(h);
        }
        let job = self.launch.job(claimed, hash, state.config.clone(), self.running.len());
        self.running.spawn(job);
    }

    /// A job ended.
    fn finished(&mut self, state: &mut State, f: Finished) -> Result<(), Critical> {
        let o = f.result?;
        tracing::debug!(file = %f.claimed.display(), outcome = ?o, "job finished");
        if let Some(h) = f.hash {
            state.inflight.remove(&h);
        }
        state.record(&o);
        Ok(())
    }

    /// Claim and start what is ready, as far as there are free workers: first the claimed
    /// inputs that waited for the same content, then the inbox's complete files.
    fn fill(&mut self, state: &mut State) -> Result<(), Critical> {
        for (claimed, hash) in std::mem::take(&mut state.deferred) {
            let waits = hash.is_some_and(|h| state.inflight.contains(&h));
            if self.busy() >= state.workers || waits {
                state.deferred.push((claimed, hash));
            } else {
                self.start(state, claimed, hash);
            }
        }
        for path in state.ready() {
            if self.busy() >= state.workers {
                break;
            }
            state.candidates.remove(&path);
            if let Some(claimed) = hotfolder::claim(&state.layout, &path)? {
                self.hash(claimed, state.config.jobs.max_file_bytes);
            }
        }
        Ok(())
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
    rt.block_on(async {
        let layout = recover(&config)?;
        let mode = effective_mode(config.watch.mode, &layout.inbox);
        // the watch is installed before the first scan, so nothing slips in between
        let (watcher, events) = watch_inbox(mode, &layout.inbox);
        let (control, controls) = tokio::sync::mpsc::unbounded_channel();
        forward_signals(control)?;
        let inputs = Inputs {
            events,
            native: mode == WatchMode::Native && watcher.is_some(),
            control: controls,
        };
        tracing::info!(dir = %config.watch.dir.display(), mode = ?mode, native = watcher.is_some(), workers = config.workers(), "watching");
        let summary = serve(config, config_path, once, inputs, std::sync::Arc::new(SystemClock)).await;
        drop(watcher);
        summary
    })
}

/// Make the hot folder's layout, and put right what an earlier run left: unfinished output
/// folders go, inputs in processing/ go back to the inbox (or to failed/ after
/// `max_crashes` deaths of the service).
fn recover(config: &Config) -> Result<Layout, Critical> {
    let layout = Layout::create(&config.watch.dir)?;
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
    Ok(layout)
}

/// Native file events on `inbox`, unless it is polled (or they are unavailable: then it is
/// polled, and said so).
fn watch_inbox(
    mode: WatchMode,
    inbox: &Path,
) -> (
    Option<notify::RecommendedWatcher>,
    tokio::sync::mpsc::UnboundedReceiver<notify::Result<notify::Event>>,
) {
    use notify::Watcher;
    let (tx, events) = tokio::sync::mpsc::unbounded_channel();
    if mode == WatchMode::Poll {
        return (None, events);
    }
    let made = notify::RecommendedWatcher::new(
        move |e| {
            let _ = tx.send(e);
        },
        notify::Config::default(),
    )
    .and_then(|mut w| w.watch(inbox, notify::RecursiveMode::NonRecursive).map(|_| w));
    match made {
        Ok(w) => (Some(w), events),
        Err(e) => {
            tracing::warn!(error = %e, "native file events unavailable; polling");
            (None, events)
        }
    }
}

/// SIGTERM and SIGINT become [`Control::Stop`], SIGHUP [`Control::Reload`].
fn forward_signals(control: tokio::sync::mpsc::UnboundedSender<Control>) -> Result<(), Critical> {
    let mut term = signal(SignalKind::terminate()).map_err(|e| critical(Path::new("SIGTERM"), e))?;
    let mut int = signal(SignalKind::interrupt()).map_err(|e| critical(Path::new("SIGINT"), e))?;
    let mut hup = signal(SignalKind::hangup()).map_err(|e| critical(Path::new("SIGHUP"), e))?;
    tokio::spawn(async move {
        loop {
            let c = tokio::select! {
                _ = term.recv() => Control::Stop("SIGTERM"),
                _ = int.recv() => Control::Stop("SIGINT"),
                _ = hup.recv() => Control::Reload,
            };
            if control.send(c).is_err() {
                break;
            }
        }
    });
    Ok(())
}

/// Serve the hot folder at `config.watch.dir` (made and recovered by [`recover`]) until told
/// to stop by `inputs.control` (or, with `once`, until the inbox is empty), with `clock`
/// timing the readiness rules.
pub(super) async fn serve(
    config: Config,
    config_path: Option<PathBuf>,
    once: bool,
    mut inputs: Inputs,
    clock: std::sync::Arc<dyn Clock>,
) -> Result<Summary, Critical> {
    let root = config.watch.dir.clone();
    let layout = Layout::open(&root);
    let exe = std::env::current_exe().map_err(|e| critical(Path::new("flatloft"), e))?;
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
    // rescans: every poll_ms when polling (or as auto mode's safety net), every 10 × poll_ms
    // with native events only, every tick for --once
    let rescan_every = if inputs.native { poll_every * 10 } else { poll_every };
    let tick_ms = config.watch.poll_ms.min(config.watch.quiet_ms / 4).clamp(10, 100);
    let mut state = State {
        workers: config.workers(),
        layout: layout.clone(),
        root,
        candidates: Candidates::new(rules(&config)),
        config,
        config_path,
        clock,
        inflight: Default::default(),
        deferred: Vec::new(),
        stuck: Default::default(),
        folders: Default::default(),
        young_strays: 0,
        summary: Summary::default(),
    };
    state.scan()?;
    notify_systemd(&[
        sd_notify::NotifyState::Ready,
        sd_notify::NotifyState::Status(&state.status(0)),
    ]);
    let watchdog = sd_notify::watchdog_enabled().map(|d| d / 2);
    let mut watchdog_tick = tokio::time::interval(watchdog.unwrap_or(Duration::from_secs(3600)));
    let (stop_tx, stop_rx) = watch::channel(false);
    let mut pool = Pool {
        launch: Launch {
            exe,
            layout: layout.clone(),
            root: state.root.clone(),
            hard_stop: stop_rx,
            cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            memory_max,
        },
        hashing: JoinSet::new(),
        running: JoinSet::new(),
    };
    let mut tick = tokio::time::interval(Duration::from_millis(tick_ms));
    let mut last_scan = state.clock.now();
    let mut last_status = String::new();
    let failure: Option<Critical> = loop {
        let step: Result<bool, Critical> = tokio::select! {
            Some(c) = inputs.control.recv() => match c {
                Control::Stop(why) => { tracing::info!("{why}: stopping"); Ok(true) }
                Control::Reload => { state.reload(); Ok(false) }
            },
            Some(ev) = inputs.events.recv() => match ev {
                Ok(ev) if ev.need_rescan() => {
                    tracing::warn!("file events overflowed; rescanning the inbox");
                    state.scan().map(|()| false)
                }
                Ok(ev) => { state.on_event(ev); Ok(false) }
                Err(e) => { tracing::warn!(error = %e, "file event error; rescanning"); Ok(false) }
            },
            Some(hashed) = pool.hashing.join_next(), if !pool.hashing.is_empty() => {
                match hashed {
                    Ok((claimed, hash)) => pool.start(&mut state, claimed, hash),
                    Err(e) => tracing::error!(error = %e, "hashing an input failed"),
                }
                Ok(false)
            }
            Some(joined) = pool.running.join_next(), if !pool.running.is_empty() => match joined {
                // a worker is free: look for the next job now, not at the next tick
                Ok(f) => pool.finished(&mut state, f).map(|()| { tick.reset_immediately(); false }),
                Err(e) => { tracing::error!(error = %e, "a worker task failed"); Ok(false) }
            },
            _ = watchdog_tick.tick(), if watchdog.is_some() => {
                notify_systemd(&[sd_notify::NotifyState::Watchdog]);
                Ok(false)
            }
            _ = tick.tick() => {
                let rescan = once || state.clock.now().saturating_duration_since(last_scan) >= rescan_every;
                if rescan {
                    last_scan = state.clock.now();
                }
                on_tick(&mut state, &mut pool, rescan, once)
            }
        };
        match step {
            Ok(false) => {}
            Ok(true) => break None,
            Err(e) => break Some(e),
        }
        let status = state.status(pool.busy());
        if status != last_status {
            notify_systemd(&[sd_notify::NotifyState::Status(&status)]);
            last_status = status;
        }
    };
    drain(&mut state, pool, stop_tx, failure).await
}

/// One tick: rescan when due, start what is ready; true when `once` has nothing left to do.
fn on_tick(state: &mut State, pool: &mut Pool, rescan: bool, once: bool) -> Result<bool, Critical> {
    if !state.layout.inbox.is_dir() {
        return Err(critical(&state.layout.inbox, "the inbox vanished"));
    }
    if rescan {
        state.scan()?;
        // what a worker killed meanwhile (timeout, memory) or a predecessor's dying worker
        // left in out/
        hotfolder::clean_temporaries(&state.layout, Duration::from_secs(state.config.watch.stale_claim_s));
    }
    pool.fill(state)?;
    Ok(once && pool.busy() == 0 && state.candidates.is_empty() && state.deferred.is_empty() && state.young_strays == 0)
}

/// Stop: no new jobs; inputs waiting go back to the inbox, running jobs get
/// `stop_timeout_s`, then are stopped and put back.
async fn drain(
    state: &mut State,
    mut pool: Pool,
    stop_tx: watch::Sender<bool>,
    mut failure: Option<Critical>,
) -> Result<Summary, Critical> {
    notify_systemd(&[sd_notify::NotifyState::Stopping]);
    let limit = state.config.jobs.max_file_bytes;
    // a hash takes moments: the inputs being hashed wait for it and go back with the others
    while let Some(hashed) = pool.hashing.join_next().await {
        if let Ok((claimed, hash)) = hashed {
            state.deferred.push((claimed, hash));
        }
    }
    for (claimed, _) in std::mem::take(&mut state.deferred) {
        match hotfolder::settle_stopped(&state.layout, &claimed, true, "stopped", "the service stopped", limit) {
            Ok(o) => state.record(&o),
            Err(e) => failure = failure.or(Some(e)),
        }
    }
    let grace = Duration::from_secs_f64(state.config.jobs.stop_timeout_s);
    if !pool.running.is_empty() {
        tracing::info!(
            running = pool.running.len(),
            grace_s = grace.as_secs(),
            "waiting for running jobs"
        );
    }
    let deadline = tokio::time::sleep(grace);
    tokio::pin!(deadline);
    let mut signalled = false;
    while !pool.running.is_empty() {
        tokio::select! {
            Some(joined) = pool.running.join_next() => {
                if let Ok(f) = joined {
                    match f.result {
                        Ok(o) => state.record(&o),
                        Err(e) => failure = failure.or(Some(e)),
                    }
                }
            }
            _ = &mut deadline, if !signalled => {
                tracing::warn!(running = pool.running.len(), "stop timeout: putting unfinished jobs back");
                let _ = stop_tx.send(true);
                signalled = true;
            }
        }
    }
    let _ = std::fs::remove_dir(hotfolder::claim_dir(&state.layout));
    hotfolder::clean_temporaries(&state.layout, Duration::from_secs(state.config.watch.stale_claim_s));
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

    /// A hot folder under `d` with the readiness rules at their quickest, and its layout.
    fn folder(d: &Path) -> (Config, Layout) {
        let mut config = Config::default();
        config.watch.dir = d.join("hot");
        config.watch.quiet_ms = 0;
        config.watch.poll_ms = 10;
        let layout = recover(&config).expect("a hot folder");
        (config, layout)
    }

    fn inputs() -> (tokio::sync::mpsc::UnboundedSender<Control>, Inputs) {
        let (_, events) = tokio::sync::mpsc::unbounded_channel();
        let (tx, control) = tokio::sync::mpsc::unbounded_channel();
        let inputs = Inputs {
            events,
            native: false,
            control,
        };
        (tx, inputs)
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn serve_once_on_an_empty_inbox_returns_at_once() {
        let d = tempfile::tempdir().unwrap();
        let (config, _) = folder(d.path());
        let (_tx, inputs) = inputs();
        let s = serve(config, None, true, inputs, std::sync::Arc::new(SystemClock)).await;
        assert_eq!(s.unwrap(), Summary::default());
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn serve_refuses_a_link_and_stops_when_told() {
        let d = tempfile::tempdir().unwrap();
        let (config, layout) = folder(d.path());
        std::os::unix::fs::symlink("/etc/hostname", layout.inbox.join("link.csv")).unwrap();
        let (tx, inputs) = inputs();
        let task = tokio::spawn(serve(config, None, false, inputs, std::sync::Arc::new(SystemClock)));
        let report = layout.failed.join("link.csv.error.json");
        for _ in 0..500 {
            if report.exists() {
                break;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        tx.send(Control::Stop("test")).unwrap();
        let s = task.await.unwrap().unwrap();
        assert_eq!((s.done, s.failed, s.requeued), (0, 1, 0));
        let r: crate::report::ErrorReport = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
        assert_eq!(r.stage, "input");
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
