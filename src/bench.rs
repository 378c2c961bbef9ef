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
//! (`getrusage`, which includes the driver's threads) and the GPU time (timestamps) are taken.

use std::time::Instant;

use clap::ValueEnum;
use glam::Vec3;
use image::RgbaImage;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::mesh::{self, Mesh, Vertex};
use crate::output::{encode_png, PngCompression};
use crate::renderer::{FrameWork, Renderer};
use crate::scene::{CullMode, Scene};
use crate::shaders::Shading;

/// How much freed memory glibc's `malloc` may keep at the top of a heap before it hands it
/// back to the kernel: 64 MiB instead of the default 128 KiB (which glibc raises only after
/// large `mmap`ed blocks are freed).
pub const MALLOC_TRIM_THRESHOLD: i32 = 64 << 20;

/// From what size glibc's `malloc` maps a block of its own instead of taking it from a heap:
/// 32 MiB, the largest it accepts. Setting the trim threshold switches off glibc's dynamic
/// adjustment of this one, which would otherwise have raised it after the first large free;
/// left at the default, every 8 MB frame image would be a fresh, page-faulting `mmap`.
pub const MALLOC_MMAP_THRESHOLD: i32 = 32 << 20;

/// Lets freed heap memory stay with the process ([`MALLOC_TRIM_THRESHOLD`],
/// [`MALLOC_MMAP_THRESHOLD`]). Process-wide, so the binary and the benchmarks call it at
/// start-up; the library never does on its own.
///
/// Why: lavapipe replays command buffers on its own queue thread, and llvmpipe allocates the
/// binned scene (and the draw module's vertex buffers) there, frees them when the frame is
/// done, and allocates them again for the next. With the default threshold glibc trimmed that
/// thread's heap after every frame, and the next frame page-faulted the memory back in:
/// ~2,400 page faults per sphere-200k frame (`perf stat -e page-faults`: 263,068 over 100
/// frames, 22,253 with this), on the single thread that does vertex shading and binning.
/// Median over three alternating runs: sphere-200k Phong 0.76×, flat 0.89×, sphere-2m 0.84× /
/// 0.86× the frame time. The OpenGL reference, whose draws run on the main thread, did not
/// have the faults and did not change.
pub fn keep_freed_heap_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes malloc parameters; it is safe to call at any time.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, MALLOC_MMAP_THRESHOLD);
        libc::mallopt(libc::M_TRIM_THRESHOLD, MALLOC_TRIM_THRESHOLD);
    }
}

/// The benchmark scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchScene {
    /// UV sphere, S = R = 100: 20,000 triangles.
    #[value(name = "sphere-20k")]
    Sphere20k,
    /// UV sphere, S = R = 316: 199,712 triangles.
    #[value(name = "sphere-200k")]
    Sphere200k,
    /// UV sphere, S = R = 1000: 2,000,000 triangles.
    #[value(name = "sphere-2m")]
    Sphere2m,
    /// Two triangles covering the whole target.
    Fullscreen,
}

impl BenchScene {
    /// Every scene, in table order.
    pub const ALL: [BenchScene; 4] = [
        BenchScene::Fullscreen,
        BenchScene::Sphere20k,
        BenchScene::Sphere200k,
        BenchScene::Sphere2m,
    ];

    /// The name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            BenchScene::Sphere20k => "sphere-20k",
            BenchScene::Sphere200k => "sphere-200k",
            BenchScene::Sphere2m => "sphere-2m",
            BenchScene::Fullscreen => "fullscreen",
        }
    }

    /// Builds the scene for a target of `aspect` = width / height.
    pub fn build(self, aspect: f32) -> Result<Scene> {
        let segments = match self {
            BenchScene::Sphere20k => 100,
            BenchScene::Sphere200k => 316,
            BenchScene::Sphere2m => 1000,
            BenchScene::Fullscreen => return Ok(fullscreen_scene(aspect)),
        };
        let mut scene = Scene::new(mesh::uv_sphere(segments, segments)?);
        scene.cull = CullMode::Back;
        Ok(scene)
    }
}

