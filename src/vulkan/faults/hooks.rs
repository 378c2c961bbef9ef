//! The fault-injection switches (feature `test-hooks`): thread-local, each read once by the
//! code it names (through [`super`]) and turned off there.

use std::cell::Cell;
use std::time::Duration;

use ash::vk;

use super::SurfaceCall;
use crate::vulkan::FENCE_TIMEOUT_NS;

thread_local! {
    static FENCE_TIMEOUT: Cell<Option<Duration>> = const { Cell::new(None) };
    static WAIT_BEFORE_SUBMIT: Cell<Option<(vk::Semaphore, u64)>> = const { Cell::new(None) };
    static DEVICE_LOST_AT_WAIT: Cell<bool> = const { Cell::new(false) };
    static SURFACE_LOST: Cell<Option<(SurfaceCall, u64)>> = const { Cell::new(None) };
}

/// Test hook: fence waits on this thread give up after `timeout` instead of
/// [`FENCE_TIMEOUT_NS`] (`None`: back to that).
pub fn set_fence_timeout(timeout: Option<Duration>) {
    FENCE_TIMEOUT.set(timeout);
}

/// How long a fence wait on this thread waits before it reports `VK_TIMEOUT`.
pub(crate) fn fence_timeout_ns() -> u64 {
    FENCE_TIMEOUT.get().map_or(FENCE_TIMEOUT_NS, |t| {
        t.as_nanos().min(u128::from(u64::MAX)) as u64
    })
}

/// Test hook: the next submission of a
/// [`OneTimeCommands`](crate::vulkan::one_time::OneTimeCommands) or window frame
/// ([`FrameSlot`](crate::vulkan::frames::FrameSlot)) on this thread waits (at
/// `ALL_COMMANDS`) until the timeline `semaphore` reaches `value`. The semaphore is the
/// caller's: it signals it (`vkSignalSemaphore`) and destroys it once the GPU is done.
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
pub fn report_device_lost_at_next_wait() {
    DEVICE_LOST_AT_WAIT.set(true);
}

/// Whether this wait is to report a lost device ([`report_device_lost_at_next_wait`]), once.
pub(crate) fn take_device_lost_at_wait() -> bool {
    DEVICE_LOST_AT_WAIT.take()
}

/// Test hook: the `nth` (0: the next) call of `call` on this thread reports
/// `VK_ERROR_SURFACE_LOST_KHR`; `None` turns the hook off.
pub fn lose_surface_at(at: Option<(SurfaceCall, u64)>) {
    SURFACE_LOST.set(at);
}

/// Counts one call of `call` and says whether [`lose_surface_at`] picked it.
#[cfg(feature = "window")]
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

/// Test hook of the window: the GPU held back for a while. A timeline semaphore that the
/// next submission on this thread waits for ([`wait_before_next_submit`]), signalled from
/// the host by a thread after `hold`: a GPU that does not finish for `hold`, then catches up.
/// [`HeldGpu::release`] destroys the semaphore once the device is idle.
pub struct HeldGpu {
    semaphore: vk::Semaphore,
    signaller: Option<std::thread::JoinHandle<()>>,
}

impl HeldGpu {
    /// Holds back the next submission on this thread for `hold`.
    pub fn new(device: &ash::Device, hold: Duration) -> crate::error::Result<Self> {
        use crate::error::VkContext;
        let mut timeline = vk::SemaphoreTypeCreateInfo::default()
            .semaphore_type(vk::SemaphoreType::TIMELINE)
            .initial_value(0);
        let info = vk::SemaphoreCreateInfo::default().push_next(&mut timeline);
        // SAFETY: `device` is live, with timeline semaphores enabled (device.rs).
        let semaphore = unsafe { device.create_semaphore(&info, None) }.vk("vkCreateSemaphore")?;
        let signal_device = device.clone();
        let signaller = std::thread::spawn(move || {
            std::thread::sleep(hold);
            let signal = vk::SemaphoreSignalInfo::default()
                .semaphore(semaphore)
                .value(1);
            // SAFETY: the semaphore lives until `release` has joined this thread.
            if let Err(error) = unsafe { signal_device.signal_semaphore(&signal) } {
                log::error!("vkSignalSemaphore: {error}");
            }
        });
        wait_before_next_submit(semaphore, 1);
        Ok(Self {
            semaphore,
            signaller: Some(signaller),
        })
    }

    /// Waits for the signal, then destroys the semaphore. Call after `vkDeviceWaitIdle`
    /// (which returns once the signal was given and the held submission ran).
    pub fn release(mut self, device: &ash::Device) {
        if let Some(signaller) = self.signaller.take() {
            let _ = signaller.join();
        }
        // Armed but never taken by a submission: disarm, the semaphore goes.
        let _ = take_wait_before_submit();
        // SAFETY: the device is idle, so no queue operation waits on the semaphore.
        unsafe { device.destroy_semaphore(self.semaphore, None) };
    }
}

thread_local! {
    /// The fault-injection hook's countdown (see [`fail_allocation_after`]).
    static FAIL_AFTER: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
    /// The named hook's buffer or image name and countdown (see [`fail_allocation_named`]).
    static FAIL_NAMED: std::cell::RefCell<Option<(String, usize)>> =
        const { std::cell::RefCell::new(None) };
}

/// Test hook: makes the allocation `n` allocations from now (0: the next one) made on this
/// thread by [`Buffer::new`](crate::vulkan::memory::Buffer::new) or
/// [`Image::new`](crate::vulkan::memory::Image::new) fail as if the device were out of memory, then
/// turns itself off; `None` turns it off at once. Thread-local, so tests running in parallel
/// do not disturb each other. tests/gpu/faults.rs uses it to fail every allocation site in turn.
pub fn fail_allocation_after(n: Option<usize>) {
    FAIL_AFTER.set(n);
}

/// Test hook: makes the allocation of the `n`-th next buffer or image named `name` (0: the
/// next one; names as in the errors, e.g. `window depth`) on this thread fail as if the
/// device were out of memory, then turns itself off; `None` turns it off at once. For sites
/// whose position among all allocations varies (`vkphong window --inject-allocation-failure`).
pub fn fail_allocation_named(at: Option<(String, usize)>) {
    FAIL_NAMED.set(at);
}

/// Counts this allocation for both hooks and says whether one of them fails it.
pub(crate) fn allocation_fails(name: &str) -> bool {
    let counted = FAIL_AFTER.with(|left| match left.get() {
        Some(0) => {
            left.set(None);
            true
        }
        Some(n) => {
            left.set(Some(n - 1));
            false
        }
        None => false,
    });
    let named = FAIL_NAMED.with_borrow_mut(|hook| match hook {
        Some((wanted, 0)) if wanted == name => {
            *hook = None;
            true
        }
        Some((wanted, n)) if wanted == name => {
            *n -= 1;
            false
        }
        _ => false,
    });
    counted || named
}
