//! The scene beside the panel: with the panel shown the scene is drawn in the area right of
//! its column, with that area's aspect, and `P` saves that area; with F1 the scene has the
//! whole window again. Each `P` must equal `vkphong render` of the same options at the
//! area's size, within the window tests' tolerance ([`TOLERANCE`]: the area's pixels are
//! interpolated from another origin than the render's, which may round a channel by one).
//! The same checks run on Wayland (`wayland.rs`).

use std::path::Path;
use std::process::Output;

use image::RgbaImage;

use crate::harness::*;

/// The default window.
pub const WIDTH: u32 = 800;
pub const HEIGHT: u32 = 600;
/// The panel's column at scale 1: 300 points (`ui::widgets::WIDTH`), stated here on its own.
pub const PANEL: u32 = 300;
/// The scene options of every run here (the window's marker is not in `vkphong render`).
const OPTIONS: [&str; 4] = ["--shininess", "8", "--eye", "1,1.5,4"];

/// `vkphong render OPTIONS` at `width`×`height`, as a user would run it.
pub fn rendered(dir: &Path, width: u32, height: u32) -> RgbaImage {
    let out = dir.join(format!("render-{width}x{height}.png"));
    let output = vkphong()
        .arg("render")
        .args(OPTIONS)
        .args([
            "--width",
            &width.to_string(),
            "--height",
            &height.to_string(),
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("vkphong render runs");
    assert!(
        output.status.success(),
        "vkphong render: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    load(&out)
}

/// Runs `window` (on X11 or on Wayland) with the default window's size: `P` with the panel
/// shown, F1, `P` with it hidden, then once more with `--screenshot-panel`; checks each
/// screenshot against `vkphong render`.
pub fn check_the_scene_beside_the_panel(dir: &Path, window: impl Fn(&[&str]) -> Output) {
    let size = [WIDTH.to_string(), HEIGHT.to_string()];
    let dir_arg = dir.to_str().unwrap();
    let mut args = vec![
        "--width",
        &size[0],
        "--height",
        &size[1],
        "--no-light-marker",
    ];
    args.extend(OPTIONS);
    let shots = [&args[..], &["--frames", "3", "--keys", "p,f1,p"]].concat();
    let summary = assert_clean(&window(
        &[&shots[..], &["--screenshot-dir", dir_arg]].concat(),
    ));
    assert_eq!(summary["screenshots"], 2.0);
    assert_eq!(
        summary["panel_left_out"], 0.0,
        "the panel stayed in the window"
    );
    let shown = load(&dir.join("vkphong-001.png"));
    let hidden = load(&dir.join("vkphong-002.png"));
    let area = WIDTH - PANEL;
    assert_eq!(
        shown.dimensions(),
        (area, HEIGHT),
        "P saves the scene's area"
    );
    assert_eq!(
        hidden.dimensions(),
        (WIDTH, HEIGHT),
        "F1 gives the scene the window"
    );
    let beside = rendered(dir, area, HEIGHT);
    assert!(
        max_difference(&shown, &beside) <= TOLERANCE,
        "P with the panel shown equals vkphong render at {area}×{HEIGHT}"
    );
    // The scene at the window's own origin: exact, as the hidden panel's test is.
    assert_eq!(
        max_difference(&hidden, &rendered(dir, WIDTH, HEIGHT)),
        0,
        "P with the panel hidden equals vkphong render at {WIDTH}×{HEIGHT}"
    );
    // The whole window, as it shows: the panel's column, then the area exactly.
    let whole_path = dir.join("whole.png");
    let whole = [&args[..], &["--screenshot-panel", "--frames", "2"]].concat();
    let whole_run = [&whole[..], &["--screenshot", whole_path.to_str().unwrap()]].concat();
    assert_clean(&window(&whole_run));
    let whole = load(&whole_path);
    assert_eq!(whole.dimensions(), (WIDTH, HEIGHT));
    let right = image::imageops::crop_imm(&whole, PANEL, 0, area, HEIGHT).to_image();
    assert_eq!(
        max_difference(&right, &shown),
        0,
        "right of the panel the window shows what P saved"
    );
}

/// Catches: a scene drawn under the panel (the whole window's viewport), a projection of the
/// window's aspect in the narrower area (a stretched sphere), `P` saving the whole window or
/// cropping the wrong columns, F1 leaving the scene in the narrow area.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn p_saves_the_scene_beside_the_panel_as_vkphong_render_draws_it() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("area");
    check_the_scene_beside_the_panel(&dir, window);
}

/// Catches: a narrow window that still squeezes the scene beside the full panel, or a folded
/// panel that does not say how to hide it (its note is drawn over the scene; `P` leaves it
/// out, and the scene has the whole window).
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_window_too_narrow_for_both_folds_the_panel_and_gives_the_scene_the_window() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("area-narrow");
    let (width, height) = (400, 300);
    let size = [width.to_string(), height.to_string()];
    let mut args = vec![
        "--width",
        &size[0],
        "--height",
        &size[1],
        "--no-light-marker",
    ];
    args.extend(OPTIONS);
    let scene_path = dir.join("scene.png");
    let whole_path = dir.join("whole.png");
    let run = |extra: &[&str], path: &Path| {
        let screenshot = ["--frames", "2", "--screenshot", path.to_str().unwrap()];
        assert_clean(&window(&[&args[..], &screenshot[..], extra].concat()))
    };
    let summary = run(&[], &scene_path);
    assert_eq!(summary["panel_left_out"], 1.0, "the note is left out of P");
    assert_eq!(
        max_difference(&load(&scene_path), &rendered(&dir, width, height)),
        0,
        "the folded panel leaves the scene the whole window, at its origin: exact"
    );
    run(&["--screenshot-panel"], &whole_path);
    let whole = load(&whole_path);
    let expected = rendered(&dir, width, height);
    // The note covers the top left corner, and nothing below it.
    let differing_rows: Vec<u32> = (0..height)
        .filter(|&y| (0..width).any(|x| whole.get_pixel(x, y) != expected.get_pixel(x, y)))
        .collect();
    assert!(
        differing_rows.len() > 20 && differing_rows.iter().all(|&y| y < height / 3),
        "the folded note sits in the top third: rows {differing_rows:?}"
    );
}
