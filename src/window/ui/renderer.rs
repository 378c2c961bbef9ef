//! The panel on the device: egui's triangles recorded with ash into the scene's pass.
//!
//! Owns: an `egui_ash_renderer::Renderer` (its pipeline for dynamic rendering, descriptor
//! pool, the font atlas and other egui textures, one vertex and index buffer per frame in
//! flight), the gpu-allocator `Allocator` all of those get their memory from, and a command
//! pool for the texture uploads. [`UiRenderer::destroy`] drops the renderer (freeing its
//! allocations), then the allocator (counting what is left), then the pool; the presenter
//! calls it after waiting for the device and before the context is destroyed.
//!
//! Why a second allocator: egui-ash-renderer's gpu-allocator support wants an
//! `Arc<Mutex<Allocator>>` it can lock whenever it creates a buffer, while the [`Context`]
//! owns its allocator directly and every other module borrows it `&mut`. Sharing one would
//! turn every allocation site of the renderer into a lock. So the panel gets its own
//! gpu-allocator on the same device: still no `vkAllocateMemory` outside gpu-allocator (the
//! crate's default allocator would call it once per buffer), memory blocks sized for a panel,
//! and its leaks added to the teardown report.
//!
//! Kept pixels: lavapipe fills egui's blended, texture-sampled triangles at about the cost of
//! a Phong pixel, several layers deep, so drawing the panel every frame costs several
//! milliseconds of every frame (docs/performance.md#numbers-behind-code-comments). When
//! everything egui drew lies in the panel's column ([`PanelFrame::column`]),
//! [`UiRenderer::record_kept`] draws it into an image of its own (window-sized, so that
//! egui's triangles land on exactly the same pixels) only when egui ran since the last time,
//! and every frame [`UiRenderer::record_copy`] copies the column into the swapchain image
//! after the scene's pass. egui paints the column opaque, so the copy gives the same bytes as
//! drawing over the scene (`tests/window/panel.rs` compares the two). Otherwise (an open
//! colour picker, a tooltip) [`UiRenderer::record`] draws the triangles in the scene's pass.
//!
//! Synchronisation: [`UiRenderer::record`] writes this frame's vertex buffer from the host.
//! The renderer rotates through [`MAX_FRAMES_IN_FLIGHT`] buffers, one per call, and a call
//! only happens after the frame slot's fence was waited for, so the buffer it writes was last
//! used at least [`MAX_FRAMES_IN_FLIGHT`] frames ago and that frame is done. Texture changes
//! (rare: the font atlas at start, new glyphs) wait for the device before they touch an image
//! a frame in flight may sample.

use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

use ash::vk;
use egui_ash_renderer::{DynamicRendering, Options, Renderer, RendererError};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use gpu_allocator::AllocationSizes;

use crate::error::{Error, Result, VkContext};
use crate::vulkan::barriers::{image_barrier, pipeline_barrier};
use crate::vulkan::context::Context;
use crate::vulkan::device::wait_idle;
use crate::vulkan::draw::{self, DrawTarget};
use crate::vulkan::frames::MAX_FRAMES_IN_FLIGHT;
use crate::vulkan::gpu::{Destroy, Gpu};
use crate::vulkan::memory::Image;
use crate::vulkan::pipeline::DEPTH_FORMAT;
use crate::vulkan::readback::ImageUse;
use crate::window::ui::PanelFrame;

/// The panel's memory blocks: a few MiB (the font atlas is about 1 MiB; vertices of a full
/// panel some hundred KiB), instead of gpu-allocator's default 256 MiB device blocks.
const BLOCK_BYTES: u64 = 4 << 20;

/// egui's renderer, its allocator and its upload command pool.
pub struct UiRenderer {
    renderer: Option<Renderer>,
    /// The panel as last drawn, to copy from.
    kept: Option<Kept>,
    allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    command_pool: vk::CommandPool,
}

/// The panel's pixels, kept between egui runs.
struct Kept {
    /// Window-sized; only the panel's column is drawn and copied.
    image: Image,
    /// The egui run ([`PanelFrame::generation`]) it shows; 0: none yet.
    generation: u64,
    /// How many pixel columns from the left are the panel's.
    columns: u32,
}

/// The usage of the kept column: drawn into, copied from.
const KEPT_USAGE: vk::ImageUsageFlags = vk::ImageUsageFlags::from_raw(
    vk::ImageUsageFlags::COLOR_ATTACHMENT.as_raw() | vk::ImageUsageFlags::TRANSFER_SRC.as_raw(),
);

/// egui-ash-renderer's error as ours: a Vulkan result or an allocation failure keeps its
/// kind (so a lost device is still [`Error::DeviceLost`]); the renderer does not say which
/// Vulkan call failed, so the error names the renderer instead.
fn renderer_error(error: RendererError) -> Error {
    match error {
        RendererError::Vulkan(result) => Error::from_vk("the panel's renderer", result),
        RendererError::GpuAllocator(cause) => Error::Allocation {
            what: "panel's renderer".to_string(),
            bytes: None,
            cause,
        },
        other => Error::Window(format!("the parameter panel's renderer: {other}")),
    }
}

