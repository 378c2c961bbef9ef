//! Shared test helpers: a validated renderer per test, oracle comparison, teardown checks.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use image::RgbaImage;
use vkphong::check::compare::{self, Comparison, Tolerance};
use vkphong::check::oracle;
use vkphong::{ContextOptions, Renderer, Scene};

/// The device the tests run on: lavapipe (`llvmpipe`), whose limits and JIT they assume,
/// unless `VKPHONG_DEVICE` names another on purpose. Device selection by itself prefers a
/// discrete GPU, so the tests pin it.
pub fn test_device() -> String {
    std::env::var("VKPHONG_DEVICE")
        .ok()
        .filter(|name| !name.is_empty())
        .unwrap_or_else(|| "llvmpipe".to_string())
}

/// The tests' own cache folder (under `target/`), never the user's `~/.cache/vkphong`.
pub fn test_cache_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("vkphong-cache")
}

/// Copies the files of the checkout's `shaders/` (the GLSL; not `shaders/spirv/`, the SPIR-V
/// the package ships) into `dir`, which must exist: a copy a test may edit.
pub fn copy_shaders_into(dir: &Path) {
    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for entry in std::fs::read_dir(shaders).unwrap() {
        let path = entry.unwrap().path();
        if path.is_file() {
            std::fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
        }
    }
}

/// The `vkphong` binary, on the test device, with the test cache folder. Every test runs the
/// binary through this (or [`vkphong_command_at`] for a copy of it): `environment.rs` checks.
pub fn vkphong_command() -> Command {
    vkphong_command_at(Path::new(env!("CARGO_BIN_EXE_vkphong")))
}

/// [`vkphong_command`] for a copy of the binary at `binary`.
pub fn vkphong_command_at(binary: &Path) -> Command {
    let mut command = Command::new(binary);
    command
        .env("VKPHONG_DEVICE", test_device())
        .env("VKPHONG_CACHE_DIR", test_cache_dir());
    command
}

/// Every file below `dirs`, recursively, leaving out build output (`target/`, `target-main/`)
/// and `.git` (a folder in a clone, a file naming the folder in a worktree).
pub fn files_under(dirs: impl IntoIterator<Item = PathBuf>) -> Vec<PathBuf> {
    let mut stack: Vec<PathBuf> = dirs.into_iter().collect();
    let mut files = Vec::new();
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap_or_default();
            if name == ".git" {
                continue;
            }
            if path.is_dir() {
                if name != "target" && name != "target-main" {
                    stack.push(path);
                }
            } else {
                files.push(path);
            }
        }
    }
    files
}

/// `--profile NAME` for a `cargo build` that must build what this test binary was built
/// with: the profile is the folder above the binary's (`target/<profile>/deps/<test>`), where
/// `debug` is the `dev` profile. (`cfg!(debug_assertions)` cannot tell: the release profile
/// keeps vkphong's debug assertions on.)
pub fn profile_args() -> [String; 2] {
    let exe = std::env::current_exe().expect("the test binary's path");
    let folder = (exe.parent().and_then(Path::parent))
        .and_then(Path::file_name)
        .and_then(|name| name.to_str())
        .expect("the test binary lives in target/<profile>/deps");
    let profile = if folder == "debug" { "dev" } else { folder };
    ["--profile".to_string(), profile.to_string()]
}

/// The example `name`, rebuilt first with this test binary's profile so a test never runs a
/// stale one (`cargo test --test NAME` does not build the examples). Examples live beside
/// `deps/`, in `target/<profile>/examples/`.
pub fn example_binary(name: &str) -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let status = Command::new(cargo)
        .args(["build", "--quiet", "--example", name])
        .args(profile_args())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .expect("run cargo build --example");
    assert!(status.success(), "building the example {name} failed");
    let exe = std::env::current_exe().expect("the test binary's path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>");
    profile_dir.join("examples").join(name)
}

#[derive(clap::Parser)]
struct SceneCli {
    #[command(flatten)]
    scene: vkphong::tools::cli::SceneArgs,
}

