//! The end of a window frame: the screenshot copy, and the barrier to presentation.
//!
//! Owns: a [`Readback`] — one host-visible [`Buffer`] the size of a swapchain image, created
//! for a screenshot frame and retired to the engine ([`crate::engine::Engine::retire`]),
//! which destroys it through [`Destroy`] once that frame's fence has signalled.
//!
//! A screenshot is read from the swapchain image itself, after the draw and before
//! presentation, so it holds exactly what the window shows. That needs the swapchain to be
//! created with `TRANSFER_SRC` usage, which surfaces may not allow (see
//! `swapchain::choose_usage`).

use ash::vk;
use gpu_allocator::vulkan::Allocator;
use gpu_allocator::MemoryLocation;
use image::RgbaImage;

use crate::error::{Error, Result};
use crate::vulkan::barriers::{self, image_barrier};
use crate::vulkan::gpu::{Destroy, Gpu, Live};
use crate::vulkan::memory::Buffer;
use crate::vulkan::readback::{self, ImageUse};

/// Whether screenshots of images of `format` can be turned into an RGBA PNG: 8 bits per
/// channel, in RGBA or BGRA order.
pub fn supported_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::B8G8R8A8_UNORM
            | vk::Format::B8G8R8A8_SRGB
            | vk::Format::R8G8B8A8_UNORM
            | vk::Format::R8G8B8A8_SRGB
    )
}

/// A buffer to copy one swapchain image into.
pub struct Readback {
    buffer: Buffer,
    extent: vk::Extent2D,
    format: vk::Format,
    live: Live,
}

impl Readback {
    /// A `GpuToCpu` buffer of `width · height · 4` bytes.
    pub fn new(
        device: &ash::Device,
        allocator: &mut Allocator,
        extent: vk::Extent2D,
        format: vk::Format,
    ) -> Result<Self> {
        let size = u64::from(extent.width) * u64::from(extent.height) * 4;
        let buffer = Buffer::new(
            device,
            allocator,
            "screenshot readback",
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(Self {
            buffer,
            extent,
            format,
            live: Live::new("Readback"),
        })
    }

    /// The copied pixels as RGBA (swapping red and blue for a BGRA swapchain). Call after the
    /// frame's fence signalled.
    pub fn image(&self) -> Result<RgbaImage> {
        let len = self.extent.width as usize * self.extent.height as usize * 4;
        let mut bytes = self.buffer.mapped()?[..len].to_vec();
        if matches!(
            self.format,
            vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB
        ) {
            for pixel in bytes.chunks_exact_mut(4) {
                pixel.swap(0, 2);
            }
        }
        // `bytes` has exactly width × height pixels, so `from_raw` accepts it.
        RgbaImage::from_raw(self.extent.width, self.extent.height, bytes)
            .ok_or(Error::Internal("the screenshot image has the wrong size"))
    }

    /// Records the copy of `image` (last used as `last_use`) into this buffer, leaving the
    /// image in `TRANSFER_SRC_OPTIMAL` ([`readback::record_copy_to_readback`]).
    pub fn record_copy(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        last_use: ImageUse,
    ) {
        readback::record_copy_to_readback(
            device,
            cmd,
            image,
            self.extent,
            self.buffer.buffer,
            last_use,
        );
    }
}

impl Destroy for Readback {
    /// Frees the buffer. The frame that copied into it must have finished.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract: that frame has finished.
        unsafe { self.buffer.destroy(gpu) };
        self.live.destroyed();
    }
}

/// The frame's last step: moves the swapchain image, last used as `last_use` says (drawn,
/// copied into, read back), to `PRESENT_SRC_KHR`.
pub fn record_present_barrier(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    last_use: ImageUse,
) {
    // Presentation is not a pipeline stage: the semaphore that vkQueuePresentKHR waits on
    // makes the writes visible to it, so the barrier's second scope is empty. After a
    // readback the first scope is the copy's stage with no access: the transition (a write)
    // after a read needs an execution dependency, no memory dependency.
    let presented = (vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE);
    let to_present = image_barrier(
        image,
        vk::ImageAspectFlags::COLOR,
        last_use.scope(),
        presented,
        (last_use.layout(), vk::ImageLayout::PRESENT_SRC_KHR),
    );
    barriers::pipeline_barrier(device, cmd, &[to_present]);
}
