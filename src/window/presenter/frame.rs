//! One window frame, step by step: wait → acquire → uniforms → record → submit → present,
//! each step timed by a [`PhaseClock`] lap ([`crate::frame_time`]), the commands between two
//! GPU timestamps.
//!
//! Owns nothing beyond one call: a screenshot frame creates a [`Readback`] buffer and
//! destroys it once the frame's fence says the copy is done.

use ash::vk;
use image::RgbaImage;

use gpu_allocator::vulkan::Allocator;

use super::{area, FrameOutcome, FrameRequest, Parts};
use crate::error::{Error, Result};
use crate::frame_time::{FramePhases, PhaseClock, Triangles};
use crate::mesh::clusters::IndexRange;
use crate::scene::Scene;
use crate::shaders::FragmentShader;
use crate::uniforms::PerDraw;
use crate::vulkan::device::wait_idle;
use crate::vulkan::draw::{self, DrawCall};
use crate::vulkan::frames::{FrameInFlight, MAX_FRAMES_IN_FLIGHT};
use crate::vulkan::gpu::{Destroy, Gpu};
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::readback::ImageUse;
use crate::vulkan::shading::ShadingResources;
use crate::vulkan::swapchain::{Acquired, Presented, Swapchain};
use crate::vulkan::timestamps::{StartTimestamp, Timestamps};
use crate::window::marker::{marker_key, marker_per_draw, marker_set, write_marker_uniforms};
use crate::window::readback::{self, Readback};

use super::overlay::Overlay;
use crate::window::resize::SwapchainState;
use crate::window::ui::kept::{PanelDraw, Screenshot, Target};
use crate::window::ui::renderer::UiRenderer;
use crate::window::ui::PanelFrame;

/// What [`Frame::prepare`] set up for this frame's draws.
struct FrameSetup {
    /// Where the scene is drawn: right of the panel, or the whole image.
    area: vk::Rect2D,
    scene_pipeline: vk::Pipeline,
    marker_pipeline: vk::Pipeline,
    scene_constants: PerDraw,
    marker_constants: PerDraw,
}

/// One frame's view of the presenter's parts: the live swapchain unwrapped once, the device
/// borrowed, this frame slot's objects picked out.
struct Frame<'a> {
    device: &'a ash::Device,
    queue: vk::Queue,
    allocator: &'a mut Allocator,
    swapchain: &'a Swapchain,
    state: &'a mut SwapchainState,
    slot: &'a FrameInFlight,
    frame_index: usize,
    timestamps: Option<&'a Timestamps>,
    /// Whether this slot's timestamp pair holds a submitted frame's times, not yet read.
    timed: &'a mut bool,
    shading: &'a mut ShadingResources,
    scene_mesh: Option<&'a GpuMesh>,
    marker_mesh: Option<&'a GpuMesh>,
    /// The scene mesh's clusters that can face the camera, rewritten every frame.
    visible: &'a mut Vec<IndexRange>,
    ui: Option<&'a mut UiRenderer>,
    overlay: Option<&'a Overlay>,
    inject_sync_hazard: bool,
}

impl Parts {
    /// Draws and presents one frame into the live swapchain.
    pub(super) fn draw(&mut self, request: &FrameRequest) -> Result<FrameOutcome> {
        let mut frame = Frame {
            device: &self.context.device.device,
            queue: self.context.device.queue,
            allocator: &mut self.context.allocator,
            swapchain: self.swapchain.as_ref().ok_or_else(no_swapchain)?,
            state: &mut self.state,
            slot: &self.frames[self.frame_index],
            frame_index: self.frame_index,
            timestamps: self.timestamps.as_ref(),
            timed: &mut self.timed[self.frame_index],
            shading: &mut self.shading,
            scene_mesh: self.scene_mesh.as_ref(),
            marker_mesh: self.marker_mesh.as_ref(),
            visible: &mut self.visible,
            ui: self.ui.as_mut(),
            overlay: self.overlay.as_ref(),
            inject_sync_hazard: self.inject_sync_hazard,
        };
        frame.run(request, &mut self.frame_index)
    }
}

