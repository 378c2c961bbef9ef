//! What the presenter owns, built once and destroyed once: [`Parts`].
//!
//! Created in [`Parts::new`], in order: the swapchain configuration (chosen from what the
//! surface supports, before anything else is built), the [`Engine`] (two descriptor sets
//! per frame slot: the scene's and the light marker's), the light marker's mesh and the
//! panel's renderer. The swapchain itself comes with the first frame ([`Parts::rebuild`]).
//! [`Parts::destroy`] hands the engine the window's own objects to destroy after its one
//! wait for the device: swapchain, overlay, marker mesh, panel, surface; then the engine
//! destroys its own, the context last. A failure part-way through `new` calls the same
//! `destroy`: what was not built yet is a `None`, which it skips.

use ash::vk;

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::vulkan::context::{Context, TeardownReport};
use crate::vulkan::device::wait_idle;
#[cfg(feature = "test-hooks")]
use crate::vulkan::faults::HeldGpu;
use crate::vulkan::gpu::Destroy;
use crate::vulkan::mesh::GpuMesh;
#[cfg(feature = "test-hooks")]
use crate::vulkan::readback::ImageUse;
use crate::vulkan::surface::Surface;
use crate::vulkan::swapchain::{PresentMode, Swapchain, SwapchainConfig};
use crate::window::marker;
use crate::window::resize::{CapabilitySource, SwapchainState};
use crate::window::ui::renderer::UiRenderer;

/// A test's step after the screenshot's readback (`window::test_hooks`): records into the
/// frame, given the swapchain image and how it was last used, and says how it left it.
#[cfg(feature = "test-hooks")]
pub type TestLayer = fn(&ash::Device, vk::CommandBuffer, vk::Image, ImageUse) -> ImageUse;

pub(super) struct Parts {
    pub(super) state: SwapchainState,
    pub(super) config: SwapchainConfig,
    pub(super) swapchain: Option<Swapchain>,
    pub(super) frame_index: usize,
    pub(super) marker_mesh: Option<GpuMesh>,
    /// The parameter panel's renderer, with its own allocator (see `window::ui::renderer`).
    pub(super) ui: Option<UiRenderer>,
    /// The present mode asked for, chosen again for a new surface.
    pub(super) requested_present_mode: PresentMode,
    /// The window's handles, to replace a lost surface (`presenter/lost.rs`).
    pub(super) window_handles: Option<super::lost::WindowHandles>,
    /// Surface losses since the last presented frame.
    pub(super) losses_in_a_row: u32,
    /// Test hook: a GPU held back (`inject-gpu-hang`), released at teardown.
    #[cfg(feature = "test-hooks")]
    pub(super) held: Option<HeldGpu>,
    /// Test hook: a step recorded right after the screenshot's readback.
    #[cfg(feature = "test-hooks")]
    pub(super) test_layer: Option<TestLayer>,
    /// An image shown in the scene's area instead of the scene (`--exercise`).
    pub(super) overlay: Option<super::overlay::Overlay>,
    pub(super) surface: Surface,
    // Declared last: destroyed after everything made from it.
    pub(super) engine: Engine,
}

/// The real surface as the state machine's capability source.
pub(super) struct SurfaceQuery<'a> {
    pub(super) surface: &'a Surface,
    pub(super) physical_device: vk::PhysicalDevice,
}

impl CapabilitySource for SurfaceQuery<'_> {
    fn capabilities(&self) -> Result<vk::SurfaceCapabilitiesKHR> {
        self.surface.capabilities(self.physical_device)
    }
}

