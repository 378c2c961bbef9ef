//! What a test sets on a window run, apart from what a user sets ([`super::WindowOptions`]).
//!
//! Owns nothing. Without the `test-hooks` feature [`TestHooks`] has no fields: the only value
//! is `TestHooks::default()`, every question below answers "no hook", and nothing reads the
//! environment. With it (every test build: Cargo.toml's dev-dependency on vkphong itself),
//! `vkphong window` reads the hooks from `VKPHONG_TEST_HOOKS`, `;`-separated:
//!
//! | entry | what it does |
//! |---|---|
//! | `inject-sync-hazard` | records one wrong barrier after the screenshot's copy (needs `--screenshot`): synchronization validation must report a hazard ([`transition_before_the_copy_ends`]) |
//! | `inject-surface-loss=acquire:N` / `present:N` | call N (from 0) of `vkAcquireNextImageKHR` / `vkQueuePresentKHR` reports `VK_ERROR_SURFACE_LOST_KHR` |
//! | `inject-gpu-hang=N` | holds the GPU back from frame N (from 0) for 3 s (`GPU_HOLD`), with fence waits timing out after 1 s |
//! | `inject-allocation-failure=NAME:N` | allocation N (from 0) of the buffer or image NAME fails (`window depth:0`) |
//! | `panel-redraw` | draws the panel's triangles over the scene every frame instead of copying its kept column |
//! | `panel-without-frame-time` | the panel's frame-time line stays at 0, so two runs of one script show the same panel |
//!
//! An environment variable rather than command-line switches: `cargo build --release` and
//! `cargo test --release` write the same `target/release/vkphong`, so a binary a test run
//! built is the one a user may run next; with the hooks in the environment its command line
//! and `--help` are the user's, byte for byte.

#[cfg(feature = "test-hooks")]
use crate::error::{Error, Result};
#[cfg(feature = "test-hooks")]
use crate::vulkan::faults::{self, SurfaceCall};
#[cfg(feature = "test-hooks")]
use crate::vulkan::readback::ImageUse;

/// The environment variable a test build of `vkphong window` reads its hooks from.
#[cfg(feature = "test-hooks")]
pub const ENV: &str = "VKPHONG_TEST_HOOKS";

/// The hooks a test sets on one window run (module docs); `TestHooks::default()`: none.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TestHooks {
    /// `inject-sync-hazard`.
    #[cfg(feature = "test-hooks")]
    pub sync_hazard: bool,
    /// `inject-surface-loss=CALL:N`.
    #[cfg(feature = "test-hooks")]
    pub surface_loss: Option<(SurfaceCall, u64)>,
    /// `inject-gpu-hang=N`.
    #[cfg(feature = "test-hooks")]
    pub gpu_hang: Option<u64>,
    /// `inject-allocation-failure=NAME:N`.
    #[cfg(feature = "test-hooks")]
    pub allocation_failure: Option<(String, usize)>,
    /// `panel-redraw`.
    #[cfg(feature = "test-hooks")]
    pub panel_redraw: bool,
    /// `panel-without-frame-time`.
    #[cfg(feature = "test-hooks")]
    pub panel_without_frame_time: bool,
}

impl TestHooks {
    /// Whether the panel is drawn every frame instead of kept (`panel-redraw`).
    pub(crate) fn panel_redraw(&self) -> bool {
        #[cfg(feature = "test-hooks")]
        let answer = self.panel_redraw;
        #[cfg(not(feature = "test-hooks"))]
        let answer = false;
        answer
    }

    /// Whether the panel shows the frame time (not under `panel-without-frame-time`).
    pub(crate) fn panel_frame_time(&self) -> bool {
        #[cfg(feature = "test-hooks")]
        let answer = !self.panel_without_frame_time;
        #[cfg(not(feature = "test-hooks"))]
        let answer = true;
        answer
    }
}

#[cfg(feature = "test-hooks")]
impl TestHooks {
    /// The hooks [`ENV`] names; none when it is unset or empty.
    pub fn from_env() -> Result<Self> {
        match std::env::var(ENV) {
            Ok(text) => Self::parse(&text),
            Err(std::env::VarError::NotPresent) => Ok(Self::default()),
            Err(error) => Err(Error::InvalidInput(format!("{ENV}: {error}"))),
        }
    }