impl UiRenderer {
    /// A renderer for a pass whose colour attachment has `color_format` and whose depth
    /// attachment has the scene's depth format (egui ignores depth, but a pipeline used in a
    /// dynamic-rendering pass must name the pass's formats).
    pub fn new(context: &Context, color_format: vk::Format) -> Result<Self> {
        let device = &context.device.device;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: context.instance.instance.clone(),
            device: device.clone(),
            physical_device: context.device.info.physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: AllocationSizes::new(BLOCK_BYTES, BLOCK_BYTES),
        })
        .map_err(|cause| Error::Allocation {
            what: "panel's allocator".to_string(),
            bytes: None,
            cause,
        })?;
        let allocator = Arc::new(Mutex::new(allocator));
        // TRANSIENT: the renderer allocates a command buffer per texture upload and frees it.
        let info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::TRANSIENT)
            .queue_family_index(context.device.queue_family);
        // SAFETY: `device` is live and the queue family is one of its families.
        let command_pool =
            unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let mut ui = Self {
            renderer: None,
            kept: None,
            allocator: ManuallyDrop::new(allocator),
            command_pool,
        };
        let mode = DynamicRendering {
            color_attachment_format: color_format,
            depth_attachment_format: Some(DEPTH_FORMAT),
        };
        let options = Options {
            in_flight_frames: MAX_FRAMES_IN_FLIGHT,
            enable_depth_test: false,
            enable_depth_write: false,
            // The swapchain is UNORM holding sRGB-encoded bytes (see swapchain::choose):
            // egui's shader then encodes its colours itself.
            srgb_framebuffer: false,
        };
        match Renderer::with_gpu_allocator(Arc::clone(&ui.allocator), device.clone(), mode, options)
        {
            Ok(renderer) => {
                ui.renderer = Some(renderer);
                Ok(ui)
            }
            Err(error) => {
                ui.destroy(device);
                Err(renderer_error(error))
            }
        }
    }

    /// Uploads (and frees) the textures `frame` asks for, waiting for the device first if
    /// there are any.
    pub fn update_textures(
        &mut self,
        device: &ash::Device,
        queue: vk::Queue,
        frame: &mut PanelFrame,
    ) -> Result<()> {
        let delta = &mut frame.textures;
        if delta.is_empty() {
            return Ok(());
        }
        let Some(renderer) = self.renderer.as_mut() else {
            delta.clear();
            return Ok(());
        };
        let idle = wait_idle(device);
        let pool = self.command_pool;
        let applied = idle.and_then(|()| {
            renderer
                .set_textures(queue, pool, &delta.set)
                .and_then(|()| renderer.free_textures(&delta.free))
                .map_err(renderer_error)
        });
        // What an error left unapplied is dropped with it (egui asserts that it was handled).
        delta.clear();
        applied
    }

    /// Records the panel's triangles into `cmd`, inside the scene's rendering pass. Call once
    /// per frame that draws the panel, after the frame slot's fence was waited for.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        extent: vk::Extent2D,
        frame: &PanelFrame,
    ) -> Result<()> {
        let Some(renderer) = self.renderer.as_mut() else {
            return Ok(());
        };
        renderer
            .cmd_draw(cmd, extent, frame.pixels_per_point, &frame.primitives)
            .map_err(renderer_error)
    }

    /// Before the scene's pass: makes the kept column show `frame` — `column` pixels wide, as
    /// tall as `target` — drawing it again only if egui ran since it was last drawn (or the
    /// size changed). `target` is the frame's swapchain target (of `format`): its depth image
    /// serves the column's pass too (the render area is the column, inside it). Call once per
    /// frame that copies the column, after the frame slot's fence was waited for.
    pub fn record_kept(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        target: &DrawTarget,
        format: vk::Format,
        frame: &PanelFrame,
        column: u32,
    ) -> Result<()> {
        // As large as the window, although only the column is copied: egui's projection and
        // viewport then are the window's, so its triangles cover exactly the pixels they
        // cover when drawn over the scene (a column-sized image gave ±1 differences at
        // anti-aliased edges).
        let extent = target.extent;
        let current = self
            .kept
            .as_ref()
            .filter(|kept| kept.image.extent == extent && kept.image.format == format);
        if current.is_some_and(|kept| kept.generation == frame.generation) {
            return Ok(());
        }
        if current.is_none() {
            self.replace_kept(device, extent, format)?;
        }
        let (Some(renderer), Some(kept)) = (self.renderer.as_mut(), &mut self.kept) else {
            return Ok(());
        };
        let image = &kept.image;
        // The copy of an earlier frame (earlier in this queue) may still read the old column:
        // wait for it before the pass's clear overwrites it. An execution dependency (a write
        // after a read needs no memory dependency), which the pass's own layout transition
        // (at the colour-output stage) continues.
        let copies_done = [vk::MemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .dst_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)];
        let dependency = vk::DependencyInfo::default().memory_barriers(&copies_done);
        // SAFETY: cmd is recording, outside a rendering pass.
        unsafe { device.cmd_pipeline_barrier2(cmd, &dependency) };
        // The pass covers the column and one pixel more (egui's anti-aliasing fringe ends on
        // that pixel's centre, at zero coverage): nothing else is drawn, so nothing else needs
        // clearing. egui's viewport stays the window's.
        let columns_drawn = column.saturating_add(1).min(extent.width);
        let column_target = DrawTarget {
            color_image: image.image,
            color_view: image.view,
            extent: vk::Extent2D {
                width: columns_drawn,
                ..extent
            },
            ..*target
        };
        let mut drawn = Ok(());
        draw::record_draws_then(device, cmd, &column_target, &[], None, &mut |cmd| {
            drawn = renderer.cmd_draw(cmd, extent, frame.pixels_per_point, &frame.primitives);
        });
        drawn.map_err(renderer_error)?;
        kept.columns = column.min(extent.width);
        let to_copy = image_barrier(
            image.image,
            vk::ImageAspectFlags::COLOR,
            (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
            (
                vk::PipelineStageFlags2::COPY,
                vk::AccessFlags2::TRANSFER_READ,
            ),
            (
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            ),
        );
        pipeline_barrier(device, cmd, &[to_copy]);
        kept.generation = frame.generation;
        Ok(())
    }

    /// A new kept column of `extent`; the old one (which a frame in flight may still copy
    /// from) goes once the device is idle. Happens when the window's height or the panel's
    /// width changes.
    fn replace_kept(
        &mut self,
        device: &ash::Device,
        extent: vk::Extent2D,
        format: vk::Format,
    ) -> Result<()> {
        let mut allocator = self
            .allocator
            .lock()
            .map_err(|_| Error::Internal("a thread panicked holding the panel's allocator"))?;
        if let Some(old) = self.kept.take() {
            wait_idle(device)?;
            let allocator = &mut *allocator;
            // SAFETY: the device is idle (just waited for); the image came from `allocator`.
            unsafe { old.image.destroy(&mut Gpu { device, allocator }) };
        }
        let image = Image::new(
            device,
            &mut allocator,
            "panel column",
            extent,
            format,
            KEPT_USAGE,
            vk::ImageAspectFlags::COLOR,
        )?;
        // Generation 0: no egui run made it (runs count from 1), so the next call draws.
        self.kept = Some(Kept {
            image,
            generation: 0,
            columns: 0,
        });
        Ok(())
    }

    /// After the scene's pass: copies the kept column over the left of `image` (a swapchain
    /// image, last used as `from` says: drawn by the pass, or read back for a screenshot of
    /// the scene alone), leaving `image` in `TRANSFER_DST_OPTIMAL` after a copy write. Call
    /// after [`UiRenderer::record_kept`]. Returns how `image` was last used: by the copy, or
    /// (no column kept) still `from`.
    pub fn record_copy(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        from: ImageUse,
    ) -> ImageUse {
        let Some(Kept {
            image: kept,
            columns,
            ..
        }) = &self.kept
        else {
            return from;
        };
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
        let layers = vk::ImageSubresourceLayers::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .layer_count(1);
        let region = vk::ImageCopy::default()
            .src_subresource(layers)
            .dst_subresource(layers)
            .extent(vk::Extent3D {
                width: *columns,
                height: kept.extent.height,
                depth: 1,
            });
        // SAFETY: cmd is recording; both images are alive, in the layouts named, of the same
        // format, and the region lies inside both (the column is at most the window's size).
        unsafe {
            device.cmd_copy_image(
                cmd,
                kept.image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            );
        }
        ImageUse::CopyDestination
    }

    /// Destroys everything; returns the allocations still alive when the allocator went.
    /// The device must be idle.
    pub fn destroy(mut self, device: &ash::Device) -> usize {
        if let Some(kept) = self.kept.take() {
            match self.allocator.lock() {
                Ok(mut allocator) => {
                    let allocator = &mut *allocator;
                    // SAFETY: the device is idle (this function's contract).
                    unsafe { kept.image.destroy(&mut Gpu { device, allocator }) }
                }
                // Left to the leak count below.
                Err(_) => log::error!("the panel's allocator was poisoned"),
            }
        }
        // The renderer frees its buffers and images into the allocator as it drops.
        drop(self.renderer.take());
        // SAFETY: taken exactly once; `self` is consumed.
        let allocator = unsafe { ManuallyDrop::take(&mut self.allocator) };
        let leaked = match Arc::try_unwrap(allocator).map(Mutex::into_inner) {
            Ok(Ok(allocator)) => allocator.generate_report().allocations.len(),
            // Still shared (cannot happen once the renderer is gone) or poisoned: count it.
            _ => 1,
        };
        // SAFETY: the device is idle, so no command buffer from the pool is pending.
        unsafe { device.destroy_command_pool(self.command_pool, None) };
        leaked
    }
}
