//! The OpenGL reference of the benchmark: vkphong's bench scenes drawn by an OpenGL 3.3 core
//! program on llvmpipe (the same Mesa as lavapipe), timed the way `vkphong bench` times
//! Vulkan, so the two can be measured side by side in one session on one machine.
//!
//! ```text
//! cargo bench --bench opengl                 # 1920×1080, 30 timed frames per row
//! make bench                                 # vkphong bench first, then this: one session
//! VKPHONG_BENCH_FRAMES=3 VKPHONG_BENCH_SIZE=320x180 cargo bench --bench opengl   # smoke run
//! ```
//!
//! Environment: `VKPHONG_BENCH_FRAMES` (timed frames, default 30), `VKPHONG_BENCH_SIZE=WxH`
//! (default 1920x1080), `VKPHONG_BENCH_JSON=path` (also write the report as JSON: a
//! `vkphong::tools::bench::Report`, as under `"bench"` in `vkphong bench --json`), `VKPHONG_GL_ANY_RENDERER=1` (accept a GL renderer other than
//! llvmpipe; by default anything else is an error, since the point is the same Mesa),
//! `VKPHONG_BENCH_SCENES=fullscreen,sphere-20k` and `VKPHONG_BENCH_SHADING=phong` (measure
//! only these rows, like `vkphong bench --workload`/`--pipeline`; the oracle check covers all),
//! `VKPHONG_BENCH_MESH=model.obj` (comma-separated: rows for OBJ files, loaded and framed as
//! `vkphong bench --mesh` does; alone, without `VKPHONG_BENCH_SCENES`, only those rows; the
//! oracle check does not cover them).
//! `LP_NUM_THREADS` sets llvmpipe's rasteriser threads, as it does lavapipe's.
//!
//! **Same scene.** The meshes, camera, light and material are
//! `vkphong::tools::bench::BenchScene`'s own; the uniforms are `scene.ctm(aspect)`, `scene.model.matrix()`, `scene.normal_matrix()`
//! and `vkphong::uniforms::PhongUniforms::new(&scene)`. One interleaved VBO in `Vertex`'s
//! layout (position, normal: 24 bytes), a `u32` index buffer, `glDrawElements`; back faces
//! culled with counter-clockwise front faces (vkphong flips its viewport so that CCW is front,
//! as here); depth test LESS against a depth cleared to 1; a RGBA8 colour renderbuffer and a
//! 32-bit float depth renderbuffer (vkphong: `R8G8B8A8_UNORM`, `D32_SFLOAT`) in an FBO.
//! The CTM keeps Vulkan's 0..1 depth range: GL maps it to window depths 0.5..1 and would clip
//! at z = −w instead of z = 0, neither of which changes these scenes (nothing comes near the
//! near plane; the only depth test is against the clear).
//!
//! **Same equation.** [`PHONG_FRAG`](program::PHONG_FRAG) is `shaders/lighting.glsl` + `shaders/phong.frag` in GLSL
//! 330 for the course case (Phong shading, R·V, world space, every term): ambient, diffuse
//! where N·L > 0, specular where also R·V > 0. [`FLAT_FRAG`](program::FLAT_FRAG) is `shaders/flat.frag`, the
//! constant diffuse colour of the bench's "flat" pipeline. Both use [`VERTEX_SHADER`](program::VERTEX_SHADER), which
//! is `shaders/vertextransform.vert` without the Gouraud output.
//!
//! **Same image.** Before timing, each scene is drawn small (160×90; the finer spheres at
//! 640×360 and 1280×720, see [`check_size`]), read back (glReadPixels
//! returns rows bottom-up; they are flipped) and compared with `vkphong::check::oracle`'s CPU
//! reference at `Tolerance::STRICT`; the flat pipeline against the same reference with every
//! covered pixel set to the diffuse colour. A mismatch exits non-zero, so when this bench
//! prints numbers, it drew the picture vkphong draws.
//!
//! **Timed like `vkphong::tools::bench::measure`.** Per row: 5 warm-up frames (the first includes
//! llvmpipe's shader JIT), then N timed frames, each clear + draw + `glFinish`; wall median
//! and min, and the process CPU time per frame (`getrusage`: llvmpipe's threads included). A
//! clear-only row gives the floor. Then `glReadPixels` of the full RGBA8 frame (median, after a
//! sphere-20k Phong frame). The table is `vkphong::tools::bench::table`'s, so the two line up; GL has
//! no GPU-time column (`-`).
//!
//! Every GL call needs the context made current in [`Egl::new`] on this (the only) thread;
//! it stays current until [`Egl::destroy`], after every GL object has been deleted.
//!
//! Files: this one (options, timing, the oracle check, the report), `opengl/context.rs`
//! (EGL), `opengl/program.rs` (GLSL, uniforms, pipeline state), `opengl/resources.rs` (FBO,
//! buffers). They sit under `benches/opengl/`, and are named by `#[path]`, so that Cargo does
//! not take them for benches of their own.