/// The scene the command-line options `args` describe, as the binary builds it.
pub fn scene_from_args(args: &[&str]) -> Scene {
    use clap::Parser;
    let cli = SceneCli::try_parse_from(std::iter::once("scene").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("scene options {args:?}: {e}"));
    cli.scene.build().expect("valid scene")
}

/// Validation is always on in tests, and any error fails the test. Tests keep no pipeline
/// cache file, so they leave nothing behind in the user's cache directory. The device is
/// [`test_device`].
pub fn options() -> ContextOptions {
    ContextOptions {
        validation: true,
        pipeline_cache_dir: None,
        device: Some(test_device()),
        ..ContextOptions::from_env()
    }
}

/// Creates a renderer with validation, runs `body`, shuts it down, and fails the test on any
/// validation error (during the test or at teardown, where leaks are reported) or on a
/// leaked allocation.
pub fn with_renderer<T>(body: impl FnOnce(&mut Renderer) -> T) -> T {
    let mut renderer = Renderer::new(&options()).expect("create renderer");
    let log = renderer.validation_log();
    let result = body(&mut renderer);
    let report = renderer.shutdown();
    // First: a forgotten destroy is named in the log, where a leak report at exit is not.
    assert_eq!(
        report.undestroyed_objects, 0,
        "device objects dropped without destroy (the log names them)"
    );
    assert_eq!(
        report.validation_errors,
        0,
        "validation errors: {:#?}",
        log.messages()
    );
    assert_eq!(report.leaked_allocations, 0, "leaked allocations");
    result
}

/// Renders `scene` on the GPU and compares it with the CPU oracle at the strict tolerance.
/// Returns the comparison; panics (after writing actual/expected/diff PNGs under target/)
/// if it fails.
pub fn assert_matches_oracle(
    name: &str,
    renderer: &mut Renderer,
    scene: &Scene,
    width: u32,
    height: u32,
) -> Comparison {
    let actual = renderer.render(scene, width, height).expect("render");
    assert_image_matches_oracle(name, &actual, scene)
}

/// Compares an image with the oracle's rendering of `scene`.
pub fn assert_image_matches_oracle(name: &str, actual: &RgbaImage, scene: &Scene) -> Comparison {
    let reference = oracle::render_reference(scene, actual.width(), actual.height());
    assert_not_blank(name, &reference.image, scene);
    if std::env::var_os("VKPHONG_SAVE_IMAGES").is_some() {
        save_for_viewing(name, actual);
    }
    match compare::check(name, actual, &reference, Tolerance::STRICT) {
        Ok(comparison) => {
            eprintln!("{name}: {comparison}");
            comparison
        }
        Err(message) => panic!("{name}: {message}"),
    }
}

/// A test that passes on a black (or background-only) image is a bug: make sure the oracle
/// image has pixels that are not the background.
pub fn assert_not_blank(name: &str, image: &RgbaImage, scene: &Scene) {
    let background = oracle::to_unorm8(scene.background);
    let lit = image
        .pixels()
        .filter(|p| p.0[..3] != background && p.0[..3] != [0, 0, 0])
        .count();
    let pixels = (image.width() * image.height()) as usize;
    // At least 0.5% of the pixels (or one, for images smaller than 200 pixels).
    assert!(
        lit * 200 >= pixels && lit >= 1,
        "{name}: only {lit} pixels differ from the background — the test scene shows nothing"
    );
}

/// With `VKPHONG_SAVE_IMAGES=1`, every compared GPU image is also written to
/// `target/image-tests/{name}-gpu.png`, to look at.
fn save_for_viewing(name: &str, image: &RgbaImage) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/image-tests");
    let saved = std::fs::create_dir_all(&dir)
        .map_err(|e| e.to_string())
        .and_then(|()| {
            (image.save(dir.join(format!("{name}-gpu.png")))).map_err(|e| e.to_string())
        });
    if let Err(error) = saved {
        eprintln!("{name}: could not save the image: {error}");
    }
}
