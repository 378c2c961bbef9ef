//! The Vulkan side of the window: everything between a [`Scene`] and a presented image.
//!
//! Owns, in creation order: the [`Engine`] (its [`Context`] made with the surface
//! extensions and a device that can present to the [`Surface`]; the shading resources with
//! two descriptor sets per frame slot, the scene's and the light marker's; the pipeline
//! cache, the scene's mesh, the frame slots, the timestamps: the same engine the offscreen
//! renderer draws with), the [`Surface`], the light marker's mesh, the panel's renderer, and
//! the current [`Swapchain`] (with its depth image): all in `presenter/parts.rs`, built
//! once. [`Presenter::shutdown`] (or `Drop`) destroys the window's objects after the
//! engine's one wait for the device, then the engine; the swapchain goes before the surface,
//! the surface before the instance.
//!
//! ```text
//! Presenter ─ Parts ─┬─ Engine ── Context, ShadingResources, PipelineCache, GpuMesh,
//!                    │            FrameSlot ×2, Timestamps, Retired (deferred destruction)
//!                    ├─ Surface, Swapchain (+ depth), SwapchainState
//!                    └─ marker mesh, UiRenderer (panel), Overlay (exercise view)
//! ```
//!
//! One frame, in [`Presenter::draw_frame`]: apply the parameter panel's texture changes
//! (after waiting for the frames in flight, which may sample them), plan (draw / rebuild /
//! skip, see [`SwapchainState`]), then the steps in `presenter/frame.rs`: wait for this
//! frame slot → acquire an image → prepare → record the ordered list (the scene's pass,
//! [`Engine::record_scene`], with the marker and an over-the-scene panel inside it; then the
//! overlay, the screenshot, the kept panel's column, the barrier to `PRESENT_SRC_KHR`) →
//! submit → present. What a frame in flight may still use (an old mesh, overlay, kept image,
//! pipelines, a screenshot's buffer) is retired to the engine, never destroyed after a
//! device-wide wait.
//!
//! [`Engine`]: crate::engine::Engine
//! [`Engine::record_scene`]: crate::engine::Engine::record_scene
//! [`Swapchain`]: crate::vulkan::swapchain::Swapchain
//! [`SwapchainState`]: crate::window::resize::SwapchainState

use std::sync::Arc;

use ash::vk;
use image::RgbaImage;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::Window;

use crate::error::{Error, Result};
pub use crate::frame_time::FramePhases;
use crate::frame_time::Triangles;
use crate::mesh::Mesh;
use crate::renderer::CreationFailed;
use crate::scene::Scene;
use crate::shaders::ShaderProgram;
use crate::vulkan::context::{Context, ContextOptions, TeardownReport};
use crate::vulkan::device::DeviceInfo;
#[cfg(feature = "test-hooks")]
use crate::vulkan::faults::HeldGpu;
use crate::vulkan::surface::Surface;
use crate::vulkan::swapchain::PresentMode;
use crate::window::readback;
use crate::window::resize::{Plan, ResizeCounters};
use crate::window::ui::PanelFrame;

pub mod area;
mod frame;
mod lost;
mod offscreen;
pub mod overlay;
mod parts;

use parts::Parts;

/// What one frame should show.
pub struct FrameRequest<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Draw the light's position as a small marker.
    pub light_marker: bool,
    /// Read the presented image back.
    pub screenshot: bool,
    /// The screenshot is the whole window, the panel included, as the window shows it;
    /// otherwise the scene's area alone (read back before the panel is copied in, or from a
    /// frame drawn without it).
    pub screenshot_panel: bool,
    /// The parameter panel (`None`: not this frame); its texture changes are applied, and
    /// cleared, by [`Presenter::draw_frame`]. The scene is drawn right of the columns it
    /// takes ([`PanelFrame::scene_left`], [`area::scene_area`]).
    pub panel: Option<&'a mut PanelFrame>,
}

/// What became of a frame.
pub enum FrameOutcome {
    /// Drawn and queued for display, with the image read back if one was asked for.
    Presented {
        /// The frame (RGBA), if requested: the scene's area, or the whole window as it shows
        /// it ([`FrameRequest::screenshot_panel`]).
        screenshot: Option<RgbaImage>,
        /// The size of the image drawn (the window's, as the swapchain has it).
        extent: vk::Extent2D,
        /// Where the host spent the frame (`panel_ms` is the caller's to fill in), and the
        /// GPU time of this frame slot's previous frame.
        phases: FramePhases,
        /// The scene mesh's triangles, and those submitted after cluster culling.
        triangles: Triangles,
        /// Whether the panel is in the image shown (asked for, and not left out for a
        /// screenshot of the scene alone).
        panel_shown: bool,
    },
    /// Nothing drawn: the window has no area.
    Skipped,
    /// Nothing drawn: the swapchain went out of date at acquire; the next frame rebuilds.
    Stale,
}

/// Draws scenes into a window's swapchain.
pub struct Presenter {
    parts: Option<Parts>,
}