impl<'a> Frame<'a> {
    /// wait → acquire → uniforms → record → submit → present. Once the frame was submitted
    /// (or its submission failed), `frame_index` moves on to the next slot.
    fn run(&mut self, request: &FrameRequest, frame_index: &mut usize) -> Result<FrameOutcome> {
        let mut clock = PhaseClock::start();
        // This slot's previous submission must be done before its command buffer, uniform
        // buffers and semaphore are used again.
        self.slot.wait(self.device)?;
        // That submission's timestamps are final now that its fence has signalled.
        let gpu_ms = self.read_gpu_ms()?;
        let fence_wait_ms = clock.lap();
        let Some(index) = self.acquire()? else {
            return Ok(FrameOutcome::Stale);
        };
        let acquire_ms = clock.lap();
        let setup = self.prepare(request.scene, request.scene_left)?;
        let readback = self.create_readback(request.screenshot)?;
        let submitted = self.record_and_submit(index, &setup, request, readback.as_ref());
        let record_submit_ms = clock.lap();
        let panel_shown = matches!(submitted, Ok((true, _)));
        let triangles = submitted.as_ref().map_or(Triangles::default(), |(_, t)| *t);
        let outcome = submitted.and_then(|_| self.present_and_read_back(index, readback.as_ref()));
        // A screenshot holds the scene's area, unless it is to show the window as it is.
        let crop = (!request.screenshot_panel).then_some(setup.area);
        let outcome = outcome.map(|image| image.map(|image| area::crop(image, crop)));
        let phases = FramePhases {
            fence_wait_ms,
            acquire_ms,
            record_submit_ms,
            present_ms: clock.lap(),
            panel_ms: 0.0,
            gpu_ms,
        };
        if let Some(readback) = readback {
            if outcome.is_err() {
                // After a failed submit or present the copy may still be pending.
                let _ = wait_idle(self.device);
            }
            let mut gpu = Gpu {
                device: self.device,
                allocator: self.allocator,
            };
            // SAFETY: the copy is done: its frame's fence was waited for, or the device.
            unsafe { readback.destroy(&mut gpu) };
        }
        *frame_index = (self.frame_index + 1) % MAX_FRAMES_IN_FLIGHT;
        Ok(FrameOutcome::Presented {
            screenshot: outcome?,
            extent: self.swapchain.extent,
            phases,
            triangles,
            panel_shown,
        })
    }

    /// The GPU time of this slot's previous frame, once: its fence has signalled. `None`
    /// before the slot's first frame, or without timestamps.
    fn read_gpu_ms(&mut self) -> Result<Option<f64>> {
        match self.timestamps {
            Some(timestamps) if std::mem::take(self.timed) => timestamps
                .read_ms(self.device, self.frame_index as u32)
                .map(Some),
            _ => Ok(None),
        }
    }

