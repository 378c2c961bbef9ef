//! What the binary prints about itself: errors with what to do about them, counts in
//! English, and the `log` records of the library and its dependencies on stderr.

use std::io::Write;

use vkphong::Renderer;

use crate::args::Verbosity;
use crate::exit::Failure;

/// The error as the user reads it: its message and its causes (the library's errors name
/// each cause once, in their own message), then what to do about it where the binary knows.
pub fn describe(error: &anyhow::Error) -> String {
    let message = format!("{error:#}");
    match error.downcast_ref::<vkphong::Error>().and_then(advice) {
        Some(advice) => format!("{message}{advice}"),
        None => message,
    }
}

/// The rest of the message for an error the user fixes by installing something or running
/// another command: the library says what is missing, the program says what to do.
fn advice(error: &vkphong::Error) -> Option<&'static str> {
    use vkphong::Error;
    Some(match error {
        Error::NoLoader(_) => {
            "; install one, e.g. `apt-get install libvulkan1 mesa-vulkan-drivers`"
        }
        Error::NoDevice => {
            "; install a driver, e.g. `apt-get install mesa-vulkan-drivers` (lavapipe, a CPU driver)"
        }
        Error::NoValidationLayer => {
            "; install it, e.g. `apt-get install vulkan-validationlayers`"
        }
        Error::NoDisplay(_) => {
            ". Without one, render to a file instead: `vkphong render --out vkphong.png`"
        }
        Error::Shader(vkphong::shaders::ShaderError::CompilerMissing { .. }) => {
            "; install it, e.g. `apt-get install glslc`"
        }
        _ => return None,
    })
}

/// `vkphong: device NAME (TYPE), driver DRIVER`, the device a command renders with.
pub fn log_device(renderer: &Renderer) {
    let info = renderer.device_info();
    log::info!(
        "device {} ({}), driver {}",
        info.name,
        info.type_name(),
        info.driver
    );
}

/// Fails the command, as a failed check, when the validation layer reported an error during
/// the run.
pub fn check_teardown(report: &vkphong::TeardownReport) -> anyhow::Result<()> {
    if report.validation_errors > 0 {
        let errors = count(report.validation_errors, "validation error");
        return Err(Failure::Check(format!("{errors} (see above)")).into());
    }
    Ok(())
}

/// `1 triangle`, `2 triangles`.
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Prints the `log` records on stderr through env_logger: vkphong's own as `vkphong: …`
/// (what it did), `vkphong: warning: …` (a mesh repaired on load, a cache not saved) or
/// `vkphong: error: …`, a dependency's under its target and level, e.g.
/// `vkphong: warning: [sctk_adwaita::config ERROR] XDG Settings Portal did not return …`.
///
/// Which records print: by default vkphong's from Info up and the dependencies' from Warn
/// up; `-q` errors only; each `-v` one level more of both. `RUST_LOG`, when set, decides
/// instead (env_logger's syntax: `RUST_LOG=debug`, `RUST_LOG=vkphong=trace,winit=warn`).
pub fn init_logger(verbosity: &Verbosity) {
    use log::LevelFilter::{Debug, Error, Info, Trace, Warn};
    let mut builder = env_logger::Builder::new();
    match std::env::var("RUST_LOG") {
        Ok(filters) if !filters.is_empty() => {
            builder.parse_filters(&filters);
        }
        _ => {
            let (ours, theirs) = match (verbosity.quiet, verbosity.verbose) {
                (true, _) => (Error, Error),
                (false, 0) => (Info, Warn),
                (false, 1) => (Debug, Info),
                (false, 2) => (Trace, Debug),
                (false, _) => (Trace, Trace),
            };
            builder.filter_level(theirs).filter_module("vkphong", ours);
        }
    }
    builder.format(|out, record| {
        // The module that logged, which a record's `target:` cannot disguise.
        let module = record.module_path().unwrap_or(record.target());
        let line = log_line(record.level(), module, record.target(), record.args());
        writeln!(out, "{line}")
    });
    // Only fails when a logger is already set, and none is before `main` sets this one.
    let _ = builder.try_init();
}

