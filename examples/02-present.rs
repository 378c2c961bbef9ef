//! Stage 2 of the course (the reading order is `docs/learn.md`): the triangle of
//! `examples/01-triangle.rs`, now shown in a window. `cargo run --release --example
//! 02-present`; Escape or closing the window quits.
//!
//! New against stage 1, in the order this file creates it: the instance extensions a window
//! needs, a *surface* (the window as Vulkan sees it), a queue family that can present to it,
//! the swapchain extension, the *swapchain* (images the presentation engine lends us) with a
//! view per image, and each frame: acquire an image, draw into it, present it. Two
//! *semaphores* order those three on the GPU (acquire → draw → present), and the CPU waits for
//! the queue to go idle after each frame, so one command buffer and one semaphore pair serve
//! every frame. Stage 3 lets the CPU run ahead instead.
//!
//! The window cannot be resized here (stage 4 rebuilds the swapchain when it can). What stage
//! 1 built inline is called from `examples/course/stage1.rs`; the window and winit's event
//! loop, which are not Vulkan, are in `examples/course/window.rs`. The validation layer runs
//! with synchronization validation, and a messenger counts its errors: the program exits
//! non-zero if there was one (`examples/course/checks.rs`, which also reads `--frames N`: stop
//! after N frames).

use std::error::Error;

