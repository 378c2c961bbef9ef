//! The `vkphong` command: `window` (the default) to play with the Phong model, `render` to
//! PNG, `bench` to measure, `figure` for the docs, `info` about the Vulkan devices, `exercise`
//! to check a student's shader against the oracle.

mod args;
mod exercise;
mod messages;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;

use vkphong::output::{PendingImage, PngCompression};
use vkphong::renderer::{timed, FrameWork};
use vkphong::shaders::FragmentShader;
use vkphong::tools::{animation, bench};
use vkphong::vulkan::{device, instance};
use vkphong::window::script::Script;
use vkphong::window::WindowOptions;
use vkphong::Renderer;

use messages::{count, describe, print_warnings, quiet_on_closed_pipe};

use args::{
    BenchArgs, Cli, Command, DefaultWindow, DeviceArgs, FigureArgs, RenderArgs, TimingsFormat,
    WindowArgs,
};

fn main() -> ExitCode {
    let started = Instant::now();
    // Before any thread exists: glibc otherwise returns the driver's per-frame memory to the
    // kernel after every frame (see the function).
    vkphong::tools::process::keep_freed_heap_memory();
    quiet_on_closed_pipe();
    print_warnings();
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Window(args)) => window(*args, started),
        Some(Command::Render(args)) => render(*args),
        Some(Command::Info(args)) => info(args),
        Some(Command::Figure(args)) => figure(args),
        Some(Command::Bench(args)) => run_bench(*args),
        Some(Command::Exercise(args)) => exercise::run(args),
        None => window(DefaultWindow::parse_from(["vkphong"]).args, started),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("vkphong: error: {}", describe(&error));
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
        scene: args.scene.build()?,
        mesh_source: args.scene.mesh_source(),
        sphere: args.scene.sphere(),
        width: args.width,
        height: args.height,
        present_mode: args.present_mode,
        context: args.device.options(),
        light_marker: !args.no_light_marker,
        panel: !args.no_ui,
        exercise: args.exercise,
        screenshot_panel: args.screenshot_panel,
        frames: test.frames,
        screenshot: test.screenshot.clone(),
        screenshot_dir: args.screenshot_dir.clone(),
        script,
        shaders: vkphong::window::LiveShaders::choose(args.shaders.clone()),
        png_compression: args.png_compression,
        release_freed_memory: Some(vkphong::tools::process::release_freed_heap_memory),
        started,
        test: test_hooks()?,
    };
    let report = vkphong::window::run(options)?;
    let stats = &report.stats;
    if let Some(ms) = stats.mean_frame_ms() {
        eprintln!(
            "vkphong: {}; {ms:.2} ms per frame ({:.0} fps) after {}",
            count(stats.frames_presented as usize, "frame"),
            1000.0 / ms,
            count(vkphong::window::WARMUP_FRAMES, "warm-up frame")
        );
    }
    eprintln!("vkphong: summary {}", stats.summary(&report.teardown));
    let teardown = &report.teardown;
    if teardown.validation_errors > 0 || teardown.leaked_allocations > 0 {
        anyhow::bail!(
            "{} and {} (see above)",
            count(teardown.validation_errors, "validation error"),
            count(teardown.leaked_allocations, "leaked allocation")
        );
    }
    Ok(())
}

/// What a test sets on the window run: only a test build (the `test-hooks` feature) reads
/// `VKPHONG_TEST_HOOKS`; a user's build has no hooks and reads nothing.
fn test_hooks() -> vkphong::Result<vkphong::window::TestHooks> {
    #[cfg(feature = "test-hooks")]
    let hooks = vkphong::window::TestHooks::from_env()?;
    #[cfg(not(feature = "test-hooks"))]
    let hooks = vkphong::window::TestHooks::default();
    Ok(hooks)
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
        anyhow::bail!(
            "{} (see above)",
            count(report.validation_errors, "validation error")
        );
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
    let output = PendingImage::create(&args.out)?;
    let mut timings = RenderTimings::default();
    let (renderer, new_ms) = timed(|| Renderer::new(&args.device.options()));
    let mut renderer = renderer?;
    let startup = renderer.startup_timings();
    (timings.instance_ms, timings.device_ms) = (startup.instance_ms, startup.device_ms);
    timings.renderer_setup_ms = new_ms - startup.instance_ms - startup.device_ms;
    print_device(&renderer);
    let work = FrameWork::Draw(FragmentShader::Phong);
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
        "vkphong: wrote {} ({}×{}, {}) in {:.0} ms",
        args.out.display(),
        args.width,
        args.height,
        count(scene.mesh.triangle_count(), "triangle"),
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
    drop(PendingImage::create(&paths[0])?);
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
        cull: args.cull,
        gpu_time: args.gpu_time,
        meshes: args.mesh.clone(),
        cluster_cull: args.cluster_cull,
        ..bench::BenchOptions::default()
    };
    if !args.scene.is_empty() {
        options.scenes = args.scene.clone();
    } else if !args.mesh.is_empty() {
        options.scenes.clear();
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
    if args.print_commands {
        for command in args.figure.commands(args.width, args.height)? {
            println!("{command}");
        }
        return Ok(());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("docs/{}.png", args.figure.name())));
    let output = PendingImage::create(&out)?;
    let mut renderer = Renderer::new(&args.device.options())?;
    let image =
        vkphong::tools::figures::render(&mut renderer, args.figure, args.width, args.height)?;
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
        println!(
            "shaders compiled at build time by shaderc (glslang): {}",
            env!("VKPHONG_SHADERC_BUILD")
        );
        println!(
            "portability enumeration: {}",
            if vulkan.portability_enumeration() {
                "on (VK_KHR_portability_enumeration: portability drivers such as MoltenVK are listed too)"
            } else {
                "off (the loader does not offer VK_KHR_portability_enumeration)"
            }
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
            println!(
                "  portability subset:   {}",
                if d.portability_subset {
                    "yes (enabled on the device)"
                } else {
                    "no"
                }
            );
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
