//! The one owner of the device: [`Engine`]. The offscreen renderer
//! ([`crate::renderer::Renderer`]) is the engine drawing into offscreen targets; the window
//! (`window::presenter`) is the same engine drawing into swapchain images.
//!
//! Owns, in creation order: the [`Context`] (instance, device, allocator), the pipeline
//! cache, the [`ShadingResources`] (layout, pipelines, uniforms and descriptor sets), the
//! upload commands, the [`SLOTS`] [`FrameSlot`]s, the timestamp pool (a start/end pair per
//! slot, where the queue has timestamps), the scene's [`GpuMesh`], and the [`Retired`]
//! objects a slot may still use. Destroyed by [`Engine::destroy`] in reverse, after one wait
//! for the device; the context last.
//!
//! The frame's rules, the same for both targets: a slot is waited for ([`Engine::wait_slot`])
//! before its command buffer, uniforms and timestamps are used again, and what it may still
//! use is handed to [`Engine::retire`] instead of being destroyed: it goes once the slots
//! pending at the time have signalled. The scene's draw is recorded by one function,
//! [`Engine::record_scene`] (`engine/scene.rs`).

use std::path::Path;
use std::sync::Arc;

use ash::vk;

use crate::error::{Error, Result};
use crate::frame_time::Triangles;
use crate::mesh::clusters::IndexRange;
use crate::mesh::Mesh;
use crate::vulkan::context::{Context, TeardownReport};
use crate::vulkan::device::wait_idle;
use crate::vulkan::frames::{FrameSlot, MAX_FRAMES_IN_FLIGHT};
use crate::vulkan::gpu::{self, Destroy, Gpu};
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::one_time::OneTimeCommands;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::pipeline_cache::{self, PipelineCache};
use crate::vulkan::shading::ShadingResources;
use crate::vulkan::timestamps::{StartTimestamp, Timestamps};

mod retire;
mod scene;

pub use retire::Retired;
pub use scene::SceneDraw;

/// Frame slots: two, so one frame is recorded (or read back) while the other is drawn.
pub const SLOTS: usize = MAX_FRAMES_IN_FLIGHT;

/// The device and everything both targets draw with.
pub struct Engine {
    /// The frame slots, one type for both targets.
    pub slots: Vec<FrameSlot>,
    /// One-off uploads (meshes), waited for before they return. `None` only while
    /// [`Engine::new`] builds it.
    pub upload: Option<OneTimeCommands>,
    /// The scene's mesh, shared with the scene it came from (not a second copy), and its
    /// buffers.
    pub mesh: Option<(Arc<Mesh>, GpuMesh)>,
    /// Scene meshes uploaded so far.
    pub meshes_uploaded: u64,
    /// GPU timestamps around each frame, a pair per slot (`None` when the queue has none).
    pub timestamps: Option<Timestamps>,
    /// Whether frames write their timestamps (on lavapipe a timestamp is not free, see
    /// [`crate::Renderer::set_gpu_time`]).
    pub gpu_time: bool,
    /// Which slots' pairs a submitted frame wrote and nobody read yet.
    timed: [bool; SLOTS],
    /// Layout, pipelines, uniforms: `sets_per_slot` descriptor sets per slot.
    pub shading: ShadingResources,
    /// The pipeline cache every pipeline is created through.
    pub pipeline_cache: PipelineCache,
    /// The scene pipeline of the last frame: the one live reload builds first.
    pub last_key: Option<PipelineKey>,
    /// The mesh's cluster ranges that can face the camera, rewritten every frame.
    visible: Vec<IndexRange>,
    /// The last frame's triangles (fewer submitted than the mesh's when clusters were culled).
    pub triangles: Triangles,
    retired: Retired,
    /// The instance, device and allocator. Declared last: destroyed after everything made
    /// from it.
    pub context: Context,
}

