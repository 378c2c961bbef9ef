//! What the offscreen Vulkan exercises (10 to 13) share and are not about: stage 1's
//! instance (with the validation layer and synchronization validation, and the messenger that
//! counts their errors), device, queue and allocator; a colour image with a buffer to read it
//! back into; one submission waited for; the graphics pipeline made from any two SPIR-V
//! modules; the frame most of them record ([`frame`]); stage 1's sphere, drawn by 12 and 13
//! ([`sphere`]); the PNG. Read `examples/01-triangle.rs` for why each step is so. Included with
//! `#[path = "../common/offscreen.rs"] mod offscreen;` (a solution includes it the same way, through `exercises/solutions/common/`).
//!
//! Every exercise program takes `OUT.png` as its first argument and writes its image there;
//! `vkphong exercise check N` runs it so and compares the image with the CPU oracle.

#![allow(dead_code)] // not every exercise uses every helper

use std::error::Error;
use std::ffi::CStr;
use std::path::{Path, PathBuf};

use ash::{ext, vk};
use gpu_allocator::vulkan::Allocator;
use gpu_allocator::MemoryLocation;
use vkphong::vulkan::gpu::Destroy;
use vkphong::vulkan::memory::{Buffer, Image};

#[path = "../../examples/course/checks.rs"]
pub mod checks;
#[path = "frame.rs"]
pub mod frame;
#[path = "sphere.rs"]
pub mod sphere;
#[path = "../../examples/course/stage1.rs"]
pub mod stage1;

pub type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// The image size the exercises draw: enough pixels for the checker, quick on a CPU driver.
pub const WIDTH: u32 = 160;
pub const HEIGHT: u32 = 120;
pub const EXTENT: vk::Extent2D = vk::Extent2D {
    width: WIDTH,
    height: HEIGHT,
};
/// 8 bits per channel, round(255 · x), no sRGB conversion: what the oracle computes.
pub const FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// How long to wait for the GPU: a hung driver becomes an error, not a hang.
const GPU_TIMEOUT_NS: u64 = 60_000_000_000;

/// The command line: `PROGRAM OUT.png [--uniforms FILE]`. `--uniforms` asks exercise 11 to
/// write the bytes of its uniform buffer there, so the checker can tell which member is off.
pub struct Args {
    pub out: PathBuf,
    pub uniforms: Option<PathBuf>,
}

pub fn args() -> Result<Args> {
    let mut args = std::env::args().skip(1);
    let mut parsed = Args {
        out: PathBuf::from("exercise.png"),
        uniforms: None,
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--uniforms" => parsed.uniforms = Some(args.next().ok_or("--uniforms FILE")?.into()),
            _ if arg.starts_with("--") => return Err(format!("unknown option {arg}").into()),
            _ => parsed.out = arg.into(),
        }
    }
    Ok(parsed)
}

/// The exit status: failure when `result` is an error or the layer reported one.
pub fn exit_code(result: Result<()>) -> std::process::ExitCode {
    checks::exit_code(result.and_then(|()| checks::finish(1)))
}

/// Instance, device, queue and allocator, as stage 1 makes them.
pub struct Gpu {
    _entry: ash::Entry,
    pub instance: ash::Instance,
    messenger: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub physical_device: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub family: u32,
    pub allocator: Allocator,
}

