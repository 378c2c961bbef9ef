//! The objects every renderer needs: instance, device, allocator.
//!
//! Owns: [`Instance`], [`Device`], the gpu-allocator `Allocator`. Destroyed by
//! [`Context::destroy`] in strict reverse creation order: allocator (after every allocation
//! was freed), device, instance (which destroys the debug messenger first).

use std::ffi::c_char;
use std::mem::ManuallyDrop;
use std::sync::Arc;
use std::time::Instant;

use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use crate::error::{Error, Result};
use crate::vulkan::device::{self, Device, DeviceInfo};
use crate::vulkan::gpu::{self, Gpu};
use crate::vulkan::instance::{Instance, InstanceOptions, ValidationLog};
#[cfg(feature = "window")]
use crate::vulkan::surface::Surface;

/// Without the `window` feature there is no surface type: an `Option<&Surface>` is then
/// always `None`, and the device choice below needs no present check.
#[cfg(not(feature = "window"))]
enum Surface {}

/// How to set up Vulkan.
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    /// Enable the Khronos validation layer and count its errors.
    pub validation: bool,
    /// Also enable synchronization validation.
    pub synchronization_validation: bool,
    /// Use the device whose name contains this (case-insensitive).
    pub device: Option<String>,
    /// Keep a `VkPipelineCache` file in this directory (`None`: no file).
    pub pipeline_cache_dir: Option<std::path::PathBuf>,
}

impl ContextOptions {
    /// Options from the environment: `VKPHONG_VALIDATION=1` turns validation on,
    /// `VKPHONG_SYNC_VALIDATION=1` adds synchronization validation, `VKPHONG_DEVICE=NAME`
    /// picks a device. The pipeline cache file lives in `VKPHONG_CACHE_DIR`, else in the
    /// folder `vkphong` of the system's cache folder (`$XDG_CACHE_HOME` or `~/.cache` on
    /// Linux, `~/Library/Caches` on macOS, `%LOCALAPPDATA%` on Windows);
    /// `VKPHONG_PIPELINE_CACHE=0` turns it off.
    pub fn from_env() -> Self {
        let flag = |name| std::env::var(name).is_ok_and(|v| v == "1" || v == "true");
        let synchronization_validation = flag("VKPHONG_SYNC_VALIDATION");
        Self {
            validation: flag("VKPHONG_VALIDATION") || synchronization_validation,
            synchronization_validation,
            device: std::env::var("VKPHONG_DEVICE")
                .ok()
                .filter(|s| !s.is_empty()),
            pipeline_cache_dir: if std::env::var("VKPHONG_PIPELINE_CACHE").is_ok_and(|v| v == "0") {
                None
            } else {
                default_cache_dir()
            },
        }
    }
}

/// `VKPHONG_CACHE_DIR`, else `vkphong` in the platform's cache folder ([`dirs::cache_dir`]);
/// `None` where there is neither.
fn default_cache_dir() -> Option<std::path::PathBuf> {
    std::env::var_os("VKPHONG_CACHE_DIR")
        .filter(|dir| !dir.is_empty())
        .map(std::path::PathBuf::from)
        .or_else(|| dirs::cache_dir().map(|dir| dir.join("vkphong")))
}

/// How long each step of start-up took, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StartupTimings {
    /// Loading libvulkan and `vkCreateInstance` (with the layer, when validating).
    pub instance_ms: f64,
    /// Enumerating and choosing the physical device, `vkCreateDevice`, the allocator.
    pub device_ms: f64,
}

/// What teardown found: the numbers a test asserts to be zero.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TeardownReport {
    /// Validation errors over the context's whole life, including those the layer reports
    /// while the device and instance are destroyed (leaked objects).
    pub validation_errors: usize,
    /// Validation warnings, likewise.
    pub validation_warnings: usize,
    /// gpu-allocator allocations still alive when the allocator was destroyed.
    pub leaked_allocations: usize,
    /// Device objects dropped without being destroyed ([`gpu::undestroyed`]; 0 in builds
    /// without debug assertions). Process-wide, not per context: it counts every such object
    /// since the process started, so in a process that runs several renderers one leak shows
    /// in every later teardown.
    pub undestroyed_objects: usize,
}

/// Instance, device and allocator.
pub struct Context {
    /// The instance (and debug messenger).
    pub instance: Instance,
    /// The logical device and its queue.
    pub device: Device,
    /// Every buffer and image gets its memory here.
    pub allocator: ManuallyDrop<Allocator>,
    /// How long creating the instance and the device took.
    pub startup: StartupTimings,
}

impl Context {
    /// Offscreen: creates the instance, picks and creates the device, creates the allocator.
    pub fn new(options: &ContextOptions) -> Result<Self> {
        let start = Instant::now();
        let instance = Self::instance(options, Vec::new())?;
        let instance_ms = start.elapsed().as_secs_f64() * 1e3;
        match Self::with_instance(&instance, options, None) {
            Ok((device, allocator)) => Ok(Self::assemble(
                instance,
                device,
                allocator,
                start,
                instance_ms,
            )),
            Err(error) => {
                instance.destroy();
                Err(error)
            }
        }
    }

