//! The panel on the device: egui's triangles recorded with ash into the scene's pass.
//!
//! Owns: an `egui_ash_renderer::Renderer` (its pipeline for dynamic rendering, descriptor
//! pool, the font atlas and other egui textures, one vertex and index buffer per frame in
//! flight), the kept image (below), the gpu-allocator `Allocator` all of those get their
//! memory from, and a command pool for the texture uploads. [`UiRenderer`] is destroyed
//! through [`Destroy`] like every device object: the kept image, the renderer (which frees its
//! allocations as it drops), the allocator, the pool; an allocation still in the allocator
//! then is reported as a forgotten destroy is ([`crate::vulkan::gpu`]).
//!
//! Why the panel has an allocator of its own: egui-ash-renderer's gpu-allocator support wants
//! an `Arc<Mutex<Allocator>>` that it locks inside `set_textures` and `cmd_draw`, while the
//! [`Context`] owns its allocator directly and every other module borrows it `&mut` through a
//! [`Gpu`]. Sharing one would put a lock on every allocation in the renderer; and the window's
//! frame borrows the allocator for its whole length (for a screenshot's buffer), so it would
//! hold that lock while it records the panel, where egui's own lock would deadlock
//! (`std::sync::Mutex` is not re-entrant) unless every call into egui were kept outside the
//! frame's guard. A second
//! gpu-allocator on the same device keeps the two apart: still no `vkAllocateMemory` outside
//! gpu-allocator (the crate's default allocator would call it once per buffer), and memory
//! blocks sized for a panel.
//!
//! Kept pixels: lavapipe fills egui's blended, texture-sampled triangles at about the cost of
//! a Phong pixel, several layers deep, so drawing the panel every frame costs several
//! milliseconds of every frame (docs/performance.md#numbers-behind-code-comments). When
//! everything egui drew lies in the panel's column ([`PanelFrame::column`]), the frame's
//! [`PanelDraw`] (decided by [`super::kept::KeptPanel`]) is to keep it:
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
//! (rare: the font atlas at start, new glyphs) are applied after the presenter waited for
//! the frames in flight (their fences, [`crate::engine::Engine::wait_all_slots`]):
//! egui-ash-renderer writes a changed texture in place, and frees a replaced one at once. A
//! kept image of the old size is retired to the engine, which destroys it once the frames
//! that may copy from it have signalled ([`RetiredImage`]).

use std::sync::{Arc, Mutex, PoisonError};

use ash::vk;
use egui_ash_renderer::{DynamicRendering, Options, Renderer, RendererError};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use gpu_allocator::AllocationSizes;

use crate::error::{Error, Result, VkContext};
use crate::vulkan::barriers::{image_barrier, pipeline_barrier};
use crate::vulkan::context::Context;
use crate::vulkan::draw::{self, DrawTarget};
use crate::vulkan::frames::MAX_FRAMES_IN_FLIGHT;
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};
use crate::vulkan::memory::Image;
use crate::vulkan::pipeline::DEPTH_FORMAT;
use crate::vulkan::readback::ImageUse;
use crate::window::ui::kept::{KeptPanel, PanelDraw, Screenshot, Target};
use crate::window::ui::PanelFrame;

/// The panel's memory blocks: a few MiB (the font atlas is about 1 MiB; vertices of a full
/// panel some hundred KiB), instead of gpu-allocator's default 256 MiB device blocks.
const BLOCK_BYTES: u64 = 4 << 20;