use ash::vk::BufferUsageFlags as Usage;
use ash::{ext, khr, vk};
use gpu_allocator::vulkan::Allocator;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use vkphong::uniforms::{PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::{Destroy, Gpu};
use vkphong::vulkan::memory::{subresource_range, Buffer};
use vkphong::{mesh, Scene};
use winit::window::Window;

#[path = "course/checks.rs"]
mod checks;
#[path = "course/stage1.rs"]
mod stage1;
#[path = "course/window.rs"]
mod window;

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// How long to wait for the GPU and for an image. A wait that runs out returns `VK_TIMEOUT`,
/// a success code of the API; ash returns it as an `Err`, so a hung driver ends the
/// program with it instead of hanging it.
const GPU_TIMEOUT_NS: u64 = 60_000_000_000;

fn main() -> std::process::ExitCode {
    checks::exit_code(run())
}

fn run() -> Result<()> {
    let options = checks::Options::from_command_line();
    // Stage 1's scene: the triangle facing the camera, its highlight inside it.
    let mut scene = Scene::new(mesh::triangle());
    scene.light.position = glam::Vec3::new(0.5, 1.0, 2.0);
    // The window and winit's event loop, which are not Vulkan: `examples/course/window.rs`.
    // The window cannot be resized yet (stage 4).
    let title = "examples/02-present.rs";
    let frames = window::run(title, false, options.frames, |window| {
        let vulkan = Vulkan::new(window, &scene)?;
        Ok(Course { scene, vulkan })
    })?;
    checks::finish(frames)
}

/// What is drawn, and the Vulkan objects that draw it.
struct Course {
    scene: Scene,
    vulkan: Vulkan,
}

impl window::Stage for Course {
    fn draw(&mut self, _frame: window::Frame) -> Result<bool> {
        self.vulkan.draw_frame(&self.scene)?;
        Ok(true)
    }

    fn close(self) {
        self.vulkan.destroy();
    }
}

// ## The Vulkan objects, created in `Vulkan::new` in this order -----------------------------

struct Vulkan {
    _entry: ash::Entry,
    instance: ash::Instance,
    messenger: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    surface_loader: khr::surface::Instance,
    surface: vk::SurfaceKHR,
    device: ash::Device,
    queue: vk::Queue,
    swapchain_loader: khr::swapchain::Device,
    allocator: Allocator,
    swapchain: Swapchain,
    set_layout: vk::DescriptorSetLayout,
    pipeline_layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    /// vertices, indices, NormalTransform: the same for every frame.
    buffers: [Buffer; 3],
    /// PhongUniforms, written once.
    uniforms: Buffer,
    index_count: u32,
    descriptor_pool: vk::DescriptorPool,
    descriptor_set: vk::DescriptorSet,
    command_pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    /// Signalled by vkAcquireNextImageKHR when the acquired image may be written.
    image_available: vk::Semaphore,
    /// Signalled when the frame's commands are done; vkQueuePresentKHR waits on it.
    render_finished: vk::Semaphore,
}

/// The swapchain, its images (owned by it) and a view of each (owned by us).
struct Swapchain {
    handle: vk::SwapchainKHR,
    format: vk::Format,
    extent: vk::Extent2D,
    images: Vec<vk::Image>,
    views: Vec<vk::ImageView>,
}

impl Vulkan {
    fn new(window: &Window, scene: &Scene) -> Result<Self> {
        let display = window.display_handle()?.as_raw();
        // SAFETY: loading libvulkan.so.1 runs the loader's initialisers, nothing of ours.
        let entry = unsafe { ash::Entry::load()? };
        // New: the instance gets VK_KHR_surface and the platform's surface extension
        // (VK_KHR_xlib_surface, VK_KHR_wayland_surface, …), which ash-window names.
        let extensions = ash_window::enumerate_required_extensions(display)?.to_vec();
        let (instance, messenger) = stage1::create_instance(&entry, c"02-present", extensions)?;

        // ## Surface: the window as Vulkan sees it ----------------------------------------
        // https://registry.khronos.org/vulkan/specs/latest/man/html/vkCreateXlibSurfaceKHR.html
        // An instance-level object, made before any device: the device is then chosen for
        // being able to present to it. ash-window picks the platform's call
        // (vkCreateXlibSurfaceKHR, vkCreateWaylandSurfaceKHR, …).
        let surface_loader = khr::surface::Instance::new(&entry, &instance);
        let window_handle = window.window_handle()?.as_raw();
        // SAFETY: the handles belong to `window`, which `run` keeps alive until after
        // `destroy`; the instance has the extensions ash-window asked for.
        let surface =
            unsafe { ash_window::create_surface(&entry, &instance, display, window_handle, None)? };

        // ## Device: a queue family that draws *and* presents to this surface ---------------
        // Presenting is a queue capability of its own: a family may draw and not present.
        let presents = |device, family| {
            // SAFETY: device, family index and surface all belong to this instance.
            let supported = unsafe {
                surface_loader.get_physical_device_surface_support(device, family, surface)
            };
            Ok(supported?)
        };
        let (physical_device, family) = stage1::pick_physical_device(&instance, presents)?;
        // The swapchain is a device extension: presentation is not core Vulkan.
        let extensions = [khr::swapchain::NAME.as_ptr()];
        let (device, queue) =
            stage1::create_device(&instance, physical_device, family, &extensions)?;
        let swapchain_loader = khr::swapchain::Device::new(&instance, &device);
        let mut allocator = stage1::create_allocator(&instance, &device, physical_device)?;
        let surface_info = (&surface_loader, surface, physical_device);
        let swapchain = create_swapchain(&device, &swapchain_loader, surface_info, window)?;

        // ## Layouts, pipeline, buffers and descriptor set, as in stage 1 -------------------
        let (set_layout, pipeline_layout) = stage1::create_layouts(&device)?;
        let shape = stage1::PipelineShape {
            color_format: swapchain.format,
            // The window cannot be resized, so the viewport can be baked in.
            viewport: Some(swapchain.extent),
            depth: None,
            cull: vk::CullModeFlags::NONE,
        };
        let pipeline = stage1::create_pipeline(&device, pipeline_layout, &shape)?;
        let buffers = stage1::mesh_buffers(&device, &mut allocator, scene)?;
        let phong = PhongUniforms::new(scene);
        let bytes = bytemuck::bytes_of(&phong);
        let usage = Usage::UNIFORM_BUFFER;
        let uniforms = stage1::host_buffer(&device, &mut allocator, "PhongUniforms", bytes, usage)?;
        let (descriptor_pool, sets) =
            stage1::create_descriptor_sets(&device, set_layout, &[&uniforms], &buffers[2])?;

        // ## One command buffer and one semaphore pair, reused every frame ------------------
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(family);
        // SAFETY: the queue family exists on this device.
        let command_pool = unsafe { device.create_command_pool(&info, None)? };
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool was just created and is used by this thread only.
        let cmd = unsafe { device.allocate_command_buffers(&info)? }[0];
        let info = vk::SemaphoreCreateInfo::default();
        // SAFETY: default create-infos; the device is alive.
        let (image_available, render_finished) = unsafe {
            (
                device.create_semaphore(&info, None)?,
                device.create_semaphore(&info, None)?,
            )
        };
        println!(
            "swapchain: {}×{}, {} images, {:?}, FIFO",
            swapchain.extent.width,
            swapchain.extent.height,
            swapchain.images.len(),
            swapchain.format
        );
        Ok(Self {
            _entry: entry,
            instance,
            messenger,
            surface_loader,
            surface,
            device,
            queue,
            swapchain_loader,
            allocator,
            swapchain,
            set_layout,
            pipeline_layout,
            pipeline,
            buffers,
            uniforms,
            index_count: scene.mesh.indices.len() as u32,
            descriptor_pool,
            descriptor_set: sets[0],
            command_pool,
            cmd,
            image_available,
            render_finished,
        })
    }
}

// ## The swapchain: images the presentation engine lends us ---------------------------------

/// The surface's loader, the surface and the physical device it is queried for.
type SurfaceInfo<'a> = (
    &'a khr::surface::Instance,
    vk::SurfaceKHR,
    vk::PhysicalDevice,
);

