//! What exercise 14 (frames in flight) needs and is not about: stage 5's window program
//! without its depth buffer, drawing the course's sphere (back faces culled, so no depth test
//! is needed). The Vulkan objects ([`Vulkan::new`]), what each frame in flight owns
//! ([`FrameSlot`]), the commands of one frame ([`Vulkan::record`]), the swapchain's rebuild, the
//! tests' screenshot and the clean-up are here; the frame loop itself, `draw_frame`, is the
//! exercise's. Read `examples/04-resize.rs` for why each step is so. Included with
//! `#[path = "../common/windowed.rs"] mod windowed;` (a solution includes it the same way, through `exercises/solutions/common/`).
//!
//! `vkphong exercise check 14` runs the program with `--frames 40 --resize 480x320
//! --screenshot OUT.png` (the checker's switches, `checks.rs` beside this file).

#![allow(dead_code)] // the starting program and the solution use different parts

use std::error::Error;

use ash::vk::BufferUsageFlags as Usage;
use ash::{ext, khr, vk};
use gpu_allocator::vulkan::Allocator;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use vkphong::uniforms::{PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::{Destroy, Gpu};
use vkphong::vulkan::memory::{subresource_range, Buffer};
use vkphong::{mesh, CullMode, Scene};
use winit::dpi::PhysicalSize;
use winit::window::Window;

#[path = "checks.rs"]
pub mod checks;
#[path = "../../examples/course/stage1.rs"]
pub mod stage1;
#[path = "../../examples/course/swapchain.rs"]
pub mod swapchain;
#[path = "../../examples/course/window.rs"]
pub mod window;

pub type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// How long to wait for the GPU and for an image. A wait that runs out returns `VK_TIMEOUT`,
/// a success code of the API; ash returns it as an `Err`, so a hung driver ends the
/// program with it instead of hanging it.
pub const GPU_TIMEOUT_NS: u64 = 60_000_000_000;
/// How many frames the CPU may record ahead of the GPU.
pub const MAX_FRAMES_IN_FLIGHT: usize = 2;

/// The scene of the exercise: the course's 48 × 32 sphere seen from (0, 0, 4.5), back faces
/// culled, the light at (2, 2, 3).
pub fn sphere_scene() -> Result<Scene> {
    let mut scene = Scene::new(mesh::uv_sphere(48, 32)?);
    scene.cull = CullMode::Back;
    scene.camera.eye = glam::Vec3::new(0.0, 0.0, 4.5);
    scene.light.position = glam::Vec3::new(2.0, 2.0, 3.0);
    Ok(scene)
}

pub struct Vulkan {
    _entry: ash::Entry,
    instance: ash::Instance,
    messenger: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    surface_loader: khr::surface::Instance,
    surface: vk::SurfaceKHR,
    physical_device: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub swapchain_loader: khr::swapchain::Device,
    allocator: Allocator,
    pub swapchain: swapchain::Swapchain,
    set_layout: vk::DescriptorSetLayout,
    pipeline_layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    /// vertices, indices, NormalTransform: the same for every frame.
    buffers: [Buffer; 3],
    index_count: u32,
    descriptor_pool: vk::DescriptorPool,
    pub frames: Vec<FrameSlot>,
    /// Which of `frames` the next frame uses: 0, 1, 0, 1, …
    pub current: usize,
    screenshot: Option<checks::Screenshot>,
}

/// What one frame in flight owns: reused only after its fence says the GPU is done with it.
pub struct FrameSlot {
    pub pool: vk::CommandPool,
    pub cmd: vk::CommandBuffer,
    /// Signalled when this slot's last submission has finished (the CPU waits on it).
    pub in_flight: vk::Fence,
    /// Signalled by vkAcquireNextImageKHR when the acquired image may be written.
    pub image_available: vk::Semaphore,
    uniforms: Buffer,
    descriptor_set: vk::DescriptorSet,
}

impl Vulkan {
    /// Stage 5's objects without the depth image: instance, surface, device, swapchain,
    /// pipeline, buffers, and `MAX_FRAMES_IN_FLIGHT` slots.
    pub fn new(window: &Window, scene: &Scene) -> Result<Self> {
        let display = window.display_handle()?.as_raw();
        // SAFETY: loading libvulkan.so.1 runs the loader's initialisers, nothing of ours.
        let entry = unsafe { ash::Entry::load()? };
        let extensions = ash_window::enumerate_required_extensions(display)?.to_vec();
        let (instance, messenger) =
            stage1::create_instance(&entry, c"14-frames-in-flight", extensions)?;
        let surface_loader = khr::surface::Instance::new(&entry, &instance);
        let window_handle = window.window_handle()?.as_raw();
        // SAFETY: the handles belong to `window`, which `window::run` keeps alive until
        // after `destroy`; the instance has the extensions ash-window asked for.
        let surface =
            unsafe { ash_window::create_surface(&entry, &instance, display, window_handle, None)? };
        let presents = |device, family| {
            // SAFETY: device, family index and surface all belong to this instance.
            let supported = unsafe {
                surface_loader.get_physical_device_surface_support(device, family, surface)
            };
            Ok(supported?)
        };
        let (physical_device, family) = stage1::pick_physical_device(&instance, presents)?;
        let extensions = [khr::swapchain::NAME.as_ptr()];
        let (device, queue) =
            stage1::create_device(&instance, physical_device, family, &extensions)?;
        let swapchain_loader = khr::swapchain::Device::new(&instance, &device);
        let mut allocator = stage1::create_allocator(&instance, &device, physical_device)?;
        let surface_info = (&surface_loader, surface, physical_device);
        let (size, old) = (window.inner_size(), vk::SwapchainKHR::null());
        // TRANSFER_SRC too: the checker's screenshot copies the last frame out of its image.
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let swapchain = swapchain::create_swapchain(
            &device,
            &swapchain_loader,
            surface_info,
            size,
            usage,
            old,
        )?;
        let (set_layout, pipeline_layout) = stage1::create_layouts(&device)?;
        let shape = stage1::PipelineShape {
            color_format: swapchain.format,
            viewport: None, // dynamic, set in `record`
            depth: None,
            cull: vk::CullModeFlags::BACK,
        };
        let pipeline = stage1::create_pipeline(&device, pipeline_layout, &shape)?;
        let buffers = stage1::mesh_buffers(&device, &mut allocator, scene)?;
        let (mut uniforms, phong) = (Vec::new(), PhongUniforms::new(scene));
        for _ in 0..MAX_FRAMES_IN_FLIGHT {
            let (bytes, usage) = (bytemuck::bytes_of(&phong), Usage::UNIFORM_BUFFER);
            let buffer =
                stage1::host_buffer(&device, &mut allocator, "PhongUniforms", bytes, usage);
            uniforms.push(buffer?);
        }
        let phong: Vec<&Buffer> = uniforms.iter().collect();
        let (descriptor_pool, sets) =
            stage1::create_descriptor_sets(&device, set_layout, &phong, &buffers[2])?;
        let mut frames = Vec::new();
        for (uniforms, descriptor_set) in uniforms.into_iter().zip(sets) {
            frames.push(create_frame(&device, family, uniforms, descriptor_set)?);
        }
        Ok(Self {
            _entry: entry,
            instance,
            messenger,
            surface_loader,
            surface,
            physical_device,
            device,
            queue,
            swapchain_loader,
            allocator,
            swapchain,
            set_layout,
            pipeline_layout,
            pipeline,
            buffers,
            index_count: scene.mesh.indices.len() as u32,
            descriptor_pool,
            frames,
            current: 0,
            screenshot: None,
        })
    }
}

/// A slot: its command pool and buffer, its fence (created signalled, so that the first
/// wait returns at once), its acquire semaphore, its uniform buffer and descriptor set.
fn create_frame(
    device: &ash::Device,
    family: u32,
    uniforms: Buffer,
    descriptor_set: vk::DescriptorSet,
) -> Result<FrameSlot> {
    let info = vk::CommandPoolCreateInfo::default()
        .flags(vk::CommandPoolCreateFlags::TRANSIENT)
        .queue_family_index(family);
    // SAFETY: the queue family exists on this device.
    let pool = unsafe { device.create_command_pool(&info, None)? };
    let info = vk::CommandBufferAllocateInfo::default()
        .command_pool(pool)
        .level(vk::CommandBufferLevel::PRIMARY)
        .command_buffer_count(1);
    // SAFETY: the pool was just created and is used by this thread only.
    let cmd = unsafe { device.allocate_command_buffers(&info)? }[0];
    let info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
    // SAFETY: create-infos with only flags; the device is alive.
    let (in_flight, image_available) = unsafe {
        (
            device.create_fence(&info, None)?,
            device.create_semaphore(&Default::default(), None)?,
        )
    };
    Ok(FrameSlot {
        pool,
        cmd,
        in_flight,
        image_available,
        uniforms,
        descriptor_set,
    })
}

impl Vulkan {
    /// A fresh swapchain for the window's current size (stage 4's rebuild: waits for the
    /// device to be idle first).
    pub fn recreate_swapchain(&mut self, size: PhysicalSize<u32>, why: &str) -> Result<()> {
        let surface_info = (&self.surface_loader, self.surface, self.physical_device);
        let (device, loader) = (&self.device, &self.swapchain_loader);
        self.swapchain
            .recreate(device, loader, surface_info, size, why)
    }

    /// Everything of a frame between the fence reset and the submission: the slot's command
    /// pool reset, its uniforms written, its commands recorded for swapchain image `image`.
    /// The caller has waited on the slot's fence.
    pub fn prepare(
        &mut self,
        scene: &Scene,
        switches: &checks::Switches,
        (slot, image, last): (usize, usize, bool),
    ) -> Result<()> {
        // SAFETY: the fence wait means no pending submission uses the pool's command buffer.
        unsafe {
            let pool = self.frames[slot].pool;
            (self.device).reset_command_pool(pool, vk::CommandPoolResetFlags::empty())?;
        }
        let uniforms = PhongUniforms::new(scene);
        (self.frames[slot].uniforms).write(bytemuck::bytes_of(&uniforms))?;
        let (extent, format) = (self.swapchain.extent, self.swapchain.format);
        let (device, allocator) = (&self.device, &mut self.allocator);
        let shot = checks::Screenshot::if_asked(switches, last, device, allocator, extent, format);
        self.screenshot = shot?;
        self.record(scene, slot, image)
    }

    /// Stage 4's commands: to the attachment layout, draw, to PRESENT_SRC_KHR (or through the
    /// screenshot's copy on the last frame).
    fn record(&self, scene: &Scene, slot: usize, image: usize) -> Result<()> {
        let (device, extent) = (&self.device, self.swapchain.extent);
        let (cmd, set) = (self.frames[slot].cmd, self.frames[slot].descriptor_set);
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let color = subresource_range(vk::ImageAspectFlags::COLOR);
        let swapchain_image = self.swapchain.images[image];
        // The source stage is the one the acquire semaphore's wait blocks (stage 4 says why).
        let to_attachment = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .image(swapchain_image)
            .subresource_range(color)];
        let to_present = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
            .old_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .new_layout(vk::ImageLayout::PRESENT_SRC_KHR)
            .image(swapchain_image)
            .subresource_range(color)];
        let b = scene.background;
        let clear = vk::ClearColorValue {
            float32: [b.x, b.y, b.z, 1.0],
        };
        let color_attachments = [vk::RenderingAttachmentInfo::default()
            .image_view(self.swapchain.views[image])
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { color: clear })];
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(extent))
            .layer_count(1)
            .color_attachments(&color_attachments);
        let [vertices, indices, ..] = &self.buffers;
        let draw = stage1::Draw {
            pipeline: self.pipeline,
            layout: self.pipeline_layout,
            set,
            per_draw: PerDraw::new(scene, extent.width as f32 / extent.height as f32),
            vertices,
            indices,
            index_count: self.index_count,
        };
        // SAFETY: cmd was reset and is recorded by this thread only; every handle recorded
        // stays alive until the slot's fence has signalled.
        unsafe {
            device.begin_command_buffer(cmd, &begin)?;
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_attachment);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            device.cmd_set_viewport(cmd, 0, &[stage1::flipped_viewport(extent)]);
            device.cmd_set_scissor(cmd, 0, &[vk::Rect2D::default().extent(extent)]);
            device.cmd_begin_rendering(cmd, &rendering);
            draw.record(device, cmd);
            device.cmd_end_rendering(cmd);
            if let Some(shot) = &self.screenshot {
                shot.record(device, cmd, swapchain_image);
            } else {
                let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_present);
                device.cmd_pipeline_barrier2(cmd, &dependency);
            }
            device.end_command_buffer(cmd)?;
        }
        Ok(())
    }

    /// The checker's switches after a frame is drawn: the resize halfway through `--frames`,
    /// and, after the last frame, its screenshot.
    pub fn after_frame(
        &mut self,
        switches: &checks::Switches,
        frame: &window::Frame,
    ) -> Result<()> {
        switches.resize_halfway(frame.window, frame.number + 1);
        if !frame.last {
            return Ok(());
        }
        // SAFETY: one thread uses the queue; after it the last frame is done.
        unsafe { self.device.device_wait_idle()? };
        match (self.screenshot.take(), &switches.screenshot) {
            (Some(shot), Some(path)) => shot.save(&self.device, &mut self.allocator, path),
            _ => Ok(()),
        }
    }

    /// Destroys everything, in reverse order of creation, once the device is idle.
    pub fn destroy(mut self) {
        // SAFETY: one thread uses the queue; after it no submission is pending.
        if let Err(error) = unsafe { self.device.device_wait_idle() } {
            eprintln!("vkDeviceWaitIdle failed ({error}); destroying anyway");
        }
        let device = &self.device;
        if let Some(shot) = self.screenshot.take() {
            shot.destroy(device, &mut self.allocator);
        }
        let allocator = &mut self.allocator;
        for frame in self.frames.drain(..) {
            // SAFETY: the device is idle; the buffer came from this allocator.
            unsafe { frame.uniforms.destroy(&mut Gpu { device, allocator }) };
            // SAFETY: the device is idle; the pool frees its command buffer.
            unsafe {
                device.destroy_semaphore(frame.image_available, None);
                device.destroy_fence(frame.in_flight, None);
                device.destroy_command_pool(frame.pool, None);
            }
        }
        // SAFETY: the device is idle; the pool frees the sets.
        unsafe {
            device.destroy_descriptor_pool(self.descriptor_pool, None);
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.pipeline_layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        for buffer in self.buffers {
            // SAFETY: the device is idle; the buffer came from this allocator.
            unsafe { buffer.destroy(&mut Gpu { device, allocator }) };
        }
        self.swapchain.destroy(device, &self.swapchain_loader);
        drop(self.allocator);
        // SAFETY: everything made from the device is destroyed above; the swapchain before
        // the surface, the surface and the messenger before the instance.
        unsafe {
            self.device.destroy_device(None);
            self.surface_loader.destroy_surface(self.surface, None);
            if let Some((loader, messenger)) = self.messenger {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
