//! How every device object is destroyed: one trait, one argument, one guard.
//!
//! Vulkan has no garbage collector and no reference counts: each `vkCreate*` has its
//! `vkDestroy*`, which must be called once, after the GPU has finished with the object and
//! before the device it came from is destroyed (a rule of the API: e.g. VUID-vkDestroyBuffer-
//! buffer-00922, VUID-vkDestroyDevice-device-05137). vkphong does not hide this in `Drop`:
//! `Drop` cannot take the device and allocator as arguments, cannot wait for the GPU, and
//! would run in whatever order Rust drops fields. Instead every object that owns device
//! handles implements [`Destroy`], whose `unsafe fn destroy(self, gpu)` consumes the object
//! (so it cannot be used afterwards) and whose safety contract says what the caller
//! guarantees. Only the roots — instance, device, surface, and the owners that hold them — are
//! destroyed without a [`Gpu`], because they are what a `Gpu` borrows.
//!
//! Rust does not force anyone to call `destroy`. So each such object carries a [`Live`]
//! token: `destroy` hands it back with [`Live::destroyed`], and in a build with debug
//! assertions (vkphong's release profile keeps them, see Cargo.toml) a token dropped any other
//! way logs an error naming the object and counts it in [`undestroyed`], which every owner's
//! `TeardownReport` reports and the tests assert to be zero. A forgotten `destroy` then fails
//! a test where it happens, not only the validation layer's leak report at exit.

use std::sync::atomic::{AtomicUsize, Ordering};

use gpu_allocator::vulkan::Allocator;

/// What a device object is destroyed with: the logical device that created it and the
/// allocator its memory came from (objects without memory use only `device`).
pub struct Gpu<'a> {
    /// The `VkDevice` the object was created from.
    pub device: &'a ash::Device,
    /// The gpu-allocator `Allocator` the object's memory came from.
    pub allocator: &'a mut Allocator,
}

/// An object that owns Vulkan handles (and maybe memory) and must be destroyed explicitly.
pub trait Destroy {
    /// Destroys the object's handles, in reverse creation order, and returns its memory to
    /// the allocator.
    ///
    /// # Safety
    ///
    /// The caller guarantees that:
    /// - the GPU has finished every command that uses the object (the fence of the last
    ///   submission that used it has signalled, or the whole-device wait `device::wait_idle` returned
    ///   after it), and no other thread uses it;
    /// - the object was created from `gpu.device`, and its memory came from `gpu.allocator`.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>);
}

/// Objects dropped without `destroy` since the process started (debug builds; always 0
/// otherwise). Process-wide: any leak anywhere makes the next teardown report it.
static UNDESTROYED: AtomicUsize = AtomicUsize::new(0);

/// How many objects carrying a [`Live`] token were dropped without being destroyed in this
/// process so far.
pub fn undestroyed() -> usize {
    UNDESTROYED.load(Ordering::Relaxed)
}

/// The guard an object that owns Vulkan handles carries: create one with the object, hand it
/// back in `destroy` with [`Live::destroyed`]. Dropped any other way (the object went out of
/// scope without `destroy`), it logs an error and counts a leak, in builds with debug
/// assertions; in other builds it is empty and does nothing.
#[must_use = "a Live token belongs in the object it guards"]
pub struct Live {
    #[cfg(debug_assertions)]
    what: &'static str,
}

impl Live {
    /// A token for an object of kind `what` (its type, as the error will name it).
    pub fn new(what: &'static str) -> Self {
        #[cfg(not(debug_assertions))]
        let _ = what;
        Self {
            #[cfg(debug_assertions)]
            what,
        }
    }

    /// Called by `destroy`: the object was destroyed properly, nothing to report.
    pub fn destroyed(self) {
        std::mem::forget(self);
    }
}

impl std::fmt::Debug for Live {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Live")
    }
}

#[cfg(debug_assertions)]
impl Drop for Live {
    fn drop(&mut self) {
        // An unwinding panic already fails whatever is running; counting the objects it drops
        // would only bury the panic's message under leak reports.
        if std::thread::panicking() {
            return;
        }
        UNDESTROYED.fetch_add(1, Ordering::Relaxed);
        log::error!(
            "a {} was dropped without being destroyed: its Vulkan handles and memory leak \
             (this is a vkphong bug)",
            self.what
        );
    }
}

#[cfg(all(test, debug_assertions))]
mod tests {
    use super::*;

    /// The guard itself: destroyed → not counted; dropped → counted. (The lib's unit tests
    /// run in their own process, so no other test's objects move this counter.)
    #[test]
    fn a_dropped_token_counts_and_a_destroyed_one_does_not() {
        let before = undestroyed();
        Live::new("Test").destroyed();
        assert_eq!(undestroyed(), before);
        drop(Live::new("Test"));
        assert_eq!(undestroyed(), before + 1);
    }
}