/// egui's renderer, the kept image, their allocator and the upload command pool.
pub struct UiRenderer {
    // Before the allocator: dropped without `destroy`, it still frees its allocations first.
    renderer: Renderer,
    /// The panel as last drawn, to copy from: window-sized; only the panel's column is drawn
    /// and copied. Made by the first frame that keeps the panel.
    kept_image: Option<Image>,
    /// What `kept_image` shows, and the frame's decision made from it.
    kept: KeptPanel,
    allocator: Arc<Mutex<Allocator>>,
    command_pool: vk::CommandPool,
    live: Live,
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
        // Built in order; on an error, `?` drops what was built so far (allocator and renderer
        // clean up after themselves when dropped, and none of it was used yet).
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
        let renderer =
            Renderer::with_gpu_allocator(Arc::clone(&allocator), device.clone(), mode, options)
                .map_err(renderer_error)?;
        // TRANSIENT: the renderer allocates a command buffer per texture upload and frees it.
        let info = vk::CommandPoolCreateInfo::default()
            .flags(vk::CommandPoolCreateFlags::TRANSIENT)
            .queue_family_index(context.device.queue_family);
        // SAFETY: `device` is live and the queue family is one of its families.
        let command_pool =
            unsafe { device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        Ok(Self {
            renderer,
            kept_image: None,
            kept: KeptPanel::default(),
            allocator,
            command_pool,
            live: Live::new("UiRenderer"),
        })
    }

    /// Uploads (and frees) the textures of `delta` (not empty). Call once no frame in
    /// flight may sample them: after waiting for every frame slot.
    pub fn update_textures(&mut self, queue: vk::Queue, delta: &egui::TexturesDelta) -> Result<()> {
        let (renderer, pool) = (&mut self.renderer, self.command_pool);
        renderer
            .set_textures(queue, pool, &delta.set)
            .and_then(|()| renderer.free_textures(&delta.free))
            .map_err(renderer_error)
    }

    /// How this frame shows `panel` (`None`: not this frame) in `target`: see
    /// [`KeptPanel::decide`]. Once per frame, before recording.
    pub fn decide(
        &mut self,
        panel: Option<&PanelFrame>,
        target: Target,
        screenshot: Screenshot,
    ) -> PanelDraw {
        self.kept.decide(panel, target, screenshot)
    }

    /// For a [`PanelDraw::DrawOver`]: records the panel's triangles into `cmd`, inside the
    /// scene's rendering pass. Call after the frame slot's fence was waited for.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        extent: vk::Extent2D,
        frame: &PanelFrame,
    ) -> Result<()> {
        self.renderer
            .cmd_draw(cmd, extent, frame.pixels_per_point, &frame.primitives)
            .map_err(renderer_error)
    }

    /// For a [`PanelDraw::Redraw`], after the scene's pass: draws `frame` into the kept
    /// image, `columns` wide and as tall as `target`. `target` is the frame's swapchain target
    /// (of `format`): its depth image, which the scene is done with, serves the kept image's
    /// pass too (the pass's layout barrier waits for the scene's depth writes; the render area
    /// is the column, inside it). Call after the frame slot's fence was waited for. Returns
    /// the kept image of another size or format, for the caller to retire.
    pub fn record_kept(
        &mut self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        target: &DrawTarget,
        format: vk::Format,
        frame: &PanelFrame,
        columns: u32,
    ) -> Result<Option<RetiredImage>> {
        // As large as the window, although only the column is copied: egui's projection and
        // viewport then are the window's, so its triangles cover exactly the pixels they
        // cover when drawn over the scene (a column-sized image gave ±1 differences at
        // anti-aliased edges).
        let extent = target.extent;
        let (image, old) = self.take_kept_image(device, extent, format)?;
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
        let columns_drawn = columns.saturating_add(1).min(extent.width);
        let column_target = DrawTarget {
            color_image: image.image,
            color_view: image.view,
            extent: vk::Extent2D {
                width: columns_drawn,
                ..extent
            },
            ..*target
        };
        let renderer = &mut self.renderer;
        let mut drawn = Ok(());
        draw::record_draws_then(device, cmd, &column_target, &[], None, &mut |cmd| {
            drawn = renderer.cmd_draw(cmd, extent, frame.pixels_per_point, &frame.primitives);
        });
        if let Err(error) = drawn {
            self.kept_image = Some(image);
            return Err(renderer_error(error));
        }
        let old = old.map(|image| RetiredImage {
            image,
            allocator: Arc::clone(&self.allocator),
        });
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
        self.kept_image = Some(image);
        Ok(old)
    }

    /// The kept image, taken out to draw into: the one there if it has this `extent` and
    /// `format`, else a new one, with the old one (which a frame in flight may still copy
    /// from: the window's size or the swapchain's format changed) to retire.
    fn take_kept_image(
        &mut self,
        device: &ash::Device,
        extent: vk::Extent2D,
        format: vk::Format,
    ) -> Result<(Image, Option<Image>)> {
        let old = match self.kept_image.take() {
            Some(image) if image.extent == extent && image.format == format => {
                return Ok((image, None))
            }
            old => old,
        };
        let mut allocator = self
            .allocator
            .lock()
            .map_err(|_| Error::Internal("a thread panicked holding the panel's allocator"))?;
        let made = Image::new(
            device,
            &mut allocator,
            "panel column",
            extent,
            format,
            KEPT_USAGE,
            vk::ImageAspectFlags::COLOR,
        )?;
        Ok((made, old))
    }

    /// For a [`PanelDraw::Keep`] or [`PanelDraw::Redraw`], after the scene's pass: copies the
    /// first `columns` pixel columns of the kept image over the left of `image` (a swapchain
    /// image, last used as `from` says: drawn by the pass, or read back for a screenshot of
    /// the scene alone), leaving `image` in `TRANSFER_DST_OPTIMAL` after a copy write. Returns
    /// how `image` was last used: by the copy, or (no image kept yet) still `from`.
    pub fn record_copy(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        from: ImageUse,
        columns: u32,
    ) -> ImageUse {
        let Some(kept) = &self.kept_image else {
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
                width: columns.min(kept.extent.width),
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
}

impl Destroy for UiRenderer {
    /// Destroys the kept image, the renderer, the panel's allocator and the upload pool. The
    /// panel's memory comes from its own allocator (see the module's header), so
    /// `gpu.allocator` is not used; an allocation still in the panel's allocator is reported
    /// as a forgotten destroy.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        let Self {
            renderer,
            kept_image,
            allocator,
            command_pool,
            live,
            ..
        } = self;
        let device = gpu.device;
        if let Some(image) = kept_image {
            let mut allocator = allocator.lock().unwrap_or_else(PoisonError::into_inner);
            let allocator = &mut *allocator;
            // SAFETY: the caller's guarantee covers the panel's objects; the image came from
            // the panel's allocator.
            unsafe { image.destroy(&mut Gpu { device, allocator }) };
        }
        // The renderer frees its buffers and images into the allocator as it drops.
        drop(renderer);
        report_leftovers(allocator);
        // SAFETY: the caller guarantees that the GPU is done with the panel, so no command
        // buffer from the pool is pending.
        unsafe { device.destroy_command_pool(command_pool, None) };
        live.destroyed();
    }
}

