//! Before timing anything: each scene drawn by the GL programs must match the CPU oracle.

use anyhow::{ensure, Result};

use vkphong::check::compare::{compare, Tolerance};
use vkphong::check::oracle::{self, BACKGROUND};
use vkphong::renderer::FrameWork;
use vkphong::shaders::FragmentShader;
use vkphong::tools::bench::BenchScene;
use vkphong::{Named, Scene};

use super::program::Programs;
use super::resources::{check_gl_error, GpuMesh, Target};
use super::{frame, prepare};

/// The size at which a scene's image is checked against the oracle. Where triangles are
/// smaller than a pixel, the oracle marks the pixels where unconnected triangles meet as Edge
/// (exempt), and `Tolerance::STRICT` fails an image that is more than 20% Edge: at 160×90,
/// sphere-200k is 33% Edge and sphere-2m 47%; at these sizes 3% and 5% (the 2M-triangle
/// reference takes the oracle about 2.5 s).
fn check_size(kind: BenchScene) -> (u32, u32) {
    match kind {
        BenchScene::Fullscreen | BenchScene::Sphere20k => (160, 90),
        BenchScene::Sphere200k => (640, 360),
        BenchScene::Sphere2m => (1280, 720),
    }
}

/// Draws each scene at its [`check_size`] with both programs and compares it with the oracle;
/// returns an error naming every mismatch.
pub fn check_images(gl: &glow::Context, programs: &Programs) -> Result<()> {
    let mut failures = Vec::new();
    for kind in BenchScene::ALL {
        let (width, height) = check_size(kind);
        let aspect = width as f32 / height as f32;
        let target = Target::new(gl, width, height)?;
        let scene = kind.build(aspect)?;
        let mesh = GpuMesh::upload(gl, &scene.mesh)?;
        let phong_reference = oracle::render_reference(&scene, width, height);
        let flat_reference = constant_colour(&phong_reference, &scene);
        for (shading, reference) in [
            (FragmentShader::Phong, &phong_reference),
            (FragmentShader::Flat, &flat_reference),
        ] {
            let work = FrameWork::Draw(shading);
            prepare(gl, programs, &scene, &mesh, work, aspect);
            frame(gl, work, &mesh);
            let comparison = compare(&target.read_back(gl), reference, Tolerance::STRICT);
            let passed = comparison.passed(Tolerance::STRICT);
            let label = format!("{} {}", kind.name(), shading.name());
            let verdict = if passed { "ok  " } else { "FAIL" };
            println!("oracle check {label:<18} {verdict}: {comparison}");
            if !passed {
                failures.push(label);
            }
        }
        check_gl_error(gl, kind.name())?;
        mesh.destroy(gl);
        target.destroy(gl);
    }
    ensure!(
        failures.is_empty(),
        "the GL image differs from the oracle's: {}",
        failures.join(", ")
    );
    Ok(())
}

/// The oracle's reference with every covered pixel set to the diffuse colour: what the flat
/// pipeline must draw (same coverage, same edge pixels).
fn constant_colour(reference: &oracle::Reference, scene: &Scene) -> oracle::Reference {
    let [r, g, b] = oracle::to_unorm8(scene.material.diffuse);
    let mut flat = reference.clone();
    for (pixel, &triangle) in flat.image.pixels_mut().zip(&reference.triangle_ids) {
        if triangle != BACKGROUND {
            pixel.0 = [r, g, b, 255];
        }
    }
    flat
}
