//! The interactive window: the offscreen renderer's scene and draw, presented with a swapchain.
//!
//! | module | owns |
//! |---|---|
//! | [`resize`] | nothing: when to rebuild the swapchain (unit-tested with a fake surface) |
//! | [`controls`] | nothing: keys and mouse → [`controls::Action`] → changes to the scene |
//! | [`marker`] | nothing: the light marker's mesh |
//! | [`script`] | nothing: the test mode's per-frame input |

pub mod controls;
pub mod marker;
pub mod resize;
pub mod script;

pub use controls::CONTROLS;
