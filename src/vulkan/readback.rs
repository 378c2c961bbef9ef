//! Recording the copy of a rendered colour image into a host-visible buffer: the one
//! copy-to-readback sequence, used by the offscreen renderer and by the window's screenshots.
//!
//! Owns nothing; the buffer belongs to the caller ([`crate::vulkan::target::OffscreenTarget`]
//! or `crate::window::readback::Readback`).

use ash::vk;

use crate::vulkan::barriers::{image_barrier, pipeline_barrier};

/// How a colour image was last used in the command buffer, and the layout that left it in:
/// what the next barrier on it must wait for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageUse {
    /// Drawn into by a rendering pass: `COLOR_ATTACHMENT_OPTIMAL`.
    ColorAttachment,
    /// Copied into (the window's panel column): `TRANSFER_DST_OPTIMAL`.
    CopyDestination,
    /// Copied from (a screenshot's readback): `TRANSFER_SRC_OPTIMAL`.
    CopySource,
}

impl ImageUse {
    /// The stage and access of that use, for a barrier's first scope. A read needs no memory
    /// dependency before a later write, only the execution dependency on its stage.
    pub fn scope(self) -> (vk::PipelineStageFlags2, vk::AccessFlags2) {
        match self {
            Self::ColorAttachment => (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
            Self::CopyDestination => (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_WRITE,
            ),
            Self::CopySource => (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::NONE),
        }
    }

    /// The layout that use left the image in.
    pub fn layout(self) -> vk::ImageLayout {
        match self {
            Self::ColorAttachment => vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            Self::CopyDestination => vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            Self::CopySource => vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        }
    }
}

/// Records the copy of a whole colour image, last used as `written` says, into a tightly
/// packed buffer: the barrier that makes the writes available to the copy and moves the image
/// to `TRANSFER_SRC_OPTIMAL`, the copy, and the barrier that makes the bytes visible to the
/// host after the fence. The image is left in `TRANSFER_SRC_OPTIMAL`.
pub fn record_copy_to_readback(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    extent: vk::Extent2D,
    buffer: vk::Buffer,
    written: ImageUse,
) {
    let to_copy = image_barrier(
        image,
        vk::ImageAspectFlags::COLOR,
        written.scope(),
        (
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_READ,
        ),
        (written.layout(), vk::ImageLayout::TRANSFER_SRC_OPTIMAL),
    );
    pipeline_barrier(device, cmd, &[to_copy]);
    let region = vk::BufferImageCopy::default()
        // Row length and image height 0: rows are packed with no padding.
        .image_subresource(
            vk::ImageSubresourceLayers::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .layer_count(1),
        )
        .image_extent(extent.into());
    let to_host = vk::BufferMemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::COPY)
        .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::HOST)
        .dst_access_mask(vk::AccessFlags2::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .size(vk::WHOLE_SIZE);
    let barriers = [to_host];
    let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&barriers);
    // SAFETY: cmd is recording; image and buffer are alive and large enough.
    unsafe {
        device.cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer,
            &[region],
        );
        device.cmd_pipeline_barrier2(cmd, &dependency);
    }
}
