//! The frame most offscreen exercises record, as stage 1 records it: the colour image to the
//! attachment layout, one rendering pass cleared to the background around the exercise's
//! draw commands, the image to the copy's layout, the copy into the readback buffer, the
//! buffer to the host. Exercises 12 (the barrier) and 13 (depth) record their own, because
//! their task is in it, with this file's `color_barrier`.

use ash::vk;
use vkphong::vulkan::memory::subresource_range;

use super::Target;

/// One image barrier on the colour image: what must be finished before (`src`), what must
/// wait for it (`dst`), and the layout it moves the image from and to.
pub fn color_barrier(
    image: vk::Image,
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
        .image(image)
        .subresource_range(subresource_range(vk::ImageAspectFlags::COLOR))
}

/// Records the frame into `cmd`, with `draw` recording the draw's commands inside the pass.
///
/// # Safety
/// `cmd` is recording, by this thread only, and every handle it records (the target's and
/// those `draw` records) stays alive until the submission is done.
pub unsafe fn record(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &Target,
    background: glam::Vec3,
    draw: impl FnOnce(&ash::Device, vk::CommandBuffer),
) {
    let image = target.color.image;
    let attachment_write = (
        vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
    );
    // Before the draw: a fresh image, its contents not needed (the pass clears it).
    let to_attachment = [color_barrier(
        image,
        (vk::PipelineStageFlags2::TOP_OF_PIPE, vk::AccessFlags2::NONE),
        attachment_write,
        (
            vk::ImageLayout::UNDEFINED,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        ),
    )];
    // After the draw: the colour writes finished and made visible to the copy's reads, and
    // the image moved to the layout the copy reads it in.
    let to_copy = [color_barrier(
        image,
        attachment_write,
        (
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_READ,
        ),
        (
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        ),
    )];
    // After the copy: its writes made visible to the CPU once the fence has signalled.
    let to_host = [vk::BufferMemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::COPY)
        .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::HOST)
        .dst_access_mask(vk::AccessFlags2::HOST_READ)
        .buffer(target.readback.buffer)
        .size(vk::WHOLE_SIZE)];
    let attachments = [target.attachment(background)];
    let rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D::default().extent(super::EXTENT))
        .layer_count(1)
        .color_attachments(&attachments);
    let copy_layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
    let readback = target.readback.buffer;
    // SAFETY: as the caller promises.
    unsafe {
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_attachment);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        device.cmd_begin_rendering(cmd, &rendering);
        draw(device, cmd);
        device.cmd_end_rendering(cmd);
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_copy);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        let region = [Target::copy_region()];
        device.cmd_copy_image_to_buffer(cmd, image, copy_layout, readback, &region);
        let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
        device.cmd_pipeline_barrier2(cmd, &dependency);
    }
}