impl Gpu {
    /// What vkphong's buffers and images are destroyed with (`vkphong::vulkan::gpu::Destroy`):
    /// this device and this allocator.
    pub fn objects(&mut self) -> vkphong::vulkan::gpu::Gpu<'_> {
        vkphong::vulkan::gpu::Gpu {
            device: &self.device,
            allocator: &mut self.allocator,
        }
    }

    pub fn new(name: &CStr) -> Result<Gpu> {
        // SAFETY: loading libvulkan.so.1 runs the loader's initialisers, nothing of ours.
        let entry = unsafe { ash::Entry::load()? };
        let (instance, messenger) = stage1::create_instance(&entry, name, Vec::new())?;
        // Offscreen: any queue that draws will do.
        let (physical_device, family) = stage1::pick_physical_device(&instance, |_, _| Ok(true))?;
        let (device, queue) = stage1::create_device(&instance, physical_device, family, &[])?;
        let allocator = stage1::create_allocator(&instance, &device, physical_device)?;
        Ok(Gpu {
            _entry: entry,
            instance,
            messenger,
            physical_device,
            device,
            queue,
            family,
            allocator,
        })
    }

    /// Records one command buffer with `record`, submits it and waits for it to finish.
    pub fn submit_and_wait(
        &self,
        record: impl FnOnce(&ash::Device, vk::CommandBuffer) -> Result<()>,
    ) -> Result<()> {
        let device = &self.device;
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(self.family);
        // SAFETY: the queue family exists on this device.
        let pool = unsafe { device.create_command_pool(&info, None)? };
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let result = (|| {
            // SAFETY: the pool was just created and only this thread uses it.
            let cmd = unsafe { device.allocate_command_buffers(&info)? }[0];
            // SAFETY: cmd is fresh; `record` records into it, and the handles it records
            // stay alive until the wait below.
            unsafe { device.begin_command_buffer(cmd, &begin)? };
            record(device, cmd)?;
            // SAFETY: as above.
            unsafe { device.end_command_buffer(cmd)? };
            // SAFETY: a default create-info (unsignalled).
            let fence = unsafe { device.create_fence(&Default::default(), None)? };
            let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
            let submit = vk::SubmitInfo2::default().command_buffer_infos(&buffers);
            // SAFETY: cmd is recorded; the fence is unsignalled; one thread uses the queue.
            let waited = unsafe {
                device
                    .queue_submit2(self.queue, &[submit], fence)
                    .and_then(|()| device.wait_for_fences(&[fence], true, GPU_TIMEOUT_NS))
            };
            // SAFETY: after the wait (or a failed submit) nothing uses the fence.
            unsafe { device.destroy_fence(fence, None) };
            Ok(waited?)
        })();
        // SAFETY: the submission is done; the pool frees its command buffer.
        unsafe { device.destroy_command_pool(pool, None) };
        result
    }

    /// Destroys the allocator, the device and the instance: the caller destroyed
    /// everything made from them.
    pub fn destroy(self) {
        drop(self.allocator);
        // SAFETY: nothing made from the device or the instance is left, and no submission
        // is pending (`submit_and_wait` waits).
        unsafe {
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.messenger {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// The colour image drawn into and the host-visible buffer it is copied to.
pub struct Target {
    pub color: Image,
    pub readback: Buffer,
}

impl Target {
    pub fn new(gpu: &mut Gpu) -> Result<Target> {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let aspect = vk::ImageAspectFlags::COLOR;
        let (device, allocator) = (&gpu.device, &mut gpu.allocator);
        let color = Image::new(device, allocator, "colour", EXTENT, FORMAT, usage, aspect)?;
        let size = u64::from(WIDTH * HEIGHT * 4);
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        let readback = Buffer::new(
            device,
            allocator,
            "readback",
            size,
            usage,
            MemoryLocation::GpuToCpu,
        );
        Ok(Target {
            color,
            readback: readback?,
        })
    }

    /// The dynamic-rendering colour attachment, cleared to `background`.
    pub fn attachment(&self, background: glam::Vec3) -> vk::RenderingAttachmentInfo<'static> {
        let b = background;
        vk::RenderingAttachmentInfo::default()
            .image_view(self.color.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: [b.x, b.y, b.z, 1.0],
                },
            })
    }

    /// The copy of the whole colour image into the readback buffer.
    pub fn copy_region() -> vk::BufferImageCopy {
        vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(EXTENT.into())
    }

    /// Writes what the readback buffer holds as a PNG. The caller has waited for the copy.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let pixels = self.readback.mapped()?.to_vec();
        let image = image::RgbaImage::from_raw(WIDTH, HEIGHT, pixels).ok_or("short readback")?;
        image.save(path)?;
        println!("wrote {}", path.display());
        Ok(())
    }

    pub fn destroy(self, gpu: &mut Gpu) {
        // SAFETY: the caller has waited for the device; both came from this gpu.
        unsafe {
            self.readback.destroy(&mut gpu.objects());
            self.color.destroy(&mut gpu.objects());
        }
    }
}

