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
use crate::messages::{check_teardown, count, log_device, progress_bar};

/// How long each step of `vkphong render` took, ms (`--timings`, and in `--json`). An
/// animation times its loop as a whole: `total_ms` only, the steps `null`.
#[derive(Debug, Default, serde::Serialize)]
struct RenderTimings {
    instance_ms: Option<f64>,
    device_ms: Option<f64>,
    renderer_setup_ms: Option<f64>,
    prepare_ms: Option<f64>,
    first_frame_ms: Option<f64>,
    readback_ms: Option<f64>,
    encode_ms: Option<f64>,
    teardown_ms: Option<f64>,
    total_ms: f64,
}

impl std::fmt::Display for RenderTimings {
    /// `name_ms: 1.23, …` for the steps that were timed, then the total.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let steps = [
            ("instance_ms", self.instance_ms),
            ("device_ms", self.device_ms),
            ("renderer_setup_ms", self.renderer_setup_ms),
            ("prepare_ms", self.prepare_ms),
            ("first_frame_ms", self.first_frame_ms),
            ("readback_ms", self.readback_ms),
            ("encode_ms", self.encode_ms),
            ("teardown_ms", self.teardown_ms),
        ];
        for (name, ms) in steps {
            if let Some(ms) = ms {
                write!(f, "{name}: {ms:.2}, ")?;
            }
        }
        write!(f, "total_ms: {:.2}", self.total_ms)
    }
}

/// What `vkphong render --json` prints, one shape with or without `--animation`: `out` is
/// always the list of files written (one without it), `frames` their number, `loop` how they
/// were rendered (`single`, `overlapped` or `serial`), `frames_per_second` the animation's
/// rate (`null` for one image).
#[derive(Debug, serde::Serialize)]
struct RenderReport {
    out: Vec<PathBuf>,
    frames: usize,
    width: u32,
    height: u32,
    triangles: usize,
    device: String,
    #[serde(rename = "loop")]
    loop_name: &'static str,
    frames_per_second: Option<f64>,
    timings: RenderTimings,
}

pub fn render(args: RenderArgs, quiet: bool) -> anyhow::Result<()> {
    let start = Instant::now();
    let scene = args.scene.build()?;
    match args.animation {
        Some(0) => return Err(Failure::Usage("--animation must be at least 1".into()).into()),
        Some(frames) => return render_animation(&args, &scene, frames, quiet),
        None => {}
    }
    // Fail on an unwritable path before spending time on Vulkan.
    let output = PendingImage::create(&args.out)?;
    let mut timings = RenderTimings::default();
    let (renderer, new_ms) = timed(|| Renderer::new(&args.device.options()));
    let mut renderer = renderer?;
    let startup = renderer.startup_timings();
    timings.instance_ms = Some(startup.instance_ms);
    timings.device_ms = Some(startup.device_ms);
    timings.renderer_setup_ms = Some(new_ms - startup.instance_ms - startup.device_ms);
    log_device(&renderer);
    let work = FrameWork::Draw(FragmentShader::Phong);
    let (prepared, ms) = timed(|| renderer.prepare(&scene, args.width, args.height, work));
    prepared?;
    timings.prepare_ms = Some(ms);
    let (frame, ms) = timed(|| renderer.frame(&scene, work));
    frame?;
    timings.first_frame_ms = Some(ms);
    let (image, ms) = timed(|| renderer.read_back());
    let image = image?;
    timings.readback_ms = Some(ms);
    let (written, ms) = timed(|| output.finish(&image, args.png_compression));
    written?;
    timings.encode_ms = Some(ms);
    let device = renderer.device_info().name.clone();
    let (report, ms) = timed(|| renderer.shutdown());
    timings.teardown_ms = Some(ms);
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
        eprintln!("vkphong: timings (ms) {{ {timings} }}");
    } else {
        log::debug!("timings (ms) {{ {timings} }}");
    }
    if args.json {
        let report = RenderReport {
            out: vec![args.out.clone()],
            frames: 1,
            width: args.width,
            height: args.height,
            triangles: scene.mesh.triangle_count(),
            device,
            loop_name: "single",
            frames_per_second: None,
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
    quiet: bool,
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
    let bar = progress_bar(frames, "{pos}/{len} frames written, {eta} left", quiet)?;
    let step = || bar.inc(1);
    let (written, ms) = timed(|| {
        let compression = args.png_compression;
        if args.serial {
            animation::render_serial(&mut renderer, scenes, size, &paths, compression, &step)
        } else {
            animation::render_overlapped(&mut renderer, scenes, size, &paths, compression, &step)
        }
    });
    bar.finish_and_clear();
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
        let report = RenderReport {
            out: paths,
            frames,
            width: args.width,
            height: args.height,
            triangles: scene.mesh.triangle_count(),
            device,
            loop_name,
            frames_per_second: Some(frames_per_second),
            timings: RenderTimings {
                total_ms: ms,
                ..RenderTimings::default()
            },
        };
        println!("{}", serde_json::to_string(&report)?);
    }
    check_teardown(&report)
}
