//! The crate's error type.
//!
//! Every fallible public function returns [`Result`]. Vulkan failures carry the name of the
//! call that failed, so an error message points at the exact step of the tour that broke.

use ash::vk;

/// Everything that can go wrong while building a scene or rendering it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A Vulkan entry point returned an error code.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan function that failed, e.g. `vkCreateDevice`.
        call: &'static str,
        /// The code it returned.
        result: vk::Result,
    },
    /// The Vulkan loader (`libvulkan.so.1`) could not be loaded.
    #[error("no Vulkan loader found ({0}); install one, e.g. `apt-get install libvulkan1 mesa-vulkan-drivers`")]
    NoLoader(String),
    /// The loader found no device that can draw.
    #[error("no Vulkan device with a graphics queue was found; install a driver, e.g. `apt-get install mesa-vulkan-drivers` (lavapipe, a CPU driver)")]
    NoDevice,
    /// `--device NAME` / `VKPHONG_DEVICE` named no device that exists.
    #[error("no Vulkan device matches {wanted:?}; available: {available}")]
    DeviceNotFound {
        /// What the user asked for.
        wanted: String,
        /// The devices that exist, comma-separated.
        available: String,
    },
    /// Validation was requested but the Khronos layer is not installed.
    #[error("validation requested but the layer VK_LAYER_KHRONOS_validation is not installed; install it, e.g. `apt-get install vulkan-validationlayers`")]
    NoValidationLayer,
    /// The device lacks something this renderer needs.
    #[error("device {device:?} is not supported: {reason}")]
    Unsupported {
        /// The device's name.
        device: String,
        /// What is missing.
        reason: String,
    },
    /// gpu-allocator could not allocate or free memory.
    #[error("GPU memory allocation failed: {0}")]
    Allocation(#[from] gpu_allocator::AllocationError),
    /// gpu-allocator could not find memory for one named buffer or image.
    #[error("GPU memory allocation failed for the {what} ({bytes} bytes): {source}")]
    AllocationFor {
        /// The buffer or image, as named to gpu-allocator (`readback`, `vertices`, …).
        what: String,
        /// How much memory it needed.
        bytes: u64,
        /// What gpu-allocator said.
        source: gpu_allocator::AllocationError,
    },
    /// A mesh file could not be read or parsed.
    #[error("{path}: {message}")]
    Mesh {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A parameter the user gave is out of range.
    #[error("{0}")]
    InvalidInput(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A shader could not be compiled at run time, or is not SPIR-V.
    #[error(transparent)]
    Shader(#[from] crate::shaders::ShaderError),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Image(#[from] image::ImageError),
    /// The device stopped working (`VK_ERROR_DEVICE_LOST`): a driver crash, a GPU reset, or a
    /// hang. Nothing made from the device can be used again, so the program ends.
    #[error("{call} failed: the Vulkan device was lost (driver crash or GPU reset); vkphong cannot continue")]
    DeviceLost {
        /// The Vulkan function that reported it.
        call: &'static str,
    },
    /// A wait for the GPU gave up (`VK_TIMEOUT`): the GPU or its driver did not finish the
    /// submitted work in time. The work may still finish; a later call waits for it again.
    #[error("{call} timed out: the GPU did not finish its work within {timeout_ms} ms (a hung GPU or driver)")]
    GpuTimeout {
        /// The wait that gave up, e.g. `vkWaitForFences`.
        call: &'static str,
        /// How long it waited.
        timeout_ms: u64,
    },
    /// The window's surface is gone (`VK_ERROR_SURFACE_LOST_KHR`), e.g. the display server
    /// closed the window under us.
    #[error("{call} failed: the window's Vulkan surface was lost (the display server took the window away)")]
    SurfaceLost {
        /// The Vulkan function that reported it.
        call: &'static str,
    },
    /// No display server to open a window on.
    #[error("cannot open a window: {0}\nvkphong's window needs an X11 or Wayland display (DISPLAY or WAYLAND_DISPLAY). Without one, render to a file instead: `vkphong render --out vkphong.png`")]
    NoDisplay(String),
    /// The windowing system refused something (creating the window, its handles).
    #[error("window system error: {0}")]
    Window(String),
}

/// Shorthand used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Attaches the name of the failing Vulkan call to a `vk::Result`.
///
/// `unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?`
pub trait VkContext<T> {
    /// Maps `Err(vk::Result)` to [`Error::Vulkan`] naming `call`.
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkContext<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::from_vk(call, result))
    }
}

impl Error {
    /// The error for `call` returning `result`: the two results that end the program for good
    /// (device lost, surface lost) get their own variants and messages.
    pub fn from_vk(call: &'static str, result: vk::Result) -> Self {
        match result {
            vk::Result::ERROR_DEVICE_LOST => Error::DeviceLost { call },
            vk::Result::ERROR_SURFACE_LOST_KHR => Error::SurfaceLost { call },
            result => Error::Vulkan { call, result },
        }
    }

    /// The error for a wait `call` with a timeout of `timeout_ns` returning `result`:
    /// `VK_TIMEOUT` becomes [`Error::GpuTimeout`], the rest as in [`Error::from_vk`].
    pub fn from_wait(call: &'static str, result: vk::Result, timeout_ns: u64) -> Self {
        match result {
            vk::Result::TIMEOUT => Error::GpuTimeout {
                call,
                timeout_ms: timeout_ns / 1_000_000,
            },
            result => Error::from_vk(call, result),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lost_devices_and_surfaces_get_their_own_messages() {
        let lost = Err::<(), _>(vk::Result::ERROR_DEVICE_LOST).vk("vkQueueSubmit2");
        assert!(matches!(
            lost,
            Err(Error::DeviceLost {
                call: "vkQueueSubmit2"
            })
        ));
        let message =
            Error::from_vk("vkAcquireNextImageKHR", vk::Result::ERROR_SURFACE_LOST_KHR).to_string();
        assert!(message.contains("surface was lost"), "{message}");
        let timeout = Error::from_wait("vkWaitForFences", vk::Result::TIMEOUT, 2_000_000_000);
        assert_eq!(
            timeout.to_string(),
            "vkWaitForFences timed out: the GPU did not finish its work within 2000 ms (a hung GPU or driver)"
        );
        let other = Error::from_vk("vkCreateImage", vk::Result::ERROR_OUT_OF_DEVICE_MEMORY);
        assert!(matches!(other, Error::Vulkan { .. }));
        assert!(Error::NoDisplay("x".into())
            .to_string()
            .contains("vkphong render"));
    }
}
