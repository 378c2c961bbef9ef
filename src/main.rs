//! The `vkphong` command: `window` (the default) to play with the Phong model, `render` to
//! PNG, `info` about the Vulkan devices.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

use vkphong::cli::SceneArgs;
use vkphong::output::{PendingPng, PngCompression};
use vkphong::vulkan::swapchain::PresentMode;
use vkphong::vulkan::{device, instance};
use vkphong::window::script::Script;
use vkphong::window::{WindowOptions, CONTROLS};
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
    /// Scripted input, one entry per frame, comma-separated: key names (1 2 3 4 + - n c p
    /// w a s d q e left right up down pageup pagedown esc), drag:DX:DY (pixels), wheel:N.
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
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Window(args)) => window(*args, started),
        Some(Command::Render(args)) => render(*args),
        Some(Command::Info(args)) => info(args),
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

fn render(args: RenderArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let scene = args.scene.build()?;
    // Fail on an unwritable path before spending time on Vulkan.
    let output = PendingPng::create(&args.out)?;
    let mut renderer = Renderer::new(&args.device.options())?;
    let info = renderer.device_info();
    eprintln!(
        "vkphong: device {} ({}), driver {}",
        info.name,
        info.type_name(),
        info.driver
    );
    let image = renderer.render(&scene, args.width, args.height)?;
    output.finish(&image, args.png_compression)?;
    let report = renderer.shutdown();
    eprintln!(
        "vkphong: wrote {} ({}×{}, {} triangles) in {:.0} ms",
        args.out.display(),
        args.width,
        args.height,
        scene.mesh.triangle_count(),
        start.elapsed().as_secs_f64() * 1e3
    );
    if report.validation_errors > 0 {
        anyhow::bail!("{} validation errors (see above)", report.validation_errors);
    }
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
