//! The command line: clap's types for every subcommand. They stop here: `main.rs` turns them
//! into the library's types ([`vkphong::Scene`], [`vkphong::window::WindowOptions`],
//! [`vkphong::tools::bench::BenchOptions`], [`vkphong::ContextOptions`]) once.

use std::path::PathBuf;

use clap::error::ErrorKind;
use clap::parser::ValueSource::CommandLine;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use vkphong::output::PngCompression;
use vkphong::shaders::FragmentShader;
use vkphong::tools::bench;
use vkphong::tools::cli::{named, SceneArgs};
use vkphong::vulkan::swapchain::PresentMode;
use vkphong::window::CONTROLS;
use vkphong::ContextOptions;

mod exercise;
mod help;

pub use exercise::*;
use help::examples;
pub use help::EXIT_CODES;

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
    after_help = format!("With no command, vkphong opens the window: `vkphong --scene cube` is \
                          `vkphong window --scene cube`.\n\n{CONTROLS}\n\n{EXIT_CODES}\n\n{}",
                          examples::section(examples::VKPHONG))
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The window's options, for `vkphong` with no command.
    #[command(flatten, next_help_heading = "Window options (with no command)")]
    pub window: Box<WindowArgs>,
    #[command(flatten)]
    pub verbosity: Verbosity,
}

impl Cli {
    /// Parses the command line; exits with clap's message and status 2 where it is wrong,
    /// among others where window options come before a command (`vkphong --scene cube
    /// render`): they would be ignored.
    pub fn parse_checked() -> Self {
        let mut command = Cli::command();
        let matches = command.get_matches_mut();
        if let Some((name, _)) = matches.subcommand() {
            let given = (command.get_arguments())
                .filter(|arg| !arg.is_global_set())
                .find(|arg| matches.value_source(arg.get_id().as_str()) == Some(CommandLine));
            if let Some(arg) = given {
                let message = format!(
                    "{arg} is an option of the window; give it after the command: \
                     vkphong {name} {arg}"
                );
                command.error(ErrorKind::ArgumentConflict, message).exit();
            }
        }
        Cli::from_arg_matches(&matches).unwrap_or_else(|error| error.exit())
    }
}

/// `-v` and `-q`, for every command: how much vkphong prints on stderr.
#[derive(clap::Args, Debug)]
pub struct Verbosity {
    /// Print more on stderr: -v adds what each step did, -vv the details, -vvv everything
    /// (RUST_LOG overrides it).
    #[arg(short, long, action = clap::ArgAction::Count, global = true, conflicts_with = "quiet")]
    #[arg(help_heading = "Messages (every command)")]
    pub verbose: u8,
    /// Print only errors on stderr: no progress lines, no summaries, no warnings (the
    /// window's `vkphong: summary` line, which scripts read, stays).
    #[arg(short, long, global = true, help_heading = "Messages (every command)")]
    pub quiet: bool,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Open a window and play with the Phong model (the default command).
    #[command(after_help = format!("{CONTROLS}\n\n{}", examples::section(examples::WINDOW)))]
    Window(Box<WindowArgs>),
    /// Render a scene offscreen and write a PNG.
    #[command(after_help = examples::section(examples::RENDER))]
    Render(Box<RenderArgs>),
    /// Print the Vulkan version and every device, and which one would be used.
    #[command(after_help = examples::section(examples::INFO))]
    Info(InfoArgs),
    /// Render a documentation figure: terms, shading, normal-matrix or views (panels side by
    /// side).
    #[command(after_help = examples::section(examples::FIGURE))]
    Figure(FigureArgs),
    /// Time steady-state frames of the benchmark scenes (and readback, PNG encoding, start-up).
    #[command(after_help = examples::section(examples::BENCH))]
    Bench(Box<BenchArgs>),
    /// Shader exercises that the CPU oracle checks: `exercise list`, `exercise check N`,
    /// `exercise hint N`.
    #[command(after_help = examples::section(examples::EXERCISE))]
    Exercise(ExerciseArgs),
    /// Print the shell completion script for SHELL on stdout.
    ///
    /// For example `vkphong completions bash > ~/.local/share/bash-completion/completions/vkphong`,
    /// or `vkphong completions zsh > ~/.zfunc/_vkphong`.
    #[command(after_help = examples::section(examples::COMPLETIONS))]
    Completions(CompletionsArgs),
    /// Print the man page on stdout (`vkphong man | man -l -`), or write one per command.
    #[command(after_help = examples::section(examples::MAN))]
    Man(ManArgs),
}

