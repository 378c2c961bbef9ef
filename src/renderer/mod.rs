//! The offscreen renderer: a [`Scene`] in, an [`image::RgbaImage`] out.
//!
//! Owns an [`Engine`](crate::engine::Engine) (the context, shading resources, pipeline
//! cache, timestamps, the uploaded mesh, the [`SLOTS`] frame slots: the same engine the
//! window draws with) and an offscreen target per slot, in `renderer/parts.rs`. Everything
//! is created once and reused across renders; a target is re-created only when the size
//! changes, the mesh only when the scene holds another one. [`Renderer::shutdown`] (or
//! `Drop`) destroys the targets, then the engine.
//!
//! Two slots let [`Renderer::render_sequence`] draw frame i + 1 while frame i is read back
//! and encoded; single renders use slot 0.

use std::sync::Arc;
use std::time::Instant;

use ash::vk;
use image::RgbaImage;

use crate::error::{Error, Result};
use crate::frame_time::{FramePhases, PhaseClock, Triangles};
use crate::scene::Scene;
use crate::shaders::{FragmentShader, ShaderProgram};
use crate::vulkan::context::{Context, ContextOptions, StartupTimings, TeardownReport};
use crate::vulkan::device::DeviceInfo;
use crate::vulkan::instance::ValidationLog;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::target::OFFSCREEN_FORMAT;

mod parts;

use parts::Parts;

/// Frame slots: the engine's two, so one frame can be drawn while the previous one is read
/// back.
pub use crate::engine::SLOTS;

/// What a frame records into its target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameWork {
    /// Only the clear: the floor of any frame on this driver.
    Clear,
    /// Clear and draw the mesh with this fragment shader.
    Draw(FragmentShader),
}

/// Renders scenes offscreen. Create one and reuse it: creating a device is the slow part.
///
/// ```no_run
/// use vkphong::{mesh, ContextOptions, Renderer, Scene, Terms};
///
/// let mut renderer = Renderer::new(&ContextOptions::from_env())?;
/// let mut scene = Scene::new(mesh::uv_sphere(100, 100)?);
/// scene.terms = Terms::SPECULAR;
/// let image = renderer.render(&scene, 320, 240)?;
/// image.save("specular.png")?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Threads
///
/// `Renderer` is `Send` and `Sync` (asserted at compile time below). `Send`: it owns its own
/// instance, device, queue, allocator and command pools, and Vulkan objects, unlike an
/// OpenGL context, belong to no thread, so a renderer can be created on one thread and used
/// or dropped on another. `Sync`: everything that records commands, submits to the queue,
/// waits on its fences or allocates memory takes `&mut self`, so the borrow checker provides
/// the external synchronisation Vulkan requires of `VkQueue`, `VkCommandPool` and the
/// allocator; the `&self` methods read plain data (device info, timings, live allocations
/// through the allocator's own lock, the validation log with its atomics and mutex). The
/// validation callback may run on any thread, which is why that log is shared through an
/// `Arc`. [`Renderer::raw_device`] hands out `&ash::Device`: Vulkan calls made through it on
/// the renderer's objects are the caller's to synchronise. Two renderers share nothing (each
/// has its own `VkInstance` and `VkDevice`), so two threads may each drive one at the same
/// time: tests/gpu/threads.rs does, and checks both threads' images against the oracle.
pub struct Renderer {
    parts: Option<Parts>,
    /// Set by the first `VK_ERROR_DEVICE_LOST` (the call that reported it): from then on
    /// every call that would use the device says so instead.
    lost: Option<&'static str>,
}

const _: () = {
    const fn send_and_sync<T: Send + Sync>() {}
    send_and_sync::<Renderer>();
};

impl Renderer {
    /// Creates instance, device, allocator, pipeline layout, command buffers and queries.
    pub fn new(options: &ContextOptions) -> Result<Self> {
        Self::new_reporting(options).map_err(|failed| failed.error)
    }

