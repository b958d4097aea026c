//! Reading inputs from disk, within limits, and resolving the files an input names.
//!
//! The hot folder reads what other people drop: an input is opened without following a
//! symbolic link (`O_NOFOLLOW`) and must be a regular file with one link, checked on the open
//! descriptor itself, so that neither a symlink nor a hard link dropped into the inbox can make
//! the service read a file its sender may not. Its size is checked on the same descriptor
//! before a byte is read.

use std::fs::{File, OpenOptions};
use std::io::Read;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Component, Path, PathBuf};

use rustix::fs::{Mode, OFlags, ResolveFlags};
use rustix::io::Errno;

use crate::contour::{ContentHash, IncludeError, Includes};

/// How an input may be opened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputPolicy {
    /// Largest file accepted, bytes.
    pub limit: usize,
    /// Follow symbolic links and accept hard-linked files (the command line, run by the user
    /// with the user's own rights); off for the hot folder.
    pub trusted: bool,
}

impl InputPolicy {
    /// Files dropped into a hot folder by others.
    pub fn dropped(limit: usize) -> Self {
        InputPolicy { limit, trusted: false }
    }

    /// Files named on the command line.
    pub fn own(limit: usize) -> Self {
        InputPolicy { limit, trusted: true }
    }
}

/// Why an input was not read. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A symbolic link where a file was expected.
    #[error(
        "{file}: is a symbolic link; the hot folder takes regular files only and never follows a link (copy the file in)"
    )]
    Symlink {
        /// The file.
        file: String,
    },
    /// A folder, a FIFO, a socket or a device.
    #[error("{file}: is {kind}, not a regular file; the hot folder takes regular files only")]
    NotAFile {
        /// The file.
        file: String,
        /// What it is.
        kind: &'static str,
    },
    /// A file with more than one hard link.
    #[error(
        "{file}: has {links} hard links; the hot folder takes files with one link only (copy the file in, do not link it)"
    )]
    HardLinked {
        /// The file.
        file: String,
        /// Its link count.
        links: u64,
    },
    /// Over the size limit (told from the file's size, before reading).
    #[error(
        "{file}: file is {bytes} bytes, over the limit of {limit} bytes (raise jobs.max_file_bytes or --max-file-bytes)"
    )]
    TooLarge {
        /// The file.
        file: String,
        /// Its size.
        bytes: u64,
        /// The limit.
        limit: usize,
    },
    /// The system refused (permissions, I/O).
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// What the system said.
        source: std::io::Error,
    },
}

impl InputError {
    /// The same error naming the file as `name` (the name it was dropped under, not the path
    /// of its claimed copy).
    pub fn named(mut self, name: &str) -> Self {
        match &mut self {
            InputError::Symlink { file }
            | InputError::NotAFile { file, .. }
            | InputError::HardLinked { file, .. }
            | InputError::TooLarge { file, .. }
            | InputError::Io { file, .. } => *file = name.to_string(),
        }
        self
    }
}