    #[cfg(feature = "window")]
    /// For a window, in the order Vulkan needs: the instance with `surface_extensions`, then
    /// the surface (`create_surface`, an instance-level object), then a device whose
    /// graphics queue can present to that surface — present support is a selection
    /// criterion, so a device that cannot present is never chosen (and one named with
    /// `VKPHONG_DEVICE` is rejected with the reason) — with `VK_KHR_swapchain`.
    pub fn with_surface(
        options: &ContextOptions,
        surface_extensions: &[*const c_char],
        create_surface: impl FnOnce(&Instance) -> Result<Surface>,
    ) -> Result<(Self, Surface)> {
        let start = Instant::now();
        let instance = Self::instance(options, surface_extensions.to_vec())?;
        let instance_ms = start.elapsed().as_secs_f64() * 1e3;
        let surface = match create_surface(&instance) {
            Ok(surface) => surface,
            Err(error) => {
                instance.destroy();
                return Err(error);
            }
        };
        match Self::with_instance(&instance, options, Some(&surface)) {
            Ok((device, allocator)) => {
                let context = Self::assemble(instance, device, allocator, start, instance_ms);
                Ok((context, surface))
            }
            Err(error) => {
                surface.destroy();
                instance.destroy();
                Err(error)
            }
        }
    }

    fn instance(
        options: &ContextOptions,
        surface_extensions: Vec<*const c_char>,
    ) -> Result<Instance> {
        Instance::new(&InstanceOptions {
            validation: options.validation,
            synchronization_validation: options.synchronization_validation,
            surface_extensions,
        })
    }

    fn assemble(
        instance: Instance,
        device: Device,
        allocator: Allocator,
        start: Instant,
        instance_ms: f64,
    ) -> Self {
        Self {
            instance,
            device,
            allocator: ManuallyDrop::new(allocator),
            startup: StartupTimings {
                instance_ms,
                device_ms: start.elapsed().as_secs_f64() * 1e3 - instance_ms,
            },
        }
    }

    /// Picks and creates the device (able to present to `surface`, if given) and the
    /// allocator.
    fn with_instance(
        instance: &Instance,
        options: &ContextOptions,
        surface: Option<&Surface>,
    ) -> Result<(Device, Allocator)> {
        let mut devices = device::enumerate(&instance.instance)?;
        if devices.is_empty() {
            return Err(Error::NoDevice);
        }
        if let Some(surface) = surface {
            mark_unable_to_present(&mut devices, surface)?;
        }
        let info = device::pick_physical_device(&devices, options.device.as_deref())?;
        let device = Device::new(&instance.instance, info, surface.is_some())?;
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.instance.clone(),
            device: device.device.clone(),
            physical_device: device.info.physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        match allocator {
            Ok(allocator) => Ok((device, allocator)),
            Err(error) => {
                device.destroy();
                Err(Error::Allocation {
                    what: "device's allocator".to_string(),
                    bytes: None,
                    cause: error,
                })
            }
        }
    }

    /// What device objects are destroyed with: this context's device and allocator.
    pub fn gpu(&mut self) -> Gpu<'_> {
        Gpu {
            device: &self.device.device,
            allocator: &mut self.allocator,
        }
    }

    /// The chosen device.
    pub fn device_info(&self) -> &DeviceInfo {
        &self.device.info
    }

    /// What the validation layer reported so far.
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.instance.validation_log()
    }

    /// Destroys allocator, device and instance, in that order. Every buffer, image and other
    /// device object must already be destroyed, so the GPU has nothing left to do (an owner
    /// that submitted work waited with `device::wait_idle` before destroying them): this does
    /// not wait again.
    pub fn destroy(mut self) -> TeardownReport {
        let leaked_allocations = self.allocator.generate_report().allocations.len();
        // SAFETY: taken exactly once; `self` is consumed, so it is never used again.
        drop(unsafe { ManuallyDrop::take(&mut self.allocator) });
        let log = self.instance.validation_log();
        self.device.destroy();
        self.instance.destroy();
        TeardownReport {
            validation_errors: log.error_count(),
            validation_warnings: log.warning_count(),
            leaked_allocations,
            undestroyed_objects: gpu::undestroyed(),
        }
    }
}

/// Marks every device whose graphics queue cannot present to `surface` as unsupported, with
/// the reason, so that [`device::pick_physical_device`] passes over it.
#[cfg(feature = "window")]
fn mark_unable_to_present(devices: &mut [DeviceInfo], surface: &Surface) -> Result<()> {
    for info in devices.iter_mut().filter(|d| d.unsupported.is_none()) {
        let Some(family) = info.graphics_queue_family else {
            continue;
        };
        if !surface.supports_present(info.physical_device, family)? {
            info.unsupported = Some("its graphics queue cannot present to this window".into());
        }
    }
    Ok(())
}

#[cfg(not(feature = "window"))]
fn mark_unable_to_present(_: &mut [DeviceInfo], surface: &Surface) -> Result<()> {
    match *surface {}
}
