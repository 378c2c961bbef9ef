//! The interactive window, tested in a real window (Xvfb under `make test`) on lavapipe.
//!
//! Every window here runs with synchronization validation on and must end with zero
//! validation errors and zero leaked allocations (the binary's summary line says so). The
//! screenshots come from the swapchain image (`--screenshot`, or the `P` key) and are compared
//! with the offscreen renderer's image of the same scene and size, within 2/255 per channel.
//!
//! The tests that open a window are `#[ignore]`d, so a plain `cargo test` lists them as
//! ignored instead of passing them unrun; `make test` runs them (`-- --include-ignored`)
//! under Xvfb. Run without a display they fail and say so. The display (X11 or Wayland) is
//! chosen in one place, `harness::Display::find`.
//!
//! Files: `area.rs` (the scene beside the panel), `breakdown.rs` (the frame's steps add up),
//! `exact.rs` (the window's image), `exercise.rs` (`--exercise N`), `input.rs` (scripted and real input), `meshes.rs` (meshes loaded while it runs),
//! `messages.rs` (what it says on stderr, and what `-q` leaves), `reload.rs` (live reload), `panel.rs` (the parameter panel); the harness is `tests/common/window.rs`.

#[path = "../common/mod.rs"]
mod common;
#[path = "../common/window.rs"]
mod harness;

mod area;
mod breakdown;
mod exact;
mod exercise;
mod faults;
mod input;
mod meshes;
mod messages;
mod panel;
mod reload;
mod wayland;
