//! The `vkphong` command: `window` (the default) to play with the Phong model, `render` to
//! PNG, `bench` to measure, `figure` for the docs, `info` about the Vulkan devices.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

use vkphong::cli::SceneArgs;
use vkphong::output::{PendingPng, PngCompression};
use vkphong::renderer::{timed, FrameWork};
use vkphong::shaders::Shading;
use vkphong::vulkan::swapchain::PresentMode;
use vkphong::vulkan::{device, instance};
use vkphong::window::script::Script;
use vkphong::window::{WindowOptions, CONTROLS};
use vkphong::{animation, bench};
use vkphong::{ContextOptions, Renderer};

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
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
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
}

#[derive(clap::Args, Debug)]
struct FigureArgs {
    /// Which figure.
    #[arg(value_enum, default_value = "terms")]
    figure: vkphong::figures::Figure,
    /// Width of one panel.
    #[arg(long, default_value_t = 240)]
    width: u32,
    /// Height of one panel.
    #[arg(long, default_value_t = 240)]
    height: u32,
    /// Output PNG (default: docs/NAME.png).
    #[arg(long, short)]
    out: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// `vkphong` with no command: the window with every option at its default.
#[derive(Parser, Debug)]
struct DefaultWindow {
    #[command(flatten)]
    args: WindowArgs,
}

#[derive(clap::Args, Debug)]
struct DeviceArgs {
    /// Enable the Khronos validation layer (also: VKPHONG_VALIDATION=1).
    #[arg(long)]
    validate: bool,
    /// Enable validation with synchronization validation (also: VKPHONG_SYNC_VALIDATION=1).
    #[arg(long)]
    sync_validate: bool,
    /// Use the device whose name contains NAME (also: VKPHONG_DEVICE).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
}

impl DeviceArgs {
    fn options(&self) -> ContextOptions {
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
struct RenderArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Image width in pixels.
    #[arg(long, default_value_t = 800)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Output PNG (written to a temporary file, then renamed: an existing file is only
    /// replaced once the new one is complete).
    #[arg(long, short, default_value = "vkphong.png")]
    out: PathBuf,
    /// PNG compression effort.
    #[arg(long, value_enum, default_value = "fast")]
    png_compression: PngCompression,
    /// Render K frames of an animation (the model turns once about Y), written as
    /// OUT-0000.png, OUT-0001.png, …; reading back and encoding overlap with rendering.
    #[arg(long, default_value_t = 1, value_name = "K")]
    frames: usize,
    /// With --frames: the strictly serial loop (render, read back, encode, repeat).
    #[arg(long, requires = "frames")]
    serial: bool,
    /// Print how long each step took (text on stderr, or json on stdout).
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "text")]
    timings: Option<TimingsFormat>,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum TimingsFormat {
    Text,
    Json,
}

#[derive(clap::Args, Debug)]
struct BenchArgs {
    /// Target width.
    #[arg(long, default_value_t = 1920)]
    width: u32,
    /// Target height.
    #[arg(long, default_value_t = 1080)]
    height: u32,
    /// Frames timed per configuration (after the warm-up).
    #[arg(long, default_value_t = 30)]
    frames: usize,
    /// Frames drawn before timing (the first includes lavapipe's shader JIT).
    #[arg(long, default_value_t = 5)]
    warmup: usize,
    /// Scenes to run (default: all), comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    scene: Vec<bench::BenchScene>,
    /// Pipelines to run (default: phong,flat), comma-separated.
    #[arg(long, value_enum, value_delimiter = ',')]
    shading: Vec<Shading>,
    /// Override back-face culling (an experiment; the benchmark as specified culls back faces).
    #[arg(long, value_enum)]
    cull: Option<vkphong::cli::CullArg>,
    /// Skip the readback and PNG-encode measurements.
    #[arg(long)]
    no_output: bool,
    /// Also time `vkphong render --scene sphere` as a new process, with cold and then warm
    /// shader caches.
    #[arg(long)]
    cold_start: bool,
    /// Also render an animation of K frames to PNG files, overlapped and serial, and compare.
    #[arg(long, value_name = "K")]
    animation: Option<usize>,
    /// Print the report as JSON on stdout instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(clap::Args, Debug)]
struct WindowArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Initial width of the window's drawable area, in pixels.
    #[arg(long, default_value_t = 800)]
    width: u32,
    /// Initial height of the window's drawable area, in pixels.
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Presentation mode; falls back to FIFO, with a message, when the surface lacks it.
    #[arg(long, value_enum, default_value = "fifo")]
    present_mode: PresentMode,
    /// Do not draw the small marker at the light's position.
    #[arg(long)]
    no_light_marker: bool,
    /// Where `P` saves screenshots (vkphong-001.png, vkphong-002.png, …).
    #[arg(long, value_name = "DIR", default_value = ".")]
    screenshot_dir: PathBuf,
    /// PNG compression effort for screenshots.
    #[arg(long, value_enum, default_value = "fast")]
    png_compression: PngCompression,
    /// Live reload: compile the shaders (vertextransform.vert, phong.frag, lighting.glsl)
    /// from DIR at start, and again whenever one of them changes or R is pressed. Without
    /// it: the checkout's shaders/, starting with those compiled into the binary.
    #[arg(long, value_name = "DIR")]
    shader_dir: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
    #[command(flatten)]
    test: TestModeArgs,
}

/// Options that let a test drive a real window deterministically.
#[derive(clap::Args, Debug)]
#[command(next_help_heading = "Test mode")]
struct TestModeArgs {
    /// Exit after this many presented frames (and after the scripted input).
    #[arg(long, value_name = "N")]
    frames: Option<u64>,
    /// Save the last frame, read back from the swapchain image, to this PNG.
    #[arg(long, value_name = "PATH.png", requires = "frames")]
    screenshot: Option<PathBuf>,
    /// Scripted input, one entry per frame, comma-separated: key names (1 2 3 4 + - g v n c
    /// r p w a s d q e left right up down pageup pagedown esc), drag:DX:DY (pixels), wheel:N,
    /// wait:PATH (hold the script, drawing on, until PATH exists: a test edits shaders, then
    /// creates PATH, and the entries after it see the edit).
    #[arg(long, value_name = "LIST")]
    keys: Option<String>,
    /// Request COUNT random window sizes between 1×1 and 2000×2000 (three per frame, with a
    /// minimise now and then), then the initial size again.
    #[arg(long, value_name = "COUNT")]
    resize_storm: Option<usize>,
    /// Seed of --resize-storm's sizes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Leave out one barrier on purpose (needs --screenshot): synchronization validation must
    /// report a hazard. Proves the layer is really on.
    #[arg(long, hide = true)]
    inject_sync_hazard: bool,
}

fn main() -> ExitCode {
    let started = Instant::now();
    // Before any thread exists: glibc otherwise returns the driver's per-frame memory to the
    // kernel after every frame (see the function).
    vkphong::bench::keep_freed_heap_memory();
    print_warnings();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Window(args)) => window(*args, started),
        Some(Command::Render(args)) => render(*args),
        Some(Command::Info(args)) => info(args),
        Some(Command::Figure(args)) => figure(args),
        Some(Command::Bench(args)) => run_bench(*args),
        None => window(DefaultWindow::parse_from(["vkphong"]).args, started),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("vkphong: error: {error:#}");
            match error.downcast_ref::<vkphong::Error>() {
                // No display: a distinct code, so scripts can fall back to `vkphong render`.
                Some(vkphong::Error::NoDisplay(_)) => ExitCode::from(2),
                _ => ExitCode::FAILURE,
            }
        }
    }
}