    /// [`Renderer::new`], and when it fails after the device was created, the
    /// [`TeardownReport`] of destroying what was built: what tests/gpu/faults.rs asserts to be
    /// clean (no validation error, which includes leaked Vulkan objects, and no live
    /// allocation) when an allocation inside `new` fails.
    pub fn new_reporting(options: &ContextOptions) -> std::result::Result<Self, CreationFailed> {
        let context = Context::new(options).map_err(|error| CreationFailed {
            error,
            teardown: None,
        })?;
        match Parts::new(context, options) {
            Ok(parts) => Ok(Self {
                parts: Some(parts),
                lost: None,
            }),
            Err((error, teardown)) => Err(CreationFailed {
                error,
                teardown: Some(teardown),
            }),
        }
    }

    /// Runs `work` on the parts, after waiting for any submission an earlier call left
    /// pending (its wait timed out). Unless the device was lost: then nothing runs and the
    /// error says so. A `VK_ERROR_DEVICE_LOST` from `work` is remembered.
    fn with_parts<T>(&mut self, work: impl FnOnce(&mut Parts) -> Result<T>) -> Result<T> {
        if let Some(call) = self.lost {
            return Err(Error::DeviceLost { call });
        }
        // Only `shutdown` (which consumes self) and `drop` take the parts.
        let parts = self
            .parts
            .as_mut()
            .expect("renderer parts exist until shutdown");
        let result = wait_for_pending(parts).and_then(|()| work(parts));
        if let Err(Error::DeviceLost { call }) = &result {
            self.lost = Some(call);
        }
        result
    }

    fn parts_ref(&self) -> &Parts {
        self.parts
            .as_ref()
            .expect("renderer parts exist until shutdown")
    }

    /// The device in use.
    pub fn device_info(&self) -> &DeviceInfo {
        &self.parts_ref().engine.context.device.info
    }

    /// How long creating the instance and the device took.
    pub fn startup_timings(&self) -> StartupTimings {
        self.parts_ref().engine.context.startup
    }

    /// What the validation layer has reported so far.
    pub fn validation_log(&self) -> std::sync::Arc<ValidationLog> {
        self.parts_ref().engine.context.validation_log()
    }

    /// gpu-allocator allocations alive now (buffers and images of the mesh, targets,
    /// readback and uniforms): what a long run watches to see that nothing leaks.
    pub fn live_allocations(&self) -> usize {
        let parts = self.parts_ref();
        parts
            .engine
            .context
            .allocator
            .generate_report()
            .allocations
            .len()
    }

    /// The last frame's triangles: the mesh's, and those it drew, fewer when
    /// [`crate::ClusterCull`] skipped the clusters that face away from the camera (none for
    /// a clear-only frame).
    pub fn triangles(&self) -> Triangles {
        self.parts_ref().engine.triangles
    }

    /// The raw `ash::Device`, for code that wants to issue its own Vulkan calls (tests do, to
    /// provoke a validation error on purpose).
    pub fn raw_device(&self) -> &ash::Device {
        &self.parts_ref().engine.context.device.device
    }

    /// Renders `scene` into a `width × height` image with the course program, specialised for
    /// the scene's [`crate::ShadingModel`] and [`crate::DebugView`].
    pub fn render(&mut self, scene: &Scene, width: u32, height: u32) -> Result<RgbaImage> {
        self.render_with(scene, width, height, FragmentShader::Phong)
    }

    /// Renders with a chosen fragment shader (the course program, or the constant-colour one
    /// for measurements).
    pub fn render_with(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        fragment_shader: FragmentShader,
    ) -> Result<RgbaImage> {
        let work = FrameWork::Draw(fragment_shader);
        self.with_parts(|parts| {
            prepare(parts, scene, width, height, work)?;
            parts.submit(0, scene, work, true)?;
            parts.wait(0)?;
            parts.image(0)
        })
    }

    /// Gets everything ready to draw `scene` at this size: validates it, checks the size
    /// against `maxImageDimension2D` before allocating, creates the targets, uploads the mesh
    /// (when it is not the one uploaded) and creates the pipeline (the driver compiles
    /// shaders here; lavapipe compiles the fragment shader again at the first draw).
    ///
    /// The mesh is validated and uploaded only when it is new: the scene's `Arc<Mesh>` is not
    /// the uploaded one and its contents differ. Drawing the same mesh again does no
    /// mesh-sized work.
    pub fn prepare(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        work: FrameWork,
    ) -> Result<()> {
        self.with_parts(|parts| prepare(parts, scene, width, height, work))
    }

