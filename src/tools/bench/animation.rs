//! `vkphong bench --animation K`: the same turntable rendered to PNG files serially and
//! overlapped, and whether both wrote the same files.

use std::time::Instant;

use serde::Serialize;

use super::{scratch_dir, BenchScene};
use crate::error::{Error, Result};
use crate::output::PngCompression;
use crate::renderer::Renderer;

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
    use crate::tools::animation::{numbered, render_overlapped, render_serial, turntable};
    if frames == 0 {
        return Err(Error::InvalidInput(
            "--animation must be at least 1".to_string(),
        ));
    }
    let dir = scratch_dir("animation")?;
    let scene = BenchScene::Sphere20k.build(width as f32 / height as f32)?;
    let mut renderer = Renderer::new(&crate::ContextOptions::from_env())?;
    let serial_paths: Vec<_> = (0..frames)
        .map(|i| numbered(&dir.path().join("serial.png"), i))
        .collect();
    let overlapped_paths: Vec<_> = (0..frames)
        .map(|i| numbered(&dir.path().join("overlapped.png"), i))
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
        &|| {},
    )?;
    let serial_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    render_overlapped(
        &mut renderer,
        turntable(&scene, frames),
        size,
        &overlapped_paths,
        PngCompression::Fast,
        &|| {},
    )?;
    let overlapped_s = start.elapsed().as_secs_f64();
    let report = renderer.shutdown();
    let identical = serial_paths.iter().zip(&overlapped_paths).all(|(a, b)| {
        std::fs::read(a)
            .ok()
            .is_some_and(|a| std::fs::read(b).ok() == Some(a))
    });
    if report.validation_errors > 0 {
        // The layer printed each one as it happened.
        return Err(Error::Internal(
            "the animation benchmark's renderer broke Vulkan's rules (validation errors above)",
        ));
    }
    Ok(AnimationRun {
        frames,
        serial_fps: frames as f64 / serial_s,
        overlapped_fps: frames as f64 / overlapped_s,
        identical,
    })
}