fn create_swapchain(
    device: &ash::Device,
    loader: &khr::swapchain::Device,
    (surface_loader, surface, physical_device): SurfaceInfo,
    window: &Window,
) -> Result<Swapchain> {
    // SAFETY: the surface and the physical device belong to the same instance.
    let (caps, formats) = unsafe {
        (
            surface_loader.get_physical_device_surface_capabilities(physical_device, surface)?,
            surface_loader.get_physical_device_surface_formats(physical_device, surface)?,
        )
    };
    // 8-bit UNORM: the shader's output stored as round(255·x), as in stage 1, so the
    // window shows what the oracle computes (an _SRGB format would encode it: a choice).
    let wanted = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];
    let format = (wanted.iter())
        .find_map(|w| formats.iter().find(|f| f.format == *w))
        .copied()
        .ok_or_else(|| format!("the surface offers no 8-bit UNORM format: {formats:?}"))?;
    // Vulkan rule: the extent lies in [minImageExtent, maxImageExtent]; currentExtent is the
    // window's size, or 0xFFFFFFFF when the window takes its size from the swapchain.
    let size = window.inner_size();
    let (min, max) = (caps.min_image_extent, caps.max_image_extent);
    let extent = if caps.current_extent.width != u32::MAX {
        caps.current_extent
    } else {
        vk::Extent2D {
            width: size.width.clamp(min.width, max.width),
            height: size.height.clamp(min.height, max.height),
        }
    };
    // One more than the minimum, so that acquiring need not wait for the presentation engine
    // to give one back (maxImageCount 0 means "no limit").
    let mut image_count = caps.min_image_count + 1;
    if caps.max_image_count > 0 {
        image_count = image_count.min(caps.max_image_count);
    }
    // The images are only drawn into: COLOR_ATTACHMENT, a usage every surface supports
    // (Vulkan rule: supportedUsageFlags always includes it), so there is nothing to check.
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
    // Opaque if the surface allows it, else whatever it supports (at least one bit is set:
    // Vulkan rule).
    let alpha = caps.supported_composite_alpha;
    let composite_alpha = if alpha.contains(vk::CompositeAlphaFlagsKHR::OPAQUE) {
        vk::CompositeAlphaFlagsKHR::OPAQUE
    } else {
        vk::CompositeAlphaFlagsKHR::from_raw(alpha.as_raw() & alpha.as_raw().wrapping_neg())
    };
    let info = vk::SwapchainCreateInfoKHR::default()
        .surface(surface)
        .min_image_count(image_count)
        .image_format(format.format)
        .image_color_space(format.color_space)
        .image_extent(extent)
        .image_array_layers(1)
        .image_usage(usage)
        // One queue family draws and presents: no ownership transfers.
        .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
        .pre_transform(caps.current_transform)
        .composite_alpha(composite_alpha)
        // FIFO waits for the vertical blank. A choice resting on a rule: it is the one mode
        // every implementation must support, so it needs no query.
        .present_mode(vk::PresentModeKHR::FIFO)
        // Pixels hidden by other windows need not be drawn.
        .clipped(true);
    // https://registry.khronos.org/vulkan/specs/latest/man/html/vkCreateSwapchainKHR.html
    // SAFETY: the surface is alive and used by no other swapchain; the create-info points at
    // locals.
    let handle = unsafe { loader.create_swapchain(&info, None)? };
    // SAFETY: the swapchain was just created from this device.
    let images = unsafe { loader.get_swapchain_images(handle)? };
    let mut views = Vec::new();
    for &image in &images {
        let info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format.format)
            .subresource_range(subresource_range(vk::ImageAspectFlags::COLOR));
        // SAFETY: the image belongs to the swapchain just created; the format is its format.
        views.push(unsafe { device.create_image_view(&info, None)? });
    }
    Ok(Swapchain {
        handle,
        format: format.format,
        extent,
        images,
        views,
    })
}