impl Parts {
    /// Chooses the swapchain configuration and builds every object that does not depend on
    /// the window's size. Returns the messages worth showing (e.g. a present-mode fallback).
    /// On error everything given or built is destroyed, and the error comes with what that
    /// teardown found (validation errors, leaked allocations).
    pub(super) fn new(
        context: Context,
        surface: Surface,
        present_mode: PresentMode,
        pipeline_cache_dir: Option<&std::path::Path>,
        extent: vk::Extent2D,
    ) -> std::result::Result<(Self, Vec<String>), (Error, TeardownReport)> {
        let physical_device = context.device.info.physical_device;
        let support = match surface.support(physical_device) {
            Ok(support) => support,
            Err(error) => {
                surface.destroy();
                return Err((error, context.destroy()));
            }
        };
        // Two descriptor sets per frame slot: the scene's and the light marker's.
        // The surface goes before the instance, should the engine fail.
        let mut surface = Some(surface);
        let destroy_surface = || surface.take().into_iter().for_each(Surface::destroy);
        let engine = Engine::new(context, pipeline_cache_dir, 2, destroy_surface)?;
        let Some(surface) = surface else {
            let error = Error::Internal("the surface went with a built engine");
            return Err((error, engine.destroy(|_| {})));
        };
        let (config, messages) = SwapchainConfig::choose(&support, present_mode);
        let mut parts = Self {
            state: SwapchainState::new(extent),
            config,
            swapchain: None,
            frame_index: 0,
            marker_mesh: None,
            ui: None,
            requested_present_mode: present_mode,
            window_handles: None,
            losses_in_a_row: 0,
            #[cfg(feature = "test-hooks")]
            held: None,
            #[cfg(feature = "test-hooks")]
            test_layer: None,
            overlay: None,
            surface,
            engine,
        };
        match parts.create_rest() {
            Ok(()) => Ok((parts, messages)),
            Err(error) => Err((error, parts.destroy())),
        }
    }

    fn create_rest(&mut self) -> Result<()> {
        let queue = self.engine.context.device.queue;
        // The window times every frame: the panel shows where the time goes.
        self.engine.gpu_time = true;
        let upload = self.engine.upload.as_ref().ok_or(Error::Internal(
            "the engine's upload commands are missing after it was built",
        ))?;
        let gpu = self.engine.context.gpu();
        let marker = GpuMesh::upload(gpu.device, gpu.allocator, upload, queue, &marker::mesh())?;
        self.marker_mesh = Some(marker);
        // The swapchain's format is chosen already, before the first swapchain exists.
        let format = self.config.format.format;
        self.ui = Some(UiRenderer::new(&self.engine.context, format)?);
        Ok(())
    }

    /// Replaces the swapchain with one of `extent`. Waits for the device first: frames in
    /// flight may still use the old swapchain's images and depth image.
    pub(super) fn rebuild(
        &mut self,
        extent: vk::Extent2D,
        capabilities: &vk::SurfaceCapabilitiesKHR,
    ) -> Result<()> {
        wait_idle(self.engine.device())?;
        let old = self.swapchain.take();
        let surface = self.surface.surface;
        let swapchain = Swapchain::new(
            &mut self.engine.context,
            surface,
            &self.config,
            capabilities,
            extent,
            old,
        )?;
        self.state.rebuilt(swapchain.extent);
        self.swapchain = Some(swapchain);
        Ok(())
    }

    /// Destroys the window's objects, then the engine (which waits for the device once, and
    /// destroys the context last).
    pub(super) fn destroy(self) -> TeardownReport {
        let Self {
            swapchain,
            overlay,
            marker_mesh,
            ui,
            surface,
            engine,
            #[cfg(feature = "test-hooks")]
            held,
            ..
        } = self;
        engine.destroy(|gpu| {
            #[cfg(feature = "test-hooks")]
            if let Some(held) = held {
                held.release(gpu.device);
            }
            // SAFETY (every block below): the engine waited for the device before calling
            // this (or it is lost, and runs nothing); everything was made from its context.
            if let Some(swapchain) = swapchain {
                // SAFETY: see above.
                unsafe { swapchain.destroy(gpu) };
            }
            if let Some(overlay) = overlay {
                // SAFETY: see above.
                unsafe { overlay.destroy(gpu) };
            }
            if let Some(mesh) = marker_mesh {
                // SAFETY: see above.
                unsafe { mesh.destroy(gpu) };
            }
            if let Some(ui) = ui {
                // SAFETY: see above.
                unsafe { ui.destroy(gpu) };
            }
            surface.destroy();
        })
    }
}
