//! Saved versions of files on disk: the one rule by which every watcher of vkphong (the
//! window's live reload and exercise view, `vkphong exercise watch` on both tracks) tells
//! that a file was saved again.
//!
//! Owns nothing but paths. A file's [`Version`] is its modification time and its length:
//! the length too, because two saves within one tick of a coarse file-system clock get the
//! same time. A file that is missing has no version, and a set of files with one missing is
//! taken as a save in progress (editors write a temporary file, delete the old one and rename
//! the new one over it): [`Watch::changed`] waits for it to reappear. The watchers poll
//! (a `stat` per file, microseconds) from loops they run anyway, so no notification crate
//! and no thread of its own.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// A file's saved version: its modification time and length; `None` while it is missing.
pub type Version = Option<(SystemTime, u64)>;

/// The version of the file at `path` now.
pub fn version(path: &Path) -> Version {
    let metadata = std::fs::metadata(path).ok()?;
    Some((metadata.modified().ok()?, metadata.len()))
}

/// Some files, and the versions of them last reported as changed.
#[derive(Debug)]
pub struct Watch {
    paths: Vec<PathBuf>,
    seen: Option<Vec<Version>>,
}

impl Watch {
    /// Watches `paths`; the first [`Watch::changed`] reports them changed.
    pub fn new(paths: impl IntoIterator<Item = PathBuf>) -> Self {
        Watch {
            paths: paths.into_iter().collect(),
            seen: None,
        }
    }

    /// The files watched.
    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }

    /// Takes the files as they are now as seen: the next change is one made after this call
    /// (a watch that starts from what is compiled already, or that has just compiled them).
    pub fn mark_seen(&mut self) {
        self.seen = Some(self.versions());
    }

    fn versions(&self) -> Vec<Version> {
        self.paths.iter().map(|path| version(path)).collect()
    }

    /// Whether every file exists and some version differs from the last one seen (always,
    /// the first time they all exist). Reporting a change makes it the one seen.
    pub fn changed(&mut self) -> bool {
        let now = self.versions();
        if now.iter().any(Option::is_none) || self.seen.as_ref() == Some(&now) {
            return false;
        }
        self.seen = Some(now);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Catches a watcher that misses a save of the same length within one clock tick, one that
    /// reports a half-saved set, and one that reports the same version twice.
    #[test]
    fn a_save_is_reported_once_and_a_missing_file_waits() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.frag"), dir.path().join("b.glsl"));
        std::fs::write(&a, "one").unwrap();
        let mut watch = Watch::new([a.clone(), b.clone()]);
        assert!(!watch.changed(), "b.glsl is missing: a save in progress");
        std::fs::write(&b, "x").unwrap();
        assert!(watch.changed(), "the first complete set");
        assert!(!watch.changed(), "nothing saved since");
        // Same modification time (set back), another length: still a new version.
        let time = std::fs::metadata(&a).unwrap().modified().unwrap();
        std::fs::write(&a, "three").unwrap();
        std::fs::File::options()
            .write(true)
            .open(&a)
            .unwrap()
            .set_modified(time)
            .unwrap();
        assert!(watch.changed(), "a.frag is longer");
        std::fs::remove_file(&b).unwrap();
        assert!(!watch.changed(), "b.glsl is being saved");
        std::fs::write(&b, "yz").unwrap();
        assert!(watch.changed(), "b.glsl is back");
        assert_eq!(watch.paths(), [a.clone(), b]);
        std::fs::write(&a, "four").unwrap();
        watch.mark_seen();
        assert!(!watch.changed(), "a save before mark_seen is seen");
    }
}
