//! Fault injection for the tests: a GPU that never finishes, a lost device, a lost surface, a
//! failing allocation.
//!
//! Owns nothing. This file is the side the renderer reads: one question per hook, asked where
//! the fault would happen (`fence_timeout_ns` before every fence wait, `allocation_fails`
//! before every allocation, …). Without the `test-hooks` feature each answer is a constant (no
//! fault, the real timeout), so the production build carries no switch and reads no state.
//! With it, the `hooks` module holds the switches: thread-local, so tests running in parallel do not
//! disturb each other, each read once and turned off by the code it names. The tests set them
//! directly (tests/gpu/faults.rs); `vkphong window` arms the window's from
//! `vkphong::window::TestHooks`, which a test build reads from `VKPHONG_TEST_HOOKS`
//! (docs/internals.md, "Test hooks").
//!
//! What is real and what is injected (docs/reliability.md says the same):
//! - `wait_before_next_submit`: the next [`OneTimeCommands`] or window-frame
//!   ([`FrameSlot`]) submission really waits on a timeline semaphore the caller holds
//!   (`HeldGpu` for the window), so the GPU really does not finish and the fence wait really
//!   times out after `set_fence_timeout`'s limit. Only the cause is staged.
//! - `report_device_lost_at_next_wait`: the next fence wait of a [`OneTimeCommands`]
//!   completes, and then reports `VK_ERROR_DEVICE_LOST` although the device is fine. The
//!   error and what the caller does with it are real; the loss is not.
//! - `lose_surface_at`: the n-th `vkAcquireNextImageKHR` (not called) or
//!   `vkQueuePresentKHR` (called, and its result replaced) reports `VK_ERROR_SURFACE_LOST_KHR`
//!   while the surface is fine.
//! - `fail_allocation_after` / `fail_allocation_named`: an allocation of
//!   [`crate::vulkan::memory`] fails as if the device were out of memory; what the caller
//!   does with the error is real.
//!
//! [`OneTimeCommands`]: crate::vulkan::one_time::OneTimeCommands
//! [`FrameSlot`]: crate::vulkan::frames::FrameSlot

#[cfg(feature = "test-hooks")]
mod hooks;
#[cfg(feature = "test-hooks")]
pub use hooks::{
    fail_allocation_after, fail_allocation_named, lose_surface_at, report_device_lost_at_next_wait,
    set_fence_timeout, wait_before_next_submit, HeldGpu,
};

/// Which swapchain call a lost-surface hook makes fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceCall {
    /// `vkAcquireNextImageKHR`.
    Acquire,
    /// `vkQueuePresentKHR`.
    Present,
}

// The questions the renderer asks, answered by the switches of `hooks` in a test build.
#[cfg(all(feature = "test-hooks", feature = "window"))]
pub(crate) use hooks::surface_lost_now;
#[cfg(feature = "test-hooks")]
pub(crate) use hooks::{
    allocation_fails, fence_timeout_ns, take_device_lost_at_wait, take_wait_before_submit,
};
// The same questions in every other build: no fault, the real timeout.
#[cfg(not(feature = "test-hooks"))]
pub(crate) use no_hooks::*;

#[cfg(not(feature = "test-hooks"))]
mod no_hooks {
    use ash::vk;

    /// How long a fence wait waits before it reports `VK_TIMEOUT`.
    pub(crate) const fn fence_timeout_ns() -> u64 {
        crate::vulkan::FENCE_TIMEOUT_NS
    }

    /// No semaphore for the next submission to wait for.
    pub(crate) const fn take_wait_before_submit() -> Option<(vk::Semaphore, u64)> {
        None
    }

    /// The wait reports what the device said.
    pub(crate) const fn take_device_lost_at_wait() -> bool {
        false
    }

    /// The swapchain call reports what the driver said.
    #[cfg(feature = "window")]
    pub(crate) const fn surface_lost_now(_call: super::SurfaceCall) -> bool {
        false
    }

    /// The allocation goes to gpu-allocator.
    pub(crate) const fn allocation_fails(_name: &str) -> bool {
        false
    }
}