#[derive(clap::Args, Debug)]
pub struct CompletionsArgs {
    /// The shell to complete in.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(clap::Args, Debug)]
pub struct ManArgs {
    /// The folder to write the files into.
    ///
    /// vkphong.1 and a page per command (vkphong-render.1, …), instead of the one page on
    /// stdout.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct FigureArgs {
    /// Which figure.
    #[arg(value_enum, default_value = "terms")]
    pub figure: vkphong::tools::figures::Figure,
    /// Width in pixels.
    ///
    /// Each panel is this wide; the figure puts its panels side by side.
    #[arg(long, value_name = "PIXELS", default_value_t = 240)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 240)]
    pub height: u32,
    /// Where to write the image.
    ///
    /// A PNG (default: NAME.png in the current folder; `make docs` writes docs/NAME.png).
    #[arg(long, short, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Render nothing; print, one line per panel, the `vkphong render` command that renders
    /// exactly that panel.
    #[arg(long)]
    pub print_commands: bool,
    /// Print the report as JSON on stdout.
    ///
    /// The figure, the file written (null with --print-commands), its size, and each panel's
    /// `vkphong render` command.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// Print the report as JSON on stdout.
    ///
    /// The instance, every device, and the one that would be used.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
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
        log::debug!(
            "validation {}, synchronization validation {}, device {}",
            on_off(options.validation),
            on_off(options.synchronization_validation),
            options.device.as_deref().unwrap_or("(the best one)")
        );
        options
    }
}

fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Width in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 800)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 600)]
    pub height: u32,
    /// Where to write the image.
    ///
    /// Its extension picks the format: .png, .jpg/.jpeg, .bmp, .tga or .ppm (written to a
    /// temporary file, then renamed: an existing file is only replaced once the new one is
    /// complete).
    #[arg(long, short, value_name = "PATH", default_value = "vkphong.png")]
    pub out: PathBuf,
    /// PNG compression effort.
    #[arg(long, value_parser = named::<PngCompression>(), default_value = "fast")]
    pub png_compression: PngCompression,
    /// Render an animation of K frames: the model turns once about Y.
    ///
    /// Written as OUT-0000.png, OUT-0001.png, …; reading back and encoding overlap with
    /// rendering.
    #[arg(long, value_name = "K")]
    pub animation: Option<usize>,
    /// With --animation: the strictly serial loop (render, read back, encode, repeat).
    #[arg(long, requires = "animation")]
    pub serial: bool,
    /// Print how long each step took, on stderr.
    #[arg(long)]
    pub timings: bool,
    /// Print the report as JSON on stdout.
    ///
    /// What was written, on which device, and how long each step took.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Width in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 1920)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 1080)]
    pub height: u32,
    /// Frames timed per configuration (after the warm-up).
    #[arg(long, value_name = "N", default_value_t = 30)]
    pub timed_frames: usize,
    /// Frames drawn before timing (the first includes lavapipe's shader JIT).
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub warmup_frames: usize,
    /// Benchmark workloads to run (default: all), comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    pub workload: Vec<bench::BenchScene>,
    /// Draw a Wavefront OBJ file.
    ///
    /// Timed as a row of its own (loaded and fitted as `render --mesh` does, back faces
    /// culled); repeatable. Without --workload, only these rows run.
    #[arg(long, value_name = "PATH.obj")]
    pub mesh: Vec<PathBuf>,
    /// Skip, on the CPU, clusters of triangles that all face away.
    ///
    /// In every row; auto does it for meshes of 50,000 triangles or more.
    #[arg(long, value_parser = named::<vkphong::ClusterCull>(), default_value = "auto")]
    pub cluster_cull: vkphong::ClusterCull,
    /// Fragment-shader pipelines to run (default: phong,flat), comma-separated.
    ///
    /// flat is a constant colour, the floor under the Phong equation's cost (flat shading
    /// is `render --shading flat`).
    #[arg(long, value_parser = named::<FragmentShader>(), value_delimiter = ',')]
    pub pipeline: Vec<FragmentShader>,
    /// Face culling.
    ///
    /// An experiment: the benchmark as specified culls back faces.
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
    /// Render an animation of K frames: the model turns once about Y.
    ///
    /// To PNG files, overlapped and serial, both timed and compared.
    #[arg(long, value_name = "K")]
    pub animation: Option<usize>,
    /// Print the report as JSON on stdout.
    ///
    /// Instead of the tables: every row, the cold start and the animation if asked for.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub device: DeviceArgs,
}

#[derive(clap::Args, Debug)]
pub struct WindowArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Width in pixels.
    ///
    /// The window's drawable area at the start; the window can be resized.
    #[arg(long, value_name = "PIXELS", default_value_t = 800)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 600)]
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
    /// PNG compression effort.
    ///
    /// For the screenshots (P, --screenshot).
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

/// Options that let a script drive a real window: a number of frames, a screenshot of the
/// last, scripted input. The resize storm is the tests' and is left out of `--help`.
#[derive(clap::Args, Debug)]
#[command(next_help_heading = "Scripting")]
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
    #[arg(long, value_name = "COUNT", hide = true)]
    pub resize_storm: Option<usize>,
    /// Seed of --resize-storm's sizes.
    #[arg(long, default_value_t = 1, hide = true)]
    pub seed: u64,
}
