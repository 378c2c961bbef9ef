//! The renderer's frame slots and the objects they draw with: [`Parts`].
//!
//! Created by [`Parts::new`] in order: pipeline cache, shading resources, timestamps, the
//! [`SLOTS`] command buffers (targets come with the first [`Parts::prepare`]); a failure
//! part-way destroys what exists, by the rule of [`crate::vulkan::gpu::build`]. Destroyed by
//! [`Parts::destroy`] in reverse: slots, mesh, timestamps, shading, pipeline cache, context.

use std::sync::Arc;

use ash::vk;
use image::RgbaImage;

use super::{FrameWork, SLOTS};
use crate::error::{Error, Result};
use crate::frame_time::Triangles;
use crate::mesh::clusters::IndexRange;
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::uniforms::PerDraw;
use crate::vulkan::context::{Context, ContextOptions, TeardownReport};
use crate::vulkan::device::wait_idle;
use crate::vulkan::draw::{self, DrawCall};
use crate::vulkan::gpu::{self, Destroy, Gpu};
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::one_time::OneTimeCommands;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::pipeline_cache::{self, PipelineCache};
use crate::vulkan::readback::{record_copy_to_readback, ImageUse};
use crate::vulkan::shading::ShadingResources;
use crate::vulkan::target::{OffscreenTarget, OFFSCREEN_FORMAT};
use crate::vulkan::timestamps::Timestamps;

/// A frame recorded, or an image read back, before [`Parts::prepare`] made the slots' targets
/// and uploaded the mesh: the renderer always prepares first, so this is a bug in it.
const NOT_PREPARED: Error =
    Error::Internal("the renderer drew before preparing its targets and mesh");

/// One frame slot: a command buffer with its fence, and an offscreen target.
pub(super) struct Slot {
    pub(super) commands: OneTimeCommands,
    pub(super) target: Option<OffscreenTarget>,
}

/// Everything a [`super::Renderer`] owns.
pub(super) struct Parts {
    pub(super) slots: Vec<Slot>,
    /// The mesh uploaded last, shared with the scene it came from (not a second copy), and
    /// its buffers.
    pub(super) mesh: Option<(Arc<Mesh>, GpuMesh)>,
    pub(super) timestamps: Option<Timestamps>,
    /// Whether frames write their GPU timestamps (off unless asked for: on lavapipe a
    /// timestamp is not free, see [`super::Renderer::set_gpu_time`]).
    pub(super) gpu_time: bool,
    pub(super) shading: ShadingResources,
    pub(super) pipeline_cache: PipelineCache,
    /// The pipeline of the last render: the one live reload builds first.
    pub(super) last_key: Option<PipelineKey>,
    /// The mesh's cluster ranges that can face the camera, rewritten every frame.
    pub(super) visible: Vec<IndexRange>,
    /// The last frame's triangles (fewer submitted than the mesh's when clusters were culled).
    pub(super) triangles: Triangles,
    // Declared last: destroyed after everything made from it.
    pub(super) context: Context,
}

impl Parts {
    /// On error, everything (the context too) is destroyed, and the error comes back with
    /// what that teardown found.
    pub(super) fn new(
        mut context: Context,
        options: &ContextOptions,
    ) -> std::result::Result<Self, (Error, TeardownReport)> {
        let info = context.device.info.clone();
        let cache_path = options
            .pipeline_cache_dir
            .as_deref()
            .map(|dir| pipeline_cache::file_for(dir, &info));
        let gpu = &mut context.gpu();
        let built = PipelineCache::new(gpu.device, &info, cache_path)
            .and_then(|cache| gpu::then(cache, gpu, |gpu| ShadingResources::new(gpu, SLOTS)));
        let (pipeline_cache, mut shading) = match built {
            Ok(built) => built,
            Err(error) => return Err((error, context.destroy())),
        };
        shading.set_pipeline_cache(pipeline_cache.cache);
        let mut parts = Self {
            slots: Vec::with_capacity(SLOTS),
            mesh: None,
            timestamps: None,
            gpu_time: false,
            shading,
            pipeline_cache,
            last_key: None,
            visible: Vec::new(),
            triangles: Triangles::default(),
            context,
        };
        match parts.create_rest() {
            Ok(()) => Ok(parts),
            Err(error) => Err((error, parts.destroy())),
        }
    }