fn window(args: WindowArgs, started: Instant) -> anyhow::Result<()> {
    let test = &args.test;
    let mut script = match &test.keys {
        Some(keys) => Script::parse_keys(keys)?,
        None => Script::default(),
    };
    if let Some(count) = test.resize_storm {
        script.add_resize_storm(count, test.seed, (args.width, args.height));
    }
    let options = WindowOptions {
        scene: args.scene.clone(),
        width: args.width,
        height: args.height,
        present_mode: args.present_mode,
        context: args.device.options(),
        light_marker: !args.no_light_marker,
        frames: test.frames,
        screenshot: test.screenshot.clone(),
        screenshot_dir: args.screenshot_dir.clone(),
        script,
        shader_dir: args.shader_dir.clone(),
        png_compression: args.png_compression,
        inject_sync_hazard: test.inject_sync_hazard,
        started,
    };
    let report = vkphong::window::run(options)?;
    let stats = &report.stats;
    if let Some(ms) = stats.mean_frame_ms() {
        eprintln!(
            "vkphong: {} frames; {ms:.2} ms per frame ({:.0} fps) after {} warm-up frames",
            stats.frames_presented,
            1000.0 / ms,
            vkphong::window::WARMUP_FRAMES
        );
    }
    eprintln!("vkphong: summary {}", stats.summary(&report.teardown));
    let teardown = &report.teardown;
    if teardown.validation_errors > 0 || teardown.leaked_allocations > 0 {
        anyhow::bail!(
            "{} validation errors and {} leaked allocations (see above)",
            teardown.validation_errors,
            teardown.leaked_allocations
        );
    }
    Ok(())
}