// ## One frame: acquire, record, submit, present, wait -----------------------------------------

impl Vulkan {
    fn draw_frame(&mut self, scene: &Scene) -> Result<()> {
        // https://registry.khronos.org/vulkan/specs/latest/man/html/vkAcquireNextImageKHR.html
        // 1. Acquire: which swapchain image to draw into. The call may return before the
        //    image is free; `image_available` is signalled when it is.
        // SAFETY: the semaphore has no pending signal (the last frame's submission, which
        //    waited on it, is over: see step 5); the swapchain is alive.
        let (image_index, _suboptimal) = unsafe {
            self.swapchain_loader.acquire_next_image(
                self.swapchain.handle,
                GPU_TIMEOUT_NS,
                self.image_available,
                vk::Fence::null(),
            )
        }
        .map_err(|e| format!("vkAcquireNextImageKHR: {e} (stage 4 rebuilds the swapchain)"))?;
        let image = image_index as usize;

        // 2. Record into the one command buffer (the queue is idle: see step 5).
        // SAFETY: no submission uses the pool's command buffer any more.
        unsafe {
            (self.device)
                .reset_command_pool(self.command_pool, vk::CommandPoolResetFlags::empty())?
        };
        self.record(scene, image)?;

        // 3. Submit, waiting for `image_available` before writing colour, signalling
        //    `render_finished` when everything is done.
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.image_available)
            // Only the colour writes need the image: vertex work may start before it is
            // free. The first barrier in `record` waits at this same stage.
            .stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.render_finished)
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&buffers)
            .signal_semaphore_infos(&signals);
        // SAFETY: cmd is fully recorded; the acquire's signal of `image_available` is
        //    pending; one thread uses the queue (Vulkan rule: externally synchronised).
        unsafe { (self.device).queue_submit2(self.queue, &[submit], vk::Fence::null())? };

        // https://registry.khronos.org/vulkan/specs/latest/man/html/vkQueuePresentKHR.html
        // 4. Present: the presentation engine waits on `render_finished`, then shows it.
        let waits = [self.render_finished];
        let swapchains = [self.swapchain.handle];
        let indices = [image_index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and the submission above signals the semaphore.
        unsafe { self.swapchain_loader.queue_present(self.queue, &info) }
            .map_err(|e| format!("vkQueuePresentKHR: {e} (stage 4 rebuilds the swapchain)"))?;

        // 5. Wait until the queue is idle: then the command buffer and `image_available` are
        //    free for the next frame. For `render_finished` this is the simple practice, not
        //    a guarantee: a present is not a submission, and nothing reports when its wait
        //    on the semaphore is over. Stage 3 gives each image its own.
        // SAFETY: one thread uses the queue.
        unsafe { self.device.queue_wait_idle(self.queue)? };
        Ok(())
    }

    fn record(&self, scene: &Scene, image: usize) -> Result<()> {
        let (device, cmd, extent) = (&self.device, self.cmd, self.swapchain.extent);
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let color = subresource_range(vk::ImageAspectFlags::COLOR);
        // UNDEFINED → COLOR_ATTACHMENT_OPTIMAL: we clear, so the old contents may go. The
        // source stage is the one the acquire semaphore's wait blocks (see step 3), which
        // chains this layout transition after the acquire: it cannot touch the image while
        // the presentation engine still reads it. No source access: the semaphore made the
        // earlier writes available.
        let to_attachment = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .image(self.swapchain.images[image])
            .subresource_range(color)];
        // COLOR_ATTACHMENT_OPTIMAL → PRESENT_SRC_KHR after the draw. Presentation is not a
        // pipeline stage: the render-finished semaphore makes the writes visible to it, so
        // the second scope is empty.
        let to_present = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
            .old_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .new_layout(vk::ImageLayout::PRESENT_SRC_KHR)
            .image(self.swapchain.images[image])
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
            set: self.descriptor_set,
            per_draw: PerDraw::new(scene, extent.width as f32 / extent.height as f32),
            vertices,
            indices,
            index_count: self.index_count,
        };
        // SAFETY: cmd was reset and is recorded by this thread only; every handle recorded
        // stays alive until the queue is idle again.
        unsafe {
            device.begin_command_buffer(cmd, &begin)?;
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_attachment);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            device.cmd_begin_rendering(cmd, &rendering);
            draw.record(device, cmd);
            device.cmd_end_rendering(cmd);
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_present);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            device.end_command_buffer(cmd)?;
        }
        Ok(())
    }
}

