//! The winit application: window events in, frames out.
//!
//! Owns: the winit `Window` and the [`Presenter`] drawing into it. The presenter (and with
//! it the surface) is shut down in `ApplicationHandler::exiting` (`app/events.rs`), before
//! the window it was made from is dropped.
//!
//! Errors cannot be returned from winit's callbacks: the first one is kept, the event loop
//! is told to exit, and [`App::finish`] hands it back to [`crate::window::run`]. A shader
//! that does not compile is not such an error: [`LiveReload`] logs it, the title shows it,
//! and the last good pipeline draws on.
//!
//! winit's callbacks (`ApplicationHandler`) are in `app/events.rs`; loading a mesh while the
//! window runs in `app/meshes.rs`; the frame meter behind the title and the panel's frame
//! breakdown in `app/meter.rs`; what a presented frame leaves behind (statistics, the title,
//! screenshots saved) in `app/present.rs`; the test mode's methods (scripted steps, the last frame,
//! giving up) in `app/test_mode.rs`.

use std::time::Instant;

use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use crate::error::{Error, Result};
use crate::frame_time::{FrameBreakdown, FramePhases, PhaseClock};
use crate::vulkan::context::TeardownReport;
use crate::window::controls::{Action, Effect, Errors, ViewState};
use crate::window::exercise::ExerciseView;
use crate::window::presenter::{FrameOutcome, FrameRequest, Presenter};
use crate::window::reload::{LiveReload, LiveShaders};
use crate::window::script::Script;
use crate::window::settle::Settle;
use crate::window::ui::Panel;
use crate::window::{RunReport, RunStats, WindowOptions, CONTROLS};
use meter::FrameMeter;

mod events;
mod exercise;
mod meshes;
mod meter;
mod present;
mod test_mode;

/// Wheel pixels per notch, for touchpads that report pixels.
const PIXELS_PER_NOTCH: f64 = 40.0;

/// The application state winit calls into.
pub struct App {
    options: WindowOptions,
    process: super::Process,
    test: super::TestHooks,
    view: ViewState,
    script: Script,
    script_resizes: bool,
    window: Option<Window>,
    presenter: Option<Presenter>,
    /// The parameter panel (egui), made with the window.
    panel: Option<Panel>,
    error: Option<Error>,
    teardown: Option<TeardownReport>,
    stats: RunStats,
    screenshot_pending: bool,
    dragging: bool,
    cursor: Option<PhysicalPosition<f64>>,
    /// Why the last mesh asked for (dropped, or typed into the panel) did not load.
    mesh_error: Option<String>,
    /// The pixel columns the shown panel takes on the left (0: none); the scene is right of
    /// them, and only there do a drag orbit and the wheel zoom.
    scene_left: u32,
    last_present: Option<Instant>,
    /// The last quarter second's frames, averaged for the title and the panel.
    meter: FrameMeter,
    next_screenshot_number: u32,
    /// `None` when live reload is off ([`LiveShaders::Off`]).
    live_reload: Option<LiveReload>,
    /// Test hook: when the current `wait:` step began waiting.
    #[cfg(feature = "test-hooks")]
    wait_started: Option<Instant>,
    /// Test hook: frames drawn while `wait:` steps waited.
    waited_frames: u64,
    /// When to hand freed heap memory back.
    settle: Settle,
    /// `--exercise N`: the exercise shown live.
    exercise: Option<ExerciseView>,
}

/// What the window says when it has no shader sources to reload.
const LIVE_RELOAD_OFF: &str = "live shader reload is off: there is no ./shaders with the course shaders here; run from a checkout or pass --shaders DIR";

impl App {
    /// Builds the scene; the window itself is created when winit says the app has resumed.
    pub fn new(
        mut options: WindowOptions,
        process: super::Process,
        test: super::TestHooks,
    ) -> Result<Self> {
        let exercise = match options.exercise {
            Some(number) => {
                let (exercise, scene) = ExerciseView::new(number, std::path::Path::new("."))?;
                options.scene = scene;
                options.mesh_source =
                    crate::scene::MeshSource::Builtin(crate::scene::SceneKind::Sphere);
                // The exercise's file is the one watched, not the course's folder.
                options.shaders = LiveShaders::Off;
                Some(exercise)
            }
            None => None,
        };
        let view = ViewState::new(
            options.scene.clone(),
            options.mesh_source.clone(),
            options.sphere,
        );
        let script = options.script.clone();
        Ok(Self {
            live_reload: options
                .shaders
                .dir()
                .map(|dir| LiveReload::new(dir.to_path_buf())),
            #[cfg(feature = "test-hooks")]
            wait_started: None,
            waited_frames: 0,
            settle: Settle::default(),
            exercise,
            script_resizes: script.resize_count() > 0,
            script,
            view,
            options,
            process,
            test,
            window: None,
            presenter: None,
            panel: None,
            error: None,
            teardown: None,
            stats: RunStats::default(),
            screenshot_pending: false,
            dragging: false,
            cursor: None,
            scene_left: 0,
            mesh_error: None,
            last_present: None,
            meter: FrameMeter::new(),
            next_screenshot_number: 1,
        })
    }