    /// The next swapchain image, or `None` when the swapchain is out of date. The images
    /// come back in whatever order the presentation engine frees them.
    fn acquire(&mut self) -> Result<Option<u32>> {
        match self.swapchain.acquire(self.slot.image_available)? {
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

    /// Pipelines for the swapchain's format, this slot's uniforms, the push constants, for
    /// the scene drawn right of the panel's `scene_left` pixel columns.
    fn prepare(&mut self, scene: &Scene, scene_left: u32) -> Result<FrameSetup> {
        let format = self.swapchain.format;
        // Both are built on first use, and again after a shader reload destroyed them.
        let scene_pipeline = self
            .shading
            .pipeline(self.device, scene_key(scene, format))?;
        let marker_pipeline = self.shading.pipeline(self.device, marker_key(format))?;
        self.shading.write_uniforms(self.frame_index, scene)?;
        write_marker_uniforms(self.shading, marker_set(self.frame_index), scene)?;
        let area = area::scene_area(self.swapchain.extent, scene_left);
        // The projection's aspect is the area's: the model is whole and centred in it.
        let aspect = area.extent.width as f32 / area.extent.height as f32;
        Ok(FrameSetup {
            area,
            scene_pipeline,
            marker_pipeline,
            scene_constants: PerDraw::new(scene, aspect),
            marker_constants: marker_per_draw(scene, aspect),
        })
    }

    /// A buffer for the screenshot copy, when one is wanted and possible.
    fn create_readback(&mut self, wanted: bool) -> Result<Option<Readback>> {
        let swapchain = self.swapchain;
        if !(wanted && swapchain.can_read_back && readback::supported_format(swapchain.format)) {
            return Ok(None);
        }
        Readback::new(
            self.device,
            self.allocator,
            swapchain.extent,
            swapchain.format,
        )
        .map(Some)
    }

    /// Records the frame — the scene, the panel, the way to presentation, between two
    /// timestamps — and submits it. Returns whether the panel is in the image shown, and the
    /// scene's triangles.
    fn record_and_submit(
        &mut self,
        index: u32,
        setup: &FrameSetup,
        request: &FrameRequest,
        readback: Option<&Readback>,
    ) -> Result<(bool, Triangles)> {
        let meshes = self.meshes()?;
        let screenshot = self.screenshot(request, readback.is_some());
        let panel = self.decide_panel(request.panel.as_deref(), screenshot);
        let cmd = self.slot.begin(self.device)?;
        let slot = self.frame_index as u32;
        let start = self
            .timestamps
            .map(|t| t.record_reset(self.device, cmd, slot));
        let triangles = self.record_scene(cmd, index, setup, request, meshes, (panel, start))?;
        let image = self.swapchain.images[index as usize];
        let drawn = ImageUse::ColorAttachment;
        let drawn = self.overlay.map_or(drawn, |overlay| {
            overlay.record(self.device, cmd, image, setup.area, drawn)
        });
        let panel_after = (panel, screenshot, drawn);
        let (last_use, readback) =
            self.record_kept_panel(cmd, index, request, panel_after, readback)?;
        readback::record_present_barriers(
            self.device,
            cmd,
            image,
            readback,
            last_use,
            self.inject_sync_hazard,
        );
        if let Some(timestamps) = self.timestamps {
            timestamps.record_end(self.device, cmd, slot);
        }
        // Signals the semaphore of *this image*: see the swapchain module for why.
        let render_finished = self.swapchain.render_finished[index as usize];
        self.slot.submit(self.device, self.queue, render_finished)?;
        *self.timed = self.timestamps.is_some();
        Ok((panel.shown(), triangles))
    }

    /// The scene's mesh and the light marker's.
    fn meshes(&self) -> Result<(&'a GpuMesh, &'a GpuMesh)> {
        let Some(scene_mesh) = self.scene_mesh else {
            return Err(Error::InvalidInput(
                "Presenter::draw_frame needs a successful Presenter::set_mesh first: there is no mesh to draw"
                    .to_string(),
            ));
        };
        // Uploaded by `Parts::new`, before the presenter exists.
        let marker_mesh = self
            .marker_mesh
            .ok_or(Error::Internal("the presenter has no light marker mesh"))?;
        Ok((scene_mesh, marker_mesh))
    }

    /// What this frame's screenshot, if any, asks of the panel: a screenshot of the scene
    /// alone is read before a kept panel is copied in, unless the test hook that leaves out a
    /// barrier is on, which lives in the readback at the frame's end.
    fn screenshot(&self, request: &FrameRequest, readback: bool) -> Screenshot {
        match (readback, request.screenshot_panel, self.inject_sync_hazard) {
            (false, _, _) | (true, true, _) => Screenshot::NoneOrAsShown,
            (true, false, false) => Screenshot::SceneAlone,
            (true, false, true) => Screenshot::SceneAloneAtEnd,
        }
    }

    /// How this frame shows the panel ([`crate::window::ui::kept::KeptPanel::decide`]).
    fn decide_panel(&mut self, panel: Option<&PanelFrame>, screenshot: Screenshot) -> PanelDraw {
        let swapchain = self.swapchain;
        let target = Target {
            extent: swapchain.extent,
            format: swapchain.format,
            can_copy_in: swapchain.can_copy_in,
        };
        self.ui
            .as_deref_mut()
            .map_or(PanelDraw::Hidden, |ui| ui.decide(panel, target, screenshot))
    }

    /// The scene's pass: the same draws as the offscreen renderer, the light marker if asked
    /// for, and, when the panel is drawn over the scene ([`PanelDraw::DrawOver`]: it reaches
    /// over it, a colour picker is open), the panel's triangles last, into the same image.
    /// Returns the scene's triangles.
    fn record_scene(
        &mut self,
        cmd: vk::CommandBuffer,
        index: u32,
        setup: &FrameSetup,
        request: &FrameRequest,
        (scene_mesh, marker_mesh): (&GpuMesh, &GpuMesh),
        (panel, start): (PanelDraw, Option<StartTimestamp>),
    ) -> Result<Triangles> {
        let b = request.scene.background;
        let ranges = scene_mesh.cull_clusters(request.scene, self.visible);
        let triangles = Triangles::of(scene_mesh.index_count, ranges);
        let scene_draw = DrawCall {
            pipeline: setup.scene_pipeline,
            pipeline_layout: self.shading.layout.pipeline_layout,
            descriptor_set: self.shading.frames[self.frame_index].descriptor_set,
            push_constants: bytemuck::bytes_of(&setup.scene_constants),
            mesh: scene_mesh,
            ranges,
            clear_color: [b.x, b.y, b.z, 1.0],
        };
        let marker_draw = DrawCall {
            pipeline: setup.marker_pipeline,
            descriptor_set: self.shading.frames[marker_set(self.frame_index)].descriptor_set,
            push_constants: bytemuck::bytes_of(&setup.marker_constants),
            mesh: marker_mesh,
            ranges: None,
            ..scene_draw
        };
        let draws: &[DrawCall] = if request.light_marker {
            &[scene_draw, marker_draw]
        } else {
            &[scene_draw]
        };
        let target = self.swapchain.draw_target(index);
        let (mut ui, frame) = (self.ui.as_deref_mut(), request.panel.as_deref());
        let mut panel_recorded = Ok(());
        let mut over_the_scene = |cmd| {
            if let (PanelDraw::DrawOver, Some(ui), Some(frame)) = (panel, ui.as_deref_mut(), frame)
            {
                panel_recorded = ui.record(cmd, target.extent, frame);
            }
        };
        let in_area = (&target, setup.area);
        draw::record_draws_in(self.device, cmd, in_area, draws, start, &mut over_the_scene);
        panel_recorded.map(|()| triangles)
    }

    /// After the scene's pass (and the overlay's copy, if any: `drawn` says how the image was
    /// last used), for a kept panel ([`PanelDraw::Keep`], [`PanelDraw::Redraw`]):
    /// a screenshot of the scene alone is read back first (so the window still shows the
    /// panel in this frame); the kept image is drawn again if egui ran since; its column is
    /// copied over the scene. Returns how the swapchain image was last used, and the readback
    /// still to record at the frame's end.
    fn record_kept_panel<'r>(
        &mut self,
        cmd: vk::CommandBuffer,
        index: u32,
        request: &FrameRequest,
        (panel, screenshot, drawn): (PanelDraw, Screenshot, ImageUse),
        readback: Option<&'r Readback>,
    ) -> Result<(ImageUse, Option<&'r Readback>)> {
        let (Some(columns), Some(ui), Some(frame)) = (
            panel.copied_columns(),
            self.ui.as_deref_mut(),
            request.panel.as_deref(),
        ) else {
            return Ok((drawn, readback));
        };
        let (device, swapchain) = (self.device, self.swapchain);
        let image = swapchain.images[index as usize];
        let (last_use, readback) = match (screenshot, readback) {
            (Screenshot::SceneAlone, Some(early)) => {
                early.record_copy(device, cmd, image, drawn);
                (ImageUse::CopySource, None)
            }
            (_, readback) => (drawn, readback),
        };
        if let PanelDraw::Redraw { .. } = panel {
            let target = swapchain.draw_target(index);
            ui.record_kept(device, cmd, &target, swapchain.format, frame, columns)?;
        }
        let last_use = ui.record_copy(device, cmd, image, last_use, columns);
        Ok((last_use, readback))
    }

    /// Queues the image for display; for a screenshot, waits for the frame and reads it.
    fn present_and_read_back(
        &mut self,
        index: u32,
        readback: Option<&Readback>,
    ) -> Result<Option<RgbaImage>> {
        if self.swapchain.present(self.queue, index)? == Presented::Stale {
            self.state.stale();
        }
        let Some(readback) = readback else {
            return Ok(None);
        };
        // The copy is done once this slot's fence is signalled.
        self.slot.wait(self.device)?;
        readback.image().map(Some)
    }
}

/// The scene's pipeline: the course program, specialised for the scene's shading model and
/// debug view.
pub(super) fn scene_key(scene: &Scene, color_format: vk::Format) -> PipelineKey {
    PipelineKey::new(scene, FragmentShader::Phong, color_format)
}

/// A frame drawn without a live swapchain: [`SwapchainState::plan`] answers `Draw` only while
/// one is live, so this is a bug in the presenter.
fn no_swapchain() -> Error {
    Error::Internal("the presenter drew a frame without a live swapchain")
}
