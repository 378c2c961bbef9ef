//! The `vkphong` binary as a user runs it, one process per run: `render`, `bench`, `info`,
//! `exercise`, the error messages and exit codes, what it leaves on disk, the best-practices
//! layer, and the short window soak. One test binary (each links the whole crate).
//!
//! Files: `cli.rs` (good and bad command lines), `usage.rs` (formats, messages, an empty
//! folder, the figures' commands), `help.rs` (every `--help` against its reviewed file under
//! help/, one meaning per option name), `exit_status.rs`, `verbosity.rs` (-q, -v, RUST_LOG),
//! `reports.rs` (completions, man pages, --json, figure's output), `bench.rs`,
//! `environment.rs` (the device and cache the tests assume), `exercises.rs`, `installed.rs`
//! (the exercises with the binary alone),
//! `best_practices.rs`, `soak.rs` (needs a display: `#[ignore]`d, run by `make test` under
//! Xvfb). Run one file's tests with a filter: `cargo test --release --test commands cli::`.

#[path = "../common/mod.rs"]
mod common;
#[path = "../common/window.rs"]
#[allow(dead_code)]
mod harness;

mod bench;
mod best_practices;
mod cli;
mod environment;
mod exercises;
mod exit_status;
mod help;
mod installed;
mod mistakes;
mod reports;
mod soak;
mod spirv;
mod usage;
mod verbosity;
mod vulkan_exercises;
