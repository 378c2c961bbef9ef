//! Command recording: the Phong draw, the barriers around it, and one-off submissions.
//!
//! Owns nothing long-lived except what [`OneTimeCommands`] creates and destroys within one
//! call. [`record_draws`] (and its one-draw form [`record_draw`]) is the single place the
//! Phong draw is recorded; the offscreen renderer and the window both call it with their own
//! target.

use ash::vk;

use crate::error::{Result, VkContext};
use crate::vulkan::memory::subresource_range;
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
/// share one scene (measured in issue 4: the depth-load stalls went from 32% of the fragment
/// shader's samples to 1%, the 1080p fullscreen frame from 23 to 16 ms on one thread).
///
/// `start`, if given, is written after the layout barriers, just before the rendering.
pub fn record_draws(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    target: &DrawTarget,
    draws: &[DrawCall],
    start: Option<StartTimestamp>,
) {
    let clear_color = draws
        .first()
        .map_or([0.0, 0.0, 0.0, 1.0], |d| d.clear_color);
    let area = vk::Rect2D::default().extent(target.extent);
    // SAFETY: cmd is recording; viewport and scissor are dynamic state of the pipelines.
    unsafe {
        device.cmd_set_viewport(cmd, 0, &[flipped_viewport(target.extent)]);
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
        // SAFETY: inside the rendering pass begun above, with `draw`'s state bound.
        unsafe { device.cmd_draw_indexed(cmd, draw.mesh.index_count, 1, 0, 0, 0) };
    }
    // SAFETY: inside the rendering pass begun above.
    unsafe { device.cmd_end_rendering(cmd) };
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
    // The previous contents are not needed (we clear), so the old layout is UNDEFINED. The
    // colour barrier waits for earlier colour writes (the previous frame into the same image)
    // and, for a swapchain image, for the acquire semaphore's wait at this same stage.
    let barriers = [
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
    ];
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

/// Records a copy of a whole colour image (in `TRANSFER_SRC_OPTIMAL`) into a tightly packed
/// buffer, and the barrier that makes the bytes visible to the host after the fence.
pub fn record_readback(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    extent: vk::Extent2D,
    buffer: vk::Buffer,
) {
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

/// A command pool with one primary command buffer and a fence: record, submit, wait.
pub struct OneTimeCommands {
    /// The pool, reset as a whole before each recording of its one buffer.
    pub pool: vk::CommandPool,
    /// The command buffer.
    pub cmd: vk::CommandBuffer,
    /// Signalled when the last submission finished.
    pub fence: vk::Fence,
}

impl OneTimeCommands {
    /// Creates the pool, allocates the buffer, and creates the fence.
    pub fn new(device: &ash::Device, queue_family: u32) -> Result<Self> {
        // No RESET_COMMAND_BUFFER flag: the pool holds one buffer, so `begin` resets the
        // whole pool, which is what the best-practices layer recommends (and cheaper).
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(queue_family);
        // SAFETY: a valid device and create-info.
        let pool = unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let allocate = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is alive.
        let cmd = match unsafe { device.allocate_command_buffers(&allocate) } {
            Ok(buffers) => buffers[0],
            Err(result) => {
                // SAFETY: nothing was allocated from it.
                unsafe { device.destroy_command_pool(pool, None) };
                return Err(crate::Error::Vulkan {
                    call: "vkAllocateCommandBuffers",
                    result,
                });
            }
        };
        // SAFETY: a valid device.
        let fence = match unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None) } {
            Ok(fence) => fence,
            Err(result) => {
                // SAFETY: the buffer was never submitted.
                unsafe { device.destroy_command_pool(pool, None) };
                return Err(crate::Error::Vulkan {
                    call: "vkCreateFence",
                    result,
                });
            }
        };
        Ok(Self { pool, cmd, fence })
    }

    /// Resets the pool (and so its command buffer) and begins recording for a single
    /// submission.
    pub fn begin(&self, device: &ash::Device) -> Result<vk::CommandBuffer> {
        let info = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the previous submission (if any) finished: `submit_and_wait` waited for it.
        unsafe {
            device
                .reset_command_pool(self.pool, vk::CommandPoolResetFlags::empty())
                .vk("vkResetCommandPool")?;
            device
                .begin_command_buffer(self.cmd, &info)
                .vk("vkBeginCommandBuffer")?;
        }
        Ok(self.cmd)
    }

    /// Ends recording, submits to `queue`, and blocks until the GPU has finished.
    pub fn submit_and_wait(&self, device: &ash::Device, queue: vk::Queue) -> Result<()> {
        self.submit(device, queue)?;
        self.wait(device)
    }

    /// Ends recording and submits to `queue`; the fence signals when the GPU is done.
    pub fn submit(&self, device: &ash::Device, queue: vk::Queue) -> Result<()> {
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let submit = vk::SubmitInfo2::default().command_buffer_infos(&buffers);
        // SAFETY: cmd is recording; the fence is unsignalled (reset after every wait).
        unsafe {
            device
                .end_command_buffer(self.cmd)
                .vk("vkEndCommandBuffer")?;
            device
                .queue_submit2(queue, &[submit], self.fence)
                .vk("vkQueueSubmit2")
        }
    }

    /// Blocks until the last submission finished, then resets the fence for the next one.
    pub fn wait(&self, device: &ash::Device) -> Result<()> {
        // SAFETY: the fence belongs to this device and was submitted with `submit`.
        unsafe {
            device
                .wait_for_fences(&[self.fence], true, FENCE_TIMEOUT_NS)
                .vk("vkWaitForFences")?;
            device.reset_fences(&[self.fence]).vk("vkResetFences")
        }
    }

    /// Destroys the fence and the pool (which frees its command buffer).
    pub fn destroy(self, device: &ash::Device) {
        // SAFETY: no submission is pending (every submit was waited for).
        unsafe {
            device.destroy_fence(self.fence, None);
            device.destroy_command_pool(self.pool, None);
        }
    }
}

/// How long to wait for the GPU before giving up with `VK_TIMEOUT`: a hung driver becomes an
/// error message instead of a hang. Generous: the slowest frame we draw takes well under 1 s.
pub const FENCE_TIMEOUT_NS: u64 = 60_000_000_000;
