//! What the binary prints about itself: errors with each cause once, counts in English, and
//! the library's `log` warnings on stderr.

/// The error and its causes, each named once. Many errors (ours, `image`'s, `std::io`'s
/// wrappers) put their cause in their own message *and* return it as `source()`; printing
/// the chain with `{:#}` would then say it twice ("No such file or directory (os error 2):
/// No such file or directory (os error 2)"). A cause already in the message is left out.
pub fn describe(error: &anyhow::Error) -> String {
    let mut message = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !message.contains(&cause) {
            message = format!("{message}: {cause}");
        }
    }
    message
}

/// `1 triangle`, `2 triangles`.
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Prints the library's `log` warnings and errors (a mesh repaired on load, a cache not
/// saved) on stderr as `vkphong: warning: …`.
pub fn print_warnings() {
    struct Stderr;
    impl log::Log for Stderr {
        fn enabled(&self, metadata: &log::Metadata) -> bool {
            metadata.level() <= log::Level::Warn
        }
        fn log(&self, record: &log::Record) {
            if self.enabled(record.metadata()) {
                let level = match record.level() {
                    log::Level::Error => "error",
                    _ => "warning",
                };
                eprintln!("vkphong: {level}: {}", record.args());
            }
        }
        fn flush(&self) {}
    }
    if log::set_logger(&Stderr).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
}

/// A closed pipe (`vkphong info | head -1`) ends the program quietly, as it ends any Unix
/// tool, instead of `println!` panicking on `EPIPE`: Rust ignores SIGPIPE by default, and
/// this puts back the default action.
pub fn quiet_on_closed_pipe() {
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
