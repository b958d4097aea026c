//! Memory and time limits of a job, and the words for them. The service applies them to each
//! worker process from outside (it polls the worker's resident memory and kills it); the
//! command line applies them to itself with a watching thread that ends the process with the
//! same message. Either way the limit is known before the job starts.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How often resident memory is sampled. Between two samples a job can grow by what it
/// allocates in this time, so a limit is kept to within that.
pub(super) const PROBE: Duration = Duration::from_millis(50);

/// Resident memory of a process, bytes (Linux `/proc/<pid>/statm`, in pages of 4 KiB).
pub(super) fn resident_bytes(pid: u32) -> Option<u64> {
    let statm = std::fs::read_to_string(format!("/proc/{pid}/statm")).ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// The message of a job stopped for its memory.
pub(super) fn over_memory(rss: u64, limit: u64) -> String {
    format!("stopped at {} MiB, over the limit of {} MiB", rss >> 20, limit >> 20)
}

/// The message of a job stopped for its time.
pub(super) fn over_time(limit: Duration) -> String {
    format!("stopped after the job timeout of {} s", limit.as_secs_f64())
}

/// The memory limit of the cgroup this process runs in (cgroup v2 `memory.max`; systemd's
/// `MemoryMax=`), bytes; `None` when there is none or it cannot be read.
pub(super) fn cgroup_memory_max() -> Option<u64> {
    let cg = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let rel = cg.lines().find_map(|l| l.strip_prefix("0::"))?.trim();
    let v = std::fs::read_to_string(format!("/sys/fs/cgroup{rel}/memory.max")).ok()?;
    v.trim().parse().ok()
}

/// Each worker's memory limit, bytes: `per_worker_mb`, but no more than an equal share of the
/// service's own limit `total` (less `reserve` for the service itself), so that the workers
/// together stay under it and the kernel's OOM killer never has to choose.
pub(super) fn worker_limit(per_worker_mb: u64, workers: usize, total: Option<u64>, reserve: u64) -> u64 {
    let own = per_worker_mb.saturating_mul(1 << 20);
    match total {
        Some(t) => own.min(t.saturating_sub(reserve) / workers.max(1) as u64),
        None => own,
    }
}

/// A watch over this process, for the command line: [`Guard::job`] names the job running now;
/// if the process's memory passes `max_memory` or the job runs past `timeout`, the process
/// prints `error: <job>: <why> (<flag>)` and exits with status 1.
#[derive(Clone, Debug)]
pub struct Guard {
    current: Arc<Mutex<Option<(String, Instant)>>>,
}

impl Guard {
    /// Start watching (a thread that samples every `PROBE`).
    pub fn start(max_memory: u64, timeout: Duration) -> Guard {
        let current: Arc<Mutex<Option<(String, Instant)>>> = Arc::default();
        let watched = Arc::clone(&current);
        let me = std::process::id();
        std::thread::spawn(move || {
            loop {
                std::thread::sleep(PROBE);
                let job = watched.lock().map(|j| j.clone()).unwrap_or(None);
                let Some((name, since)) = job else { continue };
                let why = match resident_bytes(me) {
                    Some(rss) if rss > max_memory => {
                        Some(format!("{} (--max-memory-mb)", over_memory(rss, max_memory)))
                    }
                    _ if since.elapsed() > timeout => Some(format!("{} (--timeout-s)", over_time(timeout))),
                    _ => None,
                };
                if let Some(why) = why {
                    eprintln!("error: {name}: {why}");
                    std::process::exit(1);
                }
            }
        });
        Guard { current }
    }

    /// `name` starts now (`None`: no job runs).
    pub fn job(&self, name: Option<&str>) {
        if let Ok(mut j) = self.current.lock() {
            *j = name.map(|n| (n.to_string(), Instant::now()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_worker_gets_its_share_of_the_service_limit() {
        let gib = 1u64 << 30;
        assert_eq!(worker_limit(4096, 2, None, 0), 4 * gib);
        assert_eq!(worker_limit(4096, 2, Some(8 * gib), gib / 4), (8 * gib - gib / 4) / 2);
        assert_eq!(worker_limit(1024, 2, Some(8 * gib), gib / 4), gib);
        assert!(resident_bytes(std::process::id()).is_some_and(|b| b > 0));
    }
}
