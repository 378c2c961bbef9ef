//! The renderer's parts: the [`Engine`] and an offscreen target per frame slot.
//!
//! Created by [`Parts::new`]: the engine (the targets come with the first
//! [`Parts::prepare`]). Destroyed by [`Parts::destroy`]: the targets, then the engine (which
//! waits for the device first).

use ash::vk;
use image::RgbaImage;

use super::FrameWork;
use crate::engine::{Engine, SLOTS};
use crate::error::{Error, Result};
use crate::frame_time::Triangles;
use crate::scene::Scene;
use crate::vulkan::context::{Context, ContextOptions, TeardownReport};
use crate::vulkan::draw;
use crate::vulkan::gpu::Destroy;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::readback::{record_copy_to_readback, ImageUse};
use crate::vulkan::target::{OffscreenTarget, OFFSCREEN_FORMAT};

/// A frame recorded, or an image read back, before [`Parts::prepare`] made the slots' targets
/// and uploaded the mesh: the renderer always prepares first, so this is a bug in it.
const NOT_PREPARED: Error =
    Error::Internal("the renderer drew before preparing its targets and mesh");

/// Everything a [`super::Renderer`] owns.
pub(super) struct Parts {
    /// One target per frame slot (`None` until the first [`Parts::prepare`]).
    pub(super) targets: Vec<Option<OffscreenTarget>>,
    pub(super) engine: Engine,
}

impl Parts {
    /// On error, everything (the context too) is destroyed, and the error comes back with
    /// what that teardown found.
    pub(super) fn new(
        context: Context,
        options: &ContextOptions,
    ) -> std::result::Result<Self, (Error, TeardownReport)> {
        // One descriptor set per slot: the scene's.
        let engine = Engine::new(context, options.pipeline_cache_dir.as_deref(), 1, || {})?;
        Ok(Self {
            targets: (0..SLOTS).map(|_| None).collect(),
            engine,
        })
    }

    /// Makes sure every slot's target, the mesh and the pipeline exist for this render.
    pub(super) fn prepare(
        &mut self,
        scene: &Scene,
        extent: vk::Extent2D,
        work: FrameWork,
    ) -> Result<()> {
        for index in 0..SLOTS {
            if self.targets[index].as_ref().map(|t| t.extent()) != Some(extent) {
                let gpu = self.engine.context.gpu();
                let made = OffscreenTarget::new(gpu.device, gpu.allocator, extent)?;
                if let Some(old) = self.targets[index].replace(made) {
                    self.engine.retire(old);
                }
            }
        }
        self.engine.set_mesh(&scene.mesh)?;
        if let FrameWork::Draw(shading) = work {
            let key = PipelineKey::new(scene, shading, OFFSCREEN_FORMAT);
            let device = self.engine.context.device.device.clone();
            self.engine.shading.pipeline(&device, key)?;
        }
        Ok(())
    }

    /// Whether [`Parts::prepare`] made every slot's target and uploaded a mesh.
    pub(super) fn is_prepared(&self) -> bool {
        self.engine.mesh.is_some() && self.targets.iter().all(Option::is_some)
    }

    /// Records and submits one frame into `slot`'s target, optionally followed by the copy
    /// into its readback buffer. Does not wait.
    pub(super) fn submit(
        &mut self,
        slot: usize,
        scene: &Scene,
        work: FrameWork,
        readback: bool,
    ) -> Result<()> {
        let target = self.targets[slot].as_ref().ok_or(NOT_PREPARED)?;
        let draw_target = target.draw_target();
        let (color, extent, buffer) = (target.color.image, target.extent(), target.readback.buffer);
        let aspect = extent.width as f32 / extent.height as f32;
        // Everything that can fail happens before recording starts: an error leaves no
        // half-recorded command buffer.
        let scene_draw = match work {
            FrameWork::Draw(fragment_shader) => Some(self.engine.prepare_scene(
                slot,
                scene,
                fragment_shader,
                (OFFSCREEN_FORMAT, aspect),
            )?),
            FrameWork::Clear => None,
        };
        let (cmd, start) = self.engine.begin(slot)?;
        match scene_draw {
            None => {
                self.engine.triangles = Triangles::default();
                let b = scene.background;
                let device = self.engine.device();
                draw::record_clear(device, cmd, &draw_target, [b.x, b.y, b.z, 1.0], start);
            }
            Some(scene_draw) => {
                let area = vk::Rect2D::default().extent(extent);
                let drawn = (&scene_draw, scene);
                self.engine
                    .record_scene(cmd, drawn, (&draw_target, area), start, &mut |_| {})?;
            }
        }
        if readback {
            let device = self.engine.device();
            let drawn = ImageUse::ColorAttachment;
            record_copy_to_readback(device, cmd, color, extent, buffer, drawn);
        }
        self.engine.submit(slot, cmd, None)
    }

    /// Submits only the copy of `slot`'s last frame into its readback buffer.
    pub(super) fn submit_copy_only(&mut self, slot: usize) -> Result<()> {
        let target = self.targets[slot].as_ref().ok_or(NOT_PREPARED)?;
        let (color, extent, buffer) = (target.color.image, target.extent(), target.readback.buffer);
        let cmd = self.engine.slots[slot].begin(self.engine.device())?;
        let drawn = ImageUse::ColorAttachment;
        record_copy_to_readback(self.engine.device(), cmd, color, extent, buffer, drawn);
        let device = self.engine.device();
        self.engine.slots[slot].submit(device, self.engine.context.device.queue)
    }

    pub(super) fn wait(&mut self, slot: usize) -> Result<()> {
        self.engine.wait_slot(slot)
    }

    pub(super) fn finish(&mut self, slot: usize) -> Result<RgbaImage> {
        self.wait(slot)?;
        self.image(slot)
    }

    /// Copies `slot`'s readback buffer into an image. Its submission must have finished.
    pub(super) fn image(&self, slot: usize) -> Result<RgbaImage> {
        let target = self.targets[slot].as_ref().ok_or(NOT_PREPARED)?;
        let extent = target.extent();
        let len = extent.width as usize * extent.height as usize * 4;
        let bytes = target.readback.mapped()?[..len].to_vec();
        // `bytes` has exactly width × height pixels, so `from_raw` accepts it.
        RgbaImage::from_raw(extent.width, extent.height, bytes)
            .ok_or(Error::Internal("the readback image has the wrong size"))
    }

    /// Destroys the targets, then the engine (which waits for the device once).
    pub(super) fn destroy(self) -> TeardownReport {
        let targets = self.targets;
        self.engine.destroy(|gpu| {
            for target in targets.into_iter().flatten() {
                // SAFETY: the engine waited for the device before calling this, and the
                // targets were made from its device and allocator.
                unsafe { target.destroy(gpu) };
            }
        })
    }
}
