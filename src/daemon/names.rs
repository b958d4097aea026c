//! Names in the hot folder, built to fit. A Linux file system takes at most [`NAME_MAX`]
//! bytes in one name (not characters: "ж" is two bytes), so every name the service derives —
//! a claimed copy's `.N`, the error report's `.error.json`, the job folder and its temporary
//! `.tmp-<host>-<pid>-…` — is cut at a character boundary so that the whole fits. A name that
//! does not fit would make a rename fail with `ENAMETOOLONG` on every retry.

use std::path::{Path, PathBuf};

/// The longest file name, in bytes, that Linux file systems take (ext4, xfs, btrfs, tmpfs).
pub(super) const NAME_MAX: usize = 255;

/// The longest job name, in bytes: room for `-<id>`, a `.N` suffix and the temporary folder's
/// `.tmp-<host>-<pid>-` prefix within [`NAME_MAX`].
pub(super) const JOB_NAME_MAX: usize = 120;

/// The suffix of a failed input's error report.
pub(super) const ERROR_SUFFIX: &str = ".error.json";

/// The longest prefix of `s` with at most `max` bytes that ends on a character boundary.
pub(super) fn cut_bytes(s: &str, max: usize) -> &str {
    if s.len() <= max {
        return s;
    }
    let mut end = max;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    &s[..end]
}

/// `base` followed by `suffix`, `base` cut so that the whole fits in `NAME_MAX - reserve`
/// bytes (`reserve`: what the caller will append later, such as [`ERROR_SUFFIX`]).
pub(super) fn fitted(base: &str, suffix: &str, reserve: usize) -> String {
    let room = NAME_MAX.saturating_sub(reserve + suffix.len());
    format!("{}{suffix}", cut_bytes(base, room))
}

/// A name for `name` that is free in `dir`: `name`, then `name.1`, `name.2`, …, each cut to
/// leave `reserve` bytes of [`NAME_MAX`] unused.
pub(super) fn free_name(dir: &Path, name: &str, reserve: usize) -> PathBuf {
    let mut p = dir.join(fitted(name, "", reserve));
    let mut k = 1;
    while p.symlink_metadata().is_ok() {
        p = dir.join(fitted(name, &format!(".{k}"), reserve));
        k += 1;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_cut_by_bytes_on_character_boundaries() {
        let zh = "ж".repeat(200);
        assert_eq!(cut_bytes(&zh, 255).len(), 254);
        assert_eq!(cut_bytes("abc", 2), "ab");
        assert_eq!(cut_bytes("aж", 2), "a");
        let f = fitted(&zh, ".17", ERROR_SUFFIX.len());
        assert!(
            f.len() + ERROR_SUFFIX.len() <= NAME_MAX && f.ends_with(".17"),
            "{}",
            f.len()
        );
    }

    #[test]
    fn a_free_name_fits_with_its_suffix_and_reserve() {
        let d = tempfile::tempdir().unwrap();
        let long = "x".repeat(255);
        std::fs::write(d.path().join(&long), b"").unwrap();
        let p = free_name(d.path(), &long, 0);
        let n = p.file_name().unwrap().to_str().unwrap();
        assert!(n.ends_with(".1") && n.len() == 255, "{n}");
        let p = free_name(d.path(), &long, ERROR_SUFFIX.len());
        assert_eq!(p.file_name().unwrap().len() + ERROR_SUFFIX.len(), 255);
    }
}