/// The line a record prints as. `vkphong: error:` says that vkphong itself failed, so only
/// vkphong's own Error records print so. A dependency's record is a warning whatever its
/// level, because a dependency's failure that vkphong cannot go on without comes back as an
/// `Err` from the call that needed it, and ends the program with `vkphong: error:`; what the
/// dependency only logs, vkphong has gone on past (winit's Wayland decorations log at Error
/// level that the desktop's settings portal did not answer, then draw the light theme).
/// The record's own target and level stay in the brackets, for a report to that crate.
fn log_line(
    level: log::Level,
    module: &str,
    target: &str,
    message: &dyn std::fmt::Display,
) -> String {
    // The library's crate and this binary's are both named `vkphong`.
    let ours = module.split("::").next() == Some("vkphong");
    match (ours, level) {
        (true, log::Level::Error) => format!("vkphong: error: {message}"),
        (true, log::Level::Warn) => format!("vkphong: warning: {message}"),
        (true, log::Level::Info) => format!("vkphong: {message}"),
        (true, _) => format!("vkphong: {}: {message}", level.as_str().to_lowercase()),
        (false, log::Level::Error | log::Level::Warn) => {
            format!("vkphong: warning: [{target} {level}] {message}")
        }
        // Asked for with -v or RUST_LOG: the dependency's own words, nothing to warn about.
        (false, _) => format!("vkphong: [{target} {level}] {message}"),
    }
}

/// A closed pipe (`vkphong info | head -1`) ends the program quietly, as it ends any Unix
/// tool, instead of `println!` panicking on `EPIPE`: Rust ignores SIGPIPE by default, and
/// this puts back the default action. Unix only: other systems have no SIGPIPE.
pub fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// A bar of `len` steps on stderr, `[####   ]` then `template`'s indicatif fields: drawn on a
/// terminal only (indicatif draws nothing where stderr is a file or a pipe), and not with `-q`.
pub fn progress_bar(
    len: usize,
    template: &str,
    quiet: bool,
) -> anyhow::Result<indicatif::ProgressBar> {
    if quiet {
        return Ok(indicatif::ProgressBar::hidden());
    }
    let bar = indicatif::ProgressBar::new(len as u64);
    let style = indicatif::ProgressStyle::with_template(&format!("[{{bar:30}}] {template}"))?;
    bar.set_style(style.progress_chars("#  "));
    Ok(bar)
}

#[cfg(test)]
mod tests {
    use super::log_line;
    use log::Level;

    #[test]
    fn only_vkphong_s_own_errors_print_as_errors() {
        let line = |level, module| log_line(level, module, "a::target", &"message");
        assert_eq!(
            line(Level::Error, "vkphong::vulkan::memory"),
            "vkphong: error: message"
        );
        assert_eq!(
            line(Level::Warn, "vkphong::mesh::obj"),
            "vkphong: warning: message"
        );
        assert_eq!(
            line(Level::Error, "sctk_adwaita::config"),
            "vkphong: warning: [a::target ERROR] message"
        );
        assert_eq!(
            line(Level::Warn, "gpu_allocator::vulkan"),
            "vkphong: warning: [a::target WARN] message"
        );
        // What -v adds: vkphong's steps plainly, a dependency's under its target and level.
        assert_eq!(line(Level::Info, "vkphong::render"), "vkphong: message");
        assert_eq!(
            line(Level::Debug, "vkphong::vulkan"),
            "vkphong: debug: message"
        );
        assert_eq!(
            line(Level::Info, "winit::platform"),
            "vkphong: [a::target INFO] message"
        );
        // A crate whose name only begins with vkphong's is a dependency.
        assert_eq!(
            line(Level::Error, "vkphong_extra"),
            "vkphong: warning: [a::target ERROR] message"
        );
    }
}
