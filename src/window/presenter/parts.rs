//! What the presenter owns, built once and destroyed once: [`Parts`].
//!
//! Created in [`Parts::new`], in order: the swapchain configuration (chosen from what the
//! surface supports, before anything else is built), the shading resources, the upload
//! commands, the light marker's mesh, the frames in flight and their timestamp pool. The
//! swapchain itself comes with the first frame ([`Parts::rebuild`]). [`Parts::destroy`] waits
//! for the device and destroys everything in reverse: swapchain, meshes, timestamps, frames,
//! upload commands, shading, surface, context. A failure part-way through `new` calls the
//! same `destroy`: what was not built yet is an empty list, a `None` or null handles, which
//! it skips.

use ash::vk;

use crate::error::{Error, Result};
use crate::mesh::clusters::IndexRange;
use crate::vulkan::context::{Context, TeardownReport};
use crate::vulkan::device::wait_idle;
#[cfg(feature = "test-hooks")]
use crate::vulkan::faults::HeldGpu;
use crate::vulkan::frames::{FrameInFlight, MAX_FRAMES_IN_FLIGHT};
use crate::vulkan::gpu::Destroy;
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::one_time::OneTimeCommands;
use crate::vulkan::shading::ShadingResources;
use crate::vulkan::surface::Surface;
use crate::vulkan::swapchain::{PresentMode, Swapchain, SwapchainConfig};
use crate::vulkan::timestamps::Timestamps;
use crate::window::marker;
use crate::window::resize::{CapabilitySource, SwapchainState};
use crate::window::ui::renderer::UiRenderer;