/// Compiles a GLSL file of the exercise at run time with `glslc`: its errors name the file
/// and line (`exercises/11-uniform/phong.frag:12: error: …`).
pub fn compile_glsl(path: &Path) -> Result<Vec<u32>> {
    Ok(vkphong::shader_compiler::compile_glsl(path)?)
}

/// The file `name` beside the program's source `file` (pass `file!()`): the exercise's
/// shaders live in its folder.
pub fn beside(file: &str, name: &str) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    source.with_file_name(name)
}

/// Stage 1's graphics pipeline for the 160×120 target, with the shaders given as SPIR-V
/// words: the course's vertex layout (position, normal), a fixed flipped viewport, no depth
/// test, `cull` faces culled.
pub fn create_pipeline(
    device: &ash::Device,
    layout: vk::PipelineLayout,
    (vertex, fragment): (&[u32], &[u32]),
    cull: vk::CullModeFlags,
) -> Result<vk::Pipeline> {
    let module = |words: &[u32]| {
        let info = vk::ShaderModuleCreateInfo::default().code(words);
        // SAFETY: SPIR-V from glslc (or build.rs); the create-info points at `words`.
        unsafe { device.create_shader_module(&info, None) }
    };
    let modules = [module(vertex)?, module(fragment)?];
    let stage = |stage, module| {
        vk::PipelineShaderStageCreateInfo::default()
            .stage(stage)
            .module(module)
            .name(c"main")
    };
    let stages = [
        stage(vk::ShaderStageFlags::VERTEX, modules[0]),
        stage(vk::ShaderStageFlags::FRAGMENT, modules[1]),
    ];
    let bindings = [vk::VertexInputBindingDescription::default()
        .stride(std::mem::size_of::<vkphong::Vertex>() as u32)];
    let attribute = |location, offset: usize| {
        vk::VertexInputAttributeDescription::default()
            .location(location)
            .format(vk::Format::R32G32B32_SFLOAT)
            .offset(offset as u32)
    };
    let attributes = [
        attribute(0, std::mem::offset_of!(vkphong::Vertex, position)),
        attribute(1, std::mem::offset_of!(vkphong::Vertex, normal)),
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&bindings)
        .vertex_attribute_descriptions(&attributes);
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewports = [stage1::flipped_viewport(EXTENT)];
    let scissors = [vk::Rect2D::default().extent(EXTENT)];
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewports(&viewports)
        .scissors(&scissors);
    let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
        .cull_mode(cull)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let blend = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let color_blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend);
    let formats = [FORMAT];
    let mut rendering =
        vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&formats);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&rasterization)
        .multisample_state(&multisample)
        .color_blend_state(&color_blend)
        .layout(layout)
        .push_next(&mut rendering);
    // SAFETY: the layout and the modules are alive; the create-info points at locals.
    let created =
        unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
    // SAFETY: a pipeline does not need its modules once created (or failed).
    unsafe {
        modules
            .iter()
            .for_each(|&m| device.destroy_shader_module(m, None))
    };
    Ok(created.map_err(|(_, result)| result)?[0])
}

/// The scene every offscreen exercise draws, unless its README says otherwise: the course's
/// 48 × 32 sphere seen from (0, 0, 4.5), back faces culled, the light at (2, 2, 3).
pub fn sphere_scene() -> Result<vkphong::Scene> {
    let mut scene = vkphong::Scene::new(vkphong::mesh::uv_sphere(48, 32)?);
    scene.cull = vkphong::CullMode::Back;
    scene.camera.eye = glam::Vec3::new(0.0, 0.0, 4.5);
    scene.light.position = glam::Vec3::new(2.0, 2.0, 3.0);
    Ok(scene)
}
