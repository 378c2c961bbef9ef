//! The interactive window: the offscreen renderer's scene and draw, presented with a swapchain.
//!
//! | module | owns |
//! |---|---|
//! | `app` | the winit `Window` and event handling (`ApplicationHandler`) |
//! | `presenter` | context, `VkSurfaceKHR`, swapchain, frames in flight, meshes, shading |
//! | `resize` | nothing: when to rebuild the swapchain (unit-tested with a fake surface) |
//! | `controls` | nothing: keys and mouse → `controls::Action` → changes to the scene |
//! | `exercise` | `--exercise N`: the student's file, the expected image, an offscreen renderer |
//! | `readback` | a screenshot's readback buffer; the barriers before presentation |
//! | `marker` | nothing: the light marker's mesh |
//! | `reload` | nothing Vulkan: which shader files changed, compiling them, the last error |
//! | [`script`] | nothing: the test mode's per-frame input |
//! | `settle` | nothing: when to hand freed heap memory back after heavy work |
//! | `test_hooks` | nothing: what a test sets on a run (`TestHooks`, read from the environment by a test build; public in test builds only) |
//! | `ui` | the parameter panel: egui's context and input; `ui::renderer` its Vulkan side |
//!
//! The Vulkan objects of the window path live in [`crate::vulkan::surface`],
//! [`crate::vulkan::swapchain`] and [`crate::vulkan::frames`].
//!
//! Data flow of a frame: winit event → `controls::action_for_key` (or a mouse action) →
//! `controls::ViewState::apply` changes the [`crate::Scene`] → `RedrawRequested` →
//! `presenter::Presenter::draw_frame` → the title shows the frame time. With the parameter
//! panel shown, each event goes to `ui::Panel::on_window_event` first (what it uses goes no
//! further), and before drawing `ui::Panel::update` lets the widgets edit the same scene and
//! hands the presenter the triangles it records last in the scene's pass.
//!
//! Live shader reload, once per frame before drawing: `reload::LiveReload::poll` sees a
//! shader source change (or `R` asks) → [`crate::shader_compiler::compile_program`] →
//! `presenter::Presenter::set_program` waits for the frames in flight and rebuilds the
//! pipelines, or on a compile error a warning gives `file:line: message`, the title the
//! first line, and the old pipelines draw on.
//!
//! What the window tells its user (the controls, a screenshot saved, a mesh or shader that
//! did not load) goes out as [`log`] records: the `vkphong` binary prints them on stderr, a
//! program of its own sees them once it sets a logger (`env_logger`, say). The one exception
//! is the summary line ([`RunStats::print_summary`]).

pub(crate) mod app;
pub(crate) mod controls;
pub(crate) mod exercise;
pub(crate) mod marker;
pub(crate) mod presenter;
pub(crate) mod readback;
pub(crate) mod reload;
pub(crate) mod resize;
pub mod script;
pub(crate) mod settle;
// The tests name its environment variable; nothing else outside the crate has any use for it.
#[cfg(feature = "test-hooks")]
pub mod test_hooks;
#[cfg(not(feature = "test-hooks"))]
pub(crate) mod test_hooks;
pub(crate) mod ui;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use winit::event_loop::EventLoop;

use crate::error::{Error, Result};
pub use crate::frame_time::{FrameBreakdown, FramePhases, Triangles};
use crate::output::PngCompression;
use crate::scene::{MeshSource, Scene, SceneKind, SphereDetail};
use crate::vulkan::context::{ContextOptions, TeardownReport};
use crate::vulkan::swapchain::PresentMode;
pub use crate::window::reload::LiveShaders;
pub use crate::window::resize::ResizeCounters;
use crate::window::script::Script;
use test_hooks::TestHooks;

pub use controls::CONTROLS;

