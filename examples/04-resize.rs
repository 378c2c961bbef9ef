//! Stage 4 of the course (the reading order is `docs/learn.md`): stage 3's window, now
//! resizable. `cargo run --release --example 04-resize`; Escape or closing the window quits.
//!
//! New against stage 3: the swapchain is rebuilt when the window changes size, and when
//! acquire or present says `VK_ERROR_OUT_OF_DATE_KHR` or `VK_SUBOPTIMAL_KHR` — outcomes, not
//! errors; the new swapchain is created with the old one as `oldSwapchain`; the fence is
//! reset only after a successful acquire; a minimised window (size 0) draws nothing, since a
//! swapchain cannot have a zero extent; and viewport and scissor become *dynamic* state, set
//! in the command buffer, so the pipeline survives a resize.
//!
//! Validation, the messenger and `--frames N` are as in stage 3 (`examples/course/checks.rs`).

use std::error::Error;

use ash::vk::BufferUsageFlags as Usage;
use ash::{ext, khr, vk};
use gpu_allocator::vulkan::Allocator;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use vkphong::uniforms::{PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::{Destroy, Gpu};
use vkphong::vulkan::memory::{subresource_range, Buffer};
use vkphong::{mesh, Scene};
use winit::dpi::PhysicalSize;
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
/// How many frames the CPU may record ahead of the GPU. Two: while the GPU draws one, the
/// CPU records the next; more only adds latency. (A choice, not a rule.)
const MAX_FRAMES_IN_FLIGHT: usize = 2;
/// The light turns this far about the view axis per frame (by frame number, not by clock,
/// so that frame N looks the same on every machine, however fast it draws).
const DEGREES_PER_FRAME: f32 = 3.0;

/// The light's position at frame `frame`: a circle of radius 1.5 about the view axis, 2.5
/// units in front of the scene, so the highlight travels round.
fn light_position(frame: u64) -> glam::Vec3 {
    let angle = (frame as f32 * DEGREES_PER_FRAME).to_radians();
    glam::Vec3::new(1.5 * angle.cos(), 1.5 * angle.sin(), 2.5)
}

fn main() -> std::process::ExitCode {
    checks::exit_code(run())
}

fn run() -> Result<()> {
    let options = checks::Options::from_command_line();
    // Stage 1's triangle, the light moving (see `light_position`).
    let mut scene = Scene::new(mesh::triangle());
    scene.light.position = light_position(0);
    // The window and winit's event loop, which are not Vulkan: `examples/course/window.rs`.
    // New: the window can be resized.
    let title = "examples/04-resize.rs";
    let frames = window::run(title, true, options.frames, |window| {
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
    fn draw(&mut self, frame: window::Frame) -> Result<bool> {
        let size = frame.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(false); // minimised: a swapchain cannot have a zero extent (Vulkan rule)
        }
        // New: the window's size is not the swapchain's any more (checked every frame: inner_size()
        // against the extent): rebuild before drawing. An out-of-date present may have rebuilt it already.
        let extent = self.vulkan.swapchain.extent;
        if (extent.width, extent.height) != (size.width, size.height) {
            self.vulkan
                .recreate_swapchain(size, "the window was resized")?;
        }
        self.scene.light.position = light_position(frame.number);
        // False when the swapchain was out of date: rebuilt; the next call draws this frame.
        self.vulkan.draw_frame(&self.scene, size)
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
    physical_device: vk::PhysicalDevice,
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
    index_count: u32,
    descriptor_pool: vk::DescriptorPool,
    frames: Vec<FrameSlot>,
    /// Which of `frames` the next frame uses: 0, 1, 0, 1, …
    current: usize,
}

/// What one frame in flight owns: reused only after its fence says the GPU is done with it.
struct FrameSlot {
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    /// Signalled when this slot's last submission has finished (the CPU waits on it).
    in_flight: vk::Fence,
    /// Signalled by vkAcquireNextImageKHR when the acquired image may be written.
    image_available: vk::Semaphore,
    /// PhongUniforms: the light moves, so each slot has its own copy.
    uniforms: Buffer,
    descriptor_set: vk::DescriptorSet,
}

/// The swapchain, its images (owned by it) and a view of each (owned by us).
struct Swapchain {
    handle: vk::SwapchainKHR,
    format: vk::Format,
    extent: vk::Extent2D,
    images: Vec<vk::Image>,
    views: Vec<vk::ImageView>,
    /// Signalled when a frame's commands are done; the present of that image waits on it.
    /// One per swapchain *image*, not per frame in flight (see `create_swapchain`).
    render_finished: Vec<vk::Semaphore>,
}

impl Vulkan {
    fn new(window: &Window, scene: &Scene) -> Result<Self> {
        let display = window.display_handle()?.as_raw();
        // SAFETY: loading libvulkan.so.1 runs the loader's initialisers, nothing of ours.
        let entry = unsafe { ash::Entry::load()? };
        // The instance gets VK_KHR_surface and the platform's surface extension
        // (VK_KHR_xlib_surface, VK_KHR_wayland_surface, …), which ash-window names.
        let extensions = ash_window::enumerate_required_extensions(display)?.to_vec();
        let (instance, messenger) = stage1::create_instance(&entry, c"04-resize", extensions)?;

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
        let (size, old) = (window.inner_size(), vk::SwapchainKHR::null());
        let swapchain = create_swapchain(&device, &swapchain_loader, surface_info, size, old)?;

        // ## Layouts, pipeline, buffers and descriptor set, as in stage 1 -------------------
        let (set_layout, pipeline_layout) = stage1::create_layouts(&device)?;
        let shape = stage1::PipelineShape {
            color_format: swapchain.format,
            // New: viewport and scissor are dynamic state, set in `record`.
            viewport: None,
            depth: None,
            cull: vk::CullModeFlags::NONE,
        };
        let pipeline = stage1::create_pipeline(&device, pipeline_layout, &shape)?;
        let buffers = stage1::mesh_buffers(&device, &mut allocator, scene)?;
        let (mut uniforms, phong) = (Vec::new(), PhongUniforms::new(scene));
        for _ in 0..MAX_FRAMES_IN_FLIGHT {
            let bytes = bytemuck::bytes_of(&phong);
            let usage = Usage::UNIFORM_BUFFER;
            let buffer =
                stage1::host_buffer(&device, &mut allocator, "PhongUniforms", bytes, usage);
            uniforms.push(buffer?);
        }
        let phong: Vec<&Buffer> = uniforms.iter().collect();
        let (descriptor_pool, sets) =
            stage1::create_descriptor_sets(&device, set_layout, &phong, &buffers[2])?;

        // ## Frames in flight: what each slot owns ------------------------------------------
        let mut frames = Vec::new();
        for (uniforms, descriptor_set) in uniforms.into_iter().zip(sets) {
            frames.push(create_frame(&device, family, uniforms, descriptor_set)?);
        }
        println!(
            "swapchain: {}×{}, {} images, {:?}, FIFO; {MAX_FRAMES_IN_FLIGHT} frames in flight",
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
    size: PhysicalSize<u32>,
    old: vk::SwapchainKHR,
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
        .clipped(true)
        // New: the swapchain being replaced (null the first time). Its images may still be
        // queued for presentation while the new one is made.
        .old_swapchain(old);
    // https://registry.khronos.org/vulkan/specs/latest/man/html/vkCreateSwapchainKHR.html
    // SAFETY: the surface is alive and used by no swapchain but `old`, which is named in
    // the create-info as the Vulkan rule requires; the create-info points at locals.
    let handle = unsafe { loader.create_swapchain(&info, None)? };
    // SAFETY: the swapchain was just created from this device.
    let images = unsafe { loader.get_swapchain_images(handle)? };
    let (mut views, mut render_finished) = (Vec::new(), Vec::new());
    for &image in &images {
        let info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format.format)
            .subresource_range(subresource_range(vk::ImageAspectFlags::COLOR));
        // SAFETY: the image belongs to the swapchain just created; the format is its format.
        views.push(unsafe { device.create_image_view(&info, None)? });
        // Why a semaphore per *image*. vkQueuePresentKHR waits on it, and nothing tells
        // the application when that wait is over. Only when the same image is acquired again
        // is the presentation engine done with it, so only then may its semaphore be
        // signalled again (Vulkan rule: no signal while a wait is pending). One per frame in
        // flight would be re-signalled while a present may still wait on it: the slot's fence
        // covers the submission, not the present.
        // SAFETY: a default create-info; the device is alive.
        render_finished.push(unsafe { device.create_semaphore(&Default::default(), None)? });
    }
    Ok(Swapchain {
        handle,
        format: format.format,
        extent,
        images,
        views,
        render_finished,
    })
}

impl Swapchain {
    /// Destroys the views, the semaphores and the swapchain (which owns the images). The
    /// caller waited for the device to be idle, so no submission uses them. For the
    /// semaphores the last presents waited on that is universal practice, not a guarantee: a
    /// present is not a submission, and without VK_EXT_swapchain_maintenance1 nothing
    /// reports when its wait is over.
    fn destroy(self, device: &ash::Device, loader: &khr::swapchain::Device) {
        // SAFETY: as above; every image acquired from it was presented.
        unsafe {
            for semaphore in self.render_finished {
                device.destroy_semaphore(semaphore, None);
            }
            for view in self.views {
                device.destroy_image_view(view, None);
            }
            loader.destroy_swapchain(self.handle, None);
        }
    }
}

// ## Frames in flight: command buffer, fence, acquire semaphore ------------------------------

fn create_frame(
    device: &ash::Device,
    family: u32,
    uniforms: Buffer,
    descriptor_set: vk::DescriptorSet,
) -> Result<FrameSlot> {
    // TRANSIENT: re-recorded every time it comes round; a hint, not a rule.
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
    // Created *signalled*, so that the first wait on this slot returns at once.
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

// ## One frame: wait, acquire, record, submit, present; a rebuild when out of date ----------

impl Vulkan {
    /// Draws one frame. Returns false when the swapchain was out of date (it has been
    /// rebuilt; nothing was drawn).
    fn draw_frame(&mut self, scene: &Scene, size: PhysicalSize<u32>) -> Result<bool> {
        let slot = self.current;
        let frame = &self.frames[slot];
        // https://registry.khronos.org/vulkan/specs/latest/man/html/vkWaitForFences.html
        // 1. Wait until this slot's previous submission (two frames ago) has finished: then
        //    its command buffer, its uniform buffer and its acquire semaphore are free.
        // SAFETY: the fence belongs to this device; only this thread uses it.
        let fences = [frame.in_flight];
        unsafe { self.device.wait_for_fences(&fences, true, GPU_TIMEOUT_NS)? };

        // https://registry.khronos.org/vulkan/specs/latest/man/html/vkAcquireNextImageKHR.html
        // 2. Acquire: which swapchain image to draw into. The call may return before the
        //    image is free; `image_available` is signalled when it is.
        // SAFETY: the semaphore has no pending signal (its last wait was in the submission
        //    the fence just covered); the swapchain is alive.
        let acquired = unsafe {
            self.swapchain_loader.acquire_next_image(
                self.swapchain.handle,
                GPU_TIMEOUT_NS,
                frame.image_available,
                vk::Fence::null(),
            )
        };
        let (image_index, suboptimal) = match acquired {
            Ok(result) => result,
            // New: out of date, the window changed and this swapchain can no longer present.
            // Not an error. The fence was *not* reset yet, so the next wait on it returns.
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.recreate_swapchain(size, "acquire: out of date")?;
                return Ok(false);
            }
            Err(error) => return Err(error.into()),
        };
        let image = image_index as usize;

        // 3. Only now reset the fence, then record: resetting it and then returning above
        //    would leave nothing to ever signal it, and the next wait on this slot would hang.
        // SAFETY: the fence wait means no pending submission uses the fence, the pool's
        //    command buffer or the uniform buffer.
        unsafe {
            self.device.reset_fences(&[frame.in_flight])?;
            (self.device).reset_command_pool(frame.pool, vk::CommandPoolResetFlags::empty())?;
        }
        let uniforms = PhongUniforms::new(scene);
        self.frames[slot]
            .uniforms
            .write(bytemuck::bytes_of(&uniforms))?;
        self.record(scene, slot, image)?;

        // 4. Submit, waiting for `image_available` before writing colour, signalling the
        //    image's `render_finished` for the present and the slot's fence for the CPU.
        let frame = &self.frames[slot];
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(frame.image_available)
            // Only the colour writes need the image: vertex work may start before it is
            // free. The first barrier in `record` waits at this same stage.
            .stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.swapchain.render_finished[image])
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(frame.cmd)];
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&buffers)
            .signal_semaphore_infos(&signals);
        // SAFETY: cmd is fully recorded; the fence was reset; `image_available` has the
        //    acquire's signal pending; `render_finished[image]` is free because its image was
        //    acquired again. One thread uses the queue.
        unsafe { (self.device).queue_submit2(self.queue, &[submit], frame.in_flight)? };

        // https://registry.khronos.org/vulkan/specs/latest/man/html/vkQueuePresentKHR.html
        // 5. Present: the presentation engine waits on `render_finished[image]`.
        let waits = [self.swapchain.render_finished[image]];
        let swapchains = [self.swapchain.handle];
        let indices = [image_index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&waits)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and the submission above signals the semaphore.
        let presented = match unsafe { self.swapchain_loader.queue_present(self.queue, &info) } {
            Ok(suboptimal) => !suboptimal,
            // New: out of date or suboptimal is an outcome, not an error: rebuild after it.
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => false,
            Err(error) => return Err(error.into()),
        };
        self.current = (self.current + 1) % MAX_FRAMES_IN_FLIGHT;
        if suboptimal || !presented {
            self.recreate_swapchain(size, "the swapchain is suboptimal or out of date")?;
        }
        Ok(true)
    }

    /// New: a fresh swapchain for the window's current size.
    fn recreate_swapchain(&mut self, size: PhysicalSize<u32>, why: &str) -> Result<()> {
        // The old swapchain's views may still be read by frames in flight: waiting for the
        // device covers every submission (Vulkan rule: nothing in use may be destroyed). For
        // the render-finished semaphores a present waited on it is common practice, not a
        // guarantee: a present is not a submission (docs/tour.md, 7.4).
        // SAFETY: one thread uses the queue, so nothing else submits meanwhile (Vulkan rule:
        // vkDeviceWaitIdle needs every queue externally synchronised).
        unsafe { self.device.device_wait_idle()? };
        let surface_info = (&self.surface_loader, self.surface, self.physical_device);
        let (loader, old) = (&self.swapchain_loader, self.swapchain.handle);
        let new = create_swapchain(&self.device, loader, surface_info, size, old)?;
        std::mem::replace(&mut self.swapchain, new).destroy(&self.device, loader);
        let extent = self.swapchain.extent;
        let (width, height) = (extent.width, extent.height);
        println!("swapchain recreated: {width}×{height} ({why})");
        Ok(())
    }

    fn record(&self, scene: &Scene, slot: usize, image: usize) -> Result<()> {
        let (device, extent) = (&self.device, self.swapchain.extent);
        let (cmd, set) = (self.frames[slot].cmd, self.frames[slot].descriptor_set);
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let color = subresource_range(vk::ImageAspectFlags::COLOR);
        // UNDEFINED → COLOR_ATTACHMENT_OPTIMAL: we clear, so the old contents may go. The
        // source stage is the one the acquire semaphore's wait blocks (see step 4), which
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
            // New: the dynamic state, set for this frame's size.
            device.cmd_set_viewport(cmd, 0, &[stage1::flipped_viewport(extent)]);
            device.cmd_set_scissor(cmd, 0, &[vk::Rect2D::default().extent(extent)]);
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
        for frame in self.frames.drain(..) {
            let allocator = &mut self.allocator;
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
        let allocator = &mut self.allocator;
        for buffer in self.buffers {
            // SAFETY: the device is idle; the buffer came from this allocator.
            unsafe { buffer.destroy(&mut Gpu { device, allocator }) };
        }
        self.swapchain.destroy(device, &self.swapchain_loader);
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
