//! The Vulkan side of the window: everything between a [`Scene`] and a presented image.
//!
//! Owns, in creation order: a [`Context`] (instance with the surface extensions, the
//! [`Surface`], a device that can present to it, with `VK_KHR_swapchain`, allocator), the
//! [`ShadingResources`] (uniforms and descriptor sets for every frame in flight, for the
//! scene and for the light marker), a [`OneTimeCommands`] for uploads, the light marker's
//! and the scene's [`GpuMesh`]es, the [`MAX_FRAMES_IN_FLIGHT`] [`FrameInFlight`]s, a timestamp
//! query pool with a start/end pair per frame slot (where the queue has timestamps), and the
//! current [`Swapchain`] (with its depth image): all in `presenter/parts.rs`, built once.
//! [`Presenter::shutdown`] (or `Drop`) waits for the device and destroys them in reverse
//! order; the swapchain goes before the surface, the surface before the instance.
//!
//! One frame, in [`Presenter::draw_frame`]: upload the parameter panel's new textures, plan
//! (draw / rebuild / skip, see [`SwapchainState`]), then the steps in `presenter/frame.rs`:
//! wait for this frame slot's fence → acquire an image → record the same draw as the
//! offscreen renderer ([`crate::vulkan::draw::record_draws_then`]), then the panel (its kept
//! pixels copied in after the pass, or its triangles last in the same pass, as
//! [`crate::window::ui::kept`] decides), plus the barrier to `PRESENT_SRC_KHR` (or a copy
//! into a readback buffer first, for a screenshot) → submit → present.
//!
//! [`ShadingResources`]: crate::vulkan::shading::ShadingResources
//! [`OneTimeCommands`]: crate::vulkan::one_time::OneTimeCommands
//! [`MAX_FRAMES_IN_FLIGHT`]: crate::vulkan::frames::MAX_FRAMES_IN_FLIGHT
//! [`FrameInFlight`]: crate::vulkan::frames::FrameInFlight
//! [`Swapchain`]: crate::vulkan::swapchain::Swapchain
//! [`SwapchainState`]: crate::window::resize::SwapchainState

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
use crate::vulkan::device::{wait_idle, DeviceInfo};
#[cfg(feature = "test-hooks")]
use crate::vulkan::faults::HeldGpu;
use crate::vulkan::gpu::Destroy;
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::surface::Surface;
use crate::vulkan::swapchain::PresentMode;
use crate::window::readback;
use crate::window::resize::{Plan, ResizeCounters};
use crate::window::ui::PanelFrame;

pub mod area;
mod frame;
mod lost;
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
    /// Pixel columns the panel takes on the left ([`PanelFrame::scene_left`]; 0: none): the
    /// scene is drawn right of them ([`area::scene_area`]).
    pub scene_left: u32,
    /// The parameter panel (`None`: not this frame); its texture changes are applied, and
    /// cleared, by [`Presenter::draw_frame`].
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
    /// fallback). `inject_sync_hazard` leaves out one barrier on purpose (see
    /// [`readback::record_present_barriers`]), to prove that synchronization validation is on.
    pub fn new(
        window: &Window,
        options: &ContextOptions,
        present_mode: PresentMode,
        inject_sync_hazard: bool,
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
        let (mut parts, messages) =
            Parts::new(context, surface, present_mode, inject_sync_hazard, extent).map_err(
                |(error, teardown)| CreationFailed {
                    error,
                    teardown: Some(teardown),
                },
            )?;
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
        self.parts.as_ref().map(|p| p.context.device_info())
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
            p.state.counters.rebuilds + p.shading.pipelines_created() + p.meshes_uploaded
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

    /// Uploads the mesh to draw from now on (after the frames in flight are done with the old).
    pub fn set_mesh(&mut self, mesh: &Mesh) -> Result<()> {
        let parts = self.parts()?;
        let queue = parts.context.device.queue;
        let upload = parts.upload.as_ref().ok_or(Error::Internal(
            "the presenter's upload commands are missing after it was built",
        ))?;
        let mut gpu = parts.context.gpu();
        wait_idle(gpu.device)?;
        if let Some(old) = parts.scene_mesh.take() {
            // SAFETY: the device is idle (just waited for): no frame uses the old mesh.
            unsafe { old.destroy(&mut gpu) };
        }
        let uploaded = GpuMesh::upload(gpu.device, gpu.allocator, upload, queue, mesh)?;
        parts.scene_mesh = Some(uploaded);
        parts.meshes_uploaded += 1;
        Ok(())
    }

    /// Shows `image` in the scene's area in place of the scene from the next frame on, as long
    /// as the area has its size (`None`: the scene again). Waits for the frames in flight
    /// first: they may still copy the old image.
    pub fn set_overlay(&mut self, image: Option<&RgbaImage>) -> Result<()> {
        let parts = self.parts()?;
        let format = parts.config.format.format;
        let mut gpu = parts.context.gpu();
        wait_idle(gpu.device)?;
        if let Some(old) = parts.overlay.take() {
            // SAFETY: the device is idle (just waited for): no frame copies the old image.
            unsafe { old.destroy(&mut gpu) };
        }
        if let Some(image) = image {
            let made = overlay::Overlay::new(gpu.device, gpu.allocator, image, format)?;
            parts.overlay = Some(made);
        }
        Ok(())
    }

    /// Swaps in a new shader program (live reload) and builds from it the pipelines the next
    /// frame of `scene` needs. On error the old program and pipelines stay and draw on.
    ///
    /// Waits for the device first: [`ShadingResources::set_program`] destroys every old
    /// pipeline, and the frames in flight may still be using them.
    ///
    /// [`ShadingResources::set_program`]: crate::vulkan::shading::ShadingResources::set_program
    pub fn set_program(&mut self, program: ShaderProgram, scene: &Scene) -> Result<()> {
        let parts = self.parts()?;
        let mut gpu = parts.context.gpu();
        wait_idle(gpu.device)?;
        // The swapchain's format, known before the first swapchain exists.
        let format = parts.config.format.format;
        let scene_key = frame::scene_key(scene, format);
        let old = parts.shading.program().clone();
        parts.shading.set_program(&mut gpu, program, scene_key)?;
        // The marker's pipeline uses the new vertex stage too (with flat.frag): build it now,
        // so a program it cannot use is refused here instead of failing the next frame.
        if let Err(error) = parts
            .shading
            .pipeline(gpu.device, crate::window::marker::marker_key(format))
        {
            parts.shading.set_program(&mut gpu, old, scene_key)?;
            return Err(error);
        }
        Ok(())
    }

    /// Test hook: makes the next frame's submission wait, on the GPU, until a thread signals
    /// after `hold` (`faults::HeldGpu`), as a GPU that does not finish for a while would.
    /// Once: a call while a hold is pending changes nothing.
    #[cfg(feature = "test-hooks")]
    pub fn hold_gpu(&mut self, hold: std::time::Duration) -> Result<()> {
        let parts = self.parts()?;
        if parts.held.is_none() {
            parts.held = Some(HeldGpu::new(&parts.context.device.device, hold)?);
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
            let device = &parts.context.device;
            ui.update_textures(&device.device, device.queue, panel)?;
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
            physical_device: parts.context.device.info.physical_device,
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