/// Everything `vkphong window` was asked to do. `WindowOptions::new(scene)` (or `default()`,
/// the built-in sphere) and then the fields to change: fields may be added, so the struct is
/// `#[non_exhaustive]`.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct WindowOptions {
    /// Scene, camera, light and material, as for `vkphong render`.
    pub scene: Scene,
    /// Where the scene's mesh came from (the title's name; where `N` continues).
    pub mesh_source: MeshSource,
    /// How finely `N` divides the built-in sphere.
    pub sphere: SphereDetail,
    /// Initial inner (drawable) width in pixels.
    pub width: u32,
    /// Initial inner height in pixels.
    pub height: u32,
    /// FIFO unless asked otherwise (falls back to FIFO when unsupported).
    pub present_mode: PresentMode,
    /// Validation and device choice.
    pub context: ContextOptions,
    /// Draw the light marker.
    pub light_marker: bool,
    /// Start with the parameter panel shown (F1 toggles it).
    pub panel: bool,
    /// Run this shader exercise live (`exercise`): its first scene, the student's file in
    /// place of the course's, `T` toggling yours / expected / difference.
    pub exercise: Option<u32>,
    /// Screenshots (`P`, `--screenshot`) show the panel too, as the window does; by default
    /// they hold the scene alone.
    pub screenshot_panel: bool,
    /// Unattended run: stop after this many presented frames (and the script).
    pub frames: Option<u64>,
    /// Unattended run: save the last frame here.
    pub screenshot: Option<PathBuf>,
    /// Where `P` saves screenshots.
    pub screenshot_dir: PathBuf,
    /// Unattended run: scripted input, one step per frame.
    pub script: Script,
    /// Where live reload reads and watches the shader sources, if anywhere
    /// ([`LiveShaders::choose`] picks it the way the command line does).
    pub shaders: LiveShaders,
    /// PNG effort for screenshots.
    pub png_compression: PngCompression,
}

impl WindowOptions {
    /// `scene` in an 800×600 window as `vkphong window` opens it: FIFO, validation as the
    /// environment says, the light marker and the panel shown, no exercise, screenshots of the
    /// scene alone into the current folder, no script, live reload off.
    pub fn new(scene: Scene) -> Self {
        WindowOptions {
            scene,
            mesh_source: MeshSource::Builtin(SceneKind::Sphere),
            sphere: SphereDetail::default(),
            width: 800,
            height: 600,
            present_mode: PresentMode::default(),
            context: ContextOptions::from_env(),
            light_marker: true,
            panel: true,
            exercise: None,
            screenshot_panel: false,
            frames: None,
            screenshot: None,
            screenshot_dir: PathBuf::from("."),
            script: Script::default(),
            shaders: LiveShaders::Off,
            png_compression: PngCompression::default(),
        }
    }
}

impl Default for WindowOptions {
    /// [`WindowOptions::new`] of the built-in sphere (`SphereDetail::default()`).
    fn default() -> Self {
        let sphere = SphereDetail::default();
        let mesh = match SceneKind::Sphere.build(sphere) {
            Ok((mesh, _cull)) => mesh,
            // The built-in sphere's detail is a valid constant; an empty mesh draws nothing.
            Err(_) => crate::mesh::Mesh::default(),
        };
        WindowOptions::new(Scene::new(mesh))
    }
}

/// What the program around the window adds to a run: when it started, for the summary's
/// "startup to first frame", and how it hands freed heap memory back once the window has
/// settled after heavy work. `Process::default()`: started now, nothing to hand back.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Process {
    /// When the program started.
    pub started: Instant,
    /// Called once the window has settled (the `vkphong` binary trims glibc's heap).
    pub release_freed_memory: Option<fn()>,
}

impl Process {
    /// A program that started at `started` and hands memory back with `release`, if given.
    pub fn new(started: Instant, release: Option<fn()>) -> Self {
        Process {
            started,
            release_freed_memory: release,
        }
    }
}

impl Default for Process {
    fn default() -> Self {
        Process::new(Instant::now(), None)
    }
}

