//! The tools built on the renderer: what the `vkphong` command does besides drawing.
//!
//! | module | what |
//! |---|---|
//! | [`cli`] | the command line's scene options and how they become a [`crate::Scene`] |
//! | [`bench`](mod@bench) | `vkphong bench`: fixed scenes, timed the same way every time |
//! | [`animation`] | many frames to PNG files, serially or overlapped |
//! | [`exercise`] | `vkphong exercise`: shader exercises the oracle checks |
//! | [`figures`] | the documentation's pictures (`vkphong figure`) |
//! | [`process`] | process set-up: keeping the driver's freed memory in the heap |
//!
//! Arrows point down only: these modules use the renderer (`crate::renderer`,
//! `crate::scene`, `crate::output`, …) and, for the exercises, the checks
//! (`crate::check`); nothing in the renderer imports them.

pub mod animation;
pub mod bench;
#[cfg(feature = "cli")]
pub mod cli;
pub mod exercise;
pub mod figures;
pub mod process;
