//! The reference solutions include `exercises/common/offscreen.rs` through this file, by the same
//! `#[path = "../common/offscreen.rs"]` as the exercises' starting programs: a solution copied over
//! its exercise's folder then builds unchanged.

#[path = "../../common/offscreen.rs"]
mod shared;
pub use shared::*;