    /// Parses `entry;entry;…` (module docs).
    pub fn parse(text: &str) -> Result<Self> {
        let mut hooks = Self::default();
        for entry in text.split(';').map(str::trim).filter(|e| !e.is_empty()) {
            let (name, value) = match entry.split_once('=') {
                Some((name, value)) => (name, Some(value)),
                None => (entry, None),
            };
            let invalid = |why: &str| Error::InvalidInput(format!("{ENV}: {entry:?}: {why}"));
            match (name, value) {
                ("inject-sync-hazard", None) => hooks.sync_hazard = true,
                ("panel-redraw", None) => hooks.panel_redraw = true,
                ("panel-without-frame-time", None) => hooks.panel_without_frame_time = true,
                ("inject-gpu-hang", Some(n)) => {
                    hooks.gpu_hang = Some(n.parse().map_err(|_| invalid("expected a frame"))?)
                }
                ("inject-surface-loss", Some(value)) => {
                    let (call, n) = value.split_once(':').ok_or_else(|| invalid("CALL:N"))?;
                    let call = match call {
                        "acquire" => SurfaceCall::Acquire,
                        "present" => SurfaceCall::Present,
                        _ => return Err(invalid("expected acquire:N or present:N")),
                    };
                    let n = n
                        .parse()
                        .map_err(|_| invalid("expected a number after ':'"))?;
                    hooks.surface_loss = Some((call, n));
                }
                ("inject-allocation-failure", Some(value)) => {
                    let (what, n) = value.rsplit_once(':').ok_or_else(|| invalid("NAME:N"))?;
                    let n = n
                        .parse()
                        .map_err(|_| invalid("expected a number after ':'"))?;
                    hooks.allocation_failure = Some((what.to_string(), n));
                }
                _ => {
                    return Err(invalid(
                        "no such test hook (see vkphong::window::test_hooks)",
                    ))
                }
            }
        }
        Ok(hooks)
    }

    /// Sets the thread-local switches of [`crate::vulkan::faults`] these hooks name, on the
    /// thread that runs the event loop (winit's: the main thread).
    pub(crate) fn arm(&self) {
        faults::lose_surface_at(self.surface_loss);
        faults::fail_allocation_named(self.allocation_failure.clone());
        if self.gpu_hang.is_some() {
            // Shorter than the hold, so that a wait times out before the GPU catches up.
            faults::set_fence_timeout(Some(std::time::Duration::from_secs(1)));
        }
    }
}

#[cfg(all(test, feature = "test-hooks"))]
mod tests {
    use super::*;

    #[test]
    fn every_hook_parses_and_a_wrong_one_is_refused() {
        let hooks = TestHooks::parse(
            "inject-sync-hazard; panel-redraw;panel-without-frame-time;inject-gpu-hang=3;\
             inject-surface-loss=present:2;inject-allocation-failure=window depth:1",
        )
        .unwrap();
        assert_eq!(
            hooks,
            TestHooks {
                sync_hazard: true,
                surface_loss: Some((SurfaceCall::Present, 2)),
                gpu_hang: Some(3),
                allocation_failure: Some(("window depth".to_string(), 1)),
                panel_redraw: true,
                panel_without_frame_time: true,
            }
        );
        assert_eq!(TestHooks::parse("").unwrap(), TestHooks::default());
        for wrong in [
            "inject-gpu-hang",
            "inject-gpu-hang=x",
            "inject-surface-loss=swap:1",
            "inject-allocation-failure=depth",
            "panel-redraw=1",
            "inject-everything",
        ] {
            assert!(TestHooks::parse(wrong).is_err(), "{wrong}");
        }
    }
}

/// `inject-sync-hazard`'s step after the screenshot's copy: moves the image on to
/// `TRANSFER_DST_OPTIMAL` with an empty first scope, so the layout transition (a write) is
/// not ordered after the copy that reads the image: a write-after-read hazard that only
/// synchronization validation notices. The steps after it see the image as copied into, so
/// their own barriers are right. (The layer of Vulkan SDK 1.3.239 does not yet track dynamic
/// rendering's attachment writes, so a hazard around the draw itself would go unreported.)
#[cfg(feature = "test-hooks")]
pub fn transition_before_the_copy_ends(
    device: &ash::Device,
    cmd: ash::vk::CommandBuffer,
    image: ash::vk::Image,
    last_use: ImageUse,
) -> ImageUse {
    use ash::vk;
    let wrong = crate::vulkan::barriers::image_barrier(
        image,
        vk::ImageAspectFlags::COLOR,
        // The mistake, on purpose: the copy's stage belongs here.
        (vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE),
        ImageUse::CopyDestination.scope(),
        (last_use.layout(), ImageUse::CopyDestination.layout()),
    );
    crate::vulkan::barriers::pipeline_barrier(device, cmd, &[wrong]);
    ImageUse::CopyDestination
}