/// A kept image of the panel's allocator, retired: destroyed with that allocator (not the
/// engine's) once the frames that may copy from it have signalled.
pub struct RetiredImage {
    image: Image,
    allocator: Arc<Mutex<Allocator>>,
}

impl Destroy for RetiredImage {
    /// Frees the image into the panel's allocator; `gpu.allocator` is not used.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        let mut allocator = self
            .allocator
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let allocator = &mut *allocator;
        let device = gpu.device;
        // SAFETY: the caller keeps `Destroy`'s contract: no frame copies from the image any
        // more; it came from the panel's allocator, given here.
        unsafe { self.image.destroy(&mut Gpu { device, allocator }) };
    }
}

/// Drops the panel's allocator, reporting each allocation still in it the way a forgotten
/// destroy is reported: an error line naming it, and one more object in the count of
/// undestroyed objects that teardown reports ([`gpu::count_undestroyed`]).
fn report_leftovers(allocator: Arc<Mutex<Allocator>>) {
    let leftovers = match Arc::try_unwrap(allocator) {
        Ok(allocator) => {
            let allocator = allocator
                .into_inner()
                .unwrap_or_else(PoisonError::into_inner);
            let report = allocator.generate_report();
            report
                .allocations
                .into_iter()
                .map(|allocation| format!("{:?} ({} bytes)", allocation.name, allocation.size))
                .collect()
        }
        // Only the renderer holds another reference, and it is gone.
        Err(_) => vec!["the allocator itself, still shared".to_string()],
    };
    for leftover in leftovers {
        log::error!(
            "the panel's allocator still holds {leftover} as it is destroyed (this is a vkphong bug)"
        );
        gpu::count_undestroyed();
    }
}
