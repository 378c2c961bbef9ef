//! One window frame, step by step: wait → acquire → prepare → record → submit → present,
//! each step timed by a [`PhaseClock`] lap ([`crate::frame_time`]), the commands between two
//! GPU timestamps.
//!
//! The recording is an ordered list. Inside the scene's pass ([`Engine::record_scene`], the
//! same draw as the offscreen renderer's): the scene, the light marker, the panel when it
//! reaches over the scene. After the pass, each step is given the swapchain image and how it
//! was last used ([`ImageUse`]) and hands on how it leaves it: the exercise's overlay, the
//! screenshot of the scene alone, the kept panel's column, the screenshot as shown, then the
//! barrier to presentation.
//!
//! Owns nothing beyond one call: a screenshot frame creates a [`Readback`] buffer, and
//! retires it to the engine once the frame's fence says the copy is done.

use ash::vk;
use image::RgbaImage;

use super::{area, FrameOutcome, FrameRequest, Parts};
use crate::engine::{Engine, SceneDraw};
use crate::error::{Error, Result};
use crate::frame_time::{FramePhases, PhaseClock, Triangles};
use crate::scene::Scene;
use crate::shaders::FragmentShader;
use crate::uniforms::PerDraw;
use crate::vulkan::draw::{self, DrawCall};
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::readback::ImageUse;
use crate::vulkan::swapchain::{Acquired, Presented};
use crate::window::marker::{marker_key, marker_per_draw, marker_set, write_marker_uniforms};
use crate::window::readback::{self, Readback};
use crate::window::ui::kept::{PanelDraw, Screenshot, Target};

/// What [`Parts::prepare`] set up for this frame's draws.
struct FrameSetup {
    /// Where the scene is drawn: right of the panel, or the whole image.
    area: vk::Rect2D,
    scene: SceneDraw,
    marker_pipeline: vk::Pipeline,
    marker_constants: PerDraw,
    /// How this frame shows the panel.
    panel: PanelDraw,
    /// The screenshot's buffer, when one is wanted and possible.
    readback: Option<Readback>,
    screenshot: Screenshot,
}

impl Parts {
    /// Draws and presents one frame into the live swapchain. Once the frame was submitted
    /// (or its submission failed), the frame slot moves on to the next.
    pub(super) fn draw(&mut self, request: &FrameRequest) -> Result<FrameOutcome> {
        let slot = self.frame_index;
        let mut clock = PhaseClock::start();
        // This slot's previous submission must be done before its command buffer, uniform
        // buffers and semaphore are used again; what it used and was retired goes now.
        self.engine.wait_slot(slot)?;
        // That submission's timestamps are final now that its fence has signalled.
        let gpu_ms = self.engine.gpu_ms(slot)?;
        let fence_wait_ms = clock.lap();
        let Some(index) = self.acquire(slot)? else {
            return Ok(FrameOutcome::Stale);
        };
        let acquire_ms = clock.lap();
        let mut setup = self.prepare(slot, request)?;
        let submitted = self.record_and_submit(slot, index, &setup, request);
        self.frame_index = (slot + 1) % self.engine.slots.len();
        let record_submit_ms = clock.lap();
        let outcome = submitted.and_then(|triangles| {
            let image = self.present_and_read_back(slot, index, setup.readback.as_ref())?;
            Ok((triangles, image))
        });
        // The copy is done once the slot's fence signalled; after a failed submit or present
        // the engine keeps the buffer until then.
        if let Some(readback) = setup.readback.take() {
            self.engine.retire(readback);
        }
        let (triangles, image) = outcome?;
        // A screenshot holds the scene's area, unless it is to show the window as it is.
        let crop = (!request.screenshot_panel).then_some(setup.area);
        let swapchain = self.swapchain.as_ref().ok_or_else(no_swapchain)?;
        Ok(FrameOutcome::Presented {
            screenshot: image.map(|image| area::crop(image, crop)),
            extent: swapchain.extent,
            phases: FramePhases {
                fence_wait_ms,
                acquire_ms,
                record_submit_ms,
                present_ms: clock.lap(),
                panel_ms: 0.0,
                gpu_ms,
            },
            triangles,
            panel_shown: setup.panel.shown(),
        })
    }

