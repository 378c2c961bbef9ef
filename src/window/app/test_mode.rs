//! The test mode's side of the app: one scripted step per frame, when to stop, when to give up.
//!
//! Owns nothing: these are `App` methods kept apart from the event handling a person drives.

use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::App;
use crate::error::Error;
use crate::window::controls::{self, Action};
use crate::window::presenter::Presenter;
use crate::window::script::Step;

/// Frames the test mode waits, past `--frames` and the script, for the window to reach its
/// requested size before giving up.
const SETTLE_FRAMES: u64 = 600;

impl App {
    /// Test mode: this frame's scripted input, through the same paths as real input.
    pub(super) fn take_script_step(&mut self, event_loop: &ActiveEventLoop) {
        let Some(step) = self.script.next_step() else {
            return;
        };
        match step {
            Step::Key(key) => {
                if let Some(action) = controls::action_for_key(&key) {
                    self.act(event_loop, action);
                }
            }
            Step::Drag(dx, dy) => self.act(event_loop, Action::Orbit { dx, dy }),
            Step::Wheel(notches) => self.act(event_loop, Action::Zoom(notches)),
            Step::Resize(sizes) => {
                for (width, height) in sizes {
                    let applied = self
                        .window
                        .as_ref()
                        .and_then(|w| w.request_inner_size(PhysicalSize::new(width, height)));
                    // X11 answers later with a Resized event; some platforms apply at once.
                    if let Some(size) = applied {
                        self.resized(size);
                    }
                }
            }
            Step::Minimise => self.resized(PhysicalSize::new(0, 0)),
            Step::Restore => {
                if let Some(size) = self.window.as_ref().map(Window::inner_size) {
                    self.resized(size);
                }
            }
        }
    }

    /// Test mode: whether this frame is the last one (and gets the `--screenshot`).
    pub(super) fn is_final_frame(&self) -> bool {
        let Some(frames) = self.options.frames else {
            return false;
        };
        if !self.script.is_empty() || self.stats.frames_presented + 1 < frames {
            return false;
        }
        let wanted = (self.options.width, self.options.height);
        let window = self.presenter.as_ref().map(|p| p.sizes().1);
        !self.script_resizes || window.is_some_and(|w| (w.width, w.height) == wanted)
    }

    /// Test mode: give up if the window never reaches its requested size.
    pub(super) fn check_settling(&mut self, event_loop: &ActiveEventLoop) {
        let Some(frames) = self.options.frames else {
            return;
        };
        let limit = frames + self.script_length_bound() + SETTLE_FRAMES;
        if self.stats.frames_presented + self.stats.resize.skipped_frames > limit {
            let (live, window) = self
                .presenter
                .as_ref()
                .map(Presenter::sizes)
                .unwrap_or_default();
            let error = Error::Window(format!(
                "test mode: the window did not settle at {}×{} (window {}×{}, swapchain {:?})",
                self.options.width, self.options.height, window.width, window.height, live
            ));
            self.fail(event_loop, error);
        }
        if let Some(presenter) = &self.presenter {
            self.stats.resize = presenter.counters();
        }
    }

    fn script_length_bound(&self) -> u64 {
        self.options.script.resize_count() as u64 + 100
    }
}
