//! `examples/triangle.rs` — the one-file program a student reads first — runs, draws what the
//! renderer and the oracle draw, and makes the validation layer say nothing.

mod common;

use std::path::PathBuf;
use std::process::Command;

use glam::Vec3;
use vkphong::{mesh, Scene};

/// The example binary, rebuilt first so the test never runs a stale one. `cargo test` builds
/// examples too, but `cargo test --test example` does not.
fn example_binary() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let mut build = Command::new(cargo);
    build
        .args(["build", "--quiet", "--example", "triangle"])
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    if !cfg!(debug_assertions) {
        build.arg("--release");
    }
    let status = build.status().expect("run cargo build --example triangle");
    assert!(status.success(), "building the example failed");
    // This test runs as target/<profile>/deps/example-<hash>; examples live beside deps.
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().unwrap().parent().unwrap();
    profile_dir.join("examples").join("triangle")
}

#[test]
fn the_triangle_example_writes_what_the_oracle_draws() {
    let dir = std::env::temp_dir().join(format!("vkphong-example-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("triangle.png");
    let output = Command::new(example_binary())
        .arg(&out)
        .output()
        .expect("run the example");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    // Without a debug messenger the layer prints to standard output.
    assert!(stdout.contains("validation layer: on"), "{stdout}");
    assert!(!stdout.contains("Validation Error"), "{stdout}");

    let image = image::open(&out).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (320, 240));
    // The example's scene, built the same way.
    let mut scene = Scene::new(mesh::triangle());
    scene.light.position = Vec3::new(0.5, 1.0, 2.0);
    common::assert_image_matches_oracle("example-triangle", &image, &scene);
    std::fs::remove_dir_all(dir).unwrap();
}