/// How long each step of `vkphong render` took, ms (`--timings`).
#[derive(Debug, Default, serde::Serialize)]
struct RenderTimings {
    instance_ms: f64,
    device_ms: f64,
    renderer_setup_ms: f64,
    prepare_ms: f64,
    first_frame_ms: f64,
    readback_ms: f64,
    encode_ms: f64,
    teardown_ms: f64,
    total_ms: f64,
}

/// Fails the command when the validation layer reported an error during the run.
fn check_teardown(report: &vkphong::TeardownReport) -> anyhow::Result<()> {
    if report.validation_errors > 0 {
        anyhow::bail!("{} validation errors (see above)", report.validation_errors);
    }
    Ok(())
}

fn print_device(renderer: &Renderer) {
    let info = renderer.device_info();
    eprintln!(
        "vkphong: device {} ({}), driver {}",
        info.name,
        info.type_name(),
        info.driver
    );
}

fn render(args: RenderArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let scene = args.scene.build()?;
    if args.frames == 0 {
        anyhow::bail!("--frames must be at least 1");
    }
    if args.frames > 1 {
        return render_animation(&args, &scene);
    }
    // Fail on an unwritable path before spending time on Vulkan.
    let output = PendingPng::create(&args.out)?;
    let mut timings = RenderTimings::default();
    let (renderer, new_ms) = timed(|| Renderer::new(&args.device.options()));
    let mut renderer = renderer?;
    let startup = renderer.startup_timings();
    (timings.instance_ms, timings.device_ms) = (startup.instance_ms, startup.device_ms);
    timings.renderer_setup_ms = new_ms - startup.instance_ms - startup.device_ms;
    print_device(&renderer);
    let work = FrameWork::Draw(Shading::Phong);
    let (prepared, ms) = timed(|| renderer.prepare(&scene, args.width, args.height, work));
    prepared?;
    timings.prepare_ms = ms;
    let (frame, ms) = timed(|| renderer.frame(&scene, work));
    frame?;
    timings.first_frame_ms = ms;
    let (image, ms) = timed(|| renderer.read_back());
    let image = image?;
    timings.readback_ms = ms;
    let (written, ms) = timed(|| output.finish(&image, args.png_compression));
    written?;
    timings.encode_ms = ms;
    let (report, ms) = timed(|| renderer.shutdown());
    timings.teardown_ms = ms;
    timings.total_ms = start.elapsed().as_secs_f64() * 1e3;
    eprintln!(
        "vkphong: wrote {} ({}×{}, {} triangles) in {:.0} ms",
        args.out.display(),
        args.width,
        args.height,
        scene.mesh.triangle_count(),
        timings.total_ms
    );
    match args.timings {
        Some(TimingsFormat::Json) => println!("{}", serde_json::to_string(&timings)?),
        Some(TimingsFormat::Text) => eprintln!("vkphong: timings (ms) {timings:.2?}"),
        None => {}
    }
    check_teardown(&report)?;
    Ok(())
}

fn render_animation(args: &RenderArgs, scene: &vkphong::Scene) -> anyhow::Result<()> {
    let paths: Vec<PathBuf> = (0..args.frames)
        .map(|i| animation::numbered(&args.out, i))
        .collect();
    // Fail on an unwritable directory before rendering anything.
    drop(PendingPng::create(&paths[0])?);
    let mut renderer = Renderer::new(&args.device.options())?;
    print_device(&renderer);
    let frames = args.frames;
    let scenes = animation::turntable(scene, frames);
    let size = (args.width, args.height);
    let (written, ms) = timed(|| {
        if args.serial {
            animation::render_serial(&mut renderer, scenes, size, &paths, args.png_compression)
        } else {
            animation::render_overlapped(&mut renderer, scenes, size, &paths, args.png_compression)
        }
    });
    let report = renderer.shutdown();
    written?;
    eprintln!(
        "vkphong: wrote {frames} frames {}… in {ms:.0} ms: {:.1} frames/s ({})",
        paths[0].display(),
        frames as f64 / (ms / 1e3),
        if args.serial { "serial" } else { "overlapped" }
    );
    check_teardown(&report)?;
    Ok(())
}