#![deny(unsafe_op_in_unsafe_fn)]

#[path = "opengl/checks.rs"]
mod checks;
#[path = "opengl/context.rs"]
mod context;
#[path = "opengl/options.rs"]
mod options;
#[path = "opengl/program.rs"]
mod program;
#[path = "opengl/resources.rs"]
mod resources;

use std::time::Instant;

use anyhow::{ensure, Context as _, Result};
use glow::HasContext;

use vkphong::renderer::FrameWork;
use vkphong::shaders::FragmentShader;
use vkphong::tools::bench::{self, median, BenchScene, OutputCosts, Report, Row};
use vkphong::{Named, Scene};

use checks::check_images;
use context::{identify, Egl};
use options::Options;
use program::{set_pipeline_state, set_uniforms, Programs};
use resources::{check_gl_error, GpuMesh, Target};

/// Frames drawn and thrown away before each timed row, as in `BenchOptions::default()`.
const WARMUP_FRAMES: usize = 5;

/// One frame: clear colour and depth, draw (unless `work` is clear-only), wait for llvmpipe
/// to finish. The program, uniforms and VAO are bound beforehand.
fn frame(gl: &glow::Context, work: FrameWork, mesh: &GpuMesh) {
    // SAFETY: context current; the bound VAO's index buffer holds `index_count` u32 indices,
    // each below its vertex count.
    unsafe {
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        if let FrameWork::Draw(_) = work {
            gl.draw_elements(glow::TRIANGLES, mesh.index_count, glow::UNSIGNED_INT, 0);
        }
        gl.finish();
    }
}

/// Binds `program` (with the scene's uniforms) and `mesh` for `work`.
fn prepare(
    gl: &glow::Context,
    programs: &Programs,
    scene: &Scene,
    mesh: &GpuMesh,
    work: FrameWork,
    aspect: f32,
) {
    let shading = match work {
        FrameWork::Draw(shading) => shading,
        FrameWork::Clear => FragmentShader::Flat,
    };
    set_pipeline_state(gl, scene);
    set_uniforms(gl, programs.get(shading), scene, aspect);
    // SAFETY: context current; the VAO is live.
    unsafe { gl.bind_vertex_array(Some(mesh.vertex_array)) };
}

