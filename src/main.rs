//! The `vkphong` command: `render` to PNG, `info` about the Vulkan devices.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

use vkphong::cli::SceneArgs;
use vkphong::output::{PendingPng, PngCompression};
use vkphong::vulkan::{device, instance};
use vkphong::{ContextOptions, Renderer};

#[derive(Parser, Debug)]
#[command(
    name = "vkphong",
    version,
    about = "Phong-shaded triangles in explicit Vulkan",
    long_about = "Phong-shaded triangles in explicit Vulkan: I = Ia·ka + Ip·kd·(N·L) + Ip·ks·(R·V)^n.\n\n\
                  Vectors are written x,y,z (negative values work: --light -2,3,2).\n\
                  Environment: VKPHONG_VALIDATION=1 turns on the Khronos validation layer, \
                  VKPHONG_DEVICE=NAME picks a device."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene offscreen and write a PNG.
    Render(Box<RenderArgs>),
    /// Print the Vulkan version and every device, and which one would be used.
    Info(DeviceArgs),
    /// Render a documentation figure: terms, shading, normal-matrix or views (panels side by
    /// side).
    Figure(FigureArgs),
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

#[derive(clap::Args, Debug)]
struct DeviceArgs {
    /// Enable the Khronos validation layer (also: VKPHONG_VALIDATION=1).
    #[arg(long)]
    validate: bool,
    /// Use the device whose name contains NAME (also: VKPHONG_DEVICE).
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
}

impl DeviceArgs {
    fn options(&self) -> ContextOptions {
        let mut options = ContextOptions::from_env();
        options.validation |= self.validate;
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(*args),
        Command::Info(args) => info(args),
        Command::Figure(args) => figure(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("vkphong: error: {error:#}");
            ExitCode::FAILURE
        }
    }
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
    if report.validation_errors > 0 {
        anyhow::bail!("{} validation errors (see above)", report.validation_errors);
    }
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
