//! The command line: clap's types for every subcommand. They stop here: `main.rs` turns them
//! into the library's types ([`vkphong::Scene`], [`vkphong::window::WindowOptions`],
//! [`vkphong::tools::bench::BenchOptions`], [`vkphong::ContextOptions`]) once.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use vkphong::output::PngCompression;
use vkphong::shaders::FragmentShader;
use vkphong::tools::bench;
use vkphong::tools::cli::{named, SceneArgs};
use vkphong::vulkan::swapchain::PresentMode;
use vkphong::window::CONTROLS;
use vkphong::ContextOptions;

#[derive(Parser, Debug)]
#[command(
    name = "vkphong",
    version,
    about = "Phong-shaded triangles in explicit Vulkan",
    long_about = "Phong-shaded triangles in explicit Vulkan: I = Ia·ka + Ip·kd·(N·L) + Ip·ks·(R·V)^n.\n\n\
                  Vectors are written x,y,z (negative values work: --light -2,3,2).\n\
                  Environment: VKPHONG_VALIDATION=1 turns on the Khronos validation layer, \
                  VKPHONG_SYNC_VALIDATION=1 adds synchronization validation, \
                  VKPHONG_DEVICE=NAME picks a device.",
    after_help = format!("With no command, vkphong opens the window (see `vkphong window --help`).\n\n{CONTROLS}")
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Open a window and play with the Phong model (the default command).
    #[command(after_help = CONTROLS)]
    Window(Box<WindowArgs>),
    /// Render a scene offscreen and write a PNG.
    Render(Box<RenderArgs>),
    /// Print the Vulkan version and every device, and which one would be used.
    Info(DeviceArgs),
    /// Render a documentation figure: terms, shading, normal-matrix or views (panels side by
    /// side).
    Figure(FigureArgs),
    /// Time steady-state frames of the benchmark scenes (and readback, PNG encoding, start-up).
    Bench(Box<BenchArgs>),
    /// Shader exercises that the CPU oracle checks: `exercise list`, `exercise check N`,
    /// `exercise hint N`.
    Exercise(ExerciseArgs),
}

#[derive(clap::Args, Debug)]
pub struct ExerciseArgs {
    #[command(subcommand)]
    pub command: ExerciseCommand,
}

#[derive(Subcommand, Debug)]
pub enum ExerciseCommand {
    /// List the exercises and the file each one asks you to edit.
    List,
    /// Draw exercise N with your shader and compare it with the CPU oracle: exit 0 when
    /// every scene matches, 1 when not (with what is wrong, and PNGs of the difference).
    Check(ExerciseCheckArgs),
    /// Check exercise N again every time you save your shader: the verdict in the terminal,
    /// and for each scene that differs, your image beside the oracle's and their difference
    /// (the `*-compare.png` files) rewritten. Ctrl-C stops.
    Watch(ExerciseWatchArgs),
    /// Show exercise N's next hint, one at a time (remembered in target/exercises/), or
    /// hint K again.
    Hint(ExerciseHintArgs),
}