impl Engine {
    /// Builds everything but the mesh on `context`: the pipeline cache (read from
    /// `pipeline_cache_dir`, if given), `sets_per_slot` descriptor sets per slot, the upload
    /// commands, the slots and the timestamp pool. On error everything (the context too) is
    /// destroyed, after `on_failure` destroyed the owner's objects made from the context
    /// (a window's surface), and the error comes back with what that teardown found.
    pub fn new(
        mut context: Context,
        pipeline_cache_dir: Option<&Path>,
        sets_per_slot: usize,
        on_failure: impl FnOnce(),
    ) -> std::result::Result<Self, (Error, TeardownReport)> {
        let info = context.device.info.clone();
        let cache_path = pipeline_cache_dir.map(|dir| pipeline_cache::file_for(dir, &info));
        let gpu = &mut context.gpu();
        let built = PipelineCache::new(gpu.device, &info, cache_path).and_then(|cache| {
            gpu::then(cache, gpu, |gpu| {
                ShadingResources::new(gpu, sets_per_slot * SLOTS)
            })
        });
        let (pipeline_cache, mut shading) = match built {
            Ok(built) => built,
            Err(error) => {
                on_failure();
                return Err((error, context.destroy()));
            }
        };
        shading.set_pipeline_cache(pipeline_cache.cache);
        let mut engine = Self {
            slots: Vec::with_capacity(SLOTS),
            upload: None,
            mesh: None,
            meshes_uploaded: 0,
            timestamps: None,
            gpu_time: false,
            timed: [false; SLOTS],
            shading,
            pipeline_cache,
            last_key: None,
            visible: Vec::new(),
            triangles: Triangles::default(),
            retired: Retired::default(),
            context,
        };
        match engine.create_rest() {
            Ok(()) => Ok(engine),
            Err(error) => Err((error, engine.destroy(|_| on_failure()))),
        }
    }

    /// The parts [`Engine::new`] fills in after the struct exists, so that a failure is
    /// cleaned up by [`Engine::destroy`], which skips what is still empty.
    fn create_rest(&mut self) -> Result<()> {
        let family = self.context.device.queue_family;
        let mut gpu = self.context.gpu();
        self.upload = Some(OneTimeCommands::new(&mut gpu, family)?);
        for _ in 0..SLOTS {
            self.slots.push(FrameSlot::new(&mut gpu, family)?);
        }
        self.timestamps = Timestamps::new(&self.context.device, SLOTS as u32)?;
        Ok(())
    }

    /// The raw device.
    pub fn device(&self) -> &ash::Device {
        &self.context.device.device
    }

    /// Uploads `mesh` unless it is the one uploaded (the same allocation, or equal
    /// contents): validates it, uploads it, and retires the old buffers (a frame in flight
    /// may still draw them). Returns whether it uploaded.
    pub fn set_mesh(&mut self, mesh: &Arc<Mesh>) -> Result<bool> {
        match &mut self.mesh {
            Some((uploaded, _)) if Arc::ptr_eq(uploaded, mesh) => return Ok(false),
            // An equal mesh in another allocation: keep the buffers, remember this one.
            Some((uploaded, _)) if **uploaded == **mesh => {
                *uploaded = Arc::clone(mesh);
                return Ok(false);
            }
            _ => {}
        }
        mesh.validate()?;
        let queue = self.context.device.queue;
        let upload = self.upload.as_ref().ok_or(Error::Internal(
            "the engine's upload commands are missing after it was built",
        ))?;
        let gpu = self.context.gpu();
        let uploaded = GpuMesh::upload(gpu.device, gpu.allocator, upload, queue, mesh)?;
        if let Some((_, old)) = self.mesh.replace((Arc::clone(mesh), uploaded)) {
            self.retire(old);
        }
        self.meshes_uploaded += 1;
        Ok(true)
    }