impl Presenter {
    /// Creates instance, device, surface and per-frame objects for `window` (on failure, with
    /// the teardown report of what had been built). The swapchain
    /// is created by the first frame. Returns messages worth showing (e.g. a present-mode
    /// fallback).
    pub fn new(
        window: &Window,
        options: &ContextOptions,
        present_mode: PresentMode,
    ) -> std::result::Result<(Self, Vec<String>), CreationFailed> {
        let before_device = |error| CreationFailed {
            error,
            teardown: None,
        };
        let handle_error = |e: raw_window_handle::HandleError| Error::Window(e.to_string());
        let display = window
            .display_handle()
            .map_err(|e| before_device(handle_error(e)))?
            .as_raw();
        let window_handle = window
            .window_handle()
            .map_err(|e| before_device(handle_error(e)))?
            .as_raw();
        let extensions = Surface::required_extensions(display).map_err(before_device)?;
        let (context, surface) = Context::with_surface(options, extensions, |instance| {
            // SAFETY: the handles come from a live winit window, which the caller keeps
            // alive until this presenter is shut down; the instance has the surface
            // extensions.
            unsafe { Surface::new(&instance.entry, &instance.instance, display, window_handle) }
        })
        .map_err(before_device)?;
        let size = window.inner_size();
        let extent = vk::Extent2D {
            width: size.width,
            height: size.height,
        };
        let cache_dir = options.pipeline_cache_dir.as_deref();
        let (mut parts, messages) = Parts::new(context, surface, present_mode, cache_dir, extent)
            .map_err(|(error, teardown)| CreationFailed {
            error,
            teardown: Some(teardown),
        })?;
        parts.window_handles = Some((display, window_handle));
        Ok((Self { parts: Some(parts) }, messages))
    }

    fn parts(&mut self) -> Result<&mut Parts> {
        self.parts
            .as_mut()
            // Only `shutdown` and `drop` take the parts, and both end the presenter.
            .ok_or(Error::Internal(
                "the presenter was used after its parts were destroyed",
            ))
    }

    /// The device in use.
    pub fn device_info(&self) -> Option<&DeviceInfo> {
        self.parts.as_ref().map(|p| p.engine.context.device_info())
    }

    /// The present mode in use.
    pub fn present_mode(&self) -> Option<vk::PresentModeKHR> {
        self.parts.as_ref().map(|p| p.config.present_mode)
    }

    /// Whether screenshots can be read back from the swapchain images.
    pub fn can_screenshot(&self) -> bool {
        match self.parts.as_ref().map(|p| p.swapchain.as_ref()) {
            Some(Some(s)) => s.can_read_back && readback::supported_format(s.format),
            // Not known before the first swapchain exists: assume yes.
            Some(None) => true,
            None => false,
        }
    }

    /// The window was resized (or minimised: 0×0). Takes effect at the next frame.
    pub fn resized(&mut self, width: u32, height: u32) {
        if let Some(parts) = self.parts.as_mut() {
            parts.state.resized(vk::Extent2D { width, height });
        }
    }

    /// Swapchain bookkeeping, for the summary and the tests.
    pub fn counters(&self) -> ResizeCounters {
        self.parts
            .as_ref()
            .map(|p| ResizeCounters {
                surfaces_recreated: p.surface.recreated(),
                ..p.state.counters
            })
            .unwrap_or_default()
    }

    /// How much heavy work (swapchains built, pipelines created, meshes uploaded) was done so
    /// far: what [`crate::window::settle::Settle`] watches.
    pub fn heavy_work(&self) -> u64 {
        self.parts.as_ref().map_or(0, |p| {
            let engine = &p.engine;
            p.state.counters.rebuilds + engine.shading.pipelines_created() + engine.meshes_uploaded
        })
    }

    /// The live swapchain's size and the latest window size.
    pub fn sizes(&self) -> (Option<vk::Extent2D>, vk::Extent2D) {
        self.parts
            .as_ref()
            .map_or((None, vk::Extent2D::default()), |p| {
                (p.state.live_extent(), p.state.window_size())
            })
    }

    /// Uploads the mesh to draw from now on; the old one goes once the frames in flight
    /// are done with it.
    pub fn set_mesh(&mut self, mesh: &Arc<Mesh>) -> Result<()> {
        self.parts()?.engine.set_mesh(mesh).map(|_| ())
    }

    /// Shows `image` in the scene's area in place of the scene from the next frame on, as long
    /// as the area has its size (`None`: the scene again). The old image goes once the frames
    /// in flight, which may still copy it, are done.
    pub fn set_overlay(&mut self, image: Option<&RgbaImage>) -> Result<()> {
        let parts = self.parts()?;
        let format = parts.config.format.format;
        let made = match image {
            Some(image) => {
                let gpu = parts.engine.context.gpu();
                Some(overlay::Overlay::new(
                    gpu.device,
                    gpu.allocator,
                    image,
                    format,
                )?)
            }
            None => None,
        };
        if let Some(old) = std::mem::replace(&mut parts.overlay, made) {
            parts.engine.retire(old);
        }
        Ok(())
    }

