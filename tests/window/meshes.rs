//! Meshes loaded while the window runs: a dropped OBJ file (the test mode's `drop:PATH`
//! delivers it as winit's `DroppedFile` would) and one typed into the panel's mesh field
//! replace the scene's mesh, fitted as `--mesh` fits it, and join `N`'s cycle; a file that
//! does not load leaves the last good mesh drawing, with its error in the terminal, the
//! title and the panel.

use std::path::{Path, PathBuf};

use crate::area::{HEIGHT, PANEL, WIDTH};
use crate::harness::*;

/// A model of the repository's own, far from [-1, 1] until fitted.
fn teapot() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/teapot.obj")
}

/// `vkphong render --mesh PATH` (or the default sphere) at the scene's area beside the panel.
fn rendered(dir: &Path, mesh: Option<&Path>) -> image::RgbaImage {
    let out = dir.join(format!("render-{}.png", mesh.is_some()));
    let mut command = vkphong();
    command.arg("render");
    if let Some(mesh) = mesh {
        command.arg("--mesh").arg(mesh);
    }
    let (width, height) = ((WIDTH - PANEL).to_string(), HEIGHT.to_string());
    let output = command
        .args(["--width", &width, "--height", &height, "--out"])
        .arg(&out)
        .output()
        .expect("vkphong render runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    load(&out)
}

fn window_args<'a>(size: &'a [String; 2], dir: &'a Path, keys: &'a str) -> Vec<&'a str> {
    vec![
        "--width",
        &size[0],
        "--height",
        &size[1],
        "--no-light-marker",
        "--frames",
        "3",
        "--keys",
        keys,
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]
}

/// Catches: a drop that is ignored, a mesh not fitted (the teapot is 3 units tall), a broken
/// file that takes the last good mesh with it or stops the window, a loaded file that `N`
/// never comes back to.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_dropped_obj_replaces_the_mesh_and_a_broken_one_keeps_it() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("meshes-drop");
    let broken = dir.join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let teapot = teapot();
    // Dropped, saved; the broken file dropped, saved; N five times: the four built-in scenes,
    // then the teapot again.
    let keys = format!(
        "drop:{},p,drop:{},p,n,n,n,n,n,p",
        teapot.display(),
        broken.display()
    );
    let size = [WIDTH.to_string(), HEIGHT.to_string()];
    let output = window(&window_args(&size, &dir, &keys));
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 3.0);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let said = format!(
        "vkphong: warning: mesh not loaded: {}:3: ",
        broken.display()
    );
    assert!(
        stderr.contains(&said),
        "the broken file's error, with its line: {stderr}"
    );
    let expected = rendered(&dir, Some(&teapot));
    assert!(
        max_difference(&expected, &rendered(&dir, None)) > TOLERANCE,
        "the teapot is not the sphere"
    );
    for shot in ["vkphong-001.png", "vkphong-002.png", "vkphong-003.png"] {
        assert_matches(&dir.join(shot), &expected);
    }
}

/// Catches: a mesh field whose Load does nothing (the way to load a mesh where the window
/// system delivers no drops: Wayland), and a broken file's error missing from the panel.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_panels_mesh_field_loads_a_mesh_and_shows_an_error() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("meshes-field");
    let teapot = teapot();
    let keys = format!("ui:mesh.path,type:{},ui:mesh.load,x,x,p", teapot.display());
    let size = [WIDTH.to_string(), HEIGHT.to_string()];
    assert_clean(&window(&window_args(&size, &dir, &keys)));
    assert_matches(&dir.join("vkphong-001.png"), &rendered(&dir, Some(&teapot)));
    // The error in the panel: the whole window after a broken load differs from the one
    // before it in the panel's column only.
    let shot = |name: &str, keys: &str| {
        let path = dir.join(name);
        let mut args = window_args(&size, &dir, keys);
        args.extend(["--screenshot-panel", "--screenshot"]);
        args.push(path.to_str().unwrap());
        // The frame-time line held at 0, so the two screenshots differ only where the error is.
        assert_clean(&window_with_hooks("panel-without-frame-time", &args));
        load(&path)
    };
    let missing = dir.join("missing.obj");
    let before = shot("before.png", "x,x,x");
    let after = shot(
        "after.png",
        &format!("ui:mesh.path,type:{},ui:mesh.load,x,x", missing.display()),
    );
    let changed: Vec<u32> = after
        .enumerate_pixels()
        .filter(|&(x, y, p)| p != before.get_pixel(x, y))
        .map(|(x, _, _)| x)
        .collect();
    assert!(
        changed.len() > 100,
        "the panel shows the error ({} pixels)",
        changed.len()
    );
    assert!(
        changed.iter().all(|&x| x < PANEL),
        "only the panel changed; the scene drew on"
    );
}
