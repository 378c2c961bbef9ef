//! Live shader reload through the library, as the window's `R` key and file watch use it: a
//! broken shader is an error naming `file:line` and changes nothing; a fixed one changes the
//! image.
//!
//! The shaders are copied to a scratch directory and edited there, so the checkout's own
//! `shaders/` is never touched.

use crate::common;

use std::path::{Path, PathBuf};

use common::with_renderer;
use glam::Vec3;
use image::RgbaImage;
use vkphong::shader_compiler;
use vkphong::shaders::{ShaderError, ShaderProgram};
use vkphong::{mesh, CullMode, Scene, ShadingModel};

fn scratch_shaders(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkphong-reload-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    crate::common::copy_shaders_into(&dir);
    dir
}

/// Replaces the one occurrence of `from` in `dir/file`; returns its 1-based line.
fn edit(dir: &Path, file: &str, from: &str, to: &str) -> u32 {
    let path = dir.join(file);
    let source = std::fs::read_to_string(&path).unwrap();
    assert_eq!(source.matches(from).count(), 1, "{from:?} in {file}");
    let line = source[..source.find(from).unwrap()].matches('\n').count() as u32 + 1;
    std::fs::write(&path, source.replace(from, to)).unwrap();
    line
}

fn scene() -> Scene {
    let mut scene = Scene::new(mesh::uv_sphere(24, 16).unwrap());
    scene.cull = CullMode::Back;
    scene.camera.eye = Vec3::new(0.0, 0.0, 4.0);
    scene
}

fn assert_compile_error_at(error: &ShaderError, file: &str, line: u32) {
    let message = error.to_string();
    let expected = format!("{file}:{line}: ");
    assert!(
        message.contains(&expected),
        "{expected:?} not in: {message}"
    );
    let first = &error.diagnostics()[0];
    assert!(first.file.ends_with(file), "{first:?}");
    assert_eq!(first.line, Some(line), "{first:?}");
}

/// Red and blue swapped wherever the scene is drawn (the background is the clear colour).
fn swapped(image: &RgbaImage, background: [u8; 3]) -> RgbaImage {
    let mut out = image.clone();
    for pixel in out.pixels_mut() {
        if pixel.0[..3] != background {
            pixel.0.swap(0, 2);
        }
    }
    out
}

#[test]
fn the_checked_in_shaders_compile_at_run_time_to_the_same_image() {
    let dir = scratch_shaders("same");
    let program = shader_compiler::compile_program(&dir).expect("the shipped shaders compile");
    with_renderer(|renderer| {
        for model in ShadingModel::ALL {
            let mut scene = scene();
            scene.shading_model = model;
            renderer.set_program(ShaderProgram::embedded()).unwrap();
            let built = renderer.render(&scene, 96, 72).unwrap();
            renderer.set_program(program.clone()).unwrap();
            let reloaded = renderer.render(&scene, 96, 72).unwrap();
            let difference = vkphong::check::compare::max_difference(&built, &reloaded);
            assert!(difference <= Some(1), "{model:?}: {difference:?}");
        }
    });
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_broken_shader_keeps_the_last_good_pipeline_and_a_fixed_one_changes_the_image() {
    let dir = scratch_shaders("edit");
    let scene = scene();
    let background = vkphong::check::oracle::to_unorm8(scene.background);
    with_renderer(|renderer| {
        let before = renderer.render(&scene, 96, 72).unwrap();
        common::assert_not_blank("before", &before, &scene);

        // A typo in phong.frag: the error names the file and the line, nothing changes.
        let line = edit(
            &dir,
            "phong.frag",
            "FragColor = vec4(color, 1.0);",
            "FragColor = vec4(colour, 1.0);",
        );
        let error = shader_compiler::compile_program(&dir).unwrap_err();
        eprintln!("{error}");
        assert_compile_error_at(&error, "phong.frag", line);
        assert!(error.to_string().contains("colour"), "{error}");
        let still = renderer.render(&scene, 96, 72).unwrap();
        assert_eq!(
            still.as_raw(),
            before.as_raw(),
            "the last good pipeline draws on"
        );

        // A typo in the included lighting.glsl is reported in lighting.glsl, not phong.frag.
        edit(
            &dir,
            "phong.frag",
            "FragColor = vec4(colour, 1.0);",
            "FragColor = vec4(color, 1.0);",
        );
        let line = edit(
            &dir,
            "lighting.glsl",
            "float NdotL = dot(N, L);",
            "float NdotL = dot(N, L)",
        );
        let error = shader_compiler::compile_program(&dir).unwrap_err();
        assert!(
            error.to_string().contains("lighting.glsl:"),
            "the include is named: {error}"
        );
        assert!(error.diagnostics()[0].line >= Some(line), "{error}");
        edit(
            &dir,
            "lighting.glsl",
            "float NdotL = dot(N, L)",
            "float NdotL = dot(N, L);",
        );

        // The fix: red and blue swapped. The new program renders exactly that.
        edit(
            &dir,
            "phong.frag",
            "FragColor = vec4(color, 1.0);",
            "FragColor = vec4(color.bgr, 1.0);",
        );
        let program = shader_compiler::compile_program(&dir).expect("the fixed shader compiles");
        renderer.set_program(program).unwrap();
        let after = renderer.render(&scene, 96, 72).unwrap();
        assert_ne!(after.as_raw(), before.as_raw(), "the image changed");
        assert_eq!(after.as_raw(), swapped(&before, background).as_raw());

        // Pipelines for other variants are built from the new program too.
        let mut gouraud = scene.clone();
        gouraud.shading_model = ShadingModel::Gouraud;
        let reloaded_gouraud = renderer.render(&gouraud, 96, 72).unwrap();
        renderer.set_program(ShaderProgram::embedded()).unwrap();
        let built_gouraud = renderer.render(&gouraud, 96, 72).unwrap();
        assert_eq!(
            reloaded_gouraud.as_raw(),
            swapped(&built_gouraud, background).as_raw()
        );
    });
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn words_that_are_not_spirv_are_refused_before_vulkan_sees_them() {
    let good = ShaderProgram::embedded();
    let error = ShaderProgram::new(good.vertex().to_vec(), vec![0xdead_beef; 8]).unwrap_err();
    assert!(
        error.to_string().contains("fragment shader is not SPIR-V"),
        "{error}"
    );
    assert!(ShaderProgram::new(Vec::new(), good.fragment().to_vec()).is_err());
}

#[test]
fn a_missing_file_or_compiler_is_an_error_not_a_panic() {
    let error = shader_compiler::compile_glsl(Path::new("/nonexistent/phong.frag")).unwrap_err();
    assert!(
        error.to_string().contains("/nonexistent/phong.frag"),
        "{error}"
    );
    let error = shader_compiler::compile_glsl(Path::new("shaders/lighting.glsl")).unwrap_err();
    assert!(matches!(error, ShaderError::UnknownStage { .. }), "{error}");
    let no_compiler = Path::new("/nonexistent/glslc");
    let shader = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/phong.frag");
    let error = shader_compiler::compile_glsl_with(no_compiler, &shader).unwrap_err();
    assert!(
        matches!(error, ShaderError::CompilerMissing { .. }),
        "{error}"
    );
    // The library names the compiler and why it did not start; what to install is the
    // binary's advice (src/bin/vkphong/messages.rs), not the library's.
    let message = error.to_string();
    assert!(message.contains("\"/nonexistent/glslc\""), "{message}");
    assert!(!message.contains("apt-get"), "{message}");
}
