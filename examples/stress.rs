//! One renderer, many renders that change mesh, size, shading and view between frames:
//! resident memory and live GPU allocations must stay flat.
//!
//! `cargo run --release --example stress [FRAMES]` (default 2,000; `VKPHONG_VALIDATION=1`
//! adds the validation layer). It prints the resident set size (from `/proc/self/statm`) and
//! the live gpu-allocator allocations after a warm-up pass over every kind of frame, every
//! 500 frames, and at the end, then exits with status 1 if allocations grew, any leaked at
//! teardown, or the validation layer reported an error. Nothing is asserted on wall time.
//! `tests/gpu/threads.rs` runs a short version in `cargo test`.

use std::process::ExitCode;
use std::time::Instant;

use glam::Vec3;
use vkphong::{mesh, ContextOptions, CullMode, DebugView, Renderer, Scene, ShadingModel};

const SIZES: [(u32, u32); 5] = [(64, 48), (320, 240), (200, 200), (640, 360), (17, 93)];
const VIEWS: [DebugView; 5] = [
    DebugView::Shaded,
    DebugView::Normal,
    DebugView::NDotL,
    DebugView::RDotV,
    DebugView::Depth,
];

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(error) => {
            eprintln!("stress: error: {error}");
            ExitCode::FAILURE
        }
    }
}

/// The meshes the run cycles through: the built-in shapes, and the teapot when the
/// repository's models are there.
fn meshes() -> vkphong::Result<Vec<mesh::Mesh>> {
    let mut meshes = vec![
        mesh::triangle(),
        mesh::triangles(),
        mesh::cube(),
        mesh::uv_sphere(48, 24)?,
    ];
    let teapot = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/teapot.obj");
    if teapot.exists() {
        let mut mesh = mesh::load_obj(&teapot)?;
        mesh::fit_to_unit(&mut mesh)?;
        meshes.push(mesh);
    }
    Ok(meshes)
}

/// Frame `i`'s scene and size. Mesh, shading, view, size and camera each change on their own
/// period, so consecutive frames differ in several ways at once.
fn frame(meshes: &[mesh::Mesh], i: usize) -> (Scene, u32, u32) {
    let mut scene = Scene::new(meshes[i % meshes.len()].clone());
    scene.cull = if i.is_multiple_of(2) {
        CullMode::Back
    } else {
        CullMode::None
    };
    scene.shading_model = ShadingModel::ALL[(i / 2) % ShadingModel::ALL.len()];
    scene.view = VIEWS[(i / 3) % VIEWS.len()];
    let angle = i as f32 * 0.37;
    scene.camera.eye = Vec3::new(3.0 * angle.sin(), 0.8, 3.0 * angle.cos());
    let (width, height) = SIZES[(i / 7) % SIZES.len()];
    (scene, width, height)
}

/// Resident set size in MiB: the second field of `/proc/self/statm`, in pages.
fn resident_mib() -> f64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: f64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|field| field.parse().ok())
        .unwrap_or(f64::NAN);
    #[cfg(unix)]
    // SAFETY: sysconf only reads a system constant.
    let page_size = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as f64;
    // Linux only, like /proc: elsewhere the size reads as not measured.
    #[cfg(not(unix))]
    let page_size = f64::NAN;
    pages * page_size / (1024.0 * 1024.0)
}

fn run() -> vkphong::Result<bool> {
    let frames: usize = match std::env::args().nth(1) {
        Some(arg) => arg.parse().map_err(|_| {
            vkphong::Error::InvalidInput(format!("FRAMES must be a whole number, got {arg:?}"))
        })?,
        None => 2_000,
    };
    // As the vkphong binary does: glibc keeps freed heap memory, so the resident size
    // measures what the program holds, not when glibc returns pages to the kernel.
    vkphong::tools::process::keep_freed_heap_memory();
    let meshes = meshes()?;
    let mut renderer = Renderer::new(&ContextOptions::from_env())?;
    // Every combination of mesh, cull, shading, view and size has been drawn (and every
    // pipeline compiled) after the least common multiple of their periods: 4 or 5 meshes, 2
    // culls, 2 × 4 shadings, 3 × 5 views and 7 × 5 sizes give 840.
    let warm_up = 840;
    let report = |renderer: &Renderer, label: &str, done: usize| {
        println!(
            "stress: {label:>8} {done:>6} frames: resident {:8.1} MiB, live allocations {}",
            resident_mib(),
            renderer.live_allocations()
        );
    };
    report(&renderer, "created", 0);
    let started = Instant::now();
    let (mut warm_resident, mut warm_live) = (0.0, 0);
    for i in 0..frames.max(warm_up) {
        let (scene, width, height) = frame(&meshes, i);
        renderer.render(&scene, width, height)?;
        let done = i + 1;
        if done == warm_up {
            report(&renderer, "warm", done);
            (warm_resident, warm_live) = (resident_mib(), renderer.live_allocations());
        } else if done.is_multiple_of(500) {
            report(&renderer, "", done);
        }
    }
    let done = frames.max(warm_up);
    report(&renderer, "end", done);
    let (end_resident, end_live) = (resident_mib(), renderer.live_allocations());
    println!(
        "stress: {done} frames in {:.1} s; after warm-up ({warm_up} frames) resident {:+.1} MiB, \
         live allocations {:+}",
        started.elapsed().as_secs_f64(),
        end_resident - warm_resident,
        end_live as i64 - warm_live as i64
    );
    let teardown = renderer.shutdown();
    println!(
        "stress: teardown: {} validation errors, {} leaked allocations",
        teardown.validation_errors, teardown.leaked_allocations
    );
    Ok(
        end_live == warm_live
            && teardown.validation_errors == 0
            && teardown.leaked_allocations == 0,
    )
}