    /// The parts [`Parts::new`] fills in after the struct exists, so that a failure is
    /// cleaned up by [`Parts::destroy`], which skips what is still empty.
    fn create_rest(&mut self) -> Result<()> {
        let family = self.context.device.queue_family;
        self.timestamps = Timestamps::new(&self.context.device, SLOTS as u32)?;
        for _ in 0..SLOTS {
            let commands = OneTimeCommands::new(&mut self.context.gpu(), family)?;
            self.slots.push(Slot {
                commands,
                target: None,
            });
        }
        Ok(())
    }

    /// Makes sure every slot's target, the mesh and the pipeline exist for this render.
    pub(super) fn prepare(
        &mut self,
        scene: &Scene,
        extent: vk::Extent2D,
        work: FrameWork,
    ) -> Result<()> {
        let device = self.context.device.device.clone();
        let queue = self.context.device.queue;
        let mut gpu = Gpu {
            device: &device,
            allocator: &mut self.context.allocator,
        };
        for slot in &mut self.slots {
            if slot.target.as_ref().map(|t| t.extent()) != Some(extent) {
                if let Some(old) = slot.target.take() {
                    // SAFETY: every submission of the renderer is waited for before it
                    // returns, so no GPU work uses the old target.
                    unsafe { old.destroy(&mut gpu) };
                }
                let allocator = &mut *gpu.allocator;
                slot.target = Some(OffscreenTarget::new(&device, allocator, extent)?);
            }
        }
        match &mut self.mesh {
            Some((uploaded, _)) if Arc::ptr_eq(uploaded, &scene.mesh) => {}
            // An equal mesh in another allocation: keep the buffers, remember this one.
            Some((uploaded, _)) if **uploaded == *scene.mesh => *uploaded = scene.mesh.clone(),
            _ => {
                scene.mesh.validate()?;
                if let Some((_, old)) = self.mesh.take() {
                    // SAFETY: as for the old target: no GPU work uses the old mesh.
                    unsafe { old.destroy(&mut gpu) };
                }
                let commands = &self.slots[0].commands;
                let allocator = &mut *gpu.allocator;
                let uploaded = GpuMesh::upload(&device, allocator, commands, queue, &scene.mesh)?;
                self.mesh = Some((scene.mesh.clone(), uploaded));
            }
        }
        if let FrameWork::Draw(shading) = work {
            let key = PipelineKey::new(scene, shading, OFFSCREEN_FORMAT);
            self.shading.pipeline(&device, key)?;
        }
        Ok(())
    }

    /// Whether [`Parts::prepare`] made every slot's target and uploaded a mesh.
    pub(super) fn is_prepared(&self) -> bool {
        self.mesh.is_some() && self.slots.iter().all(|slot| slot.target.is_some())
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
        let device = &self.context.device.device;
        let Some(target) = &self.slots[slot].target else {
            return Err(NOT_PREPARED);
        };
        // Everything that can fail happens before recording starts: an error leaves no
        // half-recorded command buffer.
        let drawing = match work {
            FrameWork::Draw(fragment_shader) => {
                let Some((_, mesh)) = &self.mesh else {
                    return Err(NOT_PREPARED);
                };
                let key = PipelineKey::new(scene, fragment_shader, OFFSCREEN_FORMAT);
                self.last_key = Some(key);
                let pipeline = self.shading.pipeline(device, key)?;
                self.shading.write_uniforms(slot, scene)?;
                Some((pipeline, mesh))
            }
            FrameWork::Clear => None,
        };
        let timestamps = self.timestamps.as_ref().filter(|_| self.gpu_time);
        let cmd = self.slots[slot].commands.begin(device)?;
        let start = timestamps.map(|t| t.record_reset(device, cmd, slot as u32));
        let b = scene.background;
        let clear_color = [b.x, b.y, b.z, 1.0];
        let draw_target = target.draw_target();
        match drawing {
            None => {
                self.triangles = Triangles::default();
                draw::record_clear(device, cmd, &draw_target, clear_color, start);
            }
            Some((pipeline, mesh)) => {
                let aspect = draw_target.extent.width as f32 / draw_target.extent.height as f32;
                let per_draw = PerDraw::new(scene, aspect);
                let ranges = mesh.cull_clusters(scene, &mut self.visible);
                self.triangles = Triangles::of(mesh.index_count, ranges);
                let call = DrawCall {
                    pipeline,
                    pipeline_layout: self.shading.layout.pipeline_layout,
                    descriptor_set: self.shading.frames[slot].descriptor_set,
                    push_constants: bytemuck::bytes_of(&per_draw),
                    mesh,
                    ranges,
                    clear_color,
                };
                draw::record_draw(device, cmd, &draw_target, &call, start);
            }
        }
        if let Some(timestamps) = timestamps {
            timestamps.record_end(device, cmd, slot as u32);
        }
        if readback {
            record_copy_to_readback(
                device,
                cmd,
                target.color.image,
                target.extent(),
                target.readback.buffer,
                ImageUse::ColorAttachment,
            );
        }
        self.slots[slot]
            .commands
            .submit(device, self.context.device.queue)
    }

