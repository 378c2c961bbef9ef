//! The Vulkan instance and, when validation is on, the debug messenger.
//!
//! Owns: `VkInstance`, `VkDebugUtilsMessengerEXT`. Destroyed by [`Instance::destroy`]: the
//! messenger first, then the instance, after every device made from it is gone.
//!
//! The messenger counts every message of severity error in a [`ValidationLog`] that outlives
//! the instance, so a test can assert "zero validation errors" even for the messages the
//! layer prints while the device is being destroyed (that is where it reports leaked objects).
//! Each message is also a `log` record, an error or a warning as the layer rates it, which
//! the `vkphong` binary prints as `vkphong: error: validation layer: Validation Error: [ VUID… ]`.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use ash::{ext, khr, vk};

use crate::error::{Error, Result, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// What the validation layer said. Shared between the messenger callback and the caller.
#[derive(Debug, Default)]
pub struct ValidationLog {
    errors: AtomicUsize,
    warnings: AtomicUsize,
    messages: Mutex<Vec<String>>,
}

impl ValidationLog {
    /// Number of messages of severity error so far.
    pub fn error_count(&self) -> usize {
        self.errors.load(Ordering::SeqCst)
    }

    /// Number of messages of severity warning so far.
    pub fn warning_count(&self) -> usize {
        self.warnings.load(Ordering::SeqCst)
    }

    /// The error and warning messages so far, oldest first.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, message: String) {
        // An error of the layer's is vkphong's own: a call that broke a rule of the spec,
        // which fails the run at teardown.
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::SeqCst);
            log::error!("validation layer: {message}");
        } else {
            self.warnings.fetch_add(1, Ordering::SeqCst);
            log::warn!("validation layer: {message}");
        }
        if let Ok(mut messages) = self.messages.lock() {
            messages.push(message);
        }
    }
}

/// Called by the validation layer, possibly from a driver thread.
///
/// # Safety
/// `user_data` is the `ValidationLog` that [`Instance::new`] registered, kept alive by the
/// `Arc` in [`Instance`] until the messenger is destroyed.
unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call.
    let message = unsafe { data.as_ref() }
        .and_then(|d| unsafe { d.message_as_c_str() })
        .map(|m| m.to_string_lossy().into_owned())
        .unwrap_or_default();
    // SAFETY: see the function's safety section.
    if let Some(log) = unsafe { (user_data as *const ValidationLog).as_ref() } {
        log.record(severity, message);
    }
    // Returning FALSE lets the call that triggered the message go on, as the spec requires.
    vk::FALSE
}

