//! The swapchain: the images a window shows, and the choices made when creating it.
//!
//! Owns: `VkSwapchainKHR`; one `VkImageView` per swapchain image (the images themselves belong
//! to the swapchain and go with it); one *render-finished* `VkSemaphore` per swapchain image;
//! and the depth [`Image`] of the same size. Destroyed through [`Destroy`], once the device is
//! idle: semaphores, views, depth image, then the swapchain. On a resize a new
//! swapchain is created with the old one as `oldSwapchain`, and the old one is destroyed
//! right after.
//!
//! Why the render-finished semaphore is per *image* and not per frame in flight: presentation
//! waits on it, and nothing tells us when that wait is over. Only when the same image comes
//! back from [`vkAcquireNextImageKHR`] do we know the presentation engine is done with it, so
//! only then may its semaphore be signalled again. (Keeping one per frame in flight is the
//! well-known tutorial bug that the validation layer reports as semaphore reuse.)
//!
//! `VK_ERROR_OUT_OF_DATE_KHR` and `VK_SUBOPTIMAL_KHR` are outcomes, not errors: [`Acquired`]
//! and [`Presented`] report them and the caller rebuilds.
//!
//! The choices (format, present mode, extent, image count, usage) are named functions in
//! [`choose`], unit-tested without a surface.
//!
//! [`vkAcquireNextImageKHR`]: https://registry.khronos.org/vulkan/specs/1.3-extensions/man/html/vkAcquireNextImageKHR.html

use ash::{khr, vk};

use crate::error::{Error, Result, VkContext};
use crate::vulkan::context::Context;
use crate::vulkan::draw::DrawTarget;
use crate::vulkan::faults::{self, SurfaceCall};
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};
use crate::vulkan::memory::{subresource_range, Image};
use crate::vulkan::pipeline::DEPTH_FORMAT;

pub mod choose;

pub use choose::{
    choose_composite_alpha, choose_extent, choose_image_count, choose_present_mode,
    choose_surface_format, choose_usage, PresentMode, SwapchainConfig, PREFERRED_FORMATS,
};

/// What [`Swapchain::acquire`] got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Acquired {
    /// Image `index` is ours; `suboptimal` means it still works but a rebuild would fit better.
    Image {
        /// Which swapchain image (they come back in any order).
        index: u32,
        /// `VK_SUBOPTIMAL_KHR`: draw and present this one, then rebuild.
        suboptimal: bool,
    },
    /// `VK_ERROR_OUT_OF_DATE_KHR`: no image; the semaphore was not signalled; rebuild first.
    OutOfDate,
}

/// What [`Swapchain::present`] reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presented {
    /// Queued for display.
    Fine,
    /// Queued (or not, if out of date), but the swapchain no longer matches the surface.
    Stale,
}

/// A swapchain, views of its images, their render-finished semaphores, and a depth image.
pub struct Swapchain {
    /// The device-level functions of `VK_KHR_swapchain`, loaded once for the first
    /// swapchain and handed on to each one that replaces it.
    pub loader: khr::swapchain::Device,
    /// The `VkSwapchainKHR`.
    pub swapchain: vk::SwapchainKHR,
    /// Its images, in the order `vkGetSwapchainImagesKHR` lists them.
    pub images: Vec<vk::Image>,
    /// A view of each image.
    pub views: Vec<vk::ImageView>,
    /// Signalled by the submission that draws image `i`, waited on by its presentation.
    pub render_finished: Vec<vk::Semaphore>,
    /// The depth attachment, shared by every image (see `draw::record_draw`'s barrier).
    pub depth: Image,
    /// Size of every image.
    pub extent: vk::Extent2D,
    /// Format of every image.
    pub format: vk::Format,
    /// Whether the images were created with `TRANSFER_SRC` (screenshots possible).
    pub can_read_back: bool,
    /// Whether the images were created with `TRANSFER_DST` (the panel's kept column can be
    /// copied in).
    pub can_copy_in: bool,
    live: Live,
}

impl Swapchain {
    /// Creates a swapchain of `extent` for `surface`, replacing `old`, which is destroyed
    /// here (passed as `oldSwapchain`, it is retired even if creation fails). The device
    /// must be idle when there is an old swapchain. `capabilities` must have been read just
    /// now: they change with the window.
    pub fn new(
        context: &mut Context,
        surface: vk::SurfaceKHR,
        config: &SwapchainConfig,
        capabilities: &vk::SurfaceCapabilitiesKHR,
        extent: vk::Extent2D,
        old: Option<Swapchain>,
    ) -> Result<Self> {
        let loader = match &old {
            Some(old) => old.loader.clone(),
            None => khr::swapchain::Device::new(&context.instance.instance, &context.device.device),
        };
        let old_handle = old
            .as_ref()
            .map_or(vk::SwapchainKHR::null(), |s| s.swapchain);
        let created = Self::create(
            context,
            loader,
            surface,
            config,
            capabilities,
            extent,
            old_handle,
        );
        if let Some(old) = old {
            // SAFETY: the device is idle (this function's contract), and `old` is retired.
            unsafe { old.destroy(&mut context.gpu()) };
        }
        created
    }

