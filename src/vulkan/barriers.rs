//! Pipeline barriers, as two small helpers: one image barrier, and recording a batch of them.
//!
//! Owns nothing. Every layout transition of the renderer and the window goes through these.

use ash::vk;

use crate::vulkan::memory::subresource_range;

/// One image memory barrier: (stage, access) before → (stage, access) after, old → new layout.
pub fn image_barrier(
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    layouts: (vk::ImageLayout, vk::ImageLayout),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
        .old_layout(layouts.0)
        .new_layout(layouts.1)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(subresource_range(aspect))
}

/// Records `vkCmdPipelineBarrier2` with image barriers only.
pub fn pipeline_barrier(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    barriers: &[vk::ImageMemoryBarrier2],
) {
    let dependency = vk::DependencyInfo::default().image_memory_barriers(barriers);
    // SAFETY: cmd is recording; the images are alive.
    unsafe { device.cmd_pipeline_barrier2(cmd, &dependency) };
}
