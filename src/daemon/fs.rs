//! Reading inputs from disk, within limits, and resolving the files an input names.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

use crate::contour::Includes;

/// Read at most `limit + 1` bytes of `path` (one more than the limit, so that the contour
/// stage can report the size error with the file's real name).
pub fn read_limited(path: &Path, limit: usize) -> std::io::Result<Vec<u8>> {
    let f = std::fs::File::open(path)?;
    let mut buf = Vec::new();
    f.take(limit as u64 + 1).read_to_end(&mut buf)?;
    Ok(buf)
}

/// Resolves names in a wing JSON relative to the JSON's folder. Absolute paths and `..` are
/// refused, so a dropped file cannot make the service read outside its folder.
#[derive(Debug, Clone)]
pub struct FsIncludes {
    base: PathBuf,
    limit: usize,
}

impl FsIncludes {
    /// Names resolve below `base`; each file may have at most `limit` bytes.
    pub fn new(base: impl Into<PathBuf>, limit: usize) -> Self {
        FsIncludes {
            base: base.into(),
            limit,
        }
    }

    /// Resolver for the files named by the input at `input`.
    pub fn beside(input: &Path, limit: usize) -> Self {
        Self::new(
            input
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| PathBuf::from(".")),
            limit,
        )
    }
}

impl Includes for FsIncludes {
    fn load(&mut self, name: &str) -> Result<Vec<u8>, String> {
        let rel = Path::new(name);
        if rel
            .components()
            .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(
                "only relative paths below the wing file's folder are accepted (no '..', no absolute path)".into(),
            );
        }
        let path = self.base.join(rel);
        let bytes = read_limited(&path, self.limit).map_err(|e| format!("{}: {e}", path.display()))?;
        if bytes.len() > self.limit {
            return Err(format!("over the size limit of {} bytes", self.limit));
        }
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_escapes() {
        let mut inc = FsIncludes::new("/tmp", 1000);
        assert!(inc.load("../etc/passwd").unwrap_err().contains("relative"));
        assert!(inc.load("/etc/passwd").unwrap_err().contains("relative"));
    }
}