    /// The run's outcome: the first error, or the statistics and the teardown report.
    pub fn finish(mut self) -> Result<RunReport> {
        self.shut_down();
        if let Some(error) = self.error.take() {
            // A failed run was still torn down: say what that found (validation errors,
            // leaks), since the caller only gets the error.
            if let Some(teardown) = &self.teardown {
                self.stats.print_summary(teardown);
            }
            return Err(error);
        }
        Ok(RunReport {
            stats: std::mem::take(&mut self.stats),
            teardown: self.teardown.take().unwrap_or_default(),
        })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: Error) {
        if self.error.is_none() {
            self.error = Some(error);
        }
        event_loop.exit();
    }

    fn shut_down(&mut self) {
        if let Some(live_reload) = &self.live_reload {
            self.stats.shader_reloads = live_reload.reloads;
            self.stats.shader_errors = live_reload.failures;
        }
        if let Some(presenter) = self.presenter.take() {
            self.stats.resize = presenter.counters();
            self.teardown = Some(presenter.shutdown());
        }
        self.panel = None;
        self.window = None;
    }

    /// Creates the window at the requested inner size, then the presenter for it.
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let attributes = Window::default_attributes()
            .with_title("vkphong")
            // Physical pixels: the drawable area is exactly --width × --height, whatever the
            // display's scale factor.
            .with_inner_size(PhysicalSize::new(self.options.width, self.options.height));
        let window = event_loop
            .create_window(attributes)
            .map_err(|e| Error::Window(format!("creating the window failed: {e}")))?;
        let created = Presenter::new(&window, &self.options.context, self.options.present_mode);
        // A failure leaves a teardown report, said in the summary line with the error (see
        // `finish`).
        let (mut presenter, messages) = match created {
            Ok(created) => created,
            Err(failed) => {
                self.teardown = failed.teardown;
                return Err(failed.error);
            }
        };
        // A surface format or present mode other than the one asked for: the window draws on.
        for message in messages {
            log::warn!("{message}");
        }
        if let (Some(info), Some(mode)) = (presenter.device_info(), presenter.present_mode()) {
            log::info!(
                "device {} ({}), present mode {mode:?}",
                info.name,
                info.type_name()
            );
        }
        #[cfg(feature = "test-hooks")]
        if self.test.sync_hazard {
            presenter.set_test_layer(super::test_hooks::transition_before_the_copy_ends)?;
        }
        if let Err(error) = presenter.set_mesh(&self.view.scene.mesh) {
            // Shut down while the window it draws into still exists.
            self.teardown = Some(presenter.shutdown());
            return Err(error);
        }
        log::info!("{CONTROLS}");
        match &self.live_reload {
            Some(live_reload) => log::info!(
                "watching {} for shader changes ({})",
                live_reload.dir().display(),
                crate::shader_compiler::PROGRAM_SOURCES.join(", ")
            ),
            // The exercise says what it watches when it compiles.
            None if self.exercise.is_some() => {}
            None => log::info!("{LIVE_RELOAD_OFF}"),
        }
        window.request_redraw();
        self.panel = Some(Panel::new(
            &window,
            self.options.panel,
            !self.test.panel_redraw(),
        ));
        self.window = Some(window);
        self.presenter = Some(presenter);
        // Shaders from a directory named on the command line are used from the start; by
        // default the window starts with those compiled into the binary.
        if matches!(self.options.shaders, LiveShaders::CompileAndWatch(_)) {
            self.reload_shaders();
        }
        self.compile_exercise();
        Ok(())
    }

    /// Compiles the watched sources and swaps them in; on error the last good ones draw on.
    /// The title says which, at once.
    fn reload_shaders(&mut self) {
        let Some(live_reload) = self.live_reload.as_mut() else {
            log::info!("{LIVE_RELOAD_OFF}");
            return;
        };
        let (Some(presenter), scene) = (self.presenter.as_mut(), &self.view.scene) else {
            return;
        };
        live_reload.reload(|program| presenter.set_program(program, scene));
        self.show_title();
    }

    fn show_title(&self) {
        if let Some(window) = &self.window {
            let errors = Errors {
                shader: (self.live_reload.as_ref().and_then(LiveReload::error))
                    .or(self.exercise.as_ref().and_then(|e| e.error.as_deref())),
                mesh: self.mesh_error.as_deref(),
            };
            let title = self.view.title(self.meter.shown().frame_ms, errors);
            let title = match &self.exercise {
                Some(exercise) => format!("{} · {title}", exercise.title()),
                None => title,
            };
            window.set_title(&title);
        }
    }

    /// The one place actions take effect, for real and scripted input alike.
    fn act(&mut self, event_loop: &ActiveEventLoop, action: Action) {
        match action {
            Action::Quit => event_loop.exit(),
            Action::ReloadShaders => self.reload_shaders(),
            Action::NextExerciseView => {
                if let Some(exercise) = self.exercise.as_mut() {
                    exercise.shown = exercise.shown.next();
                    self.show_title();
                }
            }
            Action::TogglePanel => {
                if let Some(panel) = self.panel.as_mut() {
                    panel.toggle();
                }
            }
            Action::Screenshot => {
                if self
                    .presenter
                    .as_ref()
                    .is_some_and(Presenter::can_screenshot)
                {
                    self.screenshot_pending = true;
                } else {
                    log::warn!("this surface does not allow reading back its images (no TRANSFER_SRC usage); no screenshot");
                }
            }
            action => match self.view.apply(action) {
                Ok(Effect::Mesh) => {
                    let uploaded = match self.presenter.as_mut() {
                        Some(presenter) => presenter.set_mesh(&self.view.scene.mesh),
                        None => Ok(()),
                    };
                    if let Err(error) = uploaded {
                        self.fail(event_loop, error);
                    }
                }
                Ok(Effect::Scene | Effect::None) => {}
                Err(error) => self.fail(event_loop, error),
            },
        }
    }

    /// Whether the cursor is over the scene's area (right of the panel), or not known to be
    /// elsewhere.
    fn cursor_on_scene(&self) -> bool {
        self.cursor
            .is_none_or(|cursor| cursor.x >= f64::from(self.scene_left))
    }

    fn resized(&mut self, size: PhysicalSize<u32>) {
        if let Some(presenter) = self.presenter.as_mut() {
            presenter.resized(size.width, size.height);
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.take_script_step(event_loop);
        // After the script's step, so a test's edit is drawn in the frame that follows it.
        if self.live_reload.as_mut().is_some_and(LiveReload::poll) {
            self.reload_shaders();
        }
        if let Some(path) = self.panel.as_mut().and_then(Panel::take_mesh_request) {
            self.load_mesh(event_loop, &path);
        }
        let last = self.is_final_frame();
        if last
            && self.options.screenshot.is_some()
            && !self
                .presenter
                .as_ref()
                .is_some_and(Presenter::can_screenshot)
        {
            let error = Error::Window(
                "--screenshot: this surface does not allow reading back its images (no TRANSFER_SRC usage)".to_string(),
            );
            return self.fail(event_loop, error);
        }
        let screenshot = self.screenshot_pending || (last && self.options.screenshot.is_some());
        let (Some(_), Some(window)) = (self.presenter.as_ref(), self.window.as_ref()) else {
            return;
        };
        let breakdown = if self.test.panel_frame_time() {
            *self.meter.shown()
        } else {
            FrameBreakdown::default()
        };
        let mut clock = PhaseClock::start();
        let shown = self
            .panel
            .as_mut()
            .and_then(|panel| panel.update(window, &mut self.view.scene, &breakdown));
        let panel_ms = clock.lap();
        // This frame's panel width, once: the exercise's image, the frame's area and the
        // next events' hit tests all use it.
        self.scene_left = shown.map_or(0, |panel| panel.scene_left);
        if let Err(error) = self.exercise_frame() {
            return self.fail(event_loop, error);
        }
        let (Some(presenter), panel) = (self.presenter.as_mut(), self.panel.as_mut()) else {
            return;
        };
        let panel = panel.and_then(Panel::frame);
        #[cfg(feature = "test-hooks")]
        if self.test.gpu_hang == Some(self.stats.frames_presented) {
            if let Err(error) = presenter.hold_gpu(super::GPU_HOLD) {
                return self.fail(event_loop, error);
            }
        }
        let asked_panel = panel.is_some();

        let request = FrameRequest {
            scene: &self.view.scene,
            light_marker: self.options.light_marker,
            screenshot,
            // Unless asked otherwise a screenshot holds the scene alone.
            screenshot_panel: self.options.screenshot_panel,
            panel,
        };
        self.stats.redraws += 1;
        match presenter.draw_frame(request) {
            Ok(FrameOutcome::Presented {
                screenshot,
                extent,
                phases,
                triangles,
                panel_shown,
            }) => {
                if asked_panel && !panel_shown {
                    self.stats.panel_left_out += 1;
                }
                let phases = FramePhases { panel_ms, ..phases };
                self.presented(panel_shown, phases, triangles);
                let at_size =
                    (extent.width, extent.height) == (self.options.width, self.options.height);
                let screenshot = screenshot.map(|image| (image, at_size));
                if let Err(error) = self.after_present(event_loop, last, screenshot) {
                    self.fail(event_loop, error);
                }
            }
            Ok(FrameOutcome::Skipped | FrameOutcome::Stale) => self.check_settling(event_loop),
            Err(error) => self.fail(event_loop, error),
        }
    }
}