pub(super) struct Parts {
    pub(super) state: SwapchainState,
    pub(super) config: SwapchainConfig,
    pub(super) swapchain: Option<Swapchain>,
    pub(super) frames: Vec<FrameInFlight>,
    pub(super) frame_index: usize,
    /// GPU timestamps around each frame's commands, a pair per frame slot (`None` when the
    /// queue has none), and which slots' pairs a submitted frame wrote and nobody read yet.
    pub(super) timestamps: Option<Timestamps>,
    pub(super) timed: [bool; MAX_FRAMES_IN_FLIGHT],
    pub(super) scene_mesh: Option<GpuMesh>,
    pub(super) marker_mesh: Option<GpuMesh>,
    /// The scene mesh's visible cluster ranges, reused from frame to frame.
    pub(super) visible: Vec<IndexRange>,
    /// `None` only while [`Parts::new`] builds it.
    pub(super) upload: Option<OneTimeCommands>,
    pub(super) shading: ShadingResources,
    /// The parameter panel's renderer, with its own allocator (see `window::ui::renderer`).
    pub(super) ui: Option<UiRenderer>,
    pub(super) inject_sync_hazard: bool,
    /// The present mode asked for, chosen again for a new surface.
    pub(super) requested_present_mode: PresentMode,
    /// The window's handles, to replace a lost surface (`presenter/lost.rs`).
    pub(super) window_handles: Option<super::lost::WindowHandles>,
    /// Surface losses since the last presented frame.
    pub(super) losses_in_a_row: u32,
    /// Scene meshes uploaded so far.
    pub(super) meshes_uploaded: u64,
    /// Test hook: a GPU held back (`inject-gpu-hang`), released at teardown.
    #[cfg(feature = "test-hooks")]
    pub(super) held: Option<HeldGpu>,
    /// An image shown in the scene's area instead of the scene (`--exercise`).
    pub(super) overlay: Option<super::overlay::Overlay>,
    pub(super) surface: Surface,
    // Declared last: destroyed after everything made from it.
    pub(super) context: Context,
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
        mut context: Context,
        surface: Surface,
        present_mode: PresentMode,
        inject_sync_hazard: bool,
        extent: vk::Extent2D,
    ) -> std::result::Result<(Self, Vec<String>), (Error, TeardownReport)> {
        let physical_device = context.device.info.physical_device;
        // Two descriptor sets per frame in flight: the scene's and the light marker's.
        let built = surface.support(physical_device).and_then(|support| {
            let shading = ShadingResources::new(&mut context.gpu(), 2 * MAX_FRAMES_IN_FLIGHT)?;
            Ok((support, shading))
        });
        let (support, shading) = match built {
            Ok(built) => built,
            Err(error) => {
                surface.destroy();
                return Err((error, context.destroy()));
            }
        };
        let (config, messages) = SwapchainConfig::choose(&support, present_mode);
        let mut parts = Self {
            state: SwapchainState::new(extent),
            config,
            swapchain: None,
            frames: Vec::with_capacity(MAX_FRAMES_IN_FLIGHT),
            frame_index: 0,
            timestamps: None,
            timed: [false; MAX_FRAMES_IN_FLIGHT],
            scene_mesh: None,
            marker_mesh: None,
            visible: Vec::new(),
            upload: None,
            shading,
            ui: None,
            inject_sync_hazard,
            requested_present_mode: present_mode,
            window_handles: None,
            losses_in_a_row: 0,
            meshes_uploaded: 0,
            #[cfg(feature = "test-hooks")]
            held: None,
            overlay: None,
            surface,
            context,
        };
        match parts.create_rest() {
            Ok(()) => Ok((parts, messages)),
            Err(error) => Err((error, parts.destroy())),
        }
    }

    fn create_rest(&mut self) -> Result<()> {
        let family = self.context.device.queue_family;
        let queue = self.context.device.queue;
        let mut gpu = self.context.gpu();
        let upload = self.upload.insert(OneTimeCommands::new(&mut gpu, family)?);
        let marker = GpuMesh::upload(gpu.device, gpu.allocator, upload, queue, &marker::mesh())?;
        self.marker_mesh = Some(marker);
        for _ in 0..MAX_FRAMES_IN_FLIGHT {
            self.frames.push(FrameInFlight::new(&mut gpu, family)?);
        }
        self.timestamps = Timestamps::new(&self.context.device, MAX_FRAMES_IN_FLIGHT as u32)?;
        // The swapchain's format is chosen already, before the first swapchain exists.
        self.ui = Some(UiRenderer::new(&self.context, self.config.format.format)?);
        Ok(())
    }

    /// Replaces the swapchain with one of `extent`. Waits for the device first: frames in
    /// flight may still use the old swapchain's images and depth image.
    pub(super) fn rebuild(
        &mut self,
        extent: vk::Extent2D,
        capabilities: &vk::SurfaceCapabilitiesKHR,
    ) -> Result<()> {
        wait_idle(&self.context.device.device)?;
        let old = self.swapchain.take();
        let surface = self.surface.surface;
        let swapchain = Swapchain::new(
            &mut self.context,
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

    /// Waits for the device (once: the context does not wait again), then destroys
    /// everything, the context last.
    pub(super) fn destroy(self) -> TeardownReport {
        let mut context = self.context;
        let device = &context.device.device;
        let _ = wait_idle(device);
        #[cfg(feature = "test-hooks")]
        if let Some(held) = self.held {
            held.release(device);
        }
        let mut gpu = context.gpu();
        // SAFETY (every block below): the device is idle (waited for just above, or lost, in
        // which case it runs nothing), and everything was made from this context.
        if let Some(swapchain) = self.swapchain {
            // SAFETY: see above.
            unsafe { swapchain.destroy(&mut gpu) };
        }
        if let Some(overlay) = self.overlay {
            // SAFETY: see above.
            unsafe { overlay.destroy(&mut gpu) };
        }
        for mesh in [self.scene_mesh, self.marker_mesh].into_iter().flatten() {
            // SAFETY: see above.
            unsafe { mesh.destroy(&mut gpu) };
        }
        if let Some(timestamps) = self.timestamps {
            // SAFETY: see above.
            unsafe { timestamps.destroy(&mut gpu) };
        }
        for frame in self.frames {
            // SAFETY: see above.
            unsafe { frame.destroy(&mut gpu) };
        }
        if let Some(upload) = self.upload {
            // SAFETY: see above.
            unsafe { upload.destroy(&mut gpu) };
        }
        // SAFETY: see above.
        unsafe { self.shading.destroy(&mut gpu) };
        if let Some(ui) = self.ui {
            // SAFETY: see above.
            unsafe { ui.destroy(&mut gpu) };
        }
        self.surface.destroy();
        context.destroy()
    }
}
