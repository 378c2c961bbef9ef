//! The swapchain: the images a window shows, and the choices made when creating it.
//!
//! Owns: `VkSwapchainKHR`; one `VkImageView` per swapchain image (the images themselves belong
//! to the swapchain and go with it); one *render-finished* `VkSemaphore` per swapchain image;
//! and the depth [`Image`] of the same size. Destroyed by [`Swapchain::destroy`], once the
//! device is idle: semaphores, views, depth image, then the swapchain. On a resize a new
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
//! [`vkAcquireNextImageKHR`]: https://registry.khronos.org/vulkan/specs/1.3-extensions/man/html/vkAcquireNextImageKHR.html

use ash::{khr, vk};
use gpu_allocator::vulkan::Allocator;

use crate::error::{Error, Result, VkContext};
use crate::vulkan::draw::DrawTarget;
use crate::vulkan::memory::{subresource_range, Image};
use crate::vulkan::pipeline::DEPTH_FORMAT;
use crate::vulkan::surface::SurfaceSupport;
use crate::vulkan::FENCE_TIMEOUT_NS;

/// Formats whose 8-bit values are stored unconverted, as in the offscreen target: a window
/// screenshot then holds the same bytes as `vkphong render`. (An `_SRGB` format would encode
/// the shader's output, brightening every pixel.)
pub const PREFERRED_FORMATS: [vk::Format; 2] =
    [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];

/// `--present-mode`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum PresentMode {
    /// Wait for vertical blank; always supported; no tearing.
    #[default]
    Fifo,
    /// Replace the queued image at each new frame: no tearing, lowest latency, burns power.
    Mailbox,
    /// Show at once: may tear.
    Immediate,
}

impl PresentMode {
    /// The Vulkan enum.
    pub fn to_vk(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

/// The surface format: a preferred UNORM format if offered, else the first one.
///
/// Returns the choice and, when it is not one of [`PREFERRED_FORMATS`], a warning.
pub fn choose_surface_format(
    formats: &[vk::SurfaceFormatKHR],
) -> (vk::SurfaceFormatKHR, Option<String>) {
    // A single UNDEFINED entry means "any format you like".
    if let [only] = formats {
        if only.format == vk::Format::UNDEFINED {
            let format = vk::SurfaceFormatKHR {
                format: PREFERRED_FORMATS[0],
                color_space: vk::ColorSpaceKHR::SRGB_NONLINEAR,
            };
            return (format, None);
        }
    }
    for preferred in PREFERRED_FORMATS {
        if let Some(format) = formats.iter().find(|f| f.format == preferred) {
            return (*format, None);
        }
    }
    let fallback = formats.first().copied().unwrap_or_default();
    let warning = format!(
        "the surface offers no B8G8R8A8_UNORM or R8G8B8A8_UNORM format; using {:?}, so the window may not match `vkphong render` exactly",
        fallback.format
    );
    (fallback, Some(warning))
}

/// The present mode: the one asked for if supported, else FIFO (which every surface supports)
/// with a message saying so.
pub fn choose_present_mode(
    wanted: PresentMode,
    available: &[vk::PresentModeKHR],
) -> (vk::PresentModeKHR, Option<String>) {
    let mode = wanted.to_vk();
    if available.contains(&mode) {
        return (mode, None);
    }
    let message = format!(
        "present mode {wanted:?} is not supported by this surface (it offers {available:?}); using FIFO"
    );
    (vk::PresentModeKHR::FIFO, Some(message))
}

/// The swapchain's size. Most platforms dictate it (`currentExtent`); where the surface takes
/// its size from the swapchain (`currentExtent` = 0xFFFFFFFF, e.g. Wayland), the window's
/// size. Either way clamped to what the surface allows (a window wider than
/// `maxImageExtent` gets a smaller swapchain, scaled by the presentation engine).
pub fn choose_extent(
    capabilities: &vk::SurfaceCapabilitiesKHR,
    window: vk::Extent2D,
) -> vk::Extent2D {
    let wanted = if capabilities.current_extent.width != u32::MAX {
        capabilities.current_extent
    } else {
        window
    };
    // No area (minimised) stays no area: there is nothing to create a swapchain for.
    if wanted.width == 0 || wanted.height == 0 {
        return vk::Extent2D::default();
    }
    let (min, max) = (capabilities.min_image_extent, capabilities.max_image_extent);
    vk::Extent2D {
        width: wanted.width.clamp(min.width, max.width.max(min.width)),
        height: wanted.height.clamp(min.height, max.height.max(min.height)),
    }
}

/// One more image than the minimum, so we never wait for the driver to release one; capped
/// by the maximum (0 means no maximum).
pub fn choose_image_count(capabilities: &vk::SurfaceCapabilitiesKHR) -> u32 {
    let wanted = capabilities.min_image_count + 1;
    match capabilities.max_image_count {
        0 => wanted,
        max => wanted.min(max),
    }
}

/// Colour attachment always (the spec guarantees it); transfer source too when the surface
/// allows it, for screenshots read back from the swapchain image.
pub fn choose_usage(capabilities: &vk::SurfaceCapabilitiesKHR) -> vk::ImageUsageFlags {
    let supported = capabilities.supported_usage_flags;
    let mut usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
    if supported.contains(vk::ImageUsageFlags::TRANSFER_SRC) {
        usage |= vk::ImageUsageFlags::TRANSFER_SRC;
    }
    usage
}

/// Opaque if the compositor allows it: our alpha is always 1 but we do not want blending.
fn choose_composite_alpha(capabilities: &vk::SurfaceCapabilitiesKHR) -> vk::CompositeAlphaFlagsKHR {
    let supported = capabilities.supported_composite_alpha;
    [
        vk::CompositeAlphaFlagsKHR::OPAQUE,
        vk::CompositeAlphaFlagsKHR::INHERIT,
        vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
        vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
    ]
    .into_iter()
    .find(|&alpha| supported.contains(alpha))
    .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE)
}

/// What stays the same across rebuilds of one surface's swapchain.
#[derive(Clone, Copy, Debug)]
pub struct SwapchainConfig {
    /// Format and colour space.
    pub format: vk::SurfaceFormatKHR,
    /// FIFO, MAILBOX or IMMEDIATE.
    pub present_mode: vk::PresentModeKHR,
}

impl SwapchainConfig {
    /// Chooses format and present mode; returns the messages worth showing the user.
    pub fn choose(support: &SurfaceSupport, wanted: PresentMode) -> (Self, Vec<String>) {
        let (format, format_warning) = choose_surface_format(&support.formats);
        let (present_mode, mode_message) = choose_present_mode(wanted, &support.present_modes);
        let messages = format_warning.into_iter().chain(mode_message).collect();
        (
            Self {
                format,
                present_mode,
            },
            messages,
        )
    }
}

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
}