    /// Turns GPU timestamps around each frame on or off (off at first). On lavapipe a
    /// timestamp is not free: the end one flushes llvmpipe's binned scene and both are
    /// commands its submit thread replays, so the renderer writes them only when asked
    /// (`vkphong bench --gpu-time`; docs/performance.md has the measured cost).
    pub fn set_gpu_time(&mut self, on: bool) {
        if let Some(parts) = self.parts.as_mut() {
            parts.engine.gpu_time = on;
        }
    }

    /// Draws one frame of the [`prepare`](Self::prepare)d mesh with `scene`'s uniforms into
    /// slot 0's target, without reading it back, and waits for it: the steady-state frame of
    /// the benchmark. Returns how long its steps took: record + submit, the fence wait, and
    /// the GPU time (from timestamps; `None` unless [`set_gpu_time`](Self::set_gpu_time)
    /// turned them on, or when the queue has none).
    pub fn frame(&mut self, scene: &Scene, work: FrameWork) -> Result<FramePhases> {
        self.with_parts(|parts| {
            require_prepared(parts, "Renderer::frame")?;
            let mut clock = PhaseClock::start();
            parts.submit(0, scene, work, false)?;
            let record_submit_ms = clock.lap();
            parts.wait(0)?;
            let gpu_ms = parts.engine.gpu_ms(0)?;
            let fence_wait_ms = clock.lap();
            Ok(FramePhases {
                record_submit_ms,
                fence_wait_ms,
                gpu_ms,
                ..FramePhases::default()
            })
        })
    }

    /// Copies slot 0's last frame into the readback buffer and returns it as an image: the
    /// readback step of the benchmark, on its own.
    pub fn read_back(&mut self) -> Result<RgbaImage> {
        self.with_parts(|parts| {
            require_prepared(parts, "Renderer::read_back")?;
            parts.submit_copy_only(0)?;
            parts.wait(0)?;
            parts.image(0)
        })
    }

    /// Renders every scene of `scenes` (all with the same mesh) at `width × height` and hands
    /// each image, in order, to `sink`. Frame i + 1 is drawn on the GPU while `sink` handles
    /// frame i, so reading back and encoding overlap with rendering.
    pub fn render_sequence<I, F>(
        &mut self,
        scenes: I,
        width: u32,
        height: u32,
        mut sink: F,
    ) -> Result<()>
    where
        I: IntoIterator<Item = Scene>,
        F: FnMut(usize, RgbaImage) -> Result<()>,
    {
        let work = FrameWork::Draw(FragmentShader::Phong);
        let mut scenes = scenes.into_iter().enumerate().peekable();
        let Some((_, first)) = scenes.peek() else {
            return Ok(());
        };
        let first = first.clone();
        self.with_parts(|parts| {
            prepare(parts, &first, width, height, work)?;
            let mesh = first.mesh;
            let mut in_flight: Option<(usize, usize)> = None; // (frame index, slot)
            for (index, scene) in scenes {
                // Clones of one scene share the mesh: the comparison is a pointer's.
                if !Arc::ptr_eq(&scene.mesh, &mesh) && *scene.mesh != *mesh {
                    return Err(Error::InvalidInput(
                        "every frame of a sequence must use the same mesh".to_string(),
                    ));
                }
                scene.validate_parameters()?;
                let slot = index % SLOTS;
                parts.submit(slot, &scene, work, true)?;
                if let Some((previous, previous_slot)) = in_flight.replace((index, slot)) {
                    sink(previous, parts.finish(previous_slot)?)?;
                }
            }
            if let Some((last, slot)) = in_flight {
                sink(last, parts.finish(slot)?)?;
            }
            Ok(())
        })
    }

    /// The shader program renders use: the build-time one until [`Renderer::set_program`].
    pub fn program(&self) -> &ShaderProgram {
        self.parts_ref().engine.shading.program()
    }