    fn create(
        context: &mut Context,
        loader: khr::swapchain::Device,
        surface: vk::SurfaceKHR,
        config: &SwapchainConfig,
        capabilities: &vk::SurfaceCapabilitiesKHR,
        extent: vk::Extent2D,
        old: vk::SwapchainKHR,
    ) -> Result<Self> {
        let device = &context.device.device;
        if extent.width == 0 || extent.height == 0 {
            return Err(Error::InvalidInput(
                "a swapchain needs a non-zero extent".to_string(),
            ));
        }
        let usage = choose_usage(capabilities);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(choose_image_count(capabilities))
            .image_format(config.format.format)
            .image_color_space(config.format.color_space)
            .image_extent(extent)
            // Not a stereo display: one layer per image.
            .image_array_layers(1)
            .image_usage(usage)
            // One queue family draws and presents, so no ownership transfers are needed.
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            // Whatever rotation the display has now; we draw unrotated.
            .pre_transform(capabilities.current_transform)
            .composite_alpha(choose_composite_alpha(capabilities))
            .present_mode(config.present_mode)
            // Pixels hidden behind other windows need not be kept.
            .clipped(true)
            // Lets the driver hand resources over from the swapchain being replaced.
            .old_swapchain(old);
        let depth = Image::new(
            device,
            &mut context.allocator,
            "window depth",
            extent,
            DEPTH_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let created = Self {
            loader,
            swapchain: vk::SwapchainKHR::null(),
            images: Vec::new(),
            views: Vec::new(),
            render_finished: Vec::new(),
            depth,
            extent,
            format: config.format.format,
            can_read_back: usage.contains(vk::ImageUsageFlags::TRANSFER_SRC),
            can_copy_in: usage.contains(vk::ImageUsageFlags::TRANSFER_DST),
            live: Live::new("Swapchain"),
        };
        gpu::build(created, &mut context.gpu(), |created, gpu| {
            // SAFETY: the surface is alive and `old` (if any) was made from it; the
            // create-info points at locals.
            created.swapchain = unsafe { created.loader.create_swapchain(&info, None) }
                .vk("vkCreateSwapchainKHR")?;
            created.create_per_image(gpu.device)
        })
    }

    /// Gets the images and makes a view and a render-finished semaphore for each.
    fn create_per_image(&mut self, device: &ash::Device) -> Result<()> {
        // SAFETY: the swapchain was just created.
        self.images = unsafe { self.loader.get_swapchain_images(self.swapchain) }
            .vk("vkGetSwapchainImagesKHR")?;
        for &image in &self.images {
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(self.format)
                .subresource_range(subresource_range(vk::ImageAspectFlags::COLOR));
            // SAFETY: the image belongs to the live swapchain.
            let view =
                unsafe { device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
            self.views.push(view);
            // SAFETY: `device` is a live VkDevice; the create-info is a local with no pointers.
            let semaphore =
                unsafe { device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                    .vk("vkCreateSemaphore")?;
            self.render_finished.push(semaphore);
        }
        Ok(())
    }

    /// Asks for the next image to draw into; `image_available` is signalled when it is
    /// really free (the presentation engine may still be reading it when this returns).
    pub fn acquire(&self, image_available: vk::Semaphore) -> Result<Acquired> {
        if faults::surface_lost_now(SurfaceCall::Acquire) {
            // Injected (a test hook): as if the call had failed, without making it.
            return Err(Error::from_vk(
                "vkAcquireNextImageKHR",
                vk::Result::ERROR_SURFACE_LOST_KHR,
            ));
        }
        let timeout = faults::fence_timeout_ns();
        // SAFETY: the swapchain is alive; the semaphore is unsignalled with no pending
        // operation (its previous wait belonged to a submission whose fence we waited for).
        let result = unsafe {
            self.loader.acquire_next_image(
                self.swapchain,
                timeout,
                image_available,
                vk::Fence::null(),
            )
        };
        match result {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(Error::from_wait("vkAcquireNextImageKHR", result, timeout)),
        }
    }

    /// Queues image `index` for display once its render-finished semaphore is signalled.
    pub fn present(&self, queue: vk::Queue, index: u32) -> Result<Presented> {
        let wait = [self.render_finished[index as usize]];
        let swapchains = [self.swapchain];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and a submission that signals `wait` was queued.
        let presented = unsafe { self.loader.queue_present(queue, &info) };
        // Injected (a test hook): the present was made, its result replaced. A real
        // SURFACE_LOST present still executes its semaphore wait, so this one is faithful.
        let presented = match faults::surface_lost_now(SurfaceCall::Present) {
            true => Err(vk::Result::ERROR_SURFACE_LOST_KHR),
            false => presented,
        };
        match presented {
            Ok(false) => Ok(Presented::Fine),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Presented::Stale),
            Err(result) => Err(Error::from_vk("vkQueuePresentKHR", result)),
        }
    }

    /// Image `index` and the depth image, as a draw target.
    pub fn draw_target(&self, index: u32) -> DrawTarget {
        DrawTarget {
            color_image: self.images[index as usize],
            color_view: self.views[index as usize],
            depth_image: self.depth.image,
            depth_view: self.depth.view,
            extent: self.extent,
        }
    }
}

impl Destroy for Swapchain {
    /// Destroys semaphores, views, the depth image and the swapchain (which owns the images).
    /// The device must be idle. A half-built one's null swapchain is skipped.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract (the device is idle): no submission or
        // presentation uses them.
        unsafe {
            for semaphore in self.render_finished {
                gpu.device.destroy_semaphore(semaphore, None);
            }
            for view in self.views {
                gpu.device.destroy_image_view(view, None);
            }
            self.depth.destroy(gpu);
        }
        // SAFETY: as above, the swapchain is no longer used; its images go with it, and
        // vkDestroySwapchainKHR ignores VK_NULL_HANDLE.
        unsafe { self.loader.destroy_swapchain(self.swapchain, None) };
        self.live.destroyed();
    }
}