impl Swapchain {
    /// Creates a swapchain of `extent` for the surface, replacing `old` (or null).
    /// `capabilities` must have been read just now: they change with the window.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &ash::Device,
        loader: &khr::swapchain::Device,
        allocator: &mut Allocator,
        surface: vk::SurfaceKHR,
        config: &SwapchainConfig,
        capabilities: &vk::SurfaceCapabilitiesKHR,
        extent: vk::Extent2D,
        old: vk::SwapchainKHR,
    ) -> Result<Self> {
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
            allocator,
            "window depth",
            extent,
            DEPTH_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        // SAFETY: the surface is alive and `old` (if any) was made from it; the create-info
        // points at locals.
        let swapchain = match unsafe { loader.create_swapchain(&info, None) } {
            Ok(swapchain) => swapchain,
            Err(result) => {
                depth.destroy(device, allocator);
                return Err(Error::from_vk("vkCreateSwapchainKHR", result));
            }
        };
        let mut created = Self {
            swapchain,
            images: Vec::new(),
            views: Vec::new(),
            render_finished: Vec::new(),
            depth,
            extent,
            format: config.format.format,
            can_read_back: usage.contains(vk::ImageUsageFlags::TRANSFER_SRC),
        };
        if let Err(error) = created.create_per_image(device, loader) {
            created.destroy(device, loader, allocator);
            return Err(error);
        }
        Ok(created)
    }

    /// Gets the images and makes a view and a render-finished semaphore for each.
    fn create_per_image(
        &mut self,
        device: &ash::Device,
        loader: &khr::swapchain::Device,
    ) -> Result<()> {
        // SAFETY: the swapchain was just created.
        self.images =
            unsafe { loader.get_swapchain_images(self.swapchain) }.vk("vkGetSwapchainImagesKHR")?;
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
    pub fn acquire(
        &self,
        loader: &khr::swapchain::Device,
        image_available: vk::Semaphore,
    ) -> Result<Acquired> {
        // SAFETY: the swapchain is alive; the semaphore is unsignalled with no pending
        // operation (its previous wait belonged to a submission whose fence we waited for).
        let result = unsafe {
            loader.acquire_next_image(
                self.swapchain,
                FENCE_TIMEOUT_NS,
                image_available,
                vk::Fence::null(),
            )
        };
        match result {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(Error::from_vk("vkAcquireNextImageKHR", result)),
        }
    }

    /// Queues image `index` for display once its render-finished semaphore is signalled.
    pub fn present(
        &self,
        loader: &khr::swapchain::Device,
        queue: vk::Queue,
        index: u32,
    ) -> Result<Presented> {
        let wait = [self.render_finished[index as usize]];
        let swapchains = [self.swapchain];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and a submission that signals `wait` was queued.
        match unsafe { loader.queue_present(queue, &info) } {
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

    /// Destroys semaphores, views, the depth image and the swapchain (which owns the images).
    /// The device must be idle.
    pub fn destroy(
        self,
        device: &ash::Device,
        loader: &khr::swapchain::Device,
        allocator: &mut Allocator,
    ) {
        // SAFETY: the caller waited for the device: no submission or presentation uses them.
        unsafe {
            for semaphore in self.render_finished {
                device.destroy_semaphore(semaphore, None);
            }
            for view in self.views {
                device.destroy_image_view(view, None);
            }
        }
        self.depth.destroy(device, allocator);
        // SAFETY: the device is idle (the caller waited), so no submission or presentation
        // uses the swapchain; its images go with it.
        unsafe { loader.destroy_swapchain(self.swapchain, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn format(format: vk::Format) -> vk::SurfaceFormatKHR {
        vk::SurfaceFormatKHR {
            format,
            color_space: vk::ColorSpaceKHR::SRGB_NONLINEAR,
        }
    }

    #[test]
    fn unorm_formats_are_preferred_over_srgb() {
        let offered = [
            format(vk::Format::B8G8R8A8_SRGB),
            format(vk::Format::B8G8R8A8_UNORM),
        ];
        assert_eq!(
            choose_surface_format(&offered),
            (format(vk::Format::B8G8R8A8_UNORM), None)
        );
        let offered = [format(vk::Format::R8G8B8A8_UNORM)];
        assert_eq!(
            choose_surface_format(&offered).0.format,
            vk::Format::R8G8B8A8_UNORM
        );
        let (chosen, warning) = choose_surface_format(&[format(vk::Format::B8G8R8A8_SRGB)]);
        assert_eq!(chosen.format, vk::Format::B8G8R8A8_SRGB);
        assert!(warning.is_some());
        let (chosen, _) = choose_surface_format(&[format(vk::Format::UNDEFINED)]);
        assert_eq!(chosen.format, vk::Format::B8G8R8A8_UNORM);
    }

    #[test]
    fn unsupported_present_modes_fall_back_to_fifo_with_a_message() {
        let offered = [vk::PresentModeKHR::FIFO, vk::PresentModeKHR::IMMEDIATE];
        assert_eq!(
            choose_present_mode(PresentMode::Immediate, &offered),
            (vk::PresentModeKHR::IMMEDIATE, None)
        );
        let (mode, message) = choose_present_mode(PresentMode::Mailbox, &offered);
        assert_eq!(mode, vk::PresentModeKHR::FIFO);
        assert!(message.is_some_and(|m| m.contains("Mailbox")));
        assert_eq!(choose_present_mode(PresentMode::Fifo, &offered).1, None);
    }

    fn extent(width: u32, height: u32) -> vk::Extent2D {
        vk::Extent2D { width, height }
    }

    #[test]
    fn extent_follows_the_surface_or_the_window_within_the_limits() {
        let mut capabilities = vk::SurfaceCapabilitiesKHR {
            current_extent: extent(640, 480),
            min_image_extent: extent(1, 1),
            max_image_extent: extent(1000, 1000),
            ..Default::default()
        };
        let window = extent(2000, 3);
        assert_eq!(choose_extent(&capabilities, window), extent(640, 480));
        // The surface takes its size from the swapchain: the window's, clamped.
        capabilities.current_extent = extent(u32::MAX, u32::MAX);
        assert_eq!(choose_extent(&capabilities, window), extent(1000, 3));
        // A current extent beyond the maximum is clamped too.
        capabilities.current_extent = extent(5000, 480);
        assert_eq!(choose_extent(&capabilities, window), extent(1000, 480));
        // Minimised: no area, whatever the minimum says.
        capabilities.current_extent = extent(0, 0);
        assert_eq!(choose_extent(&capabilities, window), extent(0, 0));
    }

    #[test]
    fn image_count_is_min_plus_one_within_the_maximum() {
        let mut capabilities = vk::SurfaceCapabilitiesKHR {
            min_image_count: 2,
            ..Default::default()
        };
        assert_eq!(choose_image_count(&capabilities), 3);
        capabilities.max_image_count = 2;
        assert_eq!(choose_image_count(&capabilities), 2);
    }

    #[test]
    fn transfer_source_only_when_supported() {
        let mut capabilities = vk::SurfaceCapabilitiesKHR {
            supported_usage_flags: vk::ImageUsageFlags::COLOR_ATTACHMENT,
            ..Default::default()
        };
        assert_eq!(
            choose_usage(&capabilities),
            vk::ImageUsageFlags::COLOR_ATTACHMENT
        );
        capabilities.supported_usage_flags |= vk::ImageUsageFlags::TRANSFER_SRC;
        assert!(choose_usage(&capabilities).contains(vk::ImageUsageFlags::TRANSFER_SRC));
    }
}
