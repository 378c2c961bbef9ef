//! The crate's error type, sorted by whose fault an error is ([`Error::fault`]).
//!
//! - **The caller's input** ([`Fault::Input`]): a parameter out of range, a mesh file that
//!   does not parse, a device name that matches none, a file that cannot be read or written.
//! - **The environment** ([`Fault::Environment`]): no Vulkan loader, no device, no validation
//!   layer, no display, a device or window system that lacks what the renderer needs.
//! - **Vulkan** ([`Fault::Vulkan`]): a call that returned an error code, a lost device, a wait
//!   that timed out, memory that could not be allocated.
//! - **vkphong itself** ([`Fault::Internal`]): a state the crate's own code never reaches
//!   unless it has a bug, reported as [`Error::Internal`] instead of blaming the input.
//!
//! Each message is complete on its own: a variant that wraps another crate's error puts that
//! error's text in its message and does not also return it from `source()`, so `{}`, a log
//! line and a chain printer (`anyhow`'s `{:#}`) all name each cause once. Vulkan failures
//! carry the name of the call that failed, so an error message points at the exact step of
//! the tour that broke. What to install, or which command to run instead, is the program's
//! to say, not the library's: the `vkphong` binary adds that advice.

use ash::vk;

use crate::shaders::ShaderError;

/// Everything that can go wrong while building a scene or rendering it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A Vulkan entry point returned an error code.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan function that failed, e.g. `vkCreateDevice`, or the library that
        /// called it where the library does not say which.
        call: &'static str,
        /// The code it returned.
        result: vk::Result,
    },
    /// The Vulkan loader (`libvulkan.so.1`) could not be loaded.
    #[error("no Vulkan loader found ({0})")]
    NoLoader(String),
    /// The loader found no device that can draw.
    #[error("no Vulkan device with a graphics queue was found")]
    NoDevice,
    /// The device name asked for ([`crate::vulkan::context::ContextOptions::device`]) matches
    /// no device that exists.
    #[error("no Vulkan device matches {wanted:?}; available: {available}")]
    DeviceNotFound {
        /// What the user asked for.
        wanted: String,
        /// The devices that exist, comma-separated.
        available: String,
    },
    /// Validation was requested but the Khronos layer is not installed.
    #[error("validation requested but the layer VK_LAYER_KHRONOS_validation is not installed")]
    NoValidationLayer,
    /// The device lacks something this renderer needs.
    #[error("device {device:?} is not supported: {reason}")]
    Unsupported {
        /// The device's name.
        device: String,
        /// What is missing.
        reason: String,
    },
    /// gpu-allocator could not create an allocator, or find memory for a buffer or image.
    #[error("GPU memory allocation failed for the {what}{}: {cause}", size(.bytes))]
    Allocation {
        /// The allocator, or the buffer or image as named to gpu-allocator (`readback`,
        /// `vertices`, …).
        what: String,
        /// How much memory it needed; `None` for an allocator that could not be created.
        bytes: Option<u64>,
        /// What gpu-allocator said (in the message, not in `source()`).
        cause: gpu_allocator::AllocationError,
    },
    /// A mesh file could not be read or parsed.
    #[error("{path}: {message}")]
    Mesh {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A parameter the caller gave is out of range or inconsistent. Only for what the caller
    /// can change: a state of the crate's own is [`Error::Internal`].
    #[error("{0}")]
    InvalidInput(String),
    /// Reading or writing a file failed.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error (in the message, not in `source()`).
        cause: std::io::Error,
    },
    /// A shader could not be compiled at run time, or is not SPIR-V. Displays the
    /// [`ShaderError`]'s message, which names its causes.
    #[error("{0}")]
    Shader(ShaderError),
    /// Encoding an image failed.
    #[error("{format} encoding failed: {message}")]
    Image {
        /// The format it was writing, by name (`output::ImageFormat`'s display name: the
        /// error names the format without depending on the module that encodes it).
        format: &'static str,
        /// What the `image` crate said. Kept as text: the `image` crate's errors repeat their
        /// causes in their own messages, so a chain of them would name each cause twice.
        message: String,
    },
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
    #[error("cannot open a window: {0}\nvkphong's window needs an X11 or Wayland display (DISPLAY or WAYLAND_DISPLAY)")]
    NoDisplay(String),
    /// The windowing system refused something (creating the window, its handles).
    #[error("window system error: {0}")]
    Window(String),
    /// A program vkphong runs for its tools (cargo, another `vkphong` process) failed in a way
    /// the caller's input does not explain.
    #[error("{command} failed: {message}")]
    Subprocess {
        /// What was run, as a user would type it.
        command: String,
        /// What went wrong, with what the program printed.
        message: String,
    },
    /// A student's Vulkan exercise program did not compile: the exercise is not solved yet.
    #[error("your program does not build ({command}): cargo's messages are above")]
    ProgramDoesNotBuild {
        /// The cargo command that failed.
        command: String,
    },
    /// A state vkphong's own code should never reach: a bug in vkphong, not in the input.
    #[error("internal error: {0} (this is a vkphong bug)")]
    Internal(&'static str),
}