    /// Destroys `object` once every slot that may still use it has signalled: at once when
    /// none is pending, else when [`Engine::wait_slot`] has seen each of them finish.
    pub fn retire<T: Destroy + Send + Sync + 'static>(&mut self, object: T) {
        // SAFETY (the closure): `retire_with` runs it once no command buffer uses `object`;
        // it was made from this engine's device and allocator, which the closure is given.
        self.retire_with(move |gpu| unsafe { object.destroy(gpu) });
    }

    /// [`Engine::retire`] for an object destroyed by `destroy`, given this engine's device
    /// and allocator once the slots pending now have signalled (an object with memory from
    /// another allocator, the panel's, destroys it with its own).
    pub fn retire_with(&mut self, destroy: impl FnOnce(&mut Gpu<'_>) + Send + Sync + 'static) {
        let pending = self
            .slots
            .iter()
            .enumerate()
            .filter(|(_, slot)| slot.is_pending())
            .fold(0u32, |mask, (index, _)| mask | 1 << index);
        if let Some(now) = self.retired.push(pending, Box::new(destroy)) {
            now(&mut self.context.gpu());
        }
    }

    /// Objects retired and not destroyed yet.
    pub fn retired_count(&self) -> usize {
        self.retired.len()
    }

    /// Waits for slot `slot`'s last submission (at once when none is pending), then destroys
    /// what waited for it.
    pub fn wait_slot(&mut self, slot: usize) -> Result<()> {
        let was_pending = self.slots[slot].is_pending();
        self.slots[slot].wait(&self.context.device.device)?;
        if was_pending {
            let ready = self.retired.signalled(slot);
            retire::run(ready, &mut self.context.gpu());
        }
        Ok(())
    }

    /// [`Engine::wait_slot`] for every slot: nothing the GPU may still use is rewritten
    /// after this (an earlier wait that timed out, or a texture about to change in place).
    pub fn wait_all_slots(&mut self) -> Result<()> {
        (0..self.slots.len()).try_for_each(|slot| self.wait_slot(slot))
    }

    /// Begins recording slot `slot` (waited for already) and, when timestamps are on,
    /// records their reset: the start timestamp comes back, to write where the frame starts.
    pub fn begin(&mut self, slot: usize) -> Result<(vk::CommandBuffer, Option<StartTimestamp>)> {
        let device = &self.context.device.device;
        let cmd = self.slots[slot].begin(device)?;
        let timestamps = self.timestamps.as_ref().filter(|_| self.gpu_time);
        let start = timestamps.map(|t| t.record_reset(device, cmd, slot as u32));
        Ok((cmd, start))
    }

    /// Records the end timestamp (when they are on), then submits slot `slot`: offscreen, or
    /// presenting with `render_finished` signalled for the presentation engine.
    pub fn submit(
        &mut self,
        slot: usize,
        cmd: vk::CommandBuffer,
        render_finished: Option<vk::Semaphore>,
    ) -> Result<()> {
        let device = &self.context.device.device;
        let queue = self.context.device.queue;
        let timestamps = self.timestamps.as_ref().filter(|_| self.gpu_time);
        if let Some(timestamps) = timestamps {
            timestamps.record_end(device, cmd, slot as u32);
        }
        let slot_objects = &self.slots[slot];
        match render_finished {
            None => slot_objects.submit(device, queue)?,
            Some(semaphore) => slot_objects.submit_presenting(device, queue, semaphore)?,
        }
        self.timed[slot] = timestamps.is_some();
        Ok(())
    }

    /// The GPU time of slot `slot`'s last frame, once: call after [`Engine::wait_slot`].
    /// `None` before its first timed frame, or without timestamps.
    pub fn gpu_ms(&mut self, slot: usize) -> Result<Option<f64>> {
        match &self.timestamps {
            Some(timestamps) if std::mem::take(&mut self.timed[slot]) => timestamps
                .read_ms(&self.context.device.device, slot as u32)
                .map(Some),
            _ => Ok(None),
        }
    }

    /// Replaces the shader program and builds `key`'s pipeline from it; the old pipelines
    /// are retired. On error the old program and pipelines stay.
    pub fn set_program(
        &mut self,
        program: crate::shaders::ShaderProgram,
        key: PipelineKey,
    ) -> Result<()> {
        let device = self.context.device.device.clone();
        for old in self.shading.set_program(&device, program, key)? {
            self.retire(old);
        }
        Ok(())
    }

    /// Waits for the device (once: the context does not wait again), destroys the owner's
    /// objects made from this device with `before` (a swapchain, a surface, a panel), then
    /// everything of the engine, the context last.
    pub fn destroy(mut self, before: impl FnOnce(&mut Gpu<'_>)) -> TeardownReport {
        let _ = wait_idle(&self.context.device.device);
        let left = self.retired.take_all();
        let mut gpu = self.context.gpu();
        // SAFETY (every block below): the device is idle (waited for just above, or lost, in
        // which case it runs nothing), and everything was made from this context.
        retire::run(left, &mut gpu);
        before(&mut gpu);
        for slot in self.slots.drain(..) {
            // SAFETY: see above.
            unsafe { slot.destroy(&mut gpu) };
        }
        if let Some(upload) = self.upload.take() {
            // SAFETY: see above.
            unsafe { upload.destroy(&mut gpu) };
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