    /// The next swapchain image, or `None` when the swapchain is out of date. The images
    /// come back in whatever order the presentation engine frees them.
    fn acquire(&mut self, slot: usize) -> Result<Option<u32>> {
        let swapchain = self.swapchain.as_ref().ok_or_else(no_swapchain)?;
        match swapchain.acquire(self.engine.slots[slot].image_available)? {
            Acquired::OutOfDate => {
                self.state.stale();
                Ok(None)
            }
            Acquired::Image { index, suboptimal } => {
                // Still usable: draw and present it, rebuild at the next frame.
                if suboptimal {
                    self.state.stale();
                }
                Ok(Some(index))
            }
        }
    }

    /// Everything that can fail before recording: the pipelines for the swapchain's format,
    /// this slot's uniforms, the push constants for the scene drawn right of the panel's
    /// `scene_left` pixel columns, how the panel is shown, the screenshot's buffer.
    fn prepare(&mut self, slot: usize, request: &FrameRequest) -> Result<FrameSetup> {
        let swapchain = self.swapchain.as_ref().ok_or_else(no_swapchain)?;
        let (format, extent) = (swapchain.format, swapchain.extent);
        let scene_left = request.panel.as_deref().map_or(0, |panel| panel.scene_left);
        let area = area::scene_area(extent, scene_left);
        // The projection's aspect is the area's: the model is whole and centred in it.
        let aspect = area.extent.width as f32 / area.extent.height as f32;
        let scene = request.scene;
        let scene_draw =
            self.engine
                .prepare_scene(slot, scene, FragmentShader::Phong, (format, aspect))?;
        let device = self.engine.context.device.device.clone();
        // Built on first use, and again after a shader reload retired it.
        let marker_pipeline = self.engine.shading.pipeline(&device, marker_key(format))?;
        write_marker_uniforms(&mut self.engine.shading, marker_set(slot), scene)?;
        let readable = swapchain.can_read_back && readback::supported_format(format);
        let readback = if request.screenshot && readable {
            let gpu = self.engine.context.gpu();
            Some(Readback::new(gpu.device, gpu.allocator, extent, format)?)
        } else {
            None
        };
        // A screenshot of the scene alone is read before a kept panel is copied in.
        let screenshot = match (&readback, request.screenshot_panel) {
            (Some(_), false) => Screenshot::SceneAlone,
            _ => Screenshot::NoneOrAsShown,
        };
        let target = Target {
            extent,
            format,
            can_copy_in: swapchain.can_copy_in,
        };
        let panel = match (self.ui.as_mut(), request.panel.as_deref()) {
            (Some(ui), panel) => ui.decide(panel, target, screenshot),
            (None, _) => PanelDraw::Hidden,
        };
        Ok(FrameSetup {
            area,
            scene: scene_draw,
            marker_pipeline,
            marker_constants: marker_per_draw(scene, aspect),
            panel,
            readback,
            screenshot,
        })
    }