// ## Clean up, in reverse order of creation -------------------------------------------------

impl Vulkan {
    fn destroy(mut self) {
        // SAFETY: one thread uses the queue; after it no submission is pending.
        if let Err(error) = unsafe { self.device.device_wait_idle() } {
            eprintln!("vkDeviceWaitIdle failed ({error}); destroying anyway");
        }
        let device = &self.device;
        // SAFETY: the device is idle; the pools free their command buffer and set. The
        // semaphore the last present waited on: practice, not a guarantee (see step 5).
        unsafe {
            device.destroy_semaphore(self.render_finished, None);
            device.destroy_semaphore(self.image_available, None);
            device.destroy_command_pool(self.command_pool, None);
            device.destroy_descriptor_pool(self.descriptor_pool, None);
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.pipeline_layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        let allocator = &mut self.allocator;
        // SAFETY: the device is idle; the buffers came from this allocator.
        unsafe {
            for buffer in [self.uniforms].into_iter().chain(self.buffers) {
                buffer.destroy(&mut Gpu { device, allocator });
            }
        }
        // SAFETY: the device is idle and every acquired image was presented.
        unsafe {
            for view in self.swapchain.views {
                device.destroy_image_view(view, None);
            }
            self.swapchain_loader
                .destroy_swapchain(self.swapchain.handle, None);
        }
        // The allocator returns its VkDeviceMemory blocks: before the device goes.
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
