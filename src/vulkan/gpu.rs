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
//! token: `destroy` hands it back with [`Live::destroyed`], and in a checked build (debug
//! assertions on, or the `test-hooks` feature that every test build of vkphong has) a token
//! dropped any other way logs an error naming the object and counts it in [`undestroyed`], which every owner's
//! `TeardownReport` reports and the tests assert to be zero. A forgotten `destroy` then fails
//! a test where it happens, not only the validation layer's leak report at exit.

use std::sync::atomic::{AtomicUsize, Ordering};

use gpu_allocator::vulkan::Allocator;

use crate::error::Result;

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

/// Half-built objects, the one rule: what a constructor has built so far is a value that
/// implements [`Destroy`], and when a later step fails, that value is destroyed through
/// `Destroy` and the error comes back. So a failure part-way through leaks nothing, and no
/// hand-written clean-up path has to be kept in step with `destroy`. Two shapes of it:
///
/// - [`build`]: an object that fills in its own handles. `object` holds the first ones, the
///   later ones still empty (null handles, empty lists, `None`); `rest` creates them in
///   order, and the object's own `destroy` skips what is still empty.
/// - [`then`]: an object made of other objects. `built` (one, or a tuple of them) exists;
///   `step` makes the next one.
///
/// Neither waits for the GPU: a step must not leave GPU work pending that uses what was built.
pub fn build<T: Destroy>(
    mut object: T,
    gpu: &mut Gpu<'_>,
    rest: impl FnOnce(&mut T, &mut Gpu<'_>) -> Result<()>,
) -> Result<T> {
    match rest(&mut object, gpu) {
        Ok(()) => Ok(object),
        Err(error) => {
            // SAFETY: no GPU work uses the half-built object (`rest` leaves none pending, as
            // this function's contract says); its handles and memory came from `gpu`.
            unsafe { object.destroy(gpu) };
            Err(error)
        }
    }
}

/// The other shape of [`build`]'s rule: makes the next part of an object with `step`, after
/// `built`. Returns both; if `step` fails, destroys `built` and returns the error.
pub fn then<B: Destroy, N>(
    built: B,
    gpu: &mut Gpu<'_>,
    step: impl FnOnce(&mut Gpu<'_>) -> Result<N>,
) -> Result<(B, N)> {
    match step(gpu) {
        Ok(next) => Ok((built, next)),
        Err(error) => {
            // SAFETY: no GPU work uses what was built so far (this function's contract); it
            // came from `gpu`.
            unsafe { built.destroy(gpu) };
            Err(error)
        }
    }
}

/// Parts built so far, destroyed in reverse: the later part first.
impl<A: Destroy, B: Destroy> Destroy for (A, B) {
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract for the pair, so for each part.
        unsafe {
            self.1.destroy(gpu);
            self.0.destroy(gpu);
        }
    }
}

/// Objects dropped without `destroy` since the process started (checked builds; always 0
/// otherwise). Process-wide: any leak anywhere makes the next teardown report it.
static UNDESTROYED: AtomicUsize = AtomicUsize::new(0);

/// How many objects carrying a [`Live`] token were dropped without being destroyed in this
/// process so far.
pub fn undestroyed() -> usize {
    UNDESTROYED.load(Ordering::Relaxed)
}

/// Counts one more object that leaked without being destroyed (checked builds only, like
/// [`Live`]): a dropped token, or an owner that finds memory left in an allocator of
/// its own. The caller logs what it was.
// Called by `Live`'s Drop (checked builds) and the window's panel: an offscreen-only user build
// has neither.
#[cfg_attr(
    not(any(debug_assertions, feature = "test-hooks", feature = "window")),
    allow(dead_code)
)]
pub(crate) fn count_undestroyed() {
    if cfg!(any(debug_assertions, feature = "test-hooks")) {
        UNDESTROYED.fetch_add(1, Ordering::Relaxed);
    }
}

/// The guard an object that owns Vulkan handles carries: create one with the object, hand it
/// back in `destroy` with [`Live::destroyed`]. Dropped any other way (the object went out of
/// scope without `destroy`), it logs an error and counts a leak, in checked builds (debug
/// assertions, or the `test-hooks` feature); in a user's release build it is empty and does
/// nothing.
#[must_use = "a Live token belongs in the object it guards"]
pub struct Live {
    #[cfg(any(debug_assertions, feature = "test-hooks"))]
    what: &'static str,
}

