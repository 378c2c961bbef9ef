//! Frame slots: what lets the CPU record frame N+1 while the GPU still draws frame N.
//!
//! Owns, per slot: a [`OneTimeCommands`] (a `VkCommandPool` with one `VkCommandBuffer` and
//! a `VkFence`) and an *image-available* `VkSemaphore` for a window's acquire. Destroyed
//! through [`Destroy`] once the slot's submission has finished: the semaphore, then the
//! commands. The offscreen renderer and the window use the same slots
//! ([`crate::engine::Engine`]); the offscreen renderer never waits on the semaphore.
//!
//! One fence rule, [`OneTimeCommands`]'s: the fence is created unsignalled, a submission
//! marks the slot *pending*, and [`FrameSlot::wait`] waits for the fence and resets it only
//! when something is pending. The cycle of a window's slot: wait (its previous submission is
//! done, so its command buffer, uniform buffers and semaphore are free again) → acquire an
//! image, which signals the semaphore → begin → record → submit, waiting on the semaphore
//! and signalling the fence. An acquire that fails (out of date) leaves nothing pending, so
//! the next wait on this slot returns at once instead of waiting for a fence nobody signals.

use ash::vk;

use crate::error::{Result, VkContext};
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};
use crate::vulkan::one_time::OneTimeCommands;

/// How many frames the CPU may run ahead of the GPU. Two: while the GPU draws one, the CPU
/// records the next; more only adds latency.
pub const MAX_FRAMES_IN_FLIGHT: usize = 2;

/// The objects of one frame slot.
pub struct FrameSlot {
    /// The slot's command buffer and its fence.
    pub commands: OneTimeCommands,
    /// Signalled by `vkAcquireNextImageKHR` when the acquired image may be drawn into.
    pub image_available: vk::Semaphore,
    live: Live,
}

impl FrameSlot {
    /// Creates the commands (pool, buffer, fence) and the semaphore.
    pub fn new(gpu: &mut Gpu<'_>, queue_family: u32) -> Result<Self> {
        let commands = OneTimeCommands::new(gpu, queue_family)?;
        let slot = Self {
            commands,
            image_available: vk::Semaphore::null(),
            live: Live::new("FrameSlot"),
        };
        gpu::build(slot, gpu, |slot, gpu| {
            // SAFETY: `gpu.device` is a live VkDevice; the create-info is a local with no
            // pointers.
            slot.image_available = unsafe {
                gpu.device
                    .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
            }
            .vk("vkCreateSemaphore")?;
            Ok(())
        })
    }

    /// Blocks until the slot's previous submission has finished (at once when none is
    /// pending), or fails with [`crate::Error::GpuTimeout`] and stays pending.
    pub fn wait(&self, device: &ash::Device) -> Result<()> {
        self.commands.wait(device)
    }

    /// Whether a submission was made and not yet waited for.
    pub fn is_pending(&self) -> bool {
        self.commands.is_pending()
    }

    /// Resets the pool and begins recording (waiting first for a pending submission).
    pub fn begin(&self, device: &ash::Device) -> Result<vk::CommandBuffer> {
        self.commands.begin(device)
    }

    /// Ends recording and submits with nothing to wait for: an offscreen frame.
    pub fn submit(&self, device: &ash::Device, queue: vk::Queue) -> Result<()> {
        self.commands.submit(device, queue)
    }

    /// Ends recording and submits a window frame: waits for `image_available` before
    /// writing colour, signals `render_finished` when every command is done, and the fence.
    pub fn submit_presenting(
        &self,
        device: &ash::Device,
        queue: vk::Queue,
        render_finished: vk::Semaphore,
    ) -> Result<()> {
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.image_available)
            // Only the colour writes need the image; vertex work may start before it is free.
            .stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(render_finished)
            // Everything, including a screenshot copy, happens before presentation.
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        self.commands.submit_with(device, queue, &waits, &signals)
    }
}

impl Destroy for FrameSlot {
    /// Destroys the semaphore and the commands. The slot's submission must have finished.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract; a null semaphore, of a half-built
        // slot, is ignored by vkDestroySemaphore.
        unsafe {
            gpu.device.destroy_semaphore(self.image_available, None);
            self.commands.destroy(gpu);
        }
        self.live.destroyed();
    }
}
