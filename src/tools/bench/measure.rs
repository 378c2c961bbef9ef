//! Timing steady-state frames, and the readback and PNG encoding that follow one.

use std::time::Instant;

use image::RgbaImage;
use serde::Serialize;

use super::{BenchOptions, BenchScene};
use crate::error::Result;
use crate::frame_time::{median, process_cpu_ms, FrameBreakdown};
use crate::names::Named;
use crate::output::{encode_png, PngCompression};
use crate::renderer::{FrameWork, Renderer};
use crate::scene::Scene;
use crate::shaders::FragmentShader;

/// One timed configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Scene name, or "clear".
    pub scene: String,
    /// "phong", "flat" or "clear".
    pub shading: String,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Triangles submitted to the pipeline in the last frame: fewer than `triangles` when
    /// cluster culling skipped some (the pipeline's back-face culling then discards more).
    pub drawn_triangles: usize,
    /// Frames timed.
    pub frames: usize,
    /// Median wall time of a frame (record, submit, wait), ms.
    pub wall_median_ms: f64,
    /// Fastest frame, ms.
    pub wall_min_ms: f64,
    /// Process CPU time (user + system, all threads) per frame, ms.
    pub cpu_ms_per_frame: f64,
    /// Median GPU time from timestamps, ms (absent without `--gpu-time`, or if the queue has
    /// no timestamps).
    pub gpu_median_ms: Option<f64>,
    /// The timed frames' means, step by step (record + submit, fence wait; the window's panel
    /// shows the same breakdown): absent for the OpenGL reference, whose driver does both
    /// inside its calls.
    pub breakdown: Option<FrameBreakdown>,
}

/// Times steady-state frames of `scene` with `work`; `progress` is called after each frame.
pub fn measure(
    renderer: &mut Renderer,
    name: &str,
    scene: &Scene,
    work: FrameWork,
    options: &BenchOptions,
    progress: &mut dyn FnMut(),
) -> Result<Row> {
    renderer.prepare(scene, options.width, options.height, work)?;
    for _ in 0..options.warmup {
        renderer.frame(scene, work)?;
    }
    let mut wall = Vec::with_capacity(options.frames);
    let mut steps = Vec::with_capacity(options.frames);
    let cpu_start = process_cpu_ms();
    for _ in 0..options.frames.max(1) {
        let start = Instant::now();
        let phases = renderer.frame(scene, work)?;
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        steps.push(phases);
        progress();
    }
    let cpu_ms = process_cpu_ms() - cpu_start;
    let triangles = renderer.triangles();
    let breakdown = FrameBreakdown::of(wall.iter().copied().zip(&steps), triangles);
    let mut gpu: Vec<f64> = steps.iter().filter_map(|phases| phases.gpu_ms).collect();
    Ok(Row {
        scene: name.to_string(),
        shading: match work {
            FrameWork::Clear => "clear".to_string(),
            FrameWork::Draw(shader) => shader.name().to_string(),
        },
        triangles: triangles.mesh,
        drawn_triangles: triangles.submitted,
        frames: wall.len(),
        wall_median_ms: median(&mut wall.clone()),
        wall_min_ms: wall.iter().copied().fold(f64::INFINITY, f64::min),
        cpu_ms_per_frame: cpu_ms / wall.len() as f64,
        gpu_median_ms: (!gpu.is_empty()).then(|| median(&mut gpu)),
        breakdown: Some(breakdown),
    })
}

/// Readback and PNG-encode costs at the benchmark size.
#[derive(Clone, Debug, Serialize)]
pub struct OutputCosts {
    /// Median of copy-to-buffer + wait + copy out of the mapped buffer, ms.
    pub readback_ms: f64,
    /// Median PNG encode time per compression setting, ms, with the file size in bytes.
    pub png_encode: Vec<(String, f64, usize)>,
    /// Median wall time of the frame that was read back (sphere-20k, Phong), for the ratio.
    pub frame_ms: f64,
}

/// Measures readback and PNG encoding of the sphere-20k Phong frame.
pub fn measure_output(renderer: &mut Renderer, options: &BenchOptions) -> Result<OutputCosts> {
    let scene = BenchScene::Sphere20k.build(options.width as f32 / options.height as f32)?;
    let work = FrameWork::Draw(FragmentShader::Phong);
    renderer.prepare(&scene, options.width, options.height, work)?;
    renderer.frame(&scene, work)?;
    let mut frames = Vec::new();
    let mut readbacks = Vec::new();
    let mut image = RgbaImage::new(1, 1);
    for _ in 0..options.frames.clamp(3, 15) {
        let start = Instant::now();
        renderer.frame(&scene, work)?;
        frames.push(start.elapsed().as_secs_f64() * 1e3);
        let start = Instant::now();
        image = renderer.read_back()?;
        readbacks.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let mut png_encode = Vec::new();
    for (name, compression, runs) in [
        ("fast", PngCompression::Fast, 9),
        ("default", PngCompression::Default, 3),
        ("best", PngCompression::Best, 3),
    ] {
        let mut times = Vec::new();
        let mut size = 0;
        for _ in 0..runs {
            let start = Instant::now();
            let bytes = encode_png(&image, compression)?;
            times.push(start.elapsed().as_secs_f64() * 1e3);
            size = bytes.len();
        }
        png_encode.push((name.to_string(), median(&mut times), size));
    }
    Ok(OutputCosts {
        readback_ms: median(&mut readbacks),
        png_encode,
        frame_ms: median(&mut frames),
    })
}