/// What a run did, for the summary line and the tests.
#[derive(Clone, Debug, Default)]
pub struct RunStats {
    /// Frames drawn and queued for presentation.
    pub frames_presented: u64,
    /// `RedrawRequested` events handled: presented, skipped or found stale.
    pub redraws: u64,
    /// From program start to the first `vkQueuePresentKHR` returning.
    pub startup_to_first_present: Option<Duration>,
    /// Intervals between consecutive presents, milliseconds.
    pub frame_intervals_ms: Vec<f64>,
    /// For each interval: whether the frame that ended it drew the parameter panel.
    pub frame_drew_panel: Vec<bool>,
    /// Each presented frame's steps, in order: `frame_intervals_ms[i]` ends with
    /// `frame_phases[i + 1]`.
    pub frame_phases: Vec<FramePhases>,
    /// The last presented frame's triangles.
    pub triangles: Triangles,
    /// Swapchain bookkeeping.
    pub resize: ResizeCounters,
    /// Screenshots written.
    pub screenshots: Vec<PathBuf>,
    /// Shader programs compiled and swapped in at run time.
    pub shader_reloads: u64,
    /// Reloads that failed (the old program drew on).
    pub shader_errors: u64,
    /// Times freed heap memory was handed back ([`Process::release_freed_memory`]).
    pub memory_releases: u64,
    /// Frames drawn without the shown panel, for a screenshot of the scene alone (only while
    /// the panel reaches over the scene; otherwise the scene is read back before the panel
    /// is copied in).
    pub panel_left_out: u64,
}

/// How long the `inject-gpu-hang` test hook holds the GPU back: longer than the window's
/// fence timeout under that hook ([`TestHooks`]), so that the wait times out before it ends.
#[cfg(feature = "test-hooks")]
pub const GPU_HOLD: std::time::Duration = std::time::Duration::from_secs(3);

/// Frames left out of the frame-time average: the first ones compile shaders and fill caches.
pub const WARMUP_FRAMES: usize = 10;

impl RunStats {
    /// Mean present-to-present interval after the warm-up frames, in milliseconds.
    pub fn mean_frame_ms(&self) -> Option<f64> {
        let steady = self
            .frame_intervals_ms
            .get(WARMUP_FRAMES..)
            .filter(|s| !s.is_empty())?;
        Some(steady.iter().sum::<f64>() / steady.len() as f64)
    }

    /// Mean interval after the warm-up frames of the frames that drew the panel (`true`) or
    /// did not (`false`): a run that toggles it (F1) compares the two on the same machine.
    pub fn mean_frame_ms_with_panel(&self, drew_panel: bool) -> Option<f64> {
        let steady: Vec<f64> = self
            .frame_intervals_ms
            .iter()
            .zip(&self.frame_drew_panel)
            .skip(WARMUP_FRAMES)
            .filter(|&(_, &drew)| drew == drew_panel)
            .map(|(&ms, _)| ms)
            .collect();
        (!steady.is_empty()).then(|| steady.iter().sum::<f64>() / steady.len() as f64)
    }

    /// The frames after the warm-up, step by step ([`crate::frame_time`]): what the panel
    /// shows for each quarter second, for the whole run.
    pub fn breakdown(&self) -> FrameBreakdown {
        // Interval i is the time from frame i's present to frame i + 1's.
        let steady = self
            .frame_intervals_ms
            .iter()
            .copied()
            .zip(self.frame_phases.iter().skip(1))
            .skip(WARMUP_FRAMES);
        FrameBreakdown::of(steady, self.triangles)
    }

    /// Prints the [`summary`](Self::summary) on stderr as `vkphong: summary …`, whatever
    /// the `log` filter: it is the run's result, which scripts and the tests read, not a
    /// message about the run, so neither `-q` nor a `RUST_LOG` that names other crates only
    /// may take it away.
    pub fn print_summary(&self, teardown: &TeardownReport) {
        eprintln!("vkphong: summary {}", self.summary(teardown));
    }

