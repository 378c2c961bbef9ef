//! `vkphong bench`: the benchmark's rows with a progress line, then its tables or its JSON.

use vkphong::tools::bench;
use vkphong::Renderer;

use crate::args::BenchArgs;
use crate::messages::{check_teardown, log_device, progress_bar};

pub fn run(args: BenchArgs, quiet: bool) -> anyhow::Result<()> {
    let mut options = bench::BenchOptions {
        width: args.width,
        height: args.height,
        warmup: args.warmup_frames,
        frames: args.timed_frames,
        cull: args.cull,
        gpu_time: args.gpu_time,
        meshes: args.mesh.clone(),
        cluster_cull: args.cluster_cull,
        ..bench::BenchOptions::default()
    };
    if !args.workload.is_empty() {
        options.scenes = args.workload.clone();
    } else if !args.mesh.is_empty() {
        options.scenes.clear();
    }
    if !args.pipeline.is_empty() {
        options.shadings = args.pipeline.clone();
    }
    let mut renderer = Renderer::new(&args.device.options())?;
    log_device(&renderer);
    let rows = (options.scenes.len() + options.meshes.len()) * options.shadings.len();
    // The timed frames counted.
    let progress = progress_bar(options.frames * (1 + rows), "{pos}/{len} {msg:20}", quiet)?;
    let report = bench::run(&mut renderer, &options, !args.no_output, &mut |label| {
        progress.set_message(label.to_string());
        progress.inc(1);
    });
    progress.finish_and_clear();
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
    check_teardown(&teardown)
}