#[derive(clap::Args, Debug)]
pub struct ExerciseHintArgs {
    /// Which exercise.
    pub number: u32,
    /// Which hint (1, 2, …); without it, the first one not shown yet.
    pub hint: Option<usize>,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseWatchArgs {
    #[command(flatten)]
    pub check: ExerciseCheckArgs,
    /// Stop (exit 0) as soon as a check passes.
    #[arg(long)]
    pub exit_on_pass: bool,
    /// How often to look at the file's modification time, in milliseconds.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(10..=10_000))]
    pub poll_ms: u64,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseCheckArgs {
    /// Which exercise (1, 2, …; see `vkphong exercise list`).
    pub number: u32,
    /// Your shader (default: exercises/N-NAME/FILE under the current directory). A folder
    /// means the exercise's file in that folder.
    #[arg(long, value_name = "PATH")]
    pub shader: Option<PathBuf>,
    /// Where the PNGs of a failing scene go (default: target/exercises/N-NAME).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Width of each scene's image (the tests pin the default).
    #[arg(long, default_value_t = 160)]
    pub width: u32,
    /// Height of each scene's image.
    #[arg(long, default_value_t = 120)]
    pub height: u32,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug)]
pub struct FigureArgs {
    /// Which figure.
    #[arg(value_enum, default_value = "terms")]
    pub figure: vkphong::tools::figures::Figure,
    /// Width of one panel.
    #[arg(long, default_value_t = 240)]
    pub width: u32,
    /// Height of one panel.
    #[arg(long, default_value_t = 240)]
    pub height: u32,
    /// Output PNG (default: docs/NAME.png).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Render nothing; print, one line per panel, the `vkphong render` command that renders
    /// exactly that panel.
    #[arg(long)]
    pub print_commands: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

/// `vkphong` with no command: the window with every option at its default.
#[derive(Parser, Debug)]
pub struct DefaultWindow {
    #[command(flatten)]
    pub args: WindowArgs,
}

#[derive(clap::Args, Debug)]
pub struct DeviceArgs {
    /// Enable the Khronos validation layer (also: VKPHONG_VALIDATION=1).
    #[arg(long)]
    pub validate: bool,
    /// Enable validation with synchronization validation (also: VKPHONG_SYNC_VALIDATION=1).
    #[arg(long)]
    pub sync_validate: bool,
    /// Use the device whose name contains NAME (also: VKPHONG_DEVICE).
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
}

impl DeviceArgs {
    pub fn options(&self) -> ContextOptions {
        let mut options = ContextOptions::from_env();
        options.validation |= self.validate || self.sync_validate;
        options.synchronization_validation |= self.sync_validate;
        if let Some(name) = &self.device {
            options.device = Some(name.clone());
        }
        options
    }
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Image width in pixels.
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Output image; its extension picks the format: .png, .jpg/.jpeg, .bmp, .tga or .ppm
    /// (written to a temporary file, then renamed: an existing file is only
    /// replaced once the new one is complete).
    #[arg(long, short, default_value = "vkphong.png")]
    pub out: PathBuf,
    /// PNG compression effort.
    #[arg(long, value_parser = named::<PngCompression>(), default_value = "fast")]
    pub png_compression: PngCompression,
    /// Render K frames of an animation (the model turns once about Y), written as
    /// OUT-0000.png, OUT-0001.png, …; reading back and encoding overlap with rendering.
    #[arg(long, default_value_t = 1, value_name = "K")]
    pub frames: usize,
    /// With --frames: the strictly serial loop (render, read back, encode, repeat).
    #[arg(long, requires = "frames")]
    pub serial: bool,
    /// Print how long each step took (text on stderr, or json on stdout).
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "text")]
    pub timings: Option<TimingsFormat>,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TimingsFormat {
    Text,
    Json,
}

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Target width.
    #[arg(long, default_value_t = 1920)]
    pub width: u32,
    /// Target height.
    #[arg(long, default_value_t = 1080)]
    pub height: u32,
    /// Frames timed per configuration (after the warm-up).
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// Frames drawn before timing (the first includes lavapipe's shader JIT).
    #[arg(long, default_value_t = 5)]
    pub warmup: usize,
    /// Scenes to run (default: all), comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub scene: Vec<bench::BenchScene>,
    /// An OBJ file to time as a row of its own (loaded and fitted as `render --mesh` does,
    /// back faces culled); repeatable. Without --scene, only these rows run.
    #[arg(long, value_name = "PATH")]
    pub mesh: Vec<PathBuf>,
    /// Cluster culling in every row: auto (meshes of 50,000 triangles or more), on, off.
    #[arg(long, value_parser = named::<vkphong::ClusterCull>(), default_value = "auto")]
    pub cluster_cull: vkphong::ClusterCull,
    /// Pipelines to run (default: phong,flat), comma-separated.
    #[arg(long, value_parser = named::<FragmentShader>(), value_delimiter = ',')]
    pub shading: Vec<FragmentShader>,
    /// Override back-face culling (an experiment; the benchmark as specified culls back faces).
    #[arg(long, value_parser = named::<vkphong::CullMode>())]
    pub cull: Option<vkphong::CullMode>,
    /// Also write GPU timestamps around each frame and report the GPU time (off by default:
    /// on lavapipe the timestamps themselves cost a measurable part of a light frame).
    #[arg(long)]
    pub gpu_time: bool,
    /// Skip the readback and PNG-encode measurements.
    #[arg(long)]
    pub no_output: bool,
    /// Also time `vkphong render --scene sphere` as a new process, with cold and then warm
    /// shader caches.
    #[arg(long)]
    pub cold_start: bool,
    /// Also render an animation of K frames to PNG files, overlapped and serial, and compare.
    #[arg(long, value_name = "K")]
    pub animation: Option<usize>,
    /// Print the report as JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug)]
pub struct WindowArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Initial width of the window's drawable area, in pixels.
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Initial height of the window's drawable area, in pixels.
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Presentation mode; falls back to FIFO, with a message, when the surface lacks it.
    #[arg(long, value_parser = named::<PresentMode>(), default_value = "fifo")]
    pub present_mode: PresentMode,
    /// Do not draw the small marker at the light's position.
    #[arg(long)]
    pub no_light_marker: bool,
    /// Start without the parameter panel (F1 shows it).
    #[arg(long)]
    pub no_ui: bool,
    /// Run shader exercise N live from ./exercises (reloaded on save); T toggles your
    /// image, the expected one (the CPU oracle's) and their difference.
    #[arg(long, value_name = "N")]
    pub exercise: Option<u32>,
    /// Screenshots (P, --screenshot) save what the window shows, the panel included; by
    /// default they hold the scene alone.
    #[arg(long)]
    pub screenshot_panel: bool,
    /// Where `P` saves screenshots (vkphong-001.png, vkphong-002.png, …).
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub screenshot_dir: PathBuf,
    /// PNG compression effort for screenshots.
    #[arg(long, value_parser = named::<PngCompression>(), default_value = "fast")]
    pub png_compression: PngCompression,
    /// Live reload: compile the shaders (vertextransform.vert, phong.frag, lighting.glsl)
    /// from DIR at start, and again whenever one of them changes or R is pressed. Without
    /// it: ./shaders if it holds them (a checkout), starting with the shaders compiled into
    /// the binary; otherwise live reload is off.
    #[arg(long, visible_alias = "shader-dir", value_name = "DIR")]
    pub shaders: Option<PathBuf>,
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub test: TestModeArgs,
}

/// Options that let a test drive a real window deterministically.
#[derive(clap::Args, Debug)]
#[command(next_help_heading = "Test mode")]
pub struct TestModeArgs {
    /// Exit after this many presented frames (and after the scripted input).
    #[arg(long, value_name = "N")]
    pub frames: Option<u64>,
    /// Save the last frame, read back from the swapchain image, to this PNG.
    #[arg(long, value_name = "PATH.png", requires = "frames")]
    pub screenshot: Option<PathBuf>,
    /// Scripted input, one entry per frame, comma-separated: key names (1 2 3 4 + - g v n c
    /// r p w a s d q e left right up down pageup pagedown f1 esc), drag:DX:DY (pixels),
    /// wheel:N.
    #[arg(long, value_name = "LIST")]
    pub keys: Option<String>,
    /// Request COUNT random window sizes between 1×1 and 2000×2000 (three per frame, with a
    /// minimise now and then), then the initial size again.
    #[arg(long, value_name = "COUNT")]
    pub resize_storm: Option<usize>,
    /// Seed of --resize-storm's sizes.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}
