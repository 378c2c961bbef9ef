//! Exercise 13: the depth test (exercises/13-depth/README.md). Stage 1's program drawing the
//! course's sphere with no face culled, so that only a depth test hides its far side; the
//! rest is stage 1's, called from `exercises/common/offscreen.rs`.
//!
//! `vkphong exercise check 13` builds and runs it with the validation layer and
//! synchronization validation on, and compares its image with the CPU oracle's.

#[path = "../common/offscreen.rs"]
mod offscreen;

use ash::vk;
use offscreen::frame::color_barrier;
use offscreen::sphere::SphereDraw;
use offscreen::{stage1, Gpu, Result, Target};
use vkphong::vulkan::gpu::Destroy;
use vkphong::vulkan::memory::{subresource_range, Image};

/// 32-bit float depth: lavapipe and desktop GPUs offer it as a depth attachment (a portable
/// program asks vkGetPhysicalDeviceFormatProperties first).
const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

fn main() -> std::process::ExitCode {
    offscreen::exit_code(run())
}

fn run() -> Result<()> {
    let args = offscreen::args()?;
    let mut scene = offscreen::sphere_scene()?;
    // No face culled: the far side's triangles are drawn too, and only depth hides them.
    scene.cull = vkphong::CullMode::None;
    let mut gpu = Gpu::new(c"13-depth")?;
    let target = Target::new(&mut gpu)?;
    // The depth image: one float per pixel, the distance of the nearest surface drawn so far.
    let depth_image = {
        let usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
        let (name, aspect) = ("depth", vk::ImageAspectFlags::DEPTH);
        let (extent, allocator) = (offscreen::EXTENT, &mut gpu.allocator);
        Image::new(
            &gpu.device,
            allocator,
            name,
            extent,
            DEPTH_FORMAT,
            usage,
            aspect,
        )?
    };

    // ## The pipeline's shape; layouts, buffers and descriptor set as in stage 1 -------------
    // The depth test: a fragment is kept if it is nearer (LESS) than what the depth image
    // holds, and then its depth is written.
    let depth_state = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(vk::CompareOp::LESS);
    let shape = stage1::PipelineShape {
        color_format: offscreen::FORMAT,
        viewport: Some(offscreen::EXTENT),
        depth: Some((DEPTH_FORMAT, &depth_state)),
        cull: vk::CullModeFlags::NONE,
    };
    let sphere = SphereDraw::new(&mut gpu, &scene, &shape)?;
    let draw = sphere.draw();

    // ## Record, submit, wait, write the PNG -------------------------------------------------
    gpu.submit_and_wait(|device, cmd| {
        record(device, cmd, &target, &depth_image, &draw, scene.background);
        Ok(())
    })?;
    target.save_png(&args.out)?;

    // ## Clean up, in reverse order of creation ------------------------------------------------
    // `submit_and_wait` waited: the GPU is done with everything.
    sphere.destroy(&mut gpu);
    // SAFETY: the device is idle and depth_image came from this gpu.
    unsafe { depth_image.destroy(&mut gpu.objects()) };
    target.destroy(&mut gpu);
    gpu.destroy();
    Ok(())
}

/// The frame: both images to their attachment layouts, draw, to the copy's layout, copy,
/// to the host.
fn record(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &Target,
    depth_image: &Image,
    draw: &stage1::Draw,
    background: glam::Vec3,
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
    // The depth image, from UNDEFINED (nothing to keep: the pass clears it) to the layout
    // the depth test reads and writes it in, before the tests of the first fragment.
    let fragment_tests = vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS;
    let to_depth = [vk::ImageMemoryBarrier2::default()
        .src_stage_mask(vk::PipelineStageFlags2::TOP_OF_PIPE)
        .dst_stage_mask(fragment_tests)
        .dst_access_mask(
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
        )
        .old_layout(vk::ImageLayout::UNDEFINED)
        .new_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .image(depth_image.image)
        .subresource_range(subresource_range(vk::ImageAspectFlags::DEPTH))];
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
    // Cleared to 1.0, the far plane, so the first surface drawn at a pixel passes LESS.
    // DONT_CARE: depth is needed only during the draw.
    let far = vk::ClearDepthStencilValue {
        depth: 1.0,
        stencil: 0,
    };
    let depth_attachment = vk::RenderingAttachmentInfo::default()
        .image_view(depth_image.view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(vk::ClearValue { depth_stencil: far });
    let rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D::default().extent(offscreen::EXTENT))
        .layer_count(1)
        .color_attachments(&attachments)
        .depth_attachment(&depth_attachment);
    let copy_layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
    let readback = target.readback.buffer;
    // SAFETY: cmd is recording, by this thread only; every handle stays alive until the
    // submission is done.
    unsafe {
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_attachment);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_depth);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        device.cmd_begin_rendering(cmd, &rendering);
        draw.record(device, cmd);
        device.cmd_end_rendering(cmd);
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_copy);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        let region = [Target::copy_region()];
        device.cmd_copy_image_to_buffer(cmd, image, copy_layout, readback, &region);
        let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
        device.cmd_pipeline_barrier2(cmd, &dependency);
    }
}
