//! Exercise 12: there is no depth test yet (the task is in `README.md` beside this file).
//! Stage 1's program drawing the course's sphere with no face culled, so that only a depth
//! test hides its far side; the rest is stage 1's, called from `exercises/common/offscreen.rs`.
//!
//! `vkphong exercise check 12` builds and runs it with the validation layer and
//! synchronization validation on, and compares its image with the CPU oracle's.

#[path = "../common/offscreen.rs"]
mod offscreen;

use ash::vk;
use offscreen::{stage1, Gpu, Result, Target};
use vkphong::uniforms::{PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::Destroy;
use vkphong::vulkan::memory::subresource_range;

fn main() -> std::process::ExitCode {
    offscreen::exit_code(run())
}

fn run() -> Result<()> {
    let args = offscreen::args()?;
    let mut scene = offscreen::sphere_scene()?;
    // No face culled: the far side's triangles are drawn too, and only depth hides them.
    scene.cull = vkphong::CullMode::None;
    let mut gpu = Gpu::new(c"12-depth")?;
    let device = gpu.device.clone();
    let target = Target::new(&mut gpu)?;
    // ## Layouts, pipeline, buffers and descriptor set, as in stage 1 -----------------------
    let (set_layout, pipeline_layout) = stage1::create_layouts(&device)?;
    let shape = stage1::PipelineShape {
        color_format: offscreen::FORMAT,
        viewport: Some(offscreen::EXTENT),
        depth: None, // TODO (exercise 12): the depth test
        cull: vk::CullModeFlags::NONE,
    };
    let pipeline = stage1::create_pipeline(&device, pipeline_layout, &shape)?;
    let buffers = stage1::mesh_buffers(&device, &mut gpu.allocator, &scene)?;
    let uniforms = PhongUniforms::new(&scene);
    let (bytes, usage) = (
        bytemuck::bytes_of(&uniforms),
        vk::BufferUsageFlags::UNIFORM_BUFFER,
    );
    let phong = stage1::host_buffer(&device, &mut gpu.allocator, "PhongUniforms", bytes, usage)?;
    let (descriptor_pool, sets) =
        stage1::create_descriptor_sets(&device, set_layout, &[&phong], &buffers[2])?;
    let aspect = offscreen::WIDTH as f32 / offscreen::HEIGHT as f32;
    let draw = stage1::Draw {
        pipeline,
        layout: pipeline_layout,
        set: sets[0],
        per_draw: PerDraw::new(&scene, aspect),
        vertices: &buffers[0],
        indices: &buffers[1],
        index_count: scene.mesh.indices.len() as u32,
    };

    // ## Record, submit, wait, write the PNG -------------------------------------------------
    gpu.submit_and_wait(|device, cmd| {
        record(device, cmd, &target, &draw, scene.background);
        Ok(())
    })?;
    target.save_png(&args.out)?;

    // ## Clean up, in reverse order of creation ------------------------------------------------
    // SAFETY: `submit_and_wait` waited: the GPU is done with everything.
    unsafe {
        device.destroy_descriptor_pool(descriptor_pool, None);
        device.destroy_pipeline(pipeline, None);
        device.destroy_pipeline_layout(pipeline_layout, None);
        device.destroy_descriptor_set_layout(set_layout, None);
    }
    for buffer in buffers.into_iter().chain([phong]) {
        // SAFETY: the device is idle and buffer came from this gpu.
        unsafe { buffer.destroy(&mut gpu.objects()) };
    }
    target.destroy(&mut gpu);
    gpu.destroy();
    Ok(())
}

/// One image barrier on the colour image: what must be finished before (`src`), what must
/// wait for it (`dst`), and the layout it moves the image from and to.
fn color_barrier(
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
        let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_copy);
        device.cmd_pipeline_barrier2(cmd, &dependency);
        let region = [Target::copy_region()];
        device.cmd_copy_image_to_buffer(cmd, image, copy_layout, readback, &region);
        let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
        device.cmd_pipeline_barrier2(cmd, &dependency);
    }
}
