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
use crate::vulkan::context::Context;
use crate::vulkan::frames::MAX_FRAMES_IN_FLIGHT;
use crate::vulkan::pipeline::DEPTH_FORMAT;
use crate::window::ui::PanelFrame;

/// The panel's memory blocks: a few MiB (the font atlas is about 1 MiB; vertices of a full
/// panel some hundred KiB), instead of gpu-allocator's default 256 MiB device blocks.
const BLOCK_BYTES: u64 = 4 << 20;

/// egui's renderer, its allocator and its upload command pool.
pub struct UiRenderer {
    renderer: Option<Renderer>,
    allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    command_pool: vk::CommandPool,
}

fn renderer_error(error: RendererError) -> Error {
    Error::Window(format!("the parameter panel's renderer: {error}"))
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
        // SAFETY: vkDeviceWaitIdle needs the device's queues externally synchronised: the
        // presenter calls this under `&mut`, and it owns the only queue.
        let idle = unsafe { device.device_wait_idle() }.vk("vkDeviceWaitIdle");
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

    /// Destroys everything; returns the allocations still alive when the allocator went.
    /// The device must be idle.
    pub fn destroy(mut self, device: &ash::Device) -> usize {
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