/// Whose fault an [`Error`] is: who can do something about it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Fault {
    /// The caller's parameters, files or shaders: change them.
    Input,
    /// The machine: a missing driver, loader, layer, display or device feature.
    Environment,
    /// The driver or the GPU returned an error, ran out of memory, hung or was lost.
    Vulkan,
    /// A bug in vkphong.
    Internal,
}

/// `" (N bytes)"` for an allocation's size, nothing for an allocator's creation.
fn size(bytes: &Option<u64>) -> String {
    bytes.map_or_else(String::new, |bytes| format!(" ({bytes} bytes)"))
}

impl From<ShaderError> for Error {
    fn from(error: ShaderError) -> Self {
        Error::Shader(error)
    }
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

    /// Whose fault this error is.
    pub fn fault(&self) -> Fault {
        match self {
            Error::InvalidInput(_)
            | Error::Mesh { .. }
            | Error::DeviceNotFound { .. }
            | Error::Io { .. }
            | Error::ProgramDoesNotBuild { .. } => Fault::Input,
            Error::Shader(ShaderError::CompilerMissing { .. }) => Fault::Environment,
            Error::Shader(_) => Fault::Input,
            Error::NoLoader(_)
            | Error::NoDevice
            | Error::NoValidationLayer
            | Error::Unsupported { .. }
            | Error::NoDisplay(_)
            | Error::Window(_)
            | Error::SurfaceLost { .. }
            | Error::Image { .. } => Fault::Environment,
            Error::Vulkan { .. }
            | Error::DeviceLost { .. }
            | Error::GpuTimeout { .. }
            | Error::Allocation { .. } => Fault::Vulkan,
            Error::Internal(_) | Error::Subprocess { .. } => Fault::Internal,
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
    }

    /// Catches: an error that names its cause twice when printed as a chain, or blames the
    /// input for a state of vkphong's own.
    #[test]
    fn messages_are_complete_and_name_each_cause_once() {
        use std::error::Error as _;
        let io = Error::Io {
            path: "x.png".into(),
            cause: std::io::Error::from(std::io::ErrorKind::NotFound),
        };
        let allocation = Error::Allocation {
            what: "vertices".into(),
            bytes: Some(64),
            cause: gpu_allocator::AllocationError::OutOfMemory,
        };
        assert_eq!(
            allocation.to_string(),
            "GPU memory allocation failed for the vertices (64 bytes): Out of memory"
        );
        let missing = || ShaderError::CompilerMissing {
            compiler: "glslc".into(),
            cause: std::io::Error::from(std::io::ErrorKind::NotFound),
        };
        assert!(missing().source().is_none());
        assert!(!missing().to_string().contains("apt-get"), "{}", missing());
        for error in [io, allocation, Error::from(missing())] {
            assert!(error.source().is_none(), "{error}");
        }
        let bug = Error::Internal("mesh not uploaded");
        assert_eq!(bug.fault(), Fault::Internal);
        assert!(bug.to_string().contains("vkphong bug"), "{bug}");
        assert_eq!(Error::NoDevice.fault(), Fault::Environment);
        assert!(!Error::NoDevice.to_string().contains("apt-get"));
    }
}