    /// `scene` drawn offscreen at `width × height` by this device's engine, with the program
    /// the window draws with: what `--exercise`'s difference image compares. Waits for the
    /// frames in flight (it borrows slot 0's uniforms) and for its own submission.
    pub fn render_offscreen(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage> {
        let parts = self.parts()?;
        let max = parts.engine.context.device.info.max_image_dimension_2d;
        crate::renderer::check_size(width, height, max)?;
        parts.engine.wait_all_slots()?;
        offscreen::render(&mut parts.engine, scene, vk::Extent2D { width, height })
    }

    /// Swaps in a new shader program (live reload) and builds from it the pipelines the next
    /// frame of `scene` needs. On error the old program and pipelines stay and draw on. The
    /// old pipelines go once the frames in flight, which may still use them, are done.
    pub fn set_program(&mut self, program: ShaderProgram, scene: &Scene) -> Result<()> {
        let parts = self.parts()?;
        // The swapchain's format, known before the first swapchain exists.
        let format = parts.config.format.format;
        let scene_key = frame::scene_key(scene, format);
        let old = parts.engine.shading.program().clone();
        parts.engine.set_program(program, scene_key)?;
        // The marker's pipeline uses the new vertex stage too (with flat.frag): build it now,
        // so a program it cannot use is refused here instead of failing the next frame.
        let device = parts.engine.context.device.device.clone();
        let marker_key = crate::window::marker::marker_key(format);
        if let Err(error) = parts.engine.shading.pipeline(&device, marker_key) {
            parts.engine.set_program(old, scene_key)?;
            return Err(error);
        }
        Ok(())
    }

    /// Test hook: records `step` right after every screenshot's readback (the sync-hazard
    /// test's deliberately wrong barrier, `window::test_hooks`).
    #[cfg(feature = "test-hooks")]
    pub fn set_test_layer(&mut self, step: parts::TestLayer) -> Result<()> {
        self.parts()?.test_layer = Some(step);
        Ok(())
    }

    /// Test hook: makes the next frame's submission wait, on the GPU, until a thread signals
    /// after `hold` (`faults::HeldGpu`), as a GPU that does not finish for a while would.
    /// Once: a call while a hold is pending changes nothing.
    #[cfg(feature = "test-hooks")]
    pub fn hold_gpu(&mut self, hold: std::time::Duration) -> Result<()> {
        let parts = self.parts()?;
        if parts.held.is_none() {
            parts.held = Some(HeldGpu::new(parts.engine.device(), hold)?);
        }
        Ok(())
    }

    /// Draws and presents one frame (or skips it, or finds the swapchain stale), after
    /// uploading the panel's new textures (the font atlas, new glyphs; they stay uploaded
    /// whatever becomes of the frame). A lost surface is replaced (with its swapchain) and the
    /// frame reported [`FrameOutcome::Stale`]; only when that fails, or the surface is lost
    /// again and again, is it an error.
    pub fn draw_frame(&mut self, mut request: FrameRequest) -> Result<FrameOutcome> {
        let parts = self.parts()?;
        if let (Some(ui), Some(panel)) = (parts.ui.as_mut(), request.panel.as_deref_mut()) {
            if !panel.textures.is_empty() {
                // egui-ash-renderer changes a texture in place: no frame in flight may
                // sample it then.
                parts.engine.wait_all_slots()?;
                let applied =
                    ui.update_textures(parts.engine.context.device.queue, &panel.textures);
                // What an error left unapplied is dropped with it (egui asserts that it was
                // handled).
                panel.textures.clear();
                applied?;
            }
        }
        match Self::plan_and_draw(parts, &request) {
            Err(lost @ Error::SurfaceLost { .. }) => {
                parts.recreate_surface(lost)?;
                Ok(FrameOutcome::Stale)
            }
            Ok(outcome @ FrameOutcome::Presented { .. }) => {
                parts.losses_in_a_row = 0;
                Ok(outcome)
            }
            other => other,
        }
    }

    fn plan_and_draw(parts: &mut Parts, request: &FrameRequest) -> Result<FrameOutcome> {
        let query = parts::SurfaceQuery {
            surface: &parts.surface,
            physical_device: parts.engine.context.device.info.physical_device,
        };
        match parts.state.plan(&query)? {
            Plan::Skip => return Ok(FrameOutcome::Skipped),
            Plan::Rebuild {
                extent,
                capabilities,
            } => parts.rebuild(extent, &capabilities)?,
            Plan::Draw => {}
        }
        parts.draw(request)
    }

    /// Destroys everything and reports validation errors and leaked allocations.
    pub fn shutdown(mut self) -> TeardownReport {
        self.parts.take().map(Parts::destroy).unwrap_or_default()
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        if let Some(parts) = self.parts.take() {
            parts.destroy();
        }
    }
}