    /// Submits only the copy of `slot`'s last frame into its readback buffer.
    pub(super) fn submit_copy_only(&mut self, slot: usize) -> Result<()> {
        let device = &self.context.device.device;
        let Some(target) = &self.slots[slot].target else {
            return Err(NOT_PREPARED);
        };
        let cmd = self.slots[slot].commands.begin(device)?;
        record_copy_to_readback(
            device,
            cmd,
            target.color.image,
            target.extent(),
            target.readback.buffer,
            ImageUse::ColorAttachment,
        );
        self.slots[slot]
            .commands
            .submit(device, self.context.device.queue)
    }

    pub(super) fn wait(&self, slot: usize) -> Result<()> {
        self.slots[slot].commands.wait(&self.context.device.device)
    }

    pub(super) fn finish(&self, slot: usize) -> Result<RgbaImage> {
        self.wait(slot)?;
        self.image(slot)
    }

    pub(super) fn gpu_ms(&self, slot: usize) -> Result<Option<f64>> {
        match self.timestamps.as_ref().filter(|_| self.gpu_time) {
            Some(timestamps) => timestamps
                .read_ms(&self.context.device.device, slot as u32)
                .map(Some),
            None => Ok(None),
        }
    }

    /// Copies `slot`'s readback buffer into an image. Its submission must have finished.
    pub(super) fn image(&self, slot: usize) -> Result<RgbaImage> {
        let target = self.slots[slot].target.as_ref().ok_or(NOT_PREPARED)?;
        let extent = target.extent();
        let len = extent.width as usize * extent.height as usize * 4;
        let bytes = target.readback.mapped()?[..len].to_vec();
        // `bytes` has exactly width × height pixels, so `from_raw` accepts it.
        RgbaImage::from_raw(extent.width, extent.height, bytes)
            .ok_or(Error::Internal("the readback image has the wrong size"))
    }

    /// Waits for the device (once: the context does not wait again), then destroys
    /// everything, the context last.
    pub(super) fn destroy(mut self) -> TeardownReport {
        let _ = wait_idle(&self.context.device.device);
        let mut gpu = self.context.gpu();
        // SAFETY (every block below): the device is idle (waited for just above, or lost, in
        // which case it runs nothing), and everything was made from this context.
        for slot in self.slots.drain(..) {
            if let Some(target) = slot.target {
                // SAFETY: see above.
                unsafe { target.destroy(&mut gpu) };
            }
            // SAFETY: see above.
            unsafe { slot.commands.destroy(&mut gpu) };
        }
        if let Some((_, mesh)) = self.mesh.take() {
            // SAFETY: see above.
            unsafe { mesh.destroy(&mut gpu) };
        }
        if let Some(timestamps) = self.timestamps.take() {
            // SAFETY: see above.
            unsafe { timestamps.destroy(&mut gpu) };
        }
        // SAFETY: see above.
        unsafe {
            self.shading.destroy(&mut gpu);
            self.pipeline_cache.destroy(&mut gpu);
        }
        self.context.destroy()
    }
}