/// How the instance is created.
#[derive(Clone, Debug, Default)]
pub struct InstanceOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` and count its messages.
    pub validation: bool,
    /// Also enable the layer's synchronization validation (`VK_EXT_validation_features`).
    pub synchronization_validation: bool,
    /// Instance extensions a window surface needs (from `ash_window`), empty offscreen.
    pub surface_extensions: Vec<*const std::ffi::c_char>,
}

/// The loader entry, the instance, and the optional debug messenger.
pub struct Instance {
    /// Function pointers of the Vulkan loader (`libvulkan.so.1`, loaded at run time).
    pub entry: ash::Entry,
    /// The `VkInstance` and its function table.
    pub instance: ash::Instance,
    debug: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    log: Arc<ValidationLog>,
    portability_enumeration: bool,
}

impl Instance {
    /// Loads the Vulkan loader and creates an instance for Vulkan 1.3.
    pub fn new(options: &InstanceOptions) -> Result<Self> {
        // SAFETY: loading libvulkan runs its initialisers; we trust the system's loader.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::NoLoader(e.to_string()))?;
        if options.validation && !layer_available(&entry)? {
            return Err(Error::NoValidationLayer);
        }
        let log = Arc::new(ValidationLog::default());

        let app_info = vk::ApplicationInfo::default()
            .application_name(c"vkphong")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"vkphong")
            // The highest Vulkan version this program uses: dynamic rendering and
            // synchronization2 are core in 1.3.
            .api_version(vk::API_VERSION_1_3);

        let mut layers = Vec::new();
        let mut extensions = options.surface_extensions.clone();
        // Portability drivers (MoltenVK on macOS, some layered drivers) implement only a
        // subset of Vulkan and are listed only to an application that asks for them with
        // VK_KHR_portability_enumeration and ENUMERATE_PORTABILITY_KHR: a loader rule
        // (since loader 1.3.216), not a driver quirk. Where the loader offers the extension
        // we ask; full drivers such as lavapipe are listed either way.
        let portability_enumeration =
            instance_extension_available(&entry, khr::portability_enumeration::NAME)?;
        if portability_enumeration {
            extensions.push(khr::portability_enumeration::NAME.as_ptr());
        }
        if options.validation {
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ext::debug_utils::NAME.as_ptr());
        }

        // Messages from vkCreateInstance/vkDestroyInstance themselves go to a messenger
        // chained into the create-info, since no messenger object exists yet then.
        let mut messenger_info = messenger_create_info(&log);
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let mut create_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if portability_enumeration {
            create_info = create_info.flags(vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR);
        }
        if options.validation {
            create_info = create_info.push_next(&mut messenger_info);
            if options.synchronization_validation {
                create_info = create_info.push_next(&mut features);
            }
        }
        // SAFETY: every pointer in create_info refers to locals that outlive the call.
        let instance =
            unsafe { entry.create_instance(&create_info, None) }.map_err(
                |result| match result {
                    vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDevice,
                    result => Error::from_vk("vkCreateInstance", result),
                },
            )?;

        let debug = if options.validation {
            match create_messenger(&entry, &instance, &log) {
                Ok(debug) => Some(debug),
                Err(error) => {
                    // SAFETY: nothing else was created from this instance yet, and no other
                    // thread has it.
                    unsafe { instance.destroy_instance(None) };
                    return Err(error);
                }
            }
        } else {
            None
        };
        Ok(Self {
            entry,
            instance,
            debug,
            log,
            portability_enumeration,
        })
    }

    /// What the validation layer has reported (all zero when validation is off).
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        Arc::clone(&self.log)
    }

    /// Whether the instance was created with `VK_KHR_portability_enumeration` (the loader
    /// offered it), so that portability drivers such as MoltenVK are listed too.
    pub fn portability_enumeration(&self) -> bool {
        self.portability_enumeration
    }

    /// Whether the debug messenger is installed.
    pub fn validation_enabled(&self) -> bool {
        self.debug.is_some()
    }

    /// Destroys the messenger, then the instance. Every child object must be gone.
    pub fn destroy(self) {
        // SAFETY: the caller destroyed every device; the messenger belongs to this instance.
        unsafe {
            if let Some((loader, messenger)) = &self.debug {
                loader.destroy_debug_utils_messenger(*messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// The debug messenger that counts the validation layer's messages into `log` for the rest
/// of the instance's life.
fn create_messenger(
    entry: &ash::Entry,
    instance: &ash::Instance,
    log: &Arc<ValidationLog>,
) -> Result<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)> {
    let loader = ext::debug_utils::Instance::new(entry, instance);
    let info = messenger_create_info(log);
    // SAFETY: the instance was created with VK_EXT_debug_utils enabled; `info` points at
    // `log`, which the instance keeps alive until the messenger is destroyed.
    let messenger = unsafe { loader.create_debug_utils_messenger(&info, None) }
        .vk("vkCreateDebugUtilsMessengerEXT")?;
    Ok((loader, messenger))
}

fn messenger_create_info(
    log: &Arc<ValidationLog>,
) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        // Info and verbose messages are chatty; errors and warnings are what we act on.
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(Arc::as_ptr(log) as *mut c_void)
}

/// Whether the loader (or an implicit layer) offers the instance extension `name`.
fn instance_extension_available(entry: &ash::Entry, name: &CStr) -> Result<bool> {
    // SAFETY: a global command; needs no instance.
    let extensions = unsafe { entry.enumerate_instance_extension_properties(None) }
        .vk("vkEnumerateInstanceExtensionProperties")?;
    Ok(extensions
        .iter()
        .any(|extension| extension.extension_name_as_c_str() == Ok(name)))
}

fn layer_available(entry: &ash::Entry) -> Result<bool> {
    // SAFETY: a global command; needs no instance.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .vk("vkEnumerateInstanceLayerProperties")?;
    Ok(layers
        .iter()
        .any(|layer| layer.layer_name_as_c_str() == Ok(VALIDATION_LAYER)))
}

/// The loader's Vulkan version, e.g. "1.3.239".
pub fn instance_version(entry: &ash::Entry) -> Result<String> {
    // SAFETY: a global command; needs no instance.
    let version = unsafe { entry.try_enumerate_instance_version() }
        .vk("vkEnumerateInstanceVersion")?
        .unwrap_or(vk::API_VERSION_1_0);
    Ok(version_string(version))
}

/// Formats a packed Vulkan version number.
pub fn version_string(version: u32) -> String {
    format!(
        "{}.{}.{}",
        vk::api_version_major(version),
        vk::api_version_minor(version),
        vk::api_version_patch(version)
    )
}