/// Times steady-state frames, as `vkphong::tools::bench::measure` does for Vulkan.
fn measure(
    gl: &glow::Context,
    name: &str,
    scene: &Scene,
    mesh: &GpuMesh,
    work: FrameWork,
    frames: usize,
) -> Result<Row> {
    for _ in 0..WARMUP_FRAMES {
        frame(gl, work, mesh);
    }
    let mut wall = Vec::with_capacity(frames);
    let cpu_start = bench::process_cpu_ms();
    for _ in 0..frames {
        let start = Instant::now();
        frame(gl, work, mesh);
        wall.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let cpu_ms = bench::process_cpu_ms() - cpu_start;
    check_gl_error(gl, name)?;
    let (shading, triangles) = match work {
        FrameWork::Clear => ("clear", 0),
        FrameWork::Draw(shading) => (shading.name(), scene.mesh.triangle_count()),
    };
    Ok(Row {
        scene: name.to_string(),
        shading: shading.to_string(),
        triangles,
        // glDrawElements of the whole mesh: GL culls back faces after shading the vertices.
        drawn_triangles: triangles,
        frames,
        wall_median_ms: median(&mut wall.clone()),
        wall_min_ms: wall.iter().copied().fold(f64::INFINITY, f64::min),
        cpu_ms_per_frame: cpu_ms / frames as f64,
        gpu_median_ms: None,
        // GL's driver records and waits inside glDrawElements and glFinish: no steps to split.
        breakdown: None,
    })
}

/// Median glReadPixels of the full frame (into client memory, rows left bottom-up) after a
/// sphere-20k Phong frame, with that frame's median wall time.
fn measure_read_back(
    gl: &glow::Context,
    programs: &Programs,
    target: &Target,
    frames: usize,
) -> Result<OutputCosts> {
    let aspect = target.width as f32 / target.height as f32;
    let scene = BenchScene::Sphere20k.build(aspect)?;
    let mesh = GpuMesh::upload(gl, &scene.mesh)?;
    let work = FrameWork::Draw(FragmentShader::Phong);
    prepare(gl, programs, &scene, &mesh, work, aspect);
    frame(gl, work, &mesh);
    let (mut frame_ms, mut read_back_ms) = (Vec::new(), Vec::new());
    // Allocated once: the timed part is the glReadPixels call, not the allocation.
    let mut pixels = vec![0u8; target.width as usize * target.height as usize * 4];
    for _ in 0..frames.clamp(3, 15) {
        let start = Instant::now();
        frame(gl, work, &mesh);
        frame_ms.push(start.elapsed().as_secs_f64() * 1e3);
        let start = Instant::now();
        target.read_pixels(gl, &mut pixels);
        std::hint::black_box(&pixels);
        read_back_ms.push(start.elapsed().as_secs_f64() * 1e3);
    }
    check_gl_error(gl, "glReadPixels")?;
    mesh.destroy(gl);
    Ok(OutputCosts {
        readback_ms: median(&mut read_back_ms),
        png_encode: Vec::new(),
        frame_ms: median(&mut frame_ms),
    })
}

/// The clear floor and every scene × program at the bench size, then the readback.
fn run(
    gl: &glow::Context,
    programs: &Programs,
    options: &Options,
    (device, driver): (String, String),
) -> Result<(Report, OutputCosts)> {
    // SAFETY: context current.
    let max_size = unsafe { gl.get_parameter_i32(glow::MAX_RENDERBUFFER_SIZE) };
    ensure!(
        options.width.max(options.height) <= max_size as u32,
        "{}×{} exceeds GL_MAX_RENDERBUFFER_SIZE {max_size}",
        options.width,
        options.height
    );
    let target = Target::new(gl, options.width, options.height)?;
    let aspect = options.width as f32 / options.height as f32;
    let clear = {
        // Any mesh and program: nothing is drawn.
        let scene = BenchScene::Fullscreen.build(aspect)?;
        let mesh = GpuMesh::upload(gl, &scene.mesh)?;
        progress("clear");
        prepare(gl, programs, &scene, &mesh, FrameWork::Clear, aspect);
        let row = measure(gl, "clear", &scene, &mesh, FrameWork::Clear, options.frames)?;
        mesh.destroy(gl);
        row
    };
    let mut rows = Vec::new();
    for &kind in &options.scenes {
        let scene = kind.build(aspect)?;
        rows.extend(measure_scene(
            gl,
            programs,
            kind.name(),
            &scene,
            aspect,
            options,
        )?);
    }
    for path in &options.meshes {
        let (name, scene) = bench::mesh_scene(path)?;
        rows.extend(measure_scene(gl, programs, &name, &scene, aspect, options)?);
    }
    progress("glReadPixels");
    let output = measure_read_back(gl, programs, &target, options.frames)?;
    progress("");
    target.destroy(gl);
    let report = Report {
        device,
        driver,
        width: options.width,
        height: options.height,
        lp_num_threads: std::env::var("LP_NUM_THREADS").ok(),
        clear,
        rows,
        output: None,
        // GL draws each mesh as loaded.
        orders: Vec::new(),
    };
    Ok((report, output))
}

/// Uploads `scene`'s mesh and measures it with the Phong and the flat program.
fn measure_scene(
    gl: &glow::Context,
    programs: &Programs,
    name: &str,
    scene: &Scene,
    aspect: f32,
    options: &Options,
) -> Result<Vec<Row>> {
    let frames = options.frames;
    let mesh = GpuMesh::upload(gl, &scene.mesh)?;
    let mut rows = Vec::new();
    for &shading in &options.shadings {
        let work = FrameWork::Draw(shading);
        progress(&format!("{name} {}", shading.name()));
        prepare(gl, programs, scene, &mesh, work, aspect);
        rows.push(measure(gl, name, scene, &mesh, work, frames)?);
    }
    mesh.destroy(gl);
    Ok(rows)
}

/// Shows what is being measured on a terminal (overwriting one line); quiet otherwise. An
/// empty label clears the line.
fn progress(label: &str) {
    if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        eprint!("\r{:<40}\r", "");
        if !label.is_empty() {
            eprint!("measuring {label}");
        }
    }
}

fn main() -> Result<()> {
    // `cargo bench` passes `--bench`; there are no other arguments, only the environment.
    let options = Options::from_env()?;
    // As vkphong's binary does, so that both run with the same malloc settings.
    vkphong::tools::process::keep_freed_heap_memory();
    let (egl, gl) = Egl::new()?;
    let device = identify(&gl, options.any_renderer)?;
    let programs = Programs::new(&gl)?;
    check_images(&gl, &programs)?;
    let (report, read_back) = run(&gl, &programs, &options, device)?;
    programs.destroy(&gl);
    check_gl_error(&gl, "teardown")?;
    drop(gl);
    egl.destroy()?;

    // The same table as `vkphong bench`; its readback lines name Vulkan's copy + map and the
    // PNG encodes, so glReadPixels gets a line of its own.
    println!("\n{}", bench::table(&report));
    println!(
        "glReadPixels {}×{} RGBA8: {:.2} ms; the frame it follows (sphere-20k phong): {:.2} ms",
        report.width, report.height, read_back.readback_ms, read_back.frame_ms
    );
    if let Some(path) = &options.json {
        let report = Report {
            output: Some(read_back),
            ..report
        };
        std::fs::write(path, serde_json::to_vec_pretty(&report)?)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("JSON report: {}", path.display());
    }
    Ok(())
}
