//! What stage 4 (`examples/04-resize.rs`) built inline, as the functions stage 5
//! (`examples/05-depth-and-phong.rs`) calls, so that stage 5's own file holds what it adds:
//! the swapchain, its image views and per-image render-finished semaphores
//! ([`create_swapchain`]), their destruction, and the rebuild when the window changes size
//! ([`Swapchain::recreate`], stage 4's `recreate_swapchain` as a method of [`Swapchain`]).
//! Read stage 4 (and stage 3 for the semaphores) for why each is so; the code is stage 4's.
//! Stage 4 keeps its own copy, since the rebuild is what it teaches. Included with
//! `#[path = "course/swapchain.rs"] mod swapchain;`.

use std::error::Error;

use ash::{khr, vk};
use vkphong::vulkan::memory::subresource_range;
use winit::dpi::PhysicalSize;

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// The swapchain, its images (owned by it) and a view of each (owned by us).
pub struct Swapchain {
    pub handle: vk::SwapchainKHR,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub images: Vec<vk::Image>,
    /// What the images are made for; a rebuild asks for the same.
    pub usage: vk::ImageUsageFlags,
    pub views: Vec<vk::ImageView>,
    /// Signalled when a frame's commands are done; the present of that image waits on it.
    /// One per swapchain *image*, not per frame in flight (see `create_swapchain`).
    pub render_finished: Vec<vk::Semaphore>,
}

/// The surface's loader, the surface and the physical device it is queried for.
pub type SurfaceInfo<'a> = (
    &'a khr::surface::Instance,
    vk::SurfaceKHR,
    vk::PhysicalDevice,
);

/// Stage 4's `create_swapchain`, for images made for `usage` (stage 5 only draws into them:
/// `COLOR_ATTACHMENT`); `old` is the swapchain being replaced, null the first time.
pub fn create_swapchain(
    device: &ash::Device,
    loader: &khr::swapchain::Device,
    (surface_loader, surface, physical_device): SurfaceInfo,
    size: PhysicalSize<u32>,
    usage: vk::ImageUsageFlags,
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
    // Vulkan rule: the usage must be one the surface supports. COLOR_ATTACHMENT always is
    // (supportedUsageFlags includes it on every surface); anything more is looked up.
    if !caps.supported_usage_flags.contains(usage) {
        return Err(format!("the surface's images cannot be {usage:?}").into());
    }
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
        // The swapchain being replaced (null the first time). Its images may still be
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
        usage,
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
    pub fn destroy(self, device: &ash::Device, loader: &khr::swapchain::Device) {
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

    /// Stage 4's `recreate_swapchain`: a fresh swapchain for the window's current size, made
    /// with this one as `oldSwapchain`, which is then destroyed. Waits for the device to be
    /// idle first, so whatever else the caller rebuilds with it is free too.
    pub fn recreate(
        &mut self,
        device: &ash::Device,
        loader: &khr::swapchain::Device,
        surface_info: SurfaceInfo,
        size: PhysicalSize<u32>,
        why: &str,
    ) -> Result<()> {
        // The old swapchain's views may still be read by frames in flight: waiting for the
        // device covers every submission (Vulkan rule: nothing in use may be destroyed). For
        // the render-finished semaphores a present waited on it is common practice, not a
        // guarantee: a present is not a submission (docs/tour.md, 7.4).
        // SAFETY: one thread uses the queue, so nothing else submits meanwhile (Vulkan rule:
        // vkDeviceWaitIdle needs every queue externally synchronised).
        unsafe { device.device_wait_idle()? };
        let new = create_swapchain(device, loader, surface_info, size, self.usage, self.handle)?;
        std::mem::replace(self, new).destroy(device, loader);
        let (width, height) = (self.extent.width, self.extent.height);
        println!("swapchain recreated: {width}×{height} ({why})");
        Ok(())
    }
}
