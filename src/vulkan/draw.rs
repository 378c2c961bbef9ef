//! Recording the Phong draw: the barriers into attachment layouts, `vkCmdBeginRendering`
//! with clears, the bound state and the indexed draws.
//!
//! Owns nothing. [`record_draws`] (and its one-draw form [`record_draw`]) is the single place
//! the Phong draw is recorded; the offscreen renderer and the window both call it with their
//! own [`DrawTarget`].

use ash::vk;

use crate::mesh::clusters::IndexRange;
use crate::vulkan::barriers::{image_barrier, pipeline_barrier};
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::timestamps::StartTimestamp;

/// Where a frame is drawn: a colour image and a depth image of the same size.
#[derive(Clone, Copy, Debug)]
pub struct DrawTarget {
    /// The colour image (an offscreen image or a swapchain image).
    pub color_image: vk::Image,
    /// A view of it.
    pub color_view: vk::ImageView,
    /// The depth image.
    pub depth_image: vk::Image,
    /// A view of it.
    pub depth_view: vk::ImageView,
    /// Size of both.
    pub extent: vk::Extent2D,
}

/// What a draw needs besides its target.
#[derive(Clone, Copy)]
pub struct DrawCall<'a> {
    /// The graphics pipeline.
    pub pipeline: vk::Pipeline,
    /// Its layout (for the descriptor set and push constants).
    pub pipeline_layout: vk::PipelineLayout,
    /// The set holding the `PhongUniforms` buffer.
    pub descriptor_set: vk::DescriptorSet,
    /// The `PerDraw` push-constant bytes.
    pub push_constants: &'a [u8],
    /// The mesh.
    pub mesh: &'a GpuMesh,
    /// Which of its indices to draw: all (`None`), or these ranges
    /// ([`GpuMesh::cull_clusters`]), one `vkCmdDrawIndexed` each.
    pub ranges: Option<&'a [IndexRange]>,
    /// Clear colour, 0..1.
    pub clear_color: [f32; 4],
}

/// Records: barriers into attachment layouts, clear, the indexed draw.
///
/// On return the colour image is in `COLOR_ATTACHMENT_OPTIMAL` with the colour writes not yet
/// made visible; the caller adds the barrier for what comes next (copy or present).
pub fn record_draw(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &DrawTarget,
    draw: &DrawCall,
    start: Option<StartTimestamp>,
) {
    record_draws(device, cmd, target, std::slice::from_ref(draw), start);
}

/// [`record_draw`] for several draws into the same target in one rendering pass (the window
/// adds its light marker this way): one clear, with the first draw's clear colour, then each
/// draw in order, depth-tested against the ones before.
///
/// The first draw's pipeline and bindings are recorded *before* `vkCmdBeginRendering`. Any
/// order is valid Vulkan, but on lavapipe it decides how fast the frame is: binding a pipeline
/// after the attachments' clear was queued makes llvmpipe close its binned scene, so the clear
/// runs over the whole framebuffer first and the draw then reads the depth buffer back from
/// memory instead of from a freshly cleared, cache-hot 64×64 tile. Bound first, clear and draw
/// share one scene, and the fragment shader stops stalling on depth loads.
///
/// `start`, if given, is written after the layout barriers, just before the rendering.
pub fn record_draws(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &DrawTarget,
    draws: &[DrawCall],
    start: Option<StartTimestamp>,
) {
    record_draws_then(device, cmd, target, draws, start, &mut |_| {});
}

/// [`record_draws_in`] the whole target.
pub fn record_draws_then(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &DrawTarget,
    draws: &[DrawCall],
    start: Option<StartTimestamp>,
    last: &mut dyn FnMut(vk::CommandBuffer),
) {
    let area = vk::Rect2D::default().extent(target.extent);
    record_draws_in(device, cmd, (target, area), draws, start, last);
}

/// [`record_draws`] with viewport and scissor on `area` of the target (the window's scene
/// beside its panel; the clear still covers the whole target), then `last` records more into
/// the same rendering pass, after the draws and before `vkCmdEndRendering`: the window's
/// parameter panel is drawn this way, over the scene, into the same attachments. `last` binds
/// its own pipeline and dynamic state.
pub fn record_draws_in(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    (target, area): (&DrawTarget, vk::Rect2D),
    draws: &[DrawCall],
    start: Option<StartTimestamp>,
    last: &mut dyn FnMut(vk::CommandBuffer),
) {
    let clear_color = draws
        .first()
        .map_or([0.0, 0.0, 0.0, 1.0], |d| d.clear_color);
    // SAFETY: cmd is recording; viewport and scissor are dynamic state of the pipelines.
    unsafe {
        device.cmd_set_viewport(cmd, 0, &[flipped_viewport_in(area)]);
        device.cmd_set_scissor(cmd, 0, &[area]);
    }
    if let Some(first) = draws.first() {
        bind_draw_state(device, cmd, first);
    }
    begin_rendering(device, cmd, target, clear_color, start);
    for (i, draw) in draws.iter().enumerate() {
        if i > 0 {
            bind_draw_state(device, cmd, draw);
        }
        record_indexed(device, cmd, draw);
    }
    last(cmd);
    // SAFETY: inside the rendering pass begun above.
    unsafe { device.cmd_end_rendering(cmd) };
}

