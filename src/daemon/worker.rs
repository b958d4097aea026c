//! The worker process: one job per process, so that the service can stop a job that runs too
//! long or grows too large (kill), and a crash in one job never takes the service down.
//!
//! Protocol: the service starts `flatloft __job`, writes one JSON line ([`Request`]) on its
//! stdin and keeps stdin open; the worker processes the claimed file (commit, then move the
//! input on) and prints one JSON line ([`Reply`]) on stdout. When stdin reaches end of file
//! before the job is done, the service is gone (killed, crashed): the worker exits at once
//! without committing, and the next service start puts the claimed input back. The kernel
//! also kills the worker when the service dies (`PR_SET_PDEATHSIG`), so no orphan goes on
//! writing into out/ while the next service starts.

use std::io::{BufRead, Read, Write};
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::config::Config;
use super::hotfolder::{self, Critical, Layout, Outcome};

/// What the service asks a worker to do.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct Request {
    /// The hot folder's root.
    pub root: PathBuf,
    /// The claimed input (inside `processing/<host>-<pid>/` of the service).
    pub claimed: PathBuf,
    /// The configuration in force.
    pub config: Config,
}

/// What the worker did.
#[derive(Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase", tag = "outcome", content = "detail")]
pub(super) enum Reply {
    /// Outputs committed in this folder.
    Done(String),
    /// Content seen before; outputs in this folder.
    Duplicate(String),
    /// Failed; the message.
    Failed(String),
    /// The input was gone.
    Taken,
    /// The hot folder cannot be used (unwritable out/ …): the service must stop.
    Critical(Critical),
}

impl From<Outcome> for Reply {
    fn from(o: Outcome) -> Reply {
        match o {
            Outcome::Done(p) => Reply::Done(p.display().to_string()),
            Outcome::Duplicate(p) => Reply::Duplicate(p.display().to_string()),
            Outcome::Failed(m) => Reply::Failed(m),
            Outcome::Taken | Outcome::Requeued => Reply::Taken,
        }
    }
}

/// Exit status of a worker whose service went away.
pub(super) const ORPHANED: u8 = 75;

/// The environment variable that carries the service's process id to its workers.
pub(super) const SERVICE_PID: &str = "FLATLOFT_SERVICE_PID";

/// Ask the kernel to kill this worker the moment its service dies (prctl(2),
/// `PR_SET_PDEATHSIG`), so that an orphan never goes on writing beside the service's
/// successor. Returns false when the service is already gone (it died before the call).
fn die_with_service() -> bool {
    use rustix::process::{Signal, set_parent_process_death_signal};
    if let Err(e) = set_parent_process_death_signal(Some(Signal::KILL)) {
        eprintln!("flatloft __job: cannot ask to die with the service: {e}");
    }
    match std::env::var(SERVICE_PID).ok().and_then(|p| p.parse::<u32>().ok()) {
        Some(service) => std::os::unix::process::parent_id() == service,
        None => true,
    }
}

/// Run one job as told on stdin; returns the process exit status.
pub fn main() -> u8 {
    if !die_with_service() {
        return ORPHANED;
    }
    let stdin = std::io::stdin();
    let mut line = String::new();
    if stdin.lock().read_line(&mut line).is_err() {
        return 2;
    }
    let req: Request = match serde_json::from_str(&line) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("flatloft __job: bad request on stdin: {e}");
            return 2;
        }
    };
    // the service holds our stdin open while it lives
    std::thread::spawn(|| {
        let mut sink = Vec::new();
        let _ = std::io::stdin().lock().read_to_end(&mut sink);
        std::process::exit(i32::from(ORPHANED));
    });
    let reply = match run(&req) {
        Ok(o) => Reply::from(o),
        Err(e) => Reply::Critical(e),
    };
    let critical = matches!(reply, Reply::Critical(_));
    // the service reads the reply; a closed pipe means it is gone (its next start recovers
    // the job from the folders), which is no panic
    let line = serde_json::to_string(&reply).unwrap_or_default();
    if writeln!(std::io::stdout().lock(), "{line}").is_err() {
        return ORPHANED;
    }
    if critical { 2 } else { 0 }
}

fn run(req: &Request) -> Result<Outcome, Critical> {
    let layout = Layout::open(&req.root);
    let cfg = req.config.pipeline().map_err(|e| Critical {
        path: e.origin,
        message: e.message,
    })?;
    hotfolder::run_claimed(&layout, &req.claimed, &cfg, req.config.watch.skip_duplicates)
}
