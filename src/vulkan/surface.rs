//! The window's Vulkan surface: what the presentation engine shows, and what it supports.
//!
//! Owns: `VkSurfaceKHR` (made by `ash-window` from the window's raw handles). Destroyed by
//! [`Surface::destroy`] after every swapchain made from it and before the instance. The
//! window itself (owned by winit) must outlive the surface.
//!
//! A surface is an instance-level object: it exists before any device, and the device is
//! then asked whether its queue can present to it
//! ([`vkGetPhysicalDeviceSurfaceSupportKHR`]).
//!
//! [`vkGetPhysicalDeviceSurfaceSupportKHR`]: https://registry.khronos.org/vulkan/specs/1.3-extensions/man/html/vkGetPhysicalDeviceSurfaceSupportKHR.html

use ash::{khr, vk};
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use crate::error::{Error, Result, VkContext};

/// Everything a swapchain must respect, read from the surface in one go.
#[derive(Clone, Debug)]
pub struct SurfaceSupport {
    /// Image counts, extents, usage flags, transforms, alpha modes.
    pub capabilities: vk::SurfaceCapabilitiesKHR,
    /// The (format, colour space) pairs the surface accepts.
    pub formats: Vec<vk::SurfaceFormatKHR>,
    /// FIFO is always among them; MAILBOX and IMMEDIATE may be.
    pub present_modes: Vec<vk::PresentModeKHR>,
}

/// A `VkSurfaceKHR` and the `VK_KHR_surface` function table.
pub struct Surface {
    /// Instance-level functions of `VK_KHR_surface`.
    pub loader: khr::surface::Instance,
    /// The surface.
    pub surface: vk::SurfaceKHR,
    /// Surfaces made by [`Surface::recreate`] (lost ones replaced).
    recreated: u64,
}

impl Surface {
    /// The instance extensions a surface for this display needs (`VK_KHR_surface` plus the
    /// platform's, e.g. `VK_KHR_xlib_surface`).
    pub fn required_extensions(
        display: RawDisplayHandle,
    ) -> Result<&'static [*const std::ffi::c_char]> {
        ash_window::enumerate_required_extensions(display)
            .vk("vkEnumerateInstanceExtensionProperties")
    }

    /// Creates the surface of a window.
    ///
    /// # Safety
    /// `display` and `window` must be valid handles of a live window that outlives the
    /// surface, and `instance` must have been created with [`Surface::required_extensions`].
    pub unsafe fn new(
        entry: &ash::Entry,
        instance: &ash::Instance,
        display: RawDisplayHandle,
        window: RawWindowHandle,
    ) -> Result<Self> {
        // SAFETY: the caller guarantees the handles and the instance's extensions.
        let surface = unsafe { ash_window::create_surface(entry, instance, display, window, None) }
            .vk("vkCreate*SurfaceKHR")?;
        Ok(Self {
            loader: khr::surface::Instance::new(entry, instance),
            surface,
            recreated: 0,
        })
    }

    /// Whether `queue_family` of `physical_device` can present to this surface.
    pub fn supports_present(
        &self,
        physical_device: vk::PhysicalDevice,
        queue_family: u32,
    ) -> Result<bool> {
        // SAFETY: the physical device and the surface belong to the same instance.
        unsafe {
            self.loader.get_physical_device_surface_support(
                physical_device,
                queue_family,
                self.surface,
            )
        }
        .vk("vkGetPhysicalDeviceSurfaceSupportKHR")
    }

    /// The surface's current capabilities. They change as the window is resized, so they are
    /// read again right before every swapchain is created.
    pub fn capabilities(
        &self,
        physical_device: vk::PhysicalDevice,
    ) -> Result<vk::SurfaceCapabilitiesKHR> {
        // SAFETY: the physical device and the surface belong to the same instance.
        unsafe {
            self.loader
                .get_physical_device_surface_capabilities(physical_device, self.surface)
        }
        .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")
    }

    /// Capabilities, formats and present modes.
    pub fn support(&self, physical_device: vk::PhysicalDevice) -> Result<SurfaceSupport> {
        let capabilities = self.capabilities(physical_device)?;
        // SAFETY: the physical device and the surface belong to the same instance, and the
        // surface is alive (owned by `self`).
        let formats = unsafe {
            self.loader
                .get_physical_device_surface_formats(physical_device, self.surface)
        }
        .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        // SAFETY: the physical device and the surface belong to the same instance, and the
        // surface is alive (owned by `self`).
        let present_modes = unsafe {
            self.loader
                .get_physical_device_surface_present_modes(physical_device, self.surface)
        }
        .vk("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        if formats.is_empty() {
            return Err(Error::Window(
                "the surface offers no image formats".to_string(),
            ));
        }
        Ok(SurfaceSupport {
            capabilities,
            formats,
            present_modes,
        })
    }

    /// How many times [`Surface::recreate`] made a new surface.
    pub fn recreated(&self) -> u64 {
        self.recreated
    }

    /// Replaces a lost surface (`VK_ERROR_SURFACE_LOST_KHR`) with a new one of the same
    /// window: destroys the old one, then creates the new. On error the handle is null,
    /// which [`Surface::destroy`] skips.
    ///
    /// # Safety
    /// As for [`Surface::new`]; and every swapchain made from the old surface must be
    /// destroyed already.
    pub unsafe fn recreate(
        &mut self,
        entry: &ash::Entry,
        instance: &ash::Instance,
        display: RawDisplayHandle,
        window: RawWindowHandle,
    ) -> Result<()> {
        let old = std::mem::replace(&mut self.surface, vk::SurfaceKHR::null());
        // SAFETY: the caller destroyed the old surface's swapchains; the instance is alive.
        unsafe { self.loader.destroy_surface(old, None) };
        // SAFETY: the caller guarantees the handles and the instance's extensions.
        self.surface =
            unsafe { ash_window::create_surface(entry, instance, display, window, None) }
                .vk("vkCreate*SurfaceKHR")?;
        self.recreated += 1;
        Ok(())
    }

    /// Destroys the surface. Every swapchain made from it must be destroyed already.
    pub fn destroy(self) {
        // SAFETY: the caller destroyed every swapchain of this surface; the instance is alive.
        unsafe { self.loader.destroy_surface(self.surface, None) };
    }
}
