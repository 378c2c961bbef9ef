//! The offscreen renderer: a [`Scene`] in, an [`image::RgbaImage`] out.
//!
//! Owns a [`Context`] (instance, device, allocator), the [`Shading`] objects, one command
//! buffer with its fence, the uploaded mesh and the offscreen target. Everything is created
//! once and reused across renders; the target is re-created only when the size changes, the
//! mesh only when it changes. [`Renderer::shutdown`] (or `Drop`) destroys it all in reverse
//! order: target, mesh, command pool, shading objects, then the context.

use ash::vk;
use image::RgbaImage;

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shaders::{ShaderProgram, Shading as FragmentShading};
use crate::uniforms::PerDraw;
use crate::vulkan::commands::{self, DrawCall, OneTimeCommands};
use crate::vulkan::context::{Context, ContextOptions, TeardownReport};
use crate::vulkan::device::DeviceInfo;
use crate::vulkan::instance::ValidationLog;
use crate::vulkan::mesh::GpuMesh;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::shading::Shading;
use crate::vulkan::target::{OffscreenTarget, OFFSCREEN_FORMAT};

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
pub struct Renderer {
    parts: Option<Parts>,
}

struct Parts {
    shading: Shading,
    commands: OneTimeCommands,
    mesh: Option<(Mesh, GpuMesh)>,
    target: Option<OffscreenTarget>,
    /// The pipeline of the last render: the one live reload builds first.
    last_key: Option<PipelineKey>,
    // Declared last: destroyed after everything made from it.
    context: Context,
}

impl Renderer {
    /// Creates instance, device, allocator, pipeline layout and command buffer.
    pub fn new(options: &ContextOptions) -> Result<Self> {
        let mut context = Context::new(options, &[])?;
        let device = context.device.device.clone();
        let shading = match Shading::new(&device, &mut context.allocator, 1) {
            Ok(shading) => shading,
            Err(error) => {
                context.destroy();
                return Err(error);
            }
        };
        let commands = match OneTimeCommands::new(&device, context.device.queue_family) {
            Ok(commands) => commands,
            Err(error) => {
                shading.destroy(&device, &mut context.allocator);
                context.destroy();
                return Err(error);
            }
        };
        Ok(Self {
            parts: Some(Parts {
                shading,
                commands,
                mesh: None,
                target: None,
                last_key: None,
                context,
            }),
        })
    }

    fn parts(&mut self) -> &mut Parts {
        // Only `shutdown` (which consumes self) and `drop` take the parts.
        self.parts
            .as_mut()
            .expect("renderer parts exist until shutdown")
    }

    /// The device in use.
    pub fn device_info(&self) -> &DeviceInfo {
        &self
            .parts
            .as_ref()
            .expect("renderer parts exist")
            .context
            .device
            .info
    }

    /// What the validation layer has reported so far.
    pub fn validation_log(&self) -> std::sync::Arc<ValidationLog> {
        self.parts
            .as_ref()
            .expect("renderer parts exist")
            .context
            .validation_log()
    }

    /// The raw `ash::Device`, for code that wants to issue its own Vulkan calls (tests do, to
    /// provoke a validation error on purpose).
    pub fn raw_device(&self) -> &ash::Device {
        &self
            .parts
            .as_ref()
            .expect("renderer parts exist")
            .context
            .device
            .device
    }

    /// Renders `scene` into a `width × height` image with the course program, specialised for
    /// the scene's [`crate::ShadingModel`] and [`crate::DebugView`].
    pub fn render(&mut self, scene: &Scene, width: u32, height: u32) -> Result<RgbaImage> {
        self.render_with(scene, width, height, FragmentShading::Phong)
    }

    /// Renders with a chosen fragment shader (the course program, or the constant-colour one
    /// for measurements).
    pub fn render_with(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
        shading: FragmentShading,
    ) -> Result<RgbaImage> {
        scene.validate()?;
        let max = self.device_info().max_image_dimension_2d;
        check_size(width, height, max)?;
        let parts = self.parts();
        parts.prepare(scene, vk::Extent2D { width, height }, shading)?;
        parts.draw(scene, shading, true)?;
        parts.read_image()
    }

    /// The shader program renders use: the build-time one until [`Renderer::set_program`].
    pub fn program(&self) -> &ShaderProgram {
        self.parts
            .as_ref()
            .expect("renderer parts exist")
            .shading
            .program()
    }