/// Records `draw` into a rendering pass already begun (by [`record_draws_in`], from its
/// `last`): binds its state, then its indexed draws, depth-tested against what the pass drew.
pub fn record_in_pass(device: &ash::Device, cmd: vk::CommandBuffer, draw: &DrawCall) {
    bind_draw_state(device, cmd, draw);
    record_indexed(device, cmd, draw);
}

/// The indexed draws of `draw`, its state bound: the whole mesh, or each of its ranges.
fn record_indexed(device: &ash::Device, cmd: vk::CommandBuffer, draw: &DrawCall) {
    let whole = [IndexRange {
        first: 0,
        count: draw.mesh.index_count,
    }];
    for range in draw.ranges.unwrap_or(&whole) {
        // SAFETY: inside a rendering pass, with `draw`'s state bound; the range lies inside
        // the bound index buffer.
        unsafe { device.cmd_draw_indexed(cmd, range.count, 1, range.first, 0, 0) };
    }
}

/// Binds what `draw` needs: pipeline, descriptor set, push constants, vertex and index buffer.
fn bind_draw_state(device: &ash::Device, cmd: vk::CommandBuffer, draw: &DrawCall) {
    // SAFETY: cmd is recording; every handle in `draw` is alive until the submission that
    // executes cmd has finished.
    unsafe {
        device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, draw.pipeline);
        device.cmd_bind_descriptor_sets(
            cmd,
            vk::PipelineBindPoint::GRAPHICS,
            draw.pipeline_layout,
            0,
            &[draw.descriptor_set],
            &[],
        );
        device.cmd_push_constants(
            cmd,
            draw.pipeline_layout,
            vk::ShaderStageFlags::VERTEX,
            0,
            draw.push_constants,
        );
        device.cmd_bind_vertex_buffers(cmd, 0, &[draw.mesh.vertices.buffer], &[0]);
        device.cmd_bind_index_buffer(cmd, draw.mesh.indices.buffer, 0, vk::IndexType::UINT32);
    }
}

/// Records only the clears of [`record_draw`]: the same barriers and attachments, no draw.
/// The benchmark's floor.
pub fn record_clear(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &DrawTarget,
    clear_color: [f32; 4],
    start: Option<StartTimestamp>,
) {
    begin_rendering(device, cmd, target, clear_color, start);
    // SAFETY: cmd is recording inside the rendering begun above.
    unsafe { device.cmd_end_rendering(cmd) };
}

/// Records the barriers into attachment layouts, the start timestamp if any, and
/// `vkCmdBeginRendering` with clears.
fn begin_rendering(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &DrawTarget,
    clear_color: [f32; 4],
    start: Option<StartTimestamp>,
) {
    let barriers = attachment_barriers(target);
    pipeline_barrier(device, cmd, &barriers);
    if let Some(start) = start {
        start.record(device, cmd);
    }

    let color_attachments = [vk::RenderingAttachmentInfo::default()
        .image_view(target.color_view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(vk::ClearValue {
            color: vk::ClearColorValue {
                float32: clear_color,
            },
        })];
    let depth_attachment = vk::RenderingAttachmentInfo::default()
        .image_view(target.depth_view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        // Depth is only needed during the draw: DONT_CARE lets the driver skip writing it out.
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue {
                depth: 1.0,
                stencil: 0,
            },
        });
    let area = vk::Rect2D::default().extent(target.extent);
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&color_attachments)
        .depth_attachment(&depth_attachment);
    // SAFETY: cmd is recording and outside rendering; the views are alive until the
    // submission has finished.
    unsafe { device.cmd_begin_rendering(cmd, &rendering) };
}

/// The barriers that move the colour and depth images into attachment layouts.
fn attachment_barriers(target: &DrawTarget) -> [vk::ImageMemoryBarrier2<'static>; 2] {
    // The previous contents are not needed (we clear), so the old layout is UNDEFINED. The
    // colour barrier waits for earlier colour writes (the previous frame into the same image)
    // and, for a swapchain image, for the acquire semaphore's wait at this same stage.
    [
        image_barrier(
            target.color_image,
            vk::ImageAspectFlags::COLOR,
            (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::NONE,
            ),
            (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
            (
                vk::ImageLayout::UNDEFINED,
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            ),
        ),
        image_barrier(
            target.depth_image,
            vk::ImageAspectFlags::DEPTH,
            (
                vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
            ),
            (
                vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
                    | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ
                    | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
            ),
            (
                vk::ImageLayout::UNDEFINED,
                vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
            ),
        ),
    ]
}

/// A viewport of negative height, anchored at the bottom edge.
///
/// Vulkan's clip space has y pointing down, OpenGL's (and the course text's) up. Flipping
/// the viewport (allowed since Vulkan 1.1) keeps the y-up convention for the matrices, and
/// with it counter-clockwise front faces.
pub fn flipped_viewport(extent: vk::Extent2D) -> vk::Viewport {
    vk::Viewport {
        x: 0.0,
        y: extent.height as f32,
        width: extent.width as f32,
        height: -(extent.height as f32),
        min_depth: 0.0,
        max_depth: 1.0,
    }
}

/// [`flipped_viewport`] on `area` of the image instead of all of it.
pub fn flipped_viewport_in(area: vk::Rect2D) -> vk::Viewport {
    vk::Viewport {
        x: area.offset.x as f32,
        y: (area.offset.y as f32) + area.extent.height as f32,
        ..flipped_viewport(area.extent)
    }
}
