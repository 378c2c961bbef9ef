//! When the window hands freed heap memory back: once it has settled after heavy work.
//!
//! Owns nothing. Creating pipelines (the driver's compiler), rebuilding the swapchain (on
//! lavapipe its images and the depth image are `malloc`ed, 16 MB each at 2000×2000) and
//! uploading a mesh free a lot of memory at once. The `vkphong` binary lets glibc keep up
//! to 64 MiB of freed memory per heap (`tools::process::keep_freed_heap_memory`, for the
//! per-frame memory of lavapipe's queue thread), and fragmentation keeps more, so without a
//! trim that memory stays resident for good: docs/reliability.md has the figures. A trim on
//! every rebuild of a resize storm would give the memory back only to fault it in again the
//! next frame, so [`Settle`] waits until [`QUIET_FRAMES`] frames in a row did no heavy work.

/// Frames without heavy work after which the memory is handed back.
pub const QUIET_FRAMES: u32 = 30;

/// Counts presented frames since the last heavy work.
#[derive(Clone, Debug, Default)]
pub struct Settle {
    work: u64,
    quiet: u32,
    pending: bool,
}

impl Settle {
    /// A frame was presented; `work` counts the heavy work done so far (it only grows).
    /// True once per burst of work: at the [`QUIET_FRAMES`]th quiet frame after it.
    pub fn presented(&mut self, work: u64) -> bool {
        if work != self.work {
            self.work = work;
            self.quiet = 0;
            self.pending = true;
            return false;
        }
        self.quiet += 1;
        if self.pending && self.quiet >= QUIET_FRAMES {
            self.pending = false;
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn releases_once_per_burst_after_the_quiet_frames() {
        let mut settle = Settle::default();
        // Start-up work (the first swapchain and pipelines), then quiet frames.
        let released: Vec<bool> = (0..100).map(|_| settle.presented(3)).collect();
        assert_eq!(released.iter().filter(|&&r| r).count(), 1);
        assert!(released[usize::try_from(QUIET_FRAMES).unwrap()]);
        // A storm: work every frame never releases, the quiet after it releases once.
        assert!((4..200).all(|work| !settle.presented(work)));
        let after: Vec<bool> = (0..100).map(|_| settle.presented(199)).collect();
        assert_eq!(after.iter().filter(|&&r| r).count(), 1);
        // …counted from the end of the storm, not from the last release.
        assert!(
            after[usize::try_from(QUIET_FRAMES).unwrap() - 1],
            "{after:?}"
        );
        // Nothing new: nothing to release.
        assert!((0..1000).all(|_| !settle.presented(199)));
    }
}
