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
//! no readback. For each, the wall time (median and min), the mean of each step (record +
//! submit, fence wait: [`crate::frame_time`], the code the window's panel shows its frame with),
//! the process CPU time per frame (`getrusage`, which includes the driver's threads) and, with
//! `--gpu-time`, the GPU time (timestamps) are taken.

//!
//! | module | what |
//! |---|---|
//! | `scenes` | [`BenchScene`]: the spheres and the full-screen quad |
//! | `measure` | [`measure()`](measure::measure) one configuration; readback and PNG costs |
//! | `cold_start` | whole `vkphong render` processes, cold and warm caches |
//! | `animation` | serial vs overlapped rendering to PNG files |
//! | `tables` | the report as text |

pub(crate) mod animation;
pub(crate) mod cold_start;
pub(crate) mod measure;
pub(crate) mod scenes;
pub(crate) mod tables;

use serde::Serialize;

pub use crate::frame_time::{median, process_cpu_ms};
pub use animation::{animation, AnimationRun};
pub use cold_start::{cold_start, ProcessRun};
pub use measure::{measure, measure_output, OutputCosts, Row};
pub use scenes::{mesh_scene, BenchScene};
pub use tables::{animation_table, cold_start_table, table};

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::mesh::clusters::{acmr, GpuOrder};
use crate::renderer::{FrameWork, Renderer};
use crate::scene::{ClusterCull, CullMode, Scene};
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
    /// OBJ files to run as rows of their own, after the scenes (`--mesh`).
    pub meshes: Vec<PathBuf>,
    /// Cluster culling for every row (`--cluster-cull`; the default, auto, culls the big
    /// meshes).
    pub cluster_cull: ClusterCull,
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
            meshes: Vec::new(),
            cluster_cull: ClusterCull::Auto,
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
    /// Each row's mesh in the order it was loaded and in the order it is drawn.
    pub orders: Vec<OrderRow>,
}

/// What reordering did to one mesh (`GpuOrder`).
#[derive(Clone, Debug, Serialize)]
pub struct OrderRow {
    /// Scene name.
    pub scene: String,
    /// Triangles.
    pub triangles: usize,
    /// Clusters.
    pub clusters: usize,
    /// Vertices shaded per triangle (16-entry FIFO cache) as loaded.
    pub acmr_loaded: f32,
    /// The same in drawing order.
    pub acmr_drawn: f32,
    /// How long the reordering took, ms (once, when the mesh is uploaded).
    pub reorder_ms: f64,
}

impl OrderRow {
    fn new(scene: &str, mesh: &crate::mesh::Mesh) -> Self {
        let (order, reorder_ms) = crate::renderer::timed(|| GpuOrder::new(mesh));
        Self {
            scene: scene.to_string(),
            triangles: mesh.triangle_count(),
            clusters: order.clusters.len(),
            acmr_loaded: acmr(mesh),
            acmr_drawn: acmr(&order.mesh),
            reorder_ms,
        }
    }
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
            "--timed-frames must be at least 1".to_string(),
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
    let mut scenes: Vec<(String, Scene)> = Vec::new();
    for &kind in &options.scenes {
        scenes.push((kind.name().to_string(), kind.build(aspect)?));
    }
    for path in &options.meshes {
        scenes.push(scenes::mesh_scene(path)?);
    }
    let mut rows = Vec::new();
    let mut orders = Vec::new();
    for (name, mut scene) in scenes {
        scene.cull = options.cull.unwrap_or(scene.cull);
        scene.cluster_cull = options.cluster_cull;
        orders.push(OrderRow::new(&name, &scene.mesh));
        for &shading in &options.shadings {
            let label = format!("{name} {shading:?}").to_lowercase();
            let row = measure(
                renderer,
                &name,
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
        orders,
    })
}

/// A temporary folder for one measurement's files, removed when it is dropped, early
/// returns included.
pub(super) fn scratch_dir(name: &str) -> Result<tempfile::TempDir> {
    tempfile::Builder::new()
        .prefix(&format!("vkphong-bench-{name}-"))
        .tempdir()
        .map_err(|source| Error::Io {
            path: std::env::temp_dir().display().to_string(),
            cause: source,
        })
}