impl Live {
    /// A token for an object of kind `what` (its type, as the error will name it).
    pub fn new(what: &'static str) -> Self {
        #[cfg(not(any(debug_assertions, feature = "test-hooks")))]
        let _ = what;
        Self {
            #[cfg(any(debug_assertions, feature = "test-hooks"))]
            what,
        }
    }

    /// Called by `destroy`: the object was destroyed properly, nothing to report.
    pub fn destroyed(self) {
        // Forgotten, its Drop (the leak report) does not run; without the checks it has none.
        #[cfg(any(debug_assertions, feature = "test-hooks"))]
        std::mem::forget(self);
    }
}

impl std::fmt::Debug for Live {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Live")
    }
}

#[cfg(any(debug_assertions, feature = "test-hooks"))]
impl Drop for Live {
    fn drop(&mut self) {
        // An unwinding panic already fails whatever is running; counting the objects it drops
        // would only bury the panic's message under leak reports.
        if std::thread::panicking() {
            return;
        }
        count_undestroyed();
        log::error!(
            "a {} was dropped without being destroyed: its Vulkan handles and memory leak \
             (this is a vkphong bug)",
            self.what
        );
    }
}

#[cfg(all(test, any(debug_assertions, feature = "test-hooks")))]
mod tests {
    use std::sync::Mutex;

    use ash::vk;
    use gpu_allocator::MemoryLocation;

    use super::*;
    use crate::error::Error;
    use crate::vulkan::context::{Context, ContextOptions};
    use crate::vulkan::memory::Buffer;

    /// The counter is process-wide and the lib's unit tests run in parallel threads of one
    /// process: the tests that move it take turns.
    static COUNTER: Mutex<()> = Mutex::new(());

    /// Keeps the error lines logged in this process, to see which object a leak names.
    struct Errors(Mutex<Vec<String>>);

    impl log::Log for Errors {
        fn enabled(&self, metadata: &log::Metadata) -> bool {
            metadata.level() == log::Level::Error
        }
        fn log(&self, record: &log::Record) {
            if self.enabled(record.metadata()) {
                if let Ok(mut lines) = self.0.lock() {
                    lines.push(record.args().to_string());
                }
            }
        }
        fn flush(&self) {}
    }

    static ERRORS: Errors = Errors(Mutex::new(Vec::new()));

    /// The guard itself: destroyed → not counted; dropped → counted.
    #[test]
    fn a_dropped_token_counts_and_a_destroyed_one_does_not() {
        let _turn = COUNTER.lock().unwrap_or_else(|e| e.into_inner());
        let before = undestroyed();
        Live::new("Test").destroyed();
        assert_eq!(undestroyed(), before);
        drop(Live::new("Test"));
        assert_eq!(undestroyed(), before + 1);
    }

    /// A real buffer on the test device (lavapipe, as tests/common pins it, unless
    /// `VKPHONG_DEVICE` names another), dropped without `destroy`: counted once, named in the
    /// log, and in the context's teardown report. Skipped only where there is no Vulkan.
    #[test]
    fn a_buffer_dropped_without_destroy_is_counted_and_named() {
        let _turn = COUNTER.lock().unwrap_or_else(|e| e.into_inner());
        let _ = log::set_logger(&ERRORS);
        log::set_max_level(log::LevelFilter::Error);
        let device = std::env::var("VKPHONG_DEVICE")
            .ok()
            .filter(|name| !name.is_empty())
            .unwrap_or_else(|| "llvmpipe".to_string());
        let options = ContextOptions {
            device: Some(device),
            ..ContextOptions::default()
        };
        let mut context = match Context::new(&options) {
            Ok(context) => context,
            Err(error @ (Error::NoLoader(_) | Error::NoDevice)) => {
                eprintln!("skipped: no Vulkan here ({error})");
                return;
            }
            Err(error) => panic!("creating the context: {error}"),
        };
        let gpu = context.gpu();
        let buffer = Buffer::new(
            gpu.device,
            gpu.allocator,
            "forgotten",
            64,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )
        .expect("creating the buffer");
        let before = undestroyed();
        drop(buffer);
        assert_eq!(undestroyed(), before + 1);
        let lines = ERRORS.0.lock().unwrap_or_else(|e| e.into_inner()).clone();
        assert!(
            lines
                .iter()
                .any(|line| line.starts_with("a Buffer was dropped without being destroyed")),
            "{lines:?}"
        );
        let report = context.destroy();
        assert_eq!(report.undestroyed_objects, before + 1);
        assert_eq!(
            report.leaked_allocations, 1,
            "the buffer's memory was never freed"
        );
    }
}
