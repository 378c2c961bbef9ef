//! Exercise 12: the barrier between the draw and the copy is missing (the task is in
//! `README.md` beside this file).
//! Stage 1's program, drawing the course's sphere, shortened to what the exercise is about:
//! the commands of the frame and the barriers between them. The rest is stage 1's, called
//! from `exercises/common/offscreen.rs`.
//!
//! `vkphong exercise check 12` builds and runs it with the validation layer and
//! synchronization validation on, and compares its image with the CPU oracle's.

#[path = "../common/offscreen.rs"]
mod offscreen;

use ash::vk;
use offscreen::frame::color_barrier;
use offscreen::sphere::SphereDraw;
use offscreen::{stage1, Gpu, Result, Target};

fn main() -> std::process::ExitCode {
    offscreen::exit_code(run())
}

fn run() -> Result<()> {
    let args = offscreen::args()?;
    let scene = offscreen::sphere_scene()?;
    let mut gpu = Gpu::new(c"12-barrier")?;
    let target = Target::new(&mut gpu)?;

    // ## The pipeline's shape; layouts, buffers and descriptor set as in stage 1 -------------
    let shape = stage1::PipelineShape {
        color_format: offscreen::FORMAT,
        viewport: Some(offscreen::EXTENT),
        depth: None,
        cull: vk::CullModeFlags::BACK,
    };
    let sphere = SphereDraw::new(&mut gpu, &scene, &shape)?;
    let draw = sphere.draw();

    // ## Record, submit, wait, write the PNG -------------------------------------------------
    gpu.submit_and_wait(|device, cmd| {
        record(device, cmd, &target, &draw, scene.background);
        Ok(())
    })?;
    target.save_png(&args.out)?;

    // ## Clean up, in reverse order of creation ------------------------------------------------
    // `submit_and_wait` waited: the GPU is done with everything.
    sphere.destroy(&mut gpu);
    target.destroy(&mut gpu);
    gpu.destroy();
    Ok(())
}

/// The frame: to the attachment layout, draw, to the copy's layout, copy, to the host.
fn record(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &Target,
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
    // TODO (exercise 12): the barrier between the draw and the copy.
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
        .render_area(vk::Rect2D::default().extent(offscreen::EXTENT))
        .layer_count(1)
        .color_attachments(&attachments);
    let copy_layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
    let readback = target.readback.buffer;
    // SAFETY: cmd is recording, by this thread only; every handle stays alive until the
    // submission is done.
    unsafe {
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_attachment);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        device.cmd_begin_rendering(cmd, &rendering);
        draw.record(device, cmd);
        device.cmd_end_rendering(cmd);
        let region = [Target::copy_region()];
        device.cmd_copy_image_to_buffer(cmd, image, copy_layout, readback, &region);
        let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
        device.cmd_pipeline_barrier2(cmd, &dependency);
    }
}
