//! Test-only fault injection: a GPU that never finishes, a lost device, a lost surface.
//!
//! Owns nothing: each hook is a thread-local switch that the code it names reads once and
//! turns off (like [`crate::vulkan::memory::fail_allocation_after`], the allocation hook).
//! Thread-local, so tests running in parallel do not disturb each other; the window's hooks
//! are set by `vkphong window`'s hidden `--inject-*` options on the thread that runs the
//! event loop.
//!
//! What is real and what is injected (docs/reliability.md says the same):
//! - [`wait_before_next_submit`]: the next [`OneTimeCommands`] submission really waits on a
//!   timeline semaphore the caller holds, so the GPU really does not finish and the fence
//!   wait really times out after [`set_fence_timeout`]'s limit. Only the cause is staged.
//! - [`report_device_lost_at_next_wait`]: the next fence wait of a [`OneTimeCommands`]
//!   completes, and then reports `VK_ERROR_DEVICE_LOST` although the device is fine. The
//!   error and what the caller does with it are real; the loss is not.
//! - [`lose_surface_at`]: the n-th `vkAcquireNextImageKHR` (not called) or
//!   `vkQueuePresentKHR` (called, and its result replaced) reports `VK_ERROR_SURFACE_LOST_KHR`
//!   while the surface is fine.
//!
//! [`OneTimeCommands`]: crate::vulkan::one_time::OneTimeCommands

use std::cell::Cell;
use std::time::Duration;

use ash::vk;

use crate::vulkan::FENCE_TIMEOUT_NS;

/// Which swapchain call [`lose_surface_at`] makes fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceCall {
    /// `vkAcquireNextImageKHR`.
    Acquire,
    /// `vkQueuePresentKHR`.
    Present,
}

thread_local! {
    static FENCE_TIMEOUT: Cell<Option<Duration>> = const { Cell::new(None) };
    static WAIT_BEFORE_SUBMIT: Cell<Option<(vk::Semaphore, u64)>> = const { Cell::new(None) };
    static DEVICE_LOST_AT_WAIT: Cell<bool> = const { Cell::new(false) };
    static SURFACE_LOST: Cell<Option<(SurfaceCall, u64)>> = const { Cell::new(None) };
}

/// Test hook: fence waits on this thread give up after `timeout` instead of
/// [`FENCE_TIMEOUT_NS`] (`None`: back to that).
#[doc(hidden)]
pub fn set_fence_timeout(timeout: Option<Duration>) {
    FENCE_TIMEOUT.set(timeout);
}

/// How long a fence wait on this thread waits before it reports `VK_TIMEOUT`.
pub fn fence_timeout_ns() -> u64 {
    FENCE_TIMEOUT.get().map_or(FENCE_TIMEOUT_NS, |t| {
        t.as_nanos().min(u128::from(u64::MAX)) as u64
    })
}

/// Test hook: the next submission of a
/// [`OneTimeCommands`](crate::vulkan::one_time::OneTimeCommands) on this thread waits (at
/// `ALL_COMMANDS`) until the timeline `semaphore` reaches `value`. The semaphore is the
/// caller's: it signals it (`vkSignalSemaphore`) and destroys it once the GPU is done.
#[doc(hidden)]
pub fn wait_before_next_submit(semaphore: vk::Semaphore, value: u64) {
    WAIT_BEFORE_SUBMIT.set(Some((semaphore, value)));
}

/// The semaphore wait [`wait_before_next_submit`] asked for, once.
pub(crate) fn take_wait_before_submit() -> Option<(vk::Semaphore, u64)> {
    WAIT_BEFORE_SUBMIT.take()
}

/// Test hook: the next fence wait of a
/// [`OneTimeCommands`](crate::vulkan::one_time::OneTimeCommands) on this thread waits as usual
/// and then reports `VK_ERROR_DEVICE_LOST`.
#[doc(hidden)]
pub fn report_device_lost_at_next_wait() {
    DEVICE_LOST_AT_WAIT.set(true);
}

/// Whether this wait is to report a lost device ([`report_device_lost_at_next_wait`]), once.
pub(crate) fn take_device_lost_at_wait() -> bool {
    DEVICE_LOST_AT_WAIT.take()
}

/// Test hook: the `nth` (0: the next) call of `call` on this thread reports
/// `VK_ERROR_SURFACE_LOST_KHR`; `None` turns the hook off.
#[doc(hidden)]
pub fn lose_surface_at(at: Option<(SurfaceCall, u64)>) {
    SURFACE_LOST.set(at);
}

/// Counts one call of `call` and says whether [`lose_surface_at`] picked it.
pub(crate) fn surface_lost_now(call: SurfaceCall) -> bool {
    match SURFACE_LOST.get() {
        Some((wanted, 0)) if wanted == call => {
            SURFACE_LOST.set(None);
            true
        }
        Some((wanted, n)) if wanted == call => {
            SURFACE_LOST.set(Some((wanted, n - 1)));
            false
        }
        _ => false,
    }
}
