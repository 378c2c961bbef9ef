//! Frames in flight: what lets the CPU record frame N+1 while the GPU still draws frame N.
//!
//! Owns, per frame in flight: a `VkCommandPool` with one `VkCommandBuffer`, an *in-flight*
//! `VkFence` and an *image-available* `VkSemaphore`. Destroyed through [`Destroy`] once the
//! device is idle: semaphore, fence, then the pool (which frees its buffer).
//!
//! The cycle of one frame slot: wait for its fence (its previous submission is done, so its
//! command buffer, uniform buffers and semaphore are free again) → acquire an image, which
//! signals the semaphore → reset the fence → record → submit, waiting on the semaphore and
//! signalling the fence. The fence is reset only after a successful acquire: resetting it and
//! then bailing out (out of date) would leave nothing to ever signal it, and the next wait on
//! this slot would hang.

use ash::vk;

use crate::error::{Error, Result, VkContext};
use crate::vulkan::faults;
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};

/// How many frames the CPU may run ahead of the GPU. Two: while the GPU draws one, the CPU
/// records the next; more only adds latency.
pub const MAX_FRAMES_IN_FLIGHT: usize = 2;

/// The objects of one frame slot.
pub struct FrameInFlight {
    /// One pool per slot, reset as a whole each time the slot comes round.
    pub pool: vk::CommandPool,
    /// The slot's command buffer.
    pub cmd: vk::CommandBuffer,
    /// Signalled when the slot's last submission has finished.
    pub in_flight: vk::Fence,
    /// Signalled by `vkAcquireNextImageKHR` when the acquired image may be drawn into.
    pub image_available: vk::Semaphore,
    live: Live,
}

impl FrameInFlight {
    /// Creates the pool, the command buffer, a signalled fence and a semaphore.
    pub fn new(gpu: &mut Gpu<'_>, queue_family: u32) -> Result<Self> {
        // TRANSIENT: the buffer is re-recorded every time, so the driver need not optimise
        // for reuse.
        let pool_info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::TRANSIENT)
            .queue_family_index(queue_family);
        // SAFETY: `gpu.device` is a live VkDevice and `queue_family` one of its queue
        // families; the create-info is a local with no pointers.
        let pool = unsafe { gpu.device.create_command_pool(&pool_info, None) }
            .vk("vkCreateCommandPool")?;
        let frame = Self {
            pool,
            cmd: vk::CommandBuffer::null(),
            in_flight: vk::Fence::null(),
            image_available: vk::Semaphore::null(),
            live: Live::new("FrameInFlight"),
        };
        gpu::build(frame, gpu, |frame, gpu| frame.create_rest(gpu.device))
    }

    fn create_rest(&mut self, device: &ash::Device) -> Result<()> {
        let allocate = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is alive.
        let buffers =
            unsafe { device.allocate_command_buffers(&allocate) }.vk("vkAllocateCommandBuffers")?;
        // Vulkan returns exactly command_buffer_count buffers on success; a driver that did
        // not gets an error, not a panic.
        self.cmd = buffers
            .first()
            .copied()
            .ok_or_else(|| Error::from_vk("vkAllocateCommandBuffers", vk::Result::ERROR_UNKNOWN))?;
        // Created signalled, so the first wait on this slot returns at once.
        let fence_info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
        // SAFETY: `device` is a live VkDevice; the create-info is a local with no pointers.
        self.in_flight = unsafe { device.create_fence(&fence_info, None) }.vk("vkCreateFence")?;
        // SAFETY: `device` is a live VkDevice; the create-info is a local with no pointers.
        self.image_available =
            unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .vk("vkCreateSemaphore")?;
        Ok(())
    }

    /// Blocks until the slot's previous submission has finished, or fails with
    /// [`Error::GpuTimeout`] when the GPU takes longer than the timeout.
    pub fn wait(&self, device: &ash::Device) -> Result<()> {
        let timeout = faults::fence_timeout_ns();
        // SAFETY: the fence is alive; waiting has no other requirement.
        unsafe { device.wait_for_fences(&[self.in_flight], true, timeout) }
            .map_err(|result| Error::from_wait("vkWaitForFences", result, timeout))
    }

    /// Resets the fence and the pool and begins recording the command buffer.
    /// Call only after [`FrameInFlight::wait`] and a successful acquire.
    pub fn begin(&self, device: &ash::Device) -> Result<vk::CommandBuffer> {
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the fence was waited for, so the command buffer is not pending.
        unsafe {
            device.reset_fences(&[self.in_flight]).vk("vkResetFences")?;
            device
                .reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty())
                .vk("vkResetCommandPool")?;
            device
                .begin_command_buffer(self.cmd, &info)
                .vk("vkBeginCommandBuffer")?;
        }
        Ok(self.cmd)
    }

    /// Ends recording and submits: waits for `image_available` before writing colour,
    /// signals `render_finished` when every command is done, and the fence after that.
    pub fn submit(
        &self,
        device: &ash::Device,
        queue: vk::Queue,
        render_finished: vk::Semaphore,
    ) -> Result<()> {
        let mut waits = vec![vk::SemaphoreSubmitInfo::default()
            .semaphore(self.image_available)
            // Only the colour writes need the image; vertex work may start before it is free.
            .stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)];
        // A test holding the GPU back (`faults::HeldGpu`): wait for its semaphore too.
        if let Some((semaphore, value)) = faults::take_wait_before_submit() {
            waits.push(
                vk::SemaphoreSubmitInfo::default()
                    .semaphore(semaphore)
                    .value(value)
                    .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS),
            );
        }
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(render_finished)
            // Everything, including a screenshot copy, happens before presentation.
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&buffers)
            .signal_semaphore_infos(&signals);
        // SAFETY: cmd is recording; the fence was reset in `begin`; the semaphores are alive
        // and `image_available` has a signal operation pending (the acquire).
        unsafe {
            device
                .end_command_buffer(self.cmd)
                .vk("vkEndCommandBuffer")?;
            device
                .queue_submit2(queue, &[submit], self.in_flight)
                .vk("vkQueueSubmit2")
        }
    }
}

impl Destroy for FrameInFlight {
    /// Destroys the semaphore, the fence and the pool. The device must be idle.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract (the device is idle); null handles,
        // of a half-built slot, are ignored by vkDestroy*.
        unsafe {
            gpu.device.destroy_semaphore(self.image_available, None);
            gpu.device.destroy_fence(self.in_flight, None);
            gpu.device.destroy_command_pool(self.pool, None);
        }
        self.live.destroyed();
    }
}