    /// Replaces the shader program, e.g. with one [`crate::shader_compiler::compile_program`]
    /// compiled at run time (live reload).
    ///
    /// The pipeline of the last render (or of the default scene, before the first) is built
    /// from the new program at once, so an error shows up here, not at the next render; on
    /// error the renderer keeps its current program and pipelines and renders as before.
    pub fn set_program(&mut self, program: ShaderProgram) -> Result<()> {
        let parts = self.parts();
        let key = parts.last_key.unwrap_or(PipelineKey {
            shading: FragmentShading::Phong,
            model: Default::default(),
            view: Default::default(),
            cull: Default::default(),
            color_format: OFFSCREEN_FORMAT,
        });
        let device = &parts.context.device.device;
        parts.shading.set_program(device, program, key)?;
        Ok(())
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

impl Parts {
    /// Makes sure target, mesh and pipeline exist for this render.
    fn prepare(
        &mut self,
        scene: &Scene,
        extent: vk::Extent2D,
        shading: FragmentShading,
    ) -> Result<()> {
        let device = self.context.device.device.clone();
        let allocator = &mut self.context.allocator;
        if self.target.as_ref().map(|t| t.extent()) != Some(extent) {
            if let Some(old) = self.target.take() {
                old.destroy(&device, allocator);
            }
            self.target = Some(OffscreenTarget::new(&device, allocator, extent)?);
        }
        if self.mesh.as_ref().map(|(m, _)| m) != Some(&scene.mesh) {
            if let Some((_, old)) = self.mesh.take() {
                old.destroy(&device, allocator);
            }
            let queue = self.context.device.queue;
            let gpu = GpuMesh::upload(&device, allocator, &self.commands, queue, &scene.mesh)?;
            self.mesh = Some((scene.mesh.clone(), gpu));
        }
        self.shading
            .pipeline(&device, PipelineKey::new(scene, shading, OFFSCREEN_FORMAT))?;
        Ok(())
    }

    /// Records and submits one frame, optionally followed by the copy to the readback buffer,
    /// and waits for it.
    fn draw(&mut self, scene: &Scene, shading: FragmentShading, readback: bool) -> Result<()> {
        let device = &self.context.device.device;
        let (Some(target), Some((_, mesh))) = (&self.target, &self.mesh) else {
            return Err(Error::InvalidInput(
                "render target not prepared".to_string(),
            ));
        };
        let extent = target.extent();
        let key = PipelineKey::new(scene, shading, OFFSCREEN_FORMAT);
        let pipeline = self.shading.pipeline(device, key)?;
        self.last_key = Some(key);
        self.shading.write_uniforms(0, scene)?;
        let per_draw = PerDraw::new(scene, extent.width as f32 / extent.height as f32);
        let b = scene.background;
        let call = DrawCall {
            pipeline,
            pipeline_layout: self.shading.layout.pipeline_layout,
            descriptor_set: self.shading.frames[0].descriptor_set,
            push_constants: bytemuck::bytes_of(&per_draw),
            mesh,
            clear_color: [b.x, b.y, b.z, 1.0],
        };
        let cmd = self.commands.begin(device)?;
        commands::record_draw(device, cmd, &target.draw_target(), &call);
        if readback {
            let to_transfer = commands::image_barrier(
                target.color.image,
                vk::ImageAspectFlags::COLOR,
                (
                    vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                    vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
                ),
                (
                    vk::PipelineStageFlags2::COPY,
                    vk::AccessFlags2::TRANSFER_READ,
                ),
                (
                    vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                ),
            );
            commands::pipeline_barrier(device, cmd, &[to_transfer]);
            commands::record_readback(
                device,
                cmd,
                target.color.image,
                extent,
                target.readback.buffer,
            );
        }
        self.commands
            .submit_and_wait(device, self.context.device.queue)
    }

    /// Copies the readback buffer into an image.
    fn read_image(&self) -> Result<RgbaImage> {
        let target = self
            .target
            .as_ref()
            .ok_or_else(|| Error::InvalidInput("render target not prepared".to_string()))?;
        let extent = target.extent();
        let len = extent.width as usize * extent.height as usize * 4;
        let bytes = target.readback.mapped()?[..len].to_vec();
        RgbaImage::from_raw(extent.width, extent.height, bytes)
            .ok_or_else(|| Error::InvalidInput("readback buffer too small".to_string()))
    }

    fn destroy(mut self) -> TeardownReport {
        let device = self.context.device.device.clone();
        // SAFETY: waiting is always allowed; after it nothing is pending.
        let _ = unsafe { device.device_wait_idle() };
        let allocator = &mut self.context.allocator;
        if let Some(target) = self.target.take() {
            target.destroy(&device, allocator);
        }
        if let Some((_, mesh)) = self.mesh.take() {
            mesh.destroy(&device, allocator);
        }
        self.commands.destroy(&device);
        self.shading.destroy(&device, allocator);
        self.context.destroy()
    }
}
