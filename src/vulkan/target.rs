//! The offscreen render target: colour and depth images plus a host-visible readback buffer.
//!
//! Owns: two [`Image`]s and one [`Buffer`]. Destroyed through [`Destroy`].

use ash::vk;
use gpu_allocator::vulkan::Allocator;
use gpu_allocator::MemoryLocation;

use crate::error::Result;
use crate::vulkan::draw::DrawTarget;
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};
use crate::vulkan::memory::{Buffer, Image};
use crate::vulkan::pipeline::DEPTH_FORMAT;

/// The colour format of offscreen images: 8-bit UNORM, so the shader's 0..1 output is stored
/// as round(x · 255) with no sRGB conversion — what the course program's framebuffer held.
pub const OFFSCREEN_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// Colour + depth images of one size, and a buffer to copy the colour image into.
pub struct OffscreenTarget {
    /// Colour attachment, then copy source.
    pub color: Image,
    /// Depth attachment.
    pub depth: Image,
    /// `GpuToCpu`, persistently mapped, `width · height · 4` bytes.
    pub readback: Buffer,
    live: Live,
}

impl OffscreenTarget {
    /// Creates the images and the readback buffer for `extent`.
    pub fn new(
        device: &ash::Device,
        allocator: &mut Allocator,
        extent: vk::Extent2D,
    ) -> Result<Self> {
        let color = Image::new(
            device,
            allocator,
            "offscreen colour",
            extent,
            OFFSCREEN_FORMAT,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            vk::ImageAspectFlags::COLOR,
        )?;
        let gpu = &mut Gpu { device, allocator };
        let (color, depth) = gpu::then(color, gpu, |gpu| {
            Image::new(
                gpu.device,
                gpu.allocator,
                "offscreen depth",
                extent,
                DEPTH_FORMAT,
                vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
                vk::ImageAspectFlags::DEPTH,
            )
        })?;
        let size = u64::from(extent.width) * u64::from(extent.height) * 4;
        let ((color, depth), readback) = gpu::then((color, depth), gpu, |gpu| {
            Buffer::new(
                gpu.device,
                gpu.allocator,
                "readback",
                size,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )
        })?;
        Ok(Self {
            color,
            depth,
            readback,
            live: Live::new("OffscreenTarget"),
        })
    }

    /// The size of the images.
    pub fn extent(&self) -> vk::Extent2D {
        self.color.extent
    }

    /// The images as a draw target.
    pub fn draw_target(&self) -> DrawTarget {
        DrawTarget {
            color_image: self.color.image,
            color_view: self.color.view,
            depth_image: self.depth.image,
            depth_view: self.depth.view,
            extent: self.extent(),
        }
    }
}

impl Destroy for OffscreenTarget {
    /// Destroys the buffer and both images.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract for the target, so for its parts.
        unsafe {
            self.readback.destroy(gpu);
            self.depth.destroy(gpu);
            self.color.destroy(gpu);
        }
        self.live.destroyed();
    }
}
