//! The reference solutions include `exercises/common/windowed.rs` through this file, by the same
//! `#[path = "../common/windowed.rs"]` as the exercises' starting programs: a solution copied over
//! its exercise's folder then builds unchanged.

#[path = "../../common/windowed.rs"]
mod shared;
pub use shared::*;
