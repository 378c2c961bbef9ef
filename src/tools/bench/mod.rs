//! `vkphong bench`: fixed scenes, timed the same way every time, so runs can be compared with
//! each other and with other renderers.
//!
//! The scenes are exactly those of the benchmark issue: a UV sphere of radius 1.5 with
//! S = R = 100, 316 or 1000 (20k, 200k, 2M triangles, back faces culled), and `fullscreen`, two
//! triangles covering the whole target (the fill-bound case). Camera at (0, 0, 3) looking at
//! the origin, 60° vertical field of view, near 0.1, far 10; light at (2, 2, 2), white; the
//! default material. Each is drawn with the Phong pipeline and with a constant-colour
//! pipeline of the same layout (`flat.frag`), and a clear-only frame gives the floor.
//!
//! A steady-state frame is: clear + draw into the offscreen target, submit, wait on the fence;
//! no readback. For each, the wall time (median and min), the process CPU time per frame
//! (`getrusage`, which includes the driver's threads) and, with `--gpu-time`, the GPU time
//! (timestamps) are taken.

//!
//! | module | what |
//! |---|---|
//! | [`scenes`] | [`BenchScene`]: the spheres and the full-screen quad |
//! | [`measure`](mod@measure) | [`measure()`](measure::measure) one configuration; readback and PNG costs |
//! | [`cold_start`](mod@cold_start) | whole `vkphong render` processes, cold and warm caches |
//! | [`animation`](mod@animation) | serial vs overlapped rendering to PNG files |
//! | [`tables`] | the report as text |

pub mod animation;
pub mod cold_start;
pub mod measure;
pub mod scenes;
pub mod tables;

use serde::Serialize;

pub use animation::{animation, AnimationRun};
pub use cold_start::{cold_start, ProcessRun};
pub use measure::{measure, measure_output, median, process_cpu_ms, OutputCosts, Row};
pub use scenes::BenchScene;
pub use tables::{animation_table, cold_start_table, table};

use crate::error::{Error, Result};
use crate::renderer::{FrameWork, Renderer};
use crate::scene::CullMode;
use crate::shaders::FragmentShader;

/// How to run the benchmark.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Target width.
    pub width: u32,
    /// Target height.
    pub height: u32,
    /// Frames drawn and thrown away first (the first one includes lavapipe's shader JIT).
    pub warmup: usize,
    /// Frames timed.
    pub frames: usize,
    /// Scenes to run.
    pub scenes: Vec<BenchScene>,
    /// Pipelines to run each scene with.
    pub shadings: Vec<FragmentShader>,
    /// Override the scenes' back-face culling (an experiment: the spec'd bench culls).
    pub cull: Option<CullMode>,
    /// Write GPU timestamps around each frame and report their median (`--gpu-time`). Off by
    /// default: on lavapipe they cost a measurable part of the light frames
    /// (docs/performance.md).
    pub gpu_time: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            width: 1920,
            height: 1080,
            warmup: 5,
            frames: 30,
            scenes: BenchScene::ALL.to_vec(),
            shadings: vec![FragmentShader::Phong, FragmentShader::Flat],
            cull: None,
            gpu_time: false,
        }
    }
}

/// Everything one `vkphong bench` run measured.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Device name.
    pub device: String,
    /// Driver name and version.
    pub driver: String,
    /// Target size.
    pub width: u32,
    /// Target size.
    pub height: u32,
    /// `LP_NUM_THREADS` if set (lavapipe's rasteriser threads).
    pub lp_num_threads: Option<String>,
    /// The clear-only floor.
    pub clear: Row,
    /// Each scene × pipeline.
    pub rows: Vec<Row>,
    /// Readback and PNG encoding, when measured.
    pub output: Option<OutputCosts>,
}

/// Runs every configured scene and pipeline, the clear floor, and (if `output`) readback and
/// PNG encoding.
pub fn run(
    renderer: &mut Renderer,
    options: &BenchOptions,
    output: bool,
    progress: &mut dyn FnMut(&str),
) -> Result<Report> {
    if options.frames == 0 {
        return Err(Error::InvalidInput(
            "--frames must be at least 1".to_string(),
        ));
    }
    renderer.set_gpu_time(options.gpu_time);
    let aspect = options.width as f32 / options.height as f32;
    let floor_scene = BenchScene::Fullscreen.build(aspect)?;
    let clear = measure(
        renderer,
        "clear",
        &floor_scene,
        FrameWork::Clear,
        options,
        &mut || progress("clear"),
    )?;
    let mut rows = Vec::new();
    for &kind in &options.scenes {
        let mut scene = kind.build(aspect)?;
        scene.cull = options.cull.unwrap_or(scene.cull);
        for &shading in &options.shadings {
            let label = format!("{} {shading:?}", kind.name()).to_lowercase();
            let row = measure(
                renderer,
                kind.name(),
                &scene,
                FrameWork::Draw(shading),
                options,
                &mut || progress(&label),
            )?;
            rows.push(row);
        }
    }
    let output = if output {
        progress("readback + png");
        Some(measure_output(renderer, options)?)
    } else {
        None
    };
    let info = renderer.device_info();
    Ok(Report {
        device: info.name.clone(),
        driver: info.driver.clone(),
        width: options.width,
        height: options.height,
        lp_num_threads: std::env::var("LP_NUM_THREADS").ok(),
        clear,
        rows,
        output,
    })
}

pub(super) fn scratch_dir(name: &str) -> Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("vkphong-bench-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    Ok(dir)
}
