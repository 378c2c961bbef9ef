//! The checks: code that judges the renderer and is never imported by it.
//!
//! [`oracle`] renders a [`crate::Scene`] on the CPU, in f64, from the scene's raw parameters
//! with its own matrices and its own lighting equation; [`compare`] judges a GPU image against
//! the oracle's [`oracle::Reference`]. The renderer (scene, uniforms, `vulkan/`, `window/`)
//! imports nothing from here, so a mistake in the renderer cannot be copied into its judge.

pub mod compare;
pub mod oracle;
