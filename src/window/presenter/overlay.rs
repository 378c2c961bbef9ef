//! An image from the host shown in the scene's area in place of the scene: what
//! `vkphong window --exercise N` shows for the expected image and the difference.
//!
//! Owns: an [`Overlay`] — one host-visible [`Buffer`] holding the image in the swapchain's
//! byte order, made by [`super::Presenter::set_overlay`] (after the frames in flight are done
//! with the old one) and destroyed through [`Destroy`]. Each frame that shows it copies it
//! over the scene's area after the scene's pass (`vkCmdCopyBufferToImage`), before the
//! panel's column is copied in.

use ash::vk;
use gpu_allocator::vulkan::Allocator;
use gpu_allocator::MemoryLocation;
use image::RgbaImage;

use crate::error::Result;
use crate::vulkan::barriers::{image_barrier, pipeline_barrier};
use crate::vulkan::gpu::{Destroy, Gpu, Live};
use crate::vulkan::memory::Buffer;
use crate::vulkan::readback::ImageUse;

/// An image to copy over the scene's area.
pub struct Overlay {
    buffer: Buffer,
    extent: vk::Extent2D,
    live: Live,
}

impl Overlay {
    /// `image` in a buffer, as bytes of a swapchain image of `format` (red and blue swapped
    /// for a BGRA one).
    pub fn new(
        device: &ash::Device,
        allocator: &mut Allocator,
        image: &RgbaImage,
        format: vk::Format,
    ) -> Result<Self> {
        let mut bytes = image.as_raw().clone();
        if matches!(
            format,
            vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB
        ) {
            for pixel in bytes.chunks_exact_mut(4) {
                pixel.swap(0, 2);
            }
        }
        let usage = vk::BufferUsageFlags::TRANSFER_SRC;
        let size = bytes.len() as vk::DeviceSize;
        let mut buffer = Buffer::new(
            device,
            allocator,
            "overlay",
            size,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        if let Err(error) = buffer.write(&bytes) {
            // SAFETY: the buffer was never used by the GPU.
            unsafe { buffer.destroy(&mut Gpu { device, allocator }) };
            return Err(error);
        }
        let (width, height) = image.dimensions();
        Ok(Self {
            buffer,
            extent: vk::Extent2D { width, height },
            live: Live::new("Overlay"),
        })
    }

    /// Records the copy of the image over `area` of `image` (a swapchain image last used as
    /// `from`), when it is the area's size; returns how `image` was last used. An overlay of
    /// another size (the window was resized since it was made) is not shown.
    pub fn record(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        area: vk::Rect2D,
        from: ImageUse,
    ) -> ImageUse {
        if self.extent != area.extent {
            return from;
        }
        let to_copy = image_barrier(
            image,
            vk::ImageAspectFlags::COLOR,
            from.scope(),
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            (from.layout(), vk::ImageLayout::TRANSFER_DST_OPTIMAL),
        );
        pipeline_barrier(device, cmd, &[to_copy]);
        let region = vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_offset(vk::Offset3D {
                x: area.offset.x,
                y: area.offset.y,
                z: 0,
            })
            .image_extent(vk::Extent3D {
                width: area.extent.width,
                height: area.extent.height,
                depth: 1,
            });
        // SAFETY: cmd is recording; the buffer holds width × height tightly packed pixels of
        // the image's format, and the region lies inside the image (the area does).
        unsafe {
            device.cmd_copy_buffer_to_image(
                cmd,
                self.buffer.buffer,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            );
        }
        ImageUse::CopyDestination
    }
}

impl Destroy for Overlay {
    /// Frees the buffer. No frame that copies from it may still be running.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract.
        unsafe { self.buffer.destroy(gpu) };
        self.live.destroyed();
    }
}
