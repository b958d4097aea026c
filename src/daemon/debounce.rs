//! When an inbox file is complete: the readiness rules of the hot folder, pure (no file
//! system, no clock: the caller stats the files and passes `now`).
//!
//! A file is taken when its writer closed it or renamed it in (a native event) and it has
//! not changed for `settle`, or when its size and modification time have not changed for
//! `quiet` (any writer, any file system). A file whose time stamp is already `quiet` old when
//! it is first seen is ready at once. At most `queue` files are tracked; the rest wait in the
//! inbox, untouched, until there is room.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// What identifies a file's content without reading it: its size and modification time.
pub(super) type Signature = (u64, Option<SystemTime>);

/// The readiness rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Rules {
    /// Unchanged this long: complete, whoever wrote it.
    pub quiet: Duration,
    /// Closed or renamed in, and unchanged this long (at most `quiet`): complete.
    pub settle: Duration,
    /// Most files tracked at once.
    pub queue: usize,
}

/// A file being watched until it is complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Candidate {
    sig: Signature,
    since: Instant,
    closed: bool,
}

/// The inbox files being watched.
#[derive(Clone, Debug)]
pub(super) struct Candidates {
    rules: Rules,
    files: BTreeMap<PathBuf, Candidate>,
}

impl Candidates {
    pub(super) fn new(rules: Rules) -> Candidates {
        Candidates {
            rules,
            files: BTreeMap::new(),
        }
    }

    /// New rules (a re-read configuration); the files tracked stay.
    pub(super) fn set_rules(&mut self, rules: Rules) {
        self.rules = rules;
    }

    /// `path` was seen at `now` with `sig` (`None`: gone, or not a regular file), its time
    /// stamp `age` old; `closed`: its writer closed it or renamed it in. A changed signature
    /// restarts the file's quiet time.
    pub(super) fn touch(&mut self, path: &Path, sig: Option<Signature>, age: Duration, closed: bool, now: Instant) {
        let Some(sig) = sig else {
            self.files.remove(path);
            return;
        };
        let full = self.is_full();
        match self.files.get_mut(path) {
            Some(c) => {
                if c.sig != sig {
                    c.sig = sig;
                    c.since = now;
                }
                c.closed |= closed;
            }
            None if !full => {
                let since = now.checked_sub(age.min(self.rules.quiet)).unwrap_or(now);
                self.files.insert(path.to_path_buf(), Candidate { sig, since, closed });
            }
            None => {}
        }
    }

    /// Forget the files not in `present` (sorted): they left the inbox.
    pub(super) fn retain(&mut self, present: &[PathBuf]) {
        self.files.retain(|p, _| present.binary_search(p).is_ok());
    }

    /// No room for another file.
    pub(super) fn is_full(&self) -> bool {
        self.files.len() >= self.rules.queue
    }

    /// The files complete at `now`, the longest unchanged first.
    pub(super) fn ready(&self, now: Instant) -> Vec<PathBuf> {
        let Rules { quiet, settle, .. } = self.rules;
        let mut r: Vec<(Instant, &PathBuf)> = self
            .files
            .iter()
            .filter(|(_, c)| {
                let still = now.saturating_duration_since(c.since);
                still >= quiet || (c.closed && still >= settle.min(quiet))
            })
            .map(|(p, c)| (c.since, p))
            .collect();
        r.sort();
        r.into_iter().map(|(_, p)| p.clone()).collect()
    }

    /// The files tracked.
    pub(super) fn paths(&self) -> Vec<PathBuf> {
        self.files.keys().cloned().collect()
    }

    /// Stop tracking `path` (it was taken).
    pub(super) fn remove(&mut self, path: &Path) {
        self.files.remove(path);
    }

    pub(super) fn len(&self) -> usize {
        self.files.len()
    }

    pub(super) fn is_empty(&self) -> bool {
        self.files.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    fn rules() -> Rules {
        Rules {
            quiet: 1000 * MS,
            settle: 250 * MS,
            queue: 3,
        }
    }

    fn sig(len: u64) -> Option<Signature> {
        Some((len, Some(SystemTime::UNIX_EPOCH + Duration::from_secs(len))))
    }

    #[test]
    fn a_file_still_growing_is_not_taken_until_it_is_quiet() {
        let t0 = Instant::now();
        let mut c = Candidates::new(rules());
        let p = Path::new("inbox/a.csv");
        for k in 0..10u64 {
            c.touch(p, sig(k), Duration::ZERO, false, t0 + 300 * MS * k as u32);
            assert!(c.ready(t0 + 300 * MS * k as u32).is_empty(), "write {k}");
        }
        let last = t0 + 2700 * MS;
        assert!(c.ready(last + 999 * MS).is_empty());
        assert_eq!(c.ready(last + 1000 * MS), [p]);
    }

    #[test]
    fn a_closed_file_is_taken_after_settling_and_a_reopen_restarts_it() {
        let t0 = Instant::now();
        let mut c = Candidates::new(rules());
        let p = Path::new("inbox/a.csv");
        c.touch(p, sig(1), Duration::ZERO, true, t0);
        assert!(c.ready(t0 + 249 * MS).is_empty());
        // written again within the settling time: its time starts again
        c.touch(p, sig(2), Duration::ZERO, false, t0 + 200 * MS);
        assert!(c.ready(t0 + 449 * MS).is_empty());
        assert_eq!(c.ready(t0 + 450 * MS), [p]);
    }

    #[test]
    fn settling_never_takes_longer_than_quiet() {
        let t0 = Instant::now();
        let mut c = Candidates::new(Rules {
            quiet: 100 * MS,
            ..rules()
        });
        let p = Path::new("inbox/a.csv");
        c.touch(p, sig(1), Duration::ZERO, true, t0);
        assert_eq!(c.ready(t0 + 100 * MS), [p]);
    }

    #[test]
    fn an_old_file_found_at_start_is_ready_at_once() {
        let t0 = Instant::now() + Duration::from_secs(10);
        let mut c = Candidates::new(rules());
        c.touch(Path::new("inbox/old.csv"), sig(1), Duration::from_secs(3600), false, t0);
        c.touch(Path::new("inbox/new.csv"), sig(1), Duration::ZERO, false, t0);
        assert_eq!(c.ready(t0), [Path::new("inbox/old.csv")]);
    }

    #[test]
    fn ready_files_come_longest_unchanged_first() {
        let t0 = Instant::now();
        let mut c = Candidates::new(rules());
        for (k, name) in ["c", "a", "b"].iter().enumerate() {
            c.touch(Path::new(name), sig(1), Duration::ZERO, false, t0 + 10 * MS * k as u32);
        }
        let order: Vec<PathBuf> = c.ready(t0 + Duration::from_secs(2));
        assert_eq!(order, ["c", "a", "b"].map(PathBuf::from));
    }

    #[test]
    fn the_queue_is_bounded_and_a_vanished_file_is_forgotten() {
        let t0 = Instant::now();
        let mut c = Candidates::new(rules());
        for name in ["a", "b", "c", "d"] {
            c.touch(Path::new(name), sig(1), Duration::ZERO, false, t0);
        }
        assert_eq!(c.len(), 3);
        assert!(c.is_full());
        c.touch(Path::new("b"), None, Duration::ZERO, false, t0);
        assert_eq!(c.paths(), ["a", "c"].map(PathBuf::from));
        c.retain(&[PathBuf::from("c")]);
        assert_eq!(c.paths(), [PathBuf::from("c")]);
        c.remove(Path::new("c"));
        assert!(c.is_empty());
    }
}