/// A quad in the z = 0 plane that covers the bench camera's whole view (with a 1% margin),
/// facing the camera: every pixel runs the fragment shader once.
fn fullscreen_scene(aspect: f32) -> Scene {
    let camera = crate::scene::Camera::default();
    let half_height = camera.eye.z * (camera.fov_y_degrees.to_radians() / 2.0).tan() * 1.01;
    let half_width = half_height * aspect;
    let corner = |x: f32, y: f32| Vertex {
        position: [x * half_width, y * half_height, 0.0],
        normal: Vec3::Z.to_array(),
    };
    let mesh = Mesh {
        vertices: vec![
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        ],
        indices: vec![0, 1, 2, 0, 2, 3],
    };
    let mut scene = Scene::new(mesh);
    scene.cull = CullMode::Back;
    scene
}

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
    pub shadings: Vec<Shading>,
    /// Override the scenes' back-face culling (an experiment: the spec'd bench culls).
    pub cull: Option<CullMode>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            width: 1920,
            height: 1080,
            warmup: 5,
            frames: 30,
            scenes: BenchScene::ALL.to_vec(),
            shadings: vec![Shading::Phong, Shading::Flat],
            cull: None,
        }
    }
}

/// One timed configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Scene name, or "clear".
    pub scene: String,
    /// "phong", "flat" or "clear".
    pub shading: String,
    /// Triangles drawn (before culling).
    pub triangles: usize,
    /// Frames timed.
    pub frames: usize,
    /// Median wall time of a frame (record, submit, wait), ms.
    pub wall_median_ms: f64,
    /// Fastest frame, ms.
    pub wall_min_ms: f64,
    /// Process CPU time (user + system, all threads) per frame, ms.
    pub cpu_ms_per_frame: f64,
    /// Median GPU time from timestamps, ms (absent if the queue has no timestamps).
    pub gpu_median_ms: Option<f64>,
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
    let mut gpu = Vec::with_capacity(options.frames);
    let cpu_start = process_cpu_ms();
    for _ in 0..options.frames.max(1) {
        let start = Instant::now();
        let gpu_ms = renderer.frame(scene, work)?;
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        gpu.extend(gpu_ms);
        progress();
    }
    let cpu_ms = process_cpu_ms() - cpu_start;
    Ok(Row {
        scene: name.to_string(),
        shading: match work {
            FrameWork::Clear => "clear".to_string(),
            FrameWork::Draw(Shading::Phong) => "phong".to_string(),
            FrameWork::Draw(Shading::Flat) => "flat".to_string(),
        },
        triangles: if work == FrameWork::Clear {
            0
        } else {
            scene.mesh.triangle_count()
        },
        frames: wall.len(),
        wall_median_ms: median(&mut wall.clone()),
        wall_min_ms: wall.iter().copied().fold(f64::INFINITY, f64::min),
        cpu_ms_per_frame: cpu_ms / wall.len() as f64,
        gpu_median_ms: (!gpu.is_empty()).then(|| median(&mut gpu)),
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
    let work = FrameWork::Draw(Shading::Phong);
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

/// The report as a readable table.
pub fn table(report: &Report) -> String {
    let mut out = format!(
        "vkphong bench: {} ({}), {}×{}\n\n",
        report.device, report.driver, report.width, report.height
    );
    out += &format!(
        "{:<12} {:<6} {:>10} {:>10} {:>9} {:>10} {:>10} {:>8}\n",
        "scene", "pipe", "triangles", "median ms", "min ms", "CPU ms/fr", "GPU ms", "÷ clear"
    );
    let floor = report.clear.wall_median_ms;
    for row in std::iter::once(&report.clear).chain(&report.rows) {
        out += &format!(
            "{:<12} {:<6} {:>10} {:>10.2} {:>9.2} {:>10.2} {:>10} {:>8.1}\n",
            row.scene,
            row.shading,
            row.triangles,
            row.wall_median_ms,
            row.wall_min_ms,
            row.cpu_ms_per_frame,
            row.gpu_median_ms
                .map_or("-".to_string(), |g| format!("{g:.2}")),
            row.wall_median_ms / floor,
        );
    }
    let ratios: Vec<String> = report
        .rows
        .iter()
        .filter(|r| r.shading == "phong")
        .filter_map(|phong| {
            let flat = report
                .rows
                .iter()
                .find(|r| r.scene == phong.scene && r.shading == "flat")?;
            Some(format!(
                "{}: phong/flat {:.2}×, flat/clear {:.2}×",
                phong.scene,
                phong.wall_median_ms / flat.wall_median_ms,
                flat.wall_median_ms / floor
            ))
        })
        .collect();
    if !ratios.is_empty() {
        out += &format!("\n{}\n", ratios.join("\n"));
    }
    if let Some(output) = &report.output {
        out += &format!(
            "\nreadback (copy + map): {:.2} ms; the frame it follows: {:.2} ms\n",
            output.readback_ms, output.frame_ms
        );
        for (name, ms, bytes) in &output.png_encode {
            out += &format!(
                "png encode {name:<7}: {ms:>7.2} ms  ({:.2}× the frame, {} KiB)\n",
                ms / output.frame_ms,
                bytes / 1024
            );
        }
    }
    out
}

/// One `vkphong render` process timed from outside.
#[derive(Clone, Debug, Serialize)]
pub struct ProcessRun {
    /// "cold" (empty Mesa shader cache and pipeline cache) or "warm" (second run).
    pub label: String,
    /// Spawn → exit, ms.
    pub process_wall_ms: f64,
    /// The breakdown the process printed with `--timings json`.
    pub timings: serde_json::Value,
}

/// Runs `exe render --scene sphere` at `width × height` twice with fresh, then warm, caches:
/// Mesa's shader cache (`MESA_SHADER_CACHE_DIR`) and vkphong's pipeline cache
/// (`VKPHONG_CACHE_DIR`), both in a temporary directory.
pub fn cold_start(exe: &std::path::Path, width: u32, height: u32) -> Result<Vec<ProcessRun>> {
    let dir = scratch_dir("cold")?;
    let mut runs = Vec::new();
    for label in ["cold", "warm", "warm"] {
        let start = Instant::now();
        let output = std::process::Command::new(exe)
            .args(["render", "--scene", "sphere", "--timings", "json"])
            .args([
                "--width",
                &width.to_string(),
                "--height",
                &height.to_string(),
            ])
            .arg("--out")
            .arg(dir.join("cold.png"))
            .env("MESA_SHADER_CACHE_DIR", dir.join("mesa"))
            .env("VKPHONG_CACHE_DIR", dir.join("vkphong"))
            .env_remove("VKPHONG_VALIDATION")
            .env_remove("VKPHONG_SYNC_VALIDATION")
            .output()
            .map_err(|source| Error::Io {
                path: exe.display().to_string(),
                source,
            })?;
        let process_wall_ms = start.elapsed().as_secs_f64() * 1e3;
        if !output.status.success() {
            return Err(Error::InvalidInput(format!(
                "cold-start run failed: {}",
                String::from_utf8_lossy(&output.stderr)
            )));
        }
        let timings = serde_json::from_slice(&output.stdout).unwrap_or(serde_json::Value::Null);
        runs.push(ProcessRun {
            label: label.to_string(),
            process_wall_ms,
            timings,
        });
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(runs)
}

/// The cold-start runs as a table.
pub fn cold_start_table(runs: &[ProcessRun]) -> String {
    let mut out = String::from(
        "
vkphong render --scene sphere, as a new process (ms):
",
    );
    let keys = [
        "instance_ms",
        "device_ms",
        "renderer_setup_ms",
        "prepare_ms",
        "first_frame_ms",
        "readback_ms",
        "encode_ms",
        "teardown_ms",
        "total_ms",
    ];
    out += &format!("{:<6} {:>9}", "run", "process");
    for key in keys {
        out += &format!(" {:>10}", key.trim_end_matches("_ms"));
    }
    out += "
";
    for run in runs {
        out += &format!("{:<6} {:>9.1}", run.label, run.process_wall_ms);
        for key in keys {
            let value = run.timings.get(key).and_then(|v| v.as_f64());
            out += &format!(
                " {:>10}",
                value.map_or("-".to_string(), |v| format!("{v:.1}"))
            );
        }
        out += "
";
    }
    out
}

/// Serial vs overlapped rendering of an animation to PNG files.
#[derive(Clone, Debug, Serialize)]
pub struct AnimationRun {
    /// Frames rendered.
    pub frames: usize,
    /// Frames per second, strictly serial loop.
    pub serial_fps: f64,
    /// Frames per second, overlapped (two frame slots + an encoder thread).
    pub overlapped_fps: f64,
    /// Whether both runs wrote byte-identical images (they must).
    pub identical: bool,
}

/// Renders a `frames`-frame turntable of the sphere-20k scene to PNG files twice, serial and
/// overlapped, and compares the throughput.
pub fn animation(frames: usize, width: u32, height: u32) -> Result<AnimationRun> {
    use crate::animation::{numbered, render_overlapped, render_serial, turntable};
    if frames == 0 {
        return Err(Error::InvalidInput(
            "--animation must be at least 1".to_string(),
        ));
    }
    let dir = scratch_dir("animation")?;
    let scene = BenchScene::Sphere20k.build(width as f32 / height as f32)?;
    let mut renderer = Renderer::new(&crate::ContextOptions::from_env())?;
    let serial_paths: Vec<_> = (0..frames)
        .map(|i| numbered(&dir.join("serial.png"), i))
        .collect();
    let overlapped_paths: Vec<_> = (0..frames)
        .map(|i| numbered(&dir.join("overlapped.png"), i))
        .collect();
    // One untimed frame: the shader JIT is not part of either loop.
    renderer.render(&scene, width, height)?;
    let size = (width, height);
    let start = Instant::now();
    render_serial(
        &mut renderer,
        turntable(&scene, frames),
        size,
        &serial_paths,
        PngCompression::Fast,
    )?;
    let serial_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    render_overlapped(
        &mut renderer,
        turntable(&scene, frames),
        size,
        &overlapped_paths,
        PngCompression::Fast,
    )?;
    let overlapped_s = start.elapsed().as_secs_f64();
    let report = renderer.shutdown();
    let identical = serial_paths.iter().zip(&overlapped_paths).all(|(a, b)| {
        std::fs::read(a)
            .ok()
            .is_some_and(|a| std::fs::read(b).ok() == Some(a))
    });
    let _ = std::fs::remove_dir_all(&dir);
    if report.validation_errors > 0 {
        return Err(Error::InvalidInput(format!(
            "{} validation errors",
            report.validation_errors
        )));
    }
    Ok(AnimationRun {
        frames,
        serial_fps: frames as f64 / serial_s,
        overlapped_fps: frames as f64 / overlapped_s,
        identical,
    })
}

/// The animation comparison as text.
pub fn animation_table(run: &AnimationRun) -> String {
    format!(
        "\nanimation, {} frames to PNG (sphere-20k, fast PNG): serial {:.1} frames/s, overlapped {:.1} frames/s ({:.2}×); identical files: {}\n",
        run.frames,
        run.serial_fps,
        run.overlapped_fps,
        run.overlapped_fps / run.serial_fps,
        run.identical
    )
}

fn scratch_dir(name: &str) -> Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("vkphong-bench-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    Ok(dir)
}

/// The median of `values` (sorted in place); NaN when there are none.
pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    if values.len() % 2 == 1 {
        values[mid]
    } else {
        (values[mid - 1] + values[mid]) / 2.0
    }
}

/// User + system CPU time of the whole process (every thread, the driver's too), ms.
pub fn process_cpu_ms() -> f64 {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: getrusage writes a rusage into the pointer we pass; RUSAGE_SELF is valid.
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, usage.as_mut_ptr()) } == 0;
    if !ok {
        return f64::NAN;
    }
    // SAFETY: getrusage succeeded, so the struct is initialised.
    let usage = unsafe { usage.assume_init() };
    let ms = |t: libc::timeval| t.tv_sec as f64 * 1e3 + t.tv_usec as f64 / 1e3;
    ms(usage.ru_utime) + ms(usage.ru_stime)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_spheres_have_the_specified_sizes() {
        for (kind, segments) in [
            (BenchScene::Sphere20k, 100usize),
            (BenchScene::Sphere200k, 316),
        ] {
            let scene = kind.build(16.0 / 9.0).unwrap();
            assert_eq!(scene.mesh.triangle_count(), 2 * segments * segments);
            assert_eq!(scene.mesh.vertices.len(), (segments + 1) * (segments + 1));
            assert_eq!(scene.cull, CullMode::Back);
            assert_eq!(scene.camera.eye, Vec3::new(0.0, 0.0, 3.0));
            assert_eq!(scene.light.position, Vec3::new(2.0, 2.0, 2.0));
            assert_eq!(scene.material.shininess, 32.0);
        }
    }

    #[test]
    fn fullscreen_quad_covers_every_pixel() {
        let aspect = 16.0 / 9.0;
        let scene = BenchScene::Fullscreen.build(aspect).unwrap();
        let reference = crate::check::oracle::render_reference(&scene, 64, 36);
        assert!(reference
            .triangle_ids
            .iter()
            .all(|&id| id != crate::check::oracle::BACKGROUND));
    }

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
