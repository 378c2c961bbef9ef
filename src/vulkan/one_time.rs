//! One-off submissions: a command pool, one command buffer and a fence; record, submit, wait.
//!
//! Owns: the `VkCommandPool` (which owns the `VkCommandBuffer`) and the `VkFence` of a
//! [`OneTimeCommands`]. Destroyed through [`Destroy`]: the fence, then the pool.
//!
//! Every wait has a timeout (`faults::fence_timeout_ns`): a GPU that never finishes is an
//! [`Error::GpuTimeout`], not a hang. The submission then stays *pending*, and the next
//! [`OneTimeCommands::begin`] or [`OneTimeCommands::wait`] waits for it again before the
//! command buffer is reused, so a GPU that catches up later leaves nothing inconsistent.

use std::sync::atomic::{AtomicBool, Ordering};

use ash::vk;

use crate::error::{Error, Result, VkContext};
use crate::vulkan::faults;
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};

/// A command pool with one primary command buffer and a fence: record, submit, wait.
pub struct OneTimeCommands {
    /// The pool, reset as a whole before each recording of its one buffer.
    pub pool: vk::CommandPool,
    /// The command buffer.
    pub cmd: vk::CommandBuffer,
    /// Signalled when the last submission finished.
    pub fence: vk::Fence,
    /// A submission was made and not yet waited for (an atomic, not a `Cell`, so that the
    /// renderer stays `Sync`; every change happens under the owner's `&mut`-guarded calls).
    pending: AtomicBool,
    live: Live,
}

impl OneTimeCommands {
    /// Creates the pool, allocates the buffer, and creates the fence.
    pub fn new(gpu: &mut Gpu<'_>, queue_family: u32) -> Result<Self> {
        // No RESET_COMMAND_BUFFER flag: the pool holds one buffer, so `begin` resets the
        // whole pool, which is what the best-practices layer recommends (and cheaper).
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(queue_family);
        // SAFETY: `gpu.device` is a live VkDevice and `queue_family` one of its queue
        // families; the create-info is a local with no pointers.
        let pool =
            unsafe { gpu.device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let commands = Self {
            pool,
            cmd: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            pending: AtomicBool::new(false),
            live: Live::new("OneTimeCommands"),
        };
        gpu::build(commands, gpu, |commands, gpu| {
            commands.create_rest(gpu.device)
        })
    }

    fn create_rest(&mut self, device: &ash::Device) -> Result<()> {
        let allocate = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool was just created from `device` and is used by no other thread.
        let buffers =
            unsafe { device.allocate_command_buffers(&allocate) }.vk("vkAllocateCommandBuffers")?;
        // Vulkan returns exactly command_buffer_count buffers on success; a driver that did
        // not gets an error, not a panic.
        self.cmd = buffers
            .first()
            .copied()
            .ok_or_else(|| Error::from_vk("vkAllocateCommandBuffers", vk::Result::ERROR_UNKNOWN))?;
        // SAFETY: `device` is a live VkDevice; the create-info is a local with no pointers.
        self.fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) }
            .vk("vkCreateFence")?;
        Ok(())
    }

    /// Resets the pool (and so its command buffer) and begins recording for a single
    /// submission. Waits first for a submission whose earlier wait timed out.
    pub fn begin(&self, device: &ash::Device) -> Result<vk::CommandBuffer> {
        self.wait(device)?;
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the previous submission (if any) finished: `wait` just made sure.
        unsafe {
            device
                .reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty())
                .vk("vkResetCommandPool")?;
            device
                .begin_command_buffer(self.cmd, &info)
                .vk("vkBeginCommandBuffer")?;
        }
        Ok(self.cmd)
    }

    /// Ends recording, submits to `queue`, and blocks until the GPU has finished.
    pub fn submit_and_wait(&self, device: &ash::Device, queue: vk::Queue) -> Result<()> {
        self.submit(device, queue)?;
        self.wait(device)
    }

    /// Ends recording and submits to `queue`; the fence signals when the GPU is done.
    pub fn submit(&self, device: &ash::Device, queue: vk::Queue) -> Result<()> {
        self.submit_with(device, queue, &[], &[])
    }

    /// [`OneTimeCommands::submit`], waiting for `waits` before and signalling `signals` after
    /// (a window frame: the acquired image's semaphore, the semaphore presentation waits on).
    pub fn submit_with(
        &self,
        device: &ash::Device,
        queue: vk::Queue,
        waits: &[vk::SemaphoreSubmitInfo],
        signals: &[vk::SemaphoreSubmitInfo],
    ) -> Result<()> {
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let mut waits = waits.to_vec();
        // A test holding the GPU back (`faults::wait_before_next_submit`: a GPU that does not
        // finish, for real) makes this submission wait for its semaphore too.
        if let Some((semaphore, value)) = faults::take_wait_before_submit() {
            waits.push(
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(semaphore)
                    .value(value)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
            );
        }
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&buffers)
            .signal_semaphore_infos(signals);
        // SAFETY: cmd is recording; the fence is unsignalled (reset after every wait); the
        // semaphores are alive (a binary one waited for has its signal pending, an injected
        // timeline one is kept alive by the hook's caller until the GPU is done).
        unsafe {
            device
                .end_command_buffer(self.cmd)
                .vk("vkEndCommandBuffer")?;
            device
                .queue_submit2(queue, &[submit], self.fence)
                .vk("vkQueueSubmit2")?;
        }
        self.pending.store(true, Ordering::Release);
        Ok(())
    }

    /// Whether a submission was made and not yet waited for.
    pub fn is_pending(&self) -> bool {
        self.pending.load(Ordering::Acquire)
    }

    /// Blocks until the last submission finished, then resets the fence for the next one.
    /// Returns at once when nothing is pending. On [`Error::GpuTimeout`] the submission
    /// stays pending and the next call waits for it again.
    pub fn wait(&self, device: &ash::Device) -> Result<()> {
        if !self.pending.load(Ordering::Acquire) {
            return Ok(());
        }
        let timeout = faults::fence_timeout_ns();
        // SAFETY: the fence belongs to this device and was submitted with `submit`.
        unsafe { device.wait_for_fences(&[self.fence], true, timeout) }
            .map_err(|result| Error::from_wait("vkWaitForFences", result, timeout))?;
        // SAFETY: the fence is signalled, so no queue operation uses it any more.
        unsafe { device.reset_fences(&[self.fence]) }.vk("vkResetFences")?;
        self.pending.store(false, Ordering::Release);
        if faults::take_device_lost_at_wait() {
            return Err(Error::from_vk(
                "vkWaitForFences",
                vk::Result::ERROR_DEVICE_LOST,
            ));
        }
        Ok(())
    }
}

impl Destroy for OneTimeCommands {
    /// Destroys the fence and the pool (which frees its command buffer). Null handles (of a
    /// half-built one) are skipped by the `vkDestroy*` calls.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract (no submission pending);
        // vkDestroyFence and vkDestroyCommandPool ignore VK_NULL_HANDLE.
        unsafe {
            gpu.device.destroy_fence(self.fence, None);
            gpu.device.destroy_command_pool(self.pool, None);
        }
        self.live.destroyed();
    }
}