    /// Replaces the shader program, e.g. with one [`crate::shader_compiler::compile_program`]
    /// compiled at run time (live reload).
    ///
    /// The pipeline of the last render (or of the default scene, before the first) is built
    /// from the new program at once, so an error shows up here, not at the next render; on
    /// error the renderer keeps its current program and pipelines and renders as before.
    pub fn set_program(&mut self, program: ShaderProgram) -> Result<()> {
        self.with_parts(|parts| {
            let key = parts.engine.last_key.unwrap_or(PipelineKey {
                fragment_shader: FragmentShader::Phong,
                model: Default::default(),
                view: Default::default(),
                cull: Default::default(),
                color_format: OFFSCREEN_FORMAT,
            });
            parts.engine.set_program(program, key)
        })
    }

    /// Whether a `VK_ERROR_DEVICE_LOST` ended this renderer's use of the device (it still
    /// has to be shut down or dropped, which destroys everything as usual).
    pub fn device_lost(&self) -> bool {
        self.lost.is_some()
    }

    /// Destroys everything and reports validation errors and leaked allocations.
    pub fn shutdown(mut self) -> TeardownReport {
        match self.parts.take() {
            Some(parts) => parts.destroy(),
            None => TeardownReport::default(),
        }
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        if let Some(parts) = self.parts.take() {
            parts.destroy();
        }
    }
}

/// Why [`Renderer::new_reporting`] failed, and what destroying the part-built renderer found.
#[derive(Debug)]
pub struct CreationFailed {
    /// The error.
    pub error: Error,
    /// `None` when it failed before a device existed (nothing of ours to leak).
    pub teardown: Option<TeardownReport>,
}

/// The error's message, then what the teardown found, if anything: a leak or a validation
/// error there is a second problem, named after the first.
impl std::fmt::Display for CreationFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.error)?;
        match &self.teardown {
            Some(t) if t.validation_errors > 0 || t.leaked_allocations > 0 => write!(
                f,
                "; destroying the part-built objects found {} validation errors and {} leaked allocations",
                t.validation_errors, t.leaked_allocations
            ),
            _ => Ok(()),
        }
    }
}

/// The message names the error's cause, so `source()` returns nothing (see [`crate::error`]).
impl std::error::Error for CreationFailed {}

/// [`Renderer::prepare`]'s work: validate, check the size, then targets, mesh and pipeline.
fn prepare(
    parts: &mut Parts,
    scene: &Scene,
    width: u32,
    height: u32,
    work: FrameWork,
) -> Result<()> {
    scene.validate_parameters()?;
    check_size(
        width,
        height,
        parts.engine.context.device.info.max_image_dimension_2d,
    )?;
    parts.prepare(scene, vk::Extent2D { width, height }, work)
}

/// [`Renderer::frame`] and [`Renderer::read_back`] draw with what [`Renderer::prepare`]
/// made: called before it (or after it failed), they are the caller's mistake, said as such
/// before the parts find nothing to draw with.
fn require_prepared(parts: &Parts, call: &str) -> Result<()> {
    if parts.is_prepared() {
        Ok(())
    } else {
        Err(Error::InvalidInput(format!(
            "{call} needs a successful Renderer::prepare first: there is no target or mesh yet"
        )))
    }
}

/// Waits for every slot's submission that an earlier wait gave up on (a timeout), so that
/// nothing the GPU may still be using is re-recorded, rewritten or destroyed.
fn wait_for_pending(parts: &mut Parts) -> Result<()> {
    parts.engine.wait_all_slots()
}

/// Rejects sizes the device cannot render, before anything is allocated.
pub fn check_size(width: u32, height: u32, max: u32) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::InvalidInput(format!(
            "image size must be at least 1×1, got {width}×{height}"
        )));
    }
    if width > max || height > max {
        return Err(Error::InvalidInput(format!(
            "image size {width}×{height} exceeds this device's maxImageDimension2D ({max})"
        )));
    }
    Ok(())
}

/// Wall time of `f` in milliseconds, with its result.
pub fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let start = Instant::now();
    let value = f();
    (value, start.elapsed().as_secs_f64() * 1e3)
}
