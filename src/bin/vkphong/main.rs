//! The `vkphong` command: `window` (the default) to play with the Phong model, `render` to
//! PNG, `bench` to measure, `figure` for the docs, `info` about the Vulkan devices, `exercise`
//! to check a student's shader against the oracle.

mod args;
mod bench;
mod exercise;
mod exit;
mod info;
mod manual;
mod messages;
mod render;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use vkphong::output::{PendingImage, PngCompression};
use vkphong::window::script::Script;
use vkphong::window::{Process, WindowOptions};
use vkphong::Renderer;

use exit::{status_of, Failure, Status};
use messages::{check_teardown, count, describe, init_logger, quiet_on_closed_pipe};

use args::{Cli, Command, FigureArgs, WindowArgs};

fn main() -> ExitCode {
    let started = Instant::now();
    // Before any thread exists: glibc otherwise returns the driver's per-frame memory to the
    // kernel after every frame (see the function).
    vkphong::tools::process::keep_freed_heap_memory();
    quiet_on_closed_pipe();
    let cli = Cli::parse_checked();
    init_logger(&cli.verbosity);
    let result = match cli.command {
        Some(Command::Window(args)) => window(*args, started),
        Some(Command::Render(args)) => render::render(*args, cli.verbosity.quiet),
        Some(Command::Info(args)) => info::run(args),
        Some(Command::Figure(args)) => figure(args),
        Some(Command::Bench(args)) => bench::run(*args, cli.verbosity.quiet),
        Some(Command::Exercise(args)) => exercise::run(args),
        Some(Command::Completions(args)) => manual::completions(args),
        Some(Command::Man(args)) => manual::man(args),
        None => window(*cli.window, started),
    };
    match result {
        Ok(()) => Status::Done.into(),
        Err(error) => {
            eprintln!("vkphong: error: {}", describe(&error));
            status_of(&error).into()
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
    let mut options = WindowOptions::new(args.scene.build()?);
    options.mesh_source = args.scene.mesh_source();
    options.sphere = args.scene.sphere();
    (options.width, options.height) = (args.width, args.height);
    options.present_mode = args.present_mode;
    options.context = args.device.options();
    options.light_marker = !args.no_light_marker;
    options.panel = !args.no_ui;
    options.exercise = args.exercise;
    options.screenshot_panel = args.screenshot_panel;
    options.frames = test.frames;
    options.screenshot = test.screenshot.clone();
    options.screenshot_dir = args.screenshot_dir.clone();
    options.script = script;
    options.shaders = vkphong::window::LiveShaders::choose(args.shaders.clone());
    options.png_compression = args.png_compression;
    let process = Process::new(
        started,
        Some(vkphong::tools::process::release_freed_heap_memory),
    );
    let report = vkphong::window::run_with(options, process)?;
    let stats = &report.stats;
    if let Some(ms) = stats.mean_frame_ms() {
        log::info!(
            "{}; {ms:.2} ms per frame ({:.0} fps) after {}",
            count(stats.frames_presented as usize, "frame"),
            1000.0 / ms,
            count(vkphong::window::WARMUP_FRAMES, "warm-up frame")
        );
    }
    stats.print_summary(&report.teardown);
    let teardown = &report.teardown;
    if teardown.validation_errors > 0 || teardown.leaked_allocations > 0 {
        return Err(Failure::Check(format!(
            "{} and {} (see above)",
            count(teardown.validation_errors, "validation error"),
            count(teardown.leaked_allocations, "leaked allocation")
        ))
        .into());
    }
    Ok(())
}

fn figure(args: FigureArgs) -> anyhow::Result<()> {
    let commands = args.figure.commands(args.width, args.height)?;
    if args.print_commands {
        if args.json {
            print_figure_json(&args, None, (None, None), &commands)?;
        } else {
            for command in &commands {
                println!("{command}");
            }
        }
        return Ok(());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.png", args.figure.name())));
    let output = PendingImage::create(&out)?;
    let mut renderer = Renderer::new(&args.device.options())?;
    let image =
        vkphong::tools::figures::render(&mut renderer, args.figure, args.width, args.height)?;
    output.finish(&image, PngCompression::Best)?;
    let report = renderer.shutdown();
    check_teardown(&report)?;
    log::info!("wrote {}", out.display());
    if args.json {
        let size = (Some(image.width()), Some(image.height()));
        print_figure_json(&args, Some(&out), size, &commands)?;
    }
    Ok(())
}

/// `figure --json`: `{figure, out, width, height, panels: [{command}]}`, the whole image's
/// size (`null`s and no file with `--print-commands`).
fn print_figure_json(
    args: &FigureArgs,
    out: Option<&std::path::Path>,
    (width, height): (Option<u32>, Option<u32>),
    commands: &[String],
) -> anyhow::Result<()> {
    let panels: Vec<serde_json::Value> = (commands.iter())
        .map(|command| serde_json::json!({ "command": command }))
        .collect();
    let report = serde_json::json!({
        "figure": args.figure.name(),
        "out": out,
        "width": width,
        "height": height,
        "panels": panels,
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
