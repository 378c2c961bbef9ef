//! `vkphong render`: one image, or with `--animation K` a turntable of K numbered images.

use std::path::PathBuf;
use std::time::Instant;

use vkphong::output::PendingImage;
use vkphong::renderer::{timed, FrameWork};
use vkphong::shaders::FragmentShader;
use vkphong::tools::animation;
use vkphong::Renderer;

use crate::args::RenderArgs;
use crate::exit::Failure;
use crate::messages::{check_teardown, count, log_device};

/// How long each step of `vkphong render` took, ms (`--timings`, and in `--json`).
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

/// What `vkphong render --json` prints.
#[derive(Debug, serde::Serialize)]
struct RenderReport {
    out: PathBuf,
    width: u32,
    height: u32,
    triangles: usize,
    device: String,
    timings: RenderTimings,
}

pub fn render(args: RenderArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let scene = args.scene.build()?;
    match args.animation {
        Some(0) => return Err(Failure::Usage("--animation must be at least 1".into()).into()),
        Some(frames) => return render_animation(&args, &scene, frames),
        None => {}
    }
    // Fail on an unwritable path before spending time on Vulkan.
    let output = PendingImage::create(&args.out)?;
    let mut timings = RenderTimings::default();
    let (renderer, new_ms) = timed(|| Renderer::new(&args.device.options()));
    let mut renderer = renderer?;
    let startup = renderer.startup_timings();
    (timings.instance_ms, timings.device_ms) = (startup.instance_ms, startup.device_ms);
    timings.renderer_setup_ms = new_ms - startup.instance_ms - startup.device_ms;
    log_device(&renderer);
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
    let device = renderer.device_info().name.clone();
    let (report, ms) = timed(|| renderer.shutdown());
    timings.teardown_ms = ms;
    timings.total_ms = start.elapsed().as_secs_f64() * 1e3;
    log::info!(
        "wrote {} ({}×{}, {}) in {:.0} ms",
        args.out.display(),
        args.width,
        args.height,
        count(scene.mesh.triangle_count(), "triangle"),
        timings.total_ms
    );
    if args.timings {
        eprintln!("vkphong: timings (ms) {timings:.2?}");
    } else {
        log::debug!("timings (ms) {timings:.2?}");
    }
    if args.json {
        let report = RenderReport {
            out: args.out.clone(),
            width: args.width,
            height: args.height,
            triangles: scene.mesh.triangle_count(),
            device,
            timings,
        };
        println!("{}", serde_json::to_string(&report)?);
    }
    check_teardown(&report)
}

fn render_animation(
    args: &RenderArgs,
    scene: &vkphong::Scene,
    frames: usize,
) -> anyhow::Result<()> {
    let paths: Vec<PathBuf> = (0..frames)
        .map(|i| animation::numbered(&args.out, i))
        .collect();
    // Fail on an unwritable directory before rendering anything.
    drop(PendingImage::create(&paths[0])?);
    let mut renderer = Renderer::new(&args.device.options())?;
    log_device(&renderer);
    let device = renderer.device_info().name.clone();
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
    let loop_name = if args.serial { "serial" } else { "overlapped" };
    let frames_per_second = frames as f64 / (ms / 1e3);
    log::info!(
        "wrote {frames} frames {}… in {ms:.0} ms: {frames_per_second:.1} frames/s ({loop_name})",
        paths[0].display(),
    );
    if args.timings {
        eprintln!("vkphong: timings (ms) {{ total_ms: {ms:.2} }}");
    }
    if args.json {
        let value = serde_json::json!({
            "out": paths,
            "width": args.width,
            "height": args.height,
            "triangles": scene.mesh.triangle_count(),
            "device": device,
            "loop": loop_name,
            "frames_per_second": frames_per_second,
            "timings": { "total_ms": ms },
        });
        println!("{}", serde_json::to_string(&value)?);
    }
    check_teardown(&report)
}