fn run_bench(args: BenchArgs) -> anyhow::Result<()> {
    use std::io::IsTerminal;
    let mut options = bench::BenchOptions {
        width: args.width,
        height: args.height,
        warmup: args.warmup,
        frames: args.frames,
        cull: args.cull.map(vkphong::CullMode::from),
        ..bench::BenchOptions::default()
    };
    if !args.scene.is_empty() {
        options.scenes = args.scene.clone();
    }
    if !args.shading.is_empty() {
        options.shadings = args.shading.clone();
    }
    let mut renderer = Renderer::new(&args.device.options())?;
    print_device(&renderer);
    let total = options.frames * (1 + options.scenes.len() * options.shadings.len());
    let terminal = std::io::stderr().is_terminal();
    let mut done = 0;
    let mut progress = |label: &str| {
        done += 1;
        if terminal {
            let filled = 30 * done / total.max(1);
            eprint!(
                "\r[{}{}] {done}/{total} {label:<20}",
                "#".repeat(filled.min(30)),
                " ".repeat(30 - filled.min(30))
            );
        }
    };
    let report = bench::run(&mut renderer, &options, !args.no_output, &mut progress);
    if terminal {
        eprint!("\r{:70}\r", "");
    }
    let report = report?;
    let teardown = renderer.shutdown();
    let cold = if args.cold_start {
        Some(bench::cold_start(
            &std::env::current_exe()?,
            args.width,
            args.height,
        )?)
    } else {
        None
    };
    let animation = match args.animation {
        Some(frames) => Some(bench::animation(frames, args.width, args.height)?),
        None => None,
    };
    if args.json {
        let value =
            serde_json::json!({ "bench": report, "cold_start": cold, "animation": animation });
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!("{}", bench::table(&report));
        if let Some(cold) = &cold {
            print!("{}", bench::cold_start_table(cold));
        }
        if let Some(animation) = &animation {
            print!("{}", bench::animation_table(animation));
        }
    }
    check_teardown(&teardown)?;
    Ok(())
}

fn figure(args: FigureArgs) -> anyhow::Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("docs/{}.png", args.figure.name())));
    let output = PendingPng::create(&out)?;
    let mut renderer = Renderer::new(&args.device.options())?;
    let image = vkphong::figures::render(&mut renderer, args.figure, args.width, args.height)?;
    output.finish(&image, PngCompression::Best)?;
    let report = renderer.shutdown();
    check_teardown(&report)?;
    eprintln!("vkphong: wrote {}", out.display());
    Ok(())
}

fn info(args: DeviceArgs) -> anyhow::Result<()> {
    let options = args.options();
    let vulkan = instance::Instance::new(&instance::InstanceOptions {
        validation: options.validation,
        ..Default::default()
    })?;
    let result = (|| {
        println!(
            "Vulkan instance version: {}",
            instance::instance_version(&vulkan.entry)?
        );
        let devices = device::enumerate(&vulkan.instance)?;
        for (index, d) in devices.iter().enumerate() {
            println!("device {index}: {}", d.name);
            println!("  type:                 {}", d.type_name());
            println!(
                "  api version:          {}",
                instance::version_string(d.api_version)
            );
            println!("  driver:               {}", d.driver);
            println!("  maxImageDimension2D:  {}", d.max_image_dimension_2d);
            println!("  maxPushConstantsSize: {}", d.max_push_constants_size);
            println!("  timestampPeriod:      {} ns", d.timestamp_period);
            if let Some(reason) = &d.unsupported {
                println!("  unsupported:          {reason}");
            }
        }
        let chosen = device::pick_physical_device(&devices, options.device.as_deref())?;
        println!("would use: {}", chosen.name);
        Ok::<(), vkphong::Error>(())
    })();
    vulkan.destroy();
    Ok(result?)
}

/// Prints the library's `log` warnings and errors (a mesh repaired on load, a cache not
/// saved) on stderr as `vkphong: warning: …`.
fn print_warnings() {
    struct Stderr;
    impl log::Log for Stderr {
        fn enabled(&self, metadata: &log::Metadata) -> bool {
            metadata.level() <= log::Level::Warn
        }
        fn log(&self, record: &log::Record) {
            if self.enabled(record.metadata()) {
                let level = match record.level() {
                    log::Level::Error => "error",
                    _ => "warning",
                };
                eprintln!("vkphong: {level}: {}", record.args());
            }
        }
        fn flush(&self) {}
    }
    if log::set_logger(&Stderr).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
}
