//! What the window stages (`examples/02-present.rs` … `examples/05-depth-and-phong.rs`) check
//! about themselves, and their options: the validation messenger that prints and counts the
//! layer's messages, so that the exit status says whether the layer complained; and `--frames
//! N`, to stop after N frames. Each stage includes this file with
//! `#[path = "course/checks.rs"] mod checks;`.

#![allow(dead_code)] // not every stage reads every option

use std::error::Error;
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};

use ash::vk;
use clap::Parser;

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// The stages' command line.
#[derive(Parser)]
pub struct Options {
    /// Stop by itself after this many frames (else run until Escape or close).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Stage 5: cull no faces, so that only the depth test hides the sphere's far side.
    #[arg(long)]
    pub no_cull: bool,
}

impl Options {
    /// The options, from the command line (clap prints the usage and exits on a bad one).
    pub fn from_command_line() -> Options {
        Options::parse()
    }
}

/// The process's exit status: failure, with the error printed, if `result` is one.
pub fn exit_code(result: Result<()>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            std::process::ExitCode::FAILURE
        }
    }
}

// ## Validation: a messenger that prints and counts ----------------------------------------

static VALIDATION_ERRORS: AtomicUsize = AtomicUsize::new(0);

/// Called by the validation layer, on whichever thread made the offending call.
unsafe extern "system" fn on_validation_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    _user: *mut c_void,
) -> vk::Bool32 {
    let is_error = severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR);
    if is_error {
        VALIDATION_ERRORS.fetch_add(1, Ordering::Relaxed);
    }
    // SAFETY: the layer passes a valid callback-data struct whose message is a C string,
    // both alive for the duration of this call.
    let message = unsafe { data.as_ref().and_then(|d| d.message_as_c_str()) };
    let message = message.map_or("(no message)".into(), CStr::to_string_lossy);
    let label = if is_error { "error" } else { "warning" };
    eprintln!("validation {label}: {message}");
    // VK_FALSE: go on with the call. The spec asks applications to return it (VK_TRUE is
    // reserved for layer development).
    vk::FALSE
}

/// Warnings and errors of every kind go to `on_validation_message`.
pub fn messenger_info() -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_validation_message))
}

/// Prints the summary line the tests read; an error if the layer reported any.
pub fn finish(frames: u64) -> Result<()> {
    let errors = VALIDATION_ERRORS.load(Ordering::Relaxed);
    println!("frames: {frames}, validation errors: {errors}");
    if errors > 0 {
        return Err(format!("the validation layer reported {errors} error(s)").into());
    }
    Ok(())
}
