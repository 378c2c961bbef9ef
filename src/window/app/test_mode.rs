//! The unattended run's side of the app: one scripted step per frame, when to stop, when to
//! give up.
//!
//! Owns nothing: these are `App` methods kept apart from the event handling a person drives.
//! The steps only tests take (`ui:` clicks, `wait:`) exist with the `test-hooks` feature.

#[cfg(feature = "test-hooks")]
use std::time::{Duration, Instant};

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
/// How long a `wait:PATH` step waits for its file before the run fails.
#[cfg(feature = "test-hooks")]
const WAIT_TIMEOUT: Duration = Duration::from_secs(60);
/// A nap per frame while a `wait:PATH` step waits, so the test editing files gets the CPU.
#[cfg(feature = "test-hooks")]
const WAIT_NAP: Duration = Duration::from_millis(10);

impl App {
    /// Test mode: this frame's scripted input, through the same paths as real input.
    pub(super) fn take_script_step(&mut self, event_loop: &ActiveEventLoop) {
        #[cfg(feature = "test-hooks")]
        if let Some(panel) = self.panel.as_mut() {
            panel.release_scripted_click();
        }
        #[cfg(feature = "test-hooks")]
        if self.hold_script_step(event_loop) {
            return;
        }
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
            #[cfg(feature = "test-hooks")]
            Step::Wait(_) => self.wait_started = None,
            #[cfg(feature = "test-hooks")]
            Step::Drop(path) => self.load_mesh(event_loop, &path),
            #[cfg(feature = "test-hooks")]
            Step::Type(text) => {
                if let Some(panel) = self.panel.as_mut() {
                    panel.type_text(&text);
                }
            }
            #[cfg(feature = "test-hooks")]
            Step::Ui { widget, fraction } => {
                let clicked = match self.panel.as_mut() {
                    Some(panel) => panel.click(&widget, fraction),
                    None => Ok(()),
                };
                if let Err(error) = clicked {
                    self.fail(event_loop, error);
                }
            }
        }
    }

    /// Whether the next step waits (test hooks): a `wait:PATH` for its file, a click on the
    /// panel until the panel was laid out (its widgets have places) and the click before it
    /// was released.
    #[cfg(feature = "test-hooks")]
    fn hold_script_step(&mut self, event_loop: &ActiveEventLoop) -> bool {
        match self.script.peek() {
            Some(Step::Wait(path)) if !path.exists() => {
                let path = path.clone();
                self.keep_waiting(event_loop, &path);
                true
            }
            // A click on the panel (or typing into the field it focused) waits until the panel
            // was laid out (its widgets have places) and the click before it was released.
            Some(Step::Ui { .. } | Step::Type(_)) => self
                .panel
                .as_ref()
                .is_some_and(|p| p.visible() && (p.runs == 0 || p.clicking())),
            _ => false,
        }
    }

    /// A `wait:PATH` step whose file is not there yet: draw on, fail after [`WAIT_TIMEOUT`].
    #[cfg(feature = "test-hooks")]
    fn keep_waiting(&mut self, event_loop: &ActiveEventLoop, path: &std::path::Path) {
        let started = *self.wait_started.get_or_insert_with(Instant::now);
        self.waited_frames += 1;
        if started.elapsed() > WAIT_TIMEOUT {
            let error = Error::Window(format!(
                "test mode: wait:{} — the file did not appear within {} s",
                path.display(),
                WAIT_TIMEOUT.as_secs()
            ));
            return self.fail(event_loop, error);
        }
        std::thread::sleep(WAIT_NAP);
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
        // Frames drawn while a `wait:` step waited do not count.
        let limit = frames + self.script_length_bound() + SETTLE_FRAMES + self.waited_frames;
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