/// What kind of thing a file type is, in words.
pub(super) fn kind_of(t: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_dir() {
        "a folder"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_fifo() {
        "a named pipe"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_block_device() || t.is_char_device() {
        "a device"
    } else {
        "a regular file"
    }
}

/// Open `path` as `policy` allows and check what it is on the open descriptor.
pub(super) fn open_input(path: &Path, policy: InputPolicy) -> Result<File, InputError> {
    let file = || path.display().to_string();
    let io = |source| InputError::Io { file: file(), source };
    let mut o = OpenOptions::new();
    o.read(true);
    // never block on a named pipe; never follow a dropped link
    let mut flags = OFlags::NONBLOCK;
    if !policy.trusted {
        flags |= OFlags::NOFOLLOW;
    }
    o.custom_flags(flags.bits() as i32);
    let f = o.open(path).map_err(|e| {
        if e.raw_os_error() == Some(Errno::LOOP.raw_os_error()) && !policy.trusted {
            InputError::Symlink { file: file() }
        } else {
            io(e)
        }
    })?;
    check_opened(&f, policy, &file)?;
    Ok(f)
}

fn check_opened(f: &File, policy: InputPolicy, file: &dyn Fn() -> String) -> Result<(), InputError> {
    let m = f.metadata().map_err(|source| InputError::Io { file: file(), source })?;
    if !m.is_file() {
        return Err(InputError::NotAFile {
            file: file(),
            kind: kind_of(m.file_type()),
        });
    }
    if !policy.trusted && m.nlink() > 1 {
        return Err(InputError::HardLinked {
            file: file(),
            links: m.nlink(),
        });
    }
    if m.len() > policy.limit as u64 {
        return Err(InputError::TooLarge {
            file: file(),
            bytes: m.len(),
            limit: policy.limit,
        });
    }
    Ok(())
}

/// Read at most `policy.limit` bytes of `path` (a file that grows past the limit while it is
/// read is refused as too large).
pub fn read_input(path: &Path, policy: InputPolicy) -> Result<Vec<u8>, InputError> {
    let f = open_input(path, policy)?;
    read_opened(f, policy, path)
}

fn read_opened(f: File, policy: InputPolicy, path: &Path) -> Result<Vec<u8>, InputError> {
    let mut buf = Vec::new();
    f.take(policy.limit as u64 + 1)
        .read_to_end(&mut buf)
        .map_err(|source| InputError::Io {
            file: path.display().to_string(),
            source,
        })?;
    if buf.len() > policy.limit {
        return Err(InputError::TooLarge {
            file: path.display().to_string(),
            bytes: buf.len() as u64,
            limit: policy.limit,
        });
    }
    Ok(buf)
}

/// The BLAKE3 hash of the file at `path`, streamed (memory stays constant whatever its size),
/// opened as `policy` allows.
pub(super) fn hash_input(path: &Path, policy: InputPolicy) -> Result<ContentHash, InputError> {
    let f = open_input(path, policy)?;
    let mut h = blake3::Hasher::new();
    h.update_reader(f.take(policy.limit as u64 + 1))
        .map_err(|source| InputError::Io {
            file: path.display().to_string(),
            source,
        })?;
    Ok(ContentHash(h.finalize()))
}

/// Resolves names in a wing JSON relative to the JSON's folder. Absolute paths and `..` are
/// refused, so a dropped file cannot make the service read outside its folder; for dropped
/// files no component may be a symbolic link either (`openat2` with `RESOLVE_BENEATH` and
/// `RESOLVE_NO_SYMLINKS`).
#[derive(Debug, Clone)]
pub struct FsIncludes {
    base: PathBuf,
    policy: InputPolicy,
}

impl FsIncludes {
    /// Names resolve below `base`, opened as `policy` allows.
    pub fn new(base: impl Into<PathBuf>, policy: InputPolicy) -> Self {
        FsIncludes {
            base: base.into(),
            policy,
        }
    }

    /// Resolver for the files named by the input at `input` (a file of the user's own: links
    /// are followed).
    pub fn beside(input: &Path, limit: usize) -> Self {
        Self::new(
            input
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(".")),
            InputPolicy::own(limit),
        )
    }

    fn open_beneath(&self, rel: &Path) -> Result<File, InputError> {
        let path = self.base.join(rel);
        if self.policy.trusted {
            return open_input(&path, self.policy);
        }
        let file = || path.display().to_string();
        let io = |e: std::io::Error| InputError::Io {
            file: file(),
            source: e,
        };
        let dir = File::open(&self.base).map_err(io)?;
        let fd = rustix::fs::openat2(
            &dir,
            rel,
            OFlags::RDONLY | OFlags::CLOEXEC | OFlags::NONBLOCK | OFlags::NOFOLLOW,
            Mode::empty(),
            ResolveFlags::BENEATH | ResolveFlags::NO_SYMLINKS,
        );
        let f = match fd {
            Ok(fd) => File::from(fd),
            // kernels before 5.6: no component may be a link, the last is opened O_NOFOLLOW
            Err(Errno::NOSYS) => {
                let mut at = self.base.clone();
                for c in rel.components() {
                    at.push(c);
                    if at.symlink_metadata().is_ok_and(|m| m.file_type().is_symlink()) {
                        return Err(InputError::Symlink {
                            file: at.display().to_string(),
                        });
                    }
                }
                return open_input(&path, self.policy);
            }
            Err(Errno::LOOP | Errno::XDEV) => return Err(InputError::Symlink { file: file() }),
            Err(e) => return Err(io(e.into())),
        };
        check_opened(&f, self.policy, &file)?;
        Ok(f)
    }
}

impl Includes for FsIncludes {
    fn load(&mut self, name: &str) -> Result<Vec<u8>, IncludeError> {
        let rel = Path::new(name);
        if rel
            .components()
            .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(IncludeError::OutsideFolder);
        }
        let unreadable = |e: InputError| IncludeError::Unreadable(Box::new(e));
        let f = self.open_beneath(rel).map_err(unreadable)?;
        read_opened(f, self.policy, &self.base.join(rel)).map_err(unreadable)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_escapes() {
        let mut inc = FsIncludes::new("/tmp", InputPolicy::dropped(1000));
        assert!(matches!(inc.load("../etc/passwd"), Err(IncludeError::OutsideFolder)));
        assert!(matches!(inc.load("/etc/passwd"), Err(IncludeError::OutsideFolder)));
    }

    #[test]
    fn dropped_links_are_refused_and_own_links_followed() {
        let d = tempfile::tempdir().unwrap();
        let secret = d.path().join("secret.csv");
        std::fs::write(&secret, "TOPSECRET-42").unwrap();
        std::fs::create_dir(d.path().join("inbox")).unwrap();
        let link = d.path().join("inbox/a.csv");
        std::os::unix::fs::symlink(&secret, &link).unwrap();
        let e = read_input(&link, InputPolicy::dropped(100)).unwrap_err();
        assert!(matches!(e, InputError::Symlink { .. }), "{e}");
        assert!(e.to_string().contains("a.csv"), "{e}");
        assert_eq!(read_input(&link, InputPolicy::own(100)).unwrap(), b"TOPSECRET-42");
        let hard = d.path().join("inbox/b.csv");
        std::fs::hard_link(&secret, &hard).unwrap();
        let e = read_input(&hard, InputPolicy::dropped(100)).unwrap_err();
        assert!(matches!(e, InputError::HardLinked { links: 2, .. }), "{e}");
        let e = hash_input(&hard, InputPolicy::dropped(100)).unwrap_err();
        assert!(matches!(e, InputError::HardLinked { .. }), "{e}");
        // an include through a link is refused the same way
        std::os::unix::fs::symlink(&secret, d.path().join("inbox/foil.dat")).unwrap();
        let mut inc = FsIncludes::new(d.path().join("inbox"), InputPolicy::dropped(100));
        let e = inc.load("foil.dat").unwrap_err().to_string();
        assert!(e.contains("symbolic link") && !e.contains("TOPSECRET"), "{e}");
        std::os::unix::fs::symlink(d.path(), d.path().join("inbox/up")).unwrap();
        let e = inc.load("up/secret.csv").unwrap_err().to_string();
        assert!(e.contains("symbolic link"), "{e}");
    }

    #[test]
    fn the_size_is_checked_before_reading_and_folders_are_not_files() {
        let d = tempfile::tempdir().unwrap();
        let big = d.path().join("big.csv");
        let f = File::create(&big).unwrap();
        f.set_len(3 << 30).unwrap(); // sparse: 3 GiB of nothing
        let e = read_input(&big, InputPolicy::dropped(1 << 20)).unwrap_err();
        assert!(e.to_string().contains(&format!("{} bytes", 3u64 << 30)), "{e}");
        let e = read_input(d.path(), InputPolicy::dropped(1 << 20)).unwrap_err();
        assert!(matches!(e, InputError::NotAFile { kind: "a folder", .. }), "{e}");
    }
}