    /// Records the frame's list (see the module's header) between two timestamps and
    /// submits it. Returns the scene's triangles.
    fn record_and_submit(
        &mut self,
        slot: usize,
        index: u32,
        setup: &FrameSetup,
        request: &FrameRequest,
    ) -> Result<Triangles> {
        let swapchain = self.swapchain.as_ref().ok_or_else(no_swapchain)?;
        let (image, target) = (
            swapchain.images[index as usize],
            swapchain.draw_target(index),
        );
        let render_finished = swapchain.render_finished[index as usize];
        let marker_mesh = self
            .marker_mesh
            .as_ref()
            .ok_or(Error::Internal("the presenter has no light marker mesh"))?;
        let marker = request
            .light_marker
            .then(|| marker_draw(&self.engine, slot, setup, marker_mesh));
        let (cmd, start) = self.engine.begin(slot)?;
        // Inside the scene's pass: the marker, then a panel that reaches over the scene.
        let device = self.engine.context.device.device.clone();
        let (mut ui, panel) = (self.ui.as_mut(), request.panel.as_deref());
        let mut panel_recorded = Ok(());
        let mut in_pass = |cmd| {
            if let Some(marker) = &marker {
                draw::record_in_pass(&device, cmd, marker);
            }
            if let (PanelDraw::DrawOver, Some(ui), Some(panel)) =
                (setup.panel, ui.as_deref_mut(), panel)
            {
                panel_recorded = ui.record(cmd, target.extent, panel);
            }
        };
        let drawn = (&setup.scene, request.scene);
        let in_area = (&target, setup.area);
        let triangles = self
            .engine
            .record_scene(cmd, drawn, in_area, start, &mut in_pass)?;
        panel_recorded?;
        // After the pass: each step takes the image as the one before left it.
        let mut state = ImageUse::ColorAttachment;
        if let Some(overlay) = &self.overlay {
            state = overlay.record(&device, cmd, image, setup.area, state);
        }
        let scene_alone = setup.screenshot == Screenshot::SceneAlone;
        let (early, late) = match (&setup.readback, scene_alone && setup.panel.shown()) {
            (Some(readback), true) => (Some(readback), None),
            (readback, _) => (None, readback.as_ref()),
        };
        if let Some(readback) = early {
            state = self.read_back(cmd, image, readback, state);
        }
        if let (Some(columns), Some(ui), Some(panel)) =
            (setup.panel.copied_columns(), self.ui.as_mut(), panel)
        {
            if let PanelDraw::Redraw { .. } = setup.panel {
                let old =
                    ui.record_kept(&device, cmd, &target, swapchain.format, panel, columns)?;
                if let Some(old) = old {
                    self.engine.retire(old);
                }
            }
            state = ui.record_copy(&device, cmd, image, state, columns);
        }
        if let Some(readback) = late {
            state = self.read_back(cmd, image, readback, state);
        }
        readback::record_present_barrier(&device, cmd, image, state);
        // Signals the semaphore of *this image*: see the swapchain module for why.
        self.engine.submit(slot, cmd, Some(render_finished))?;
        Ok(triangles)
    }

    /// The screenshot's copy, then (in a test that asks for it) the test's step after it.
    fn read_back(
        &self,
        cmd: vk::CommandBuffer,
        image: vk::Image,
        readback: &Readback,
        state: ImageUse,
    ) -> ImageUse {
        let device = self.engine.device();
        readback.record_copy(device, cmd, image, state);
        let state = ImageUse::CopySource;
        #[cfg(feature = "test-hooks")]
        if let Some(step) = self.test_layer {
            return step(device, cmd, image, state);
        }
        state
    }

    /// Queues the image for display; for a screenshot, waits for the frame and reads it.
    fn present_and_read_back(
        &mut self,
        slot: usize,
        index: u32,
        readback: Option<&Readback>,
    ) -> Result<Option<RgbaImage>> {
        let swapchain = self.swapchain.as_ref().ok_or_else(no_swapchain)?;
        let queue = self.engine.context.device.queue;
        if swapchain.present(queue, index)? == Presented::Stale {
            self.state.stale();
        }
        let Some(readback) = readback else {
            return Ok(None);
        };
        // The copy is done once this slot's fence is signalled.
        self.engine.wait_slot(slot)?;
        readback.image().map(Some)
    }
}

/// The light marker's draw: constant colour, at the light, depth-tested against the scene.
fn marker_draw<'a>(
    engine: &Engine,
    slot: usize,
    setup: &'a FrameSetup,
    mesh: &'a GpuMesh,
) -> DrawCall<'a> {
    DrawCall {
        pipeline: setup.marker_pipeline,
        pipeline_layout: engine.shading.layout.pipeline_layout,
        descriptor_set: engine.shading.frames[marker_set(slot)].descriptor_set,
        push_constants: bytemuck::bytes_of(&setup.marker_constants),
        mesh,
        ranges: None,
        clear_color: setup.scene.clear_color(),
    }
}

/// The scene's pipeline: the course program, specialised for the scene's shading model and
/// debug view.
pub(super) fn scene_key(scene: &Scene, color_format: vk::Format) -> PipelineKey {
    PipelineKey::new(scene, FragmentShader::Phong, color_format)
}

/// A frame drawn without a live swapchain: [`crate::window::resize::SwapchainState::plan`]
/// answers `Draw` only while one is live, so this is a bug in the presenter.
fn no_swapchain() -> Error {
    Error::Internal("the presenter drew a frame without a live swapchain")
}