    /// One `key=value` line that tests and scripts can read.
    pub fn summary(&self, teardown: &TeardownReport) -> String {
        let frame_ms = self.mean_frame_ms().unwrap_or(0.0);
        let breakdown = self.breakdown();
        let mean = &breakdown.mean;
        let fps = if frame_ms > 0.0 {
            1000.0 / frame_ms
        } else {
            0.0
        };
        format!(
            "frames={} redraws={} skipped={} rebuilds={} resize_events={} stale={} surfaces_recreated={} screenshots={} shader_reloads={} shader_errors={} memory_releases={} panel_left_out={} startup_ms={:.1} frame_ms={:.3} fps={:.1} longest_frame_ms={:.1} frame_ms_panel_shown={:.3} frame_ms_panel_hidden={:.3} record_submit_ms={:.3} fence_wait_ms={:.3} acquire_ms={:.3} present_ms={:.3} panel_ms={:.3} other_ms={:.3} gpu_ms={} triangles={} submitted_triangles={} validation_errors={} leaked_allocations={} undestroyed_objects={}",
            self.frames_presented,
            self.redraws,
            self.resize.skipped_frames,
            self.resize.rebuilds,
            self.resize.resize_events,
            self.resize.stale_reports,
            self.resize.surfaces_recreated,
            self.screenshots.len(),
            self.shader_reloads,
            self.shader_errors,
            self.memory_releases,
            self.panel_left_out,
            self.startup_to_first_present.map_or(0.0, |d| d.as_secs_f64() * 1e3),
            frame_ms,
            fps,
            // Every interval, the warm-up's too: a stall anywhere shows.
            self.frame_intervals_ms.iter().copied().fold(0.0, f64::max),
            self.mean_frame_ms_with_panel(true).unwrap_or(0.0),
            self.mean_frame_ms_with_panel(false).unwrap_or(0.0),
            mean.record_submit_ms,
            mean.fence_wait_ms,
            mean.acquire_ms,
            mean.present_ms,
            mean.panel_ms,
            breakdown.other_ms(),
            mean.gpu_ms.map_or("none".to_string(), |ms| format!("{ms:.3}")),
            breakdown.triangles.mesh,
            breakdown.triangles.submitted,
            teardown.validation_errors,
            teardown.leaked_allocations,
            teardown.undestroyed_objects,
        )
    }
}

/// What [`run`] returns once the window closed.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// Frames, timings, rebuilds.
    pub stats: RunStats,
    /// Validation errors and leaks found at teardown.
    pub teardown: TeardownReport,
}

/// Opens the window and runs until Esc, a close request, the end of the test script, or an
/// error. Must be called on the main thread, once per process (winit's rule).
pub fn run(options: WindowOptions) -> Result<RunReport> {
    run_with(options, Process::default())
}

/// [`run`], with what the program around the window adds ([`Process`]).
pub fn run_with(options: WindowOptions, process: Process) -> Result<RunReport> {
    if options.width == 0 || options.height == 0 {
        return Err(Error::InvalidInput(format!(
            "window size must be at least 1×1, got {}×{}",
            options.width, options.height
        )));
    }
    check_display_variables()?;
    // A test build takes its hooks from the environment; a user's build has none.
    #[cfg(feature = "test-hooks")]
    let test = TestHooks::from_env()?;
    #[cfg(not(feature = "test-hooks"))]
    let test = TestHooks::default();
    #[cfg(feature = "test-hooks")]
    test.arm();
    let event_loop = EventLoop::new().map_err(|e| Error::NoDisplay(e.to_string()))?;
    let mut app = app::App::new(options, process, test)?;
    let ran = event_loop.run_app(&mut app);
    let report = app.finish();
    ran.map_err(|e| Error::Window(e.to_string()))?;
    report
}

/// Fails early, with a clear message, when no display server is named in the environment.
/// Only where X11 and Wayland are the display servers: Windows and macOS have one always,
/// and no such variables.
fn check_display_variables() -> Result<()> {
    let x11_or_wayland = cfg!(all(
        unix,
        not(any(
            target_os = "macos",
            target_os = "ios",
            target_os = "android"
        ))
    ));
    let set = |name| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if !x11_or_wayland || set("DISPLAY") || set("WAYLAND_DISPLAY") || set("WAYLAND_SOCKET") {
        Ok(())
    } else {
        Err(Error::NoDisplay(
            "neither DISPLAY nor WAYLAND_DISPLAY is set".to_string(),
        ))
    }
}
