//! Recovering from a lost surface (`VK_ERROR_SURFACE_LOST_KHR`): a new `VkSurfaceKHR` for
//! the same window, then a new swapchain at the next frame.
//!
//! Owns nothing new: it replaces the presenter's surface in place. Order, as Vulkan needs
//! it: wait for the device (frames in flight may still use the swapchain's images), destroy
//! the swapchain (a surface outlives its swapchains), replace the surface, check that the
//! queue can present to the new one, choose the format and present mode again (the new
//! surface may offer others), and mark the swapchain state so the next frame rebuilds.

use super::Parts;
use crate::error::{Error, Result};
use crate::vulkan::device::wait_idle;
use crate::vulkan::gpu::Destroy;
use crate::vulkan::swapchain::SwapchainConfig;

/// Losses in a row (without a frame presented in between) after which the window gives up:
/// a surface that is lost again at once is not coming back.
pub(super) const MAX_LOSSES_IN_A_ROW: u32 = 3;

impl Parts {
    /// Replaces the lost surface, after `lost` (the error that said so). Returns `lost`
    /// itself when recovery is pointless (lost too often in a row, or no window handles).
    pub(super) fn recreate_surface(&mut self, lost: Error) -> Result<()> {
        self.losses_in_a_row += 1;
        let Some((display, window)) = self.window_handles else {
            return Err(lost);
        };
        if self.losses_in_a_row > MAX_LOSSES_IN_A_ROW {
            return Err(lost);
        }
        let device = self.engine.device();
        // The swapchain goes before its surface, once no frame in flight uses its images.
        wait_idle(device)?;
        if let Some(swapchain) = self.swapchain.take() {
            // SAFETY: the device is idle (just waited for), so no frame uses the swapchain.
            unsafe { swapchain.destroy(&mut self.engine.context.gpu()) };
        }
        let instance = &self.engine.context.instance;
        // SAFETY: the handles are the window's, which outlives the presenter (the app shuts
        // the presenter down before dropping the window); the instance has the surface
        // extensions; the old surface's only swapchain was destroyed just above.
        unsafe {
            self.surface
                .recreate(&instance.entry, &instance.instance, display, window)?;
        }
        let physical_device = self.engine.context.device.info.physical_device;
        let family = self.engine.context.device.queue_family;
        if !self.surface.supports_present(physical_device, family)? {
            return Err(Error::Window(
                "the window's new surface cannot be presented to from this device".to_string(),
            ));
        }
        let support = self.surface.support(physical_device)?;
        let (config, _) = SwapchainConfig::choose(&support, self.requested_present_mode);
        self.config = config;
        self.state.surface_recreated();
        log::warn!("{lost}; created a new surface and swapchain for the window");
        Ok(())
    }
}

/// The window's raw handles, kept to create its surface again.
pub(super) type WindowHandles = (
    raw_window_handle::RawDisplayHandle,
    raw_window_handle::RawWindowHandle,
);
