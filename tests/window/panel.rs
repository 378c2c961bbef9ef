//! The parameter panel: scripted clicks on its widgets change the scene as the offscreen
//! renderer and the oracle predict; hidden, it leaves the window equal to the offscreen
//! render; shown, it takes its own column and the scene is drawn beside it; a drag that
//! starts on it does not orbit the camera.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use image::RgbaImage;

use crate::common::assert_image_matches_oracle;
use crate::harness::*;

/// Wide enough for the panel's column (300 points at scale 1) and the scene beside it.
const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
/// The panel's column at scale 1 (300 points): the scene is drawn right of it.
const COLUMN: u32 = 300;
/// The scene's area beside the panel.
const AREA: u32 = WIDTH - COLUMN;
/// Where the panel's column ends, with a margin for its separator line.
const PANEL_RIGHT: u32 = 310;
/// A window in which the whole panel but its readout fits.
const TALL: u32 = 900;

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn clicks_on_the_panel_change_the_material_as_the_offscreen_renderer_and_the_oracle_predict() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("panel-clicks");
    // kd.g's slider at its right end gives kd = (0.8, 1, 0.2); then specular off; then the
    // shininess slider at its left end gives n = 0 (no visible change without specular, so
    // specular comes back on before the third screenshot).
    let keys = "p,ui:kd.g:1,p,ui:specular,p,ui:specular,ui:n:0,p";
    // Tall enough for the term toggles (the panel scrolls in shorter windows).
    let size = ["--width", &WIDTH.to_string(), "--height", &TALL.to_string()].map(str::to_string);
    let mut args: Vec<&str> = size.iter().map(String::as_str).collect();
    args.extend([
        "--no-light-marker",
        "--frames",
        "1",
        "--keys",
        keys,
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    let summary = assert_clean(&window(&args));
    assert_eq!(summary["screenshots"], 4.0);
    // Each `p` read the scene back before the kept panel was copied in: the window showed the
    // panel in every frame, those included.
    assert_eq!(summary["panel_left_out"], 0.0);
    // What each `p` should hold, stated independently of the panel's code.
    let expected: [&[&str]; 4] = [
        &[],
        &["--diffuse", "0.8,1,0.2"],
        &["--diffuse", "0.8,1,0.2", "--terms", "ambient,diffuse"],
        &["--diffuse", "0.8,1,0.2", "--shininess", "0"],
    ];
    let mut previous = None;
    for (number, scene_args) in expected.iter().enumerate() {
        let path = dir.join(format!("vkphong-{:03}.png", number + 1));
        // P saves the scene's area beside the panel: the offscreen render at its size.
        assert_matches(&path, &offscreen(scene_args, AREA, TALL));
        let image = load(&path);
        assert_image_matches_oracle(
            &format!("panel-click-{}", number + 1),
            &image,
            &scene(scene_args),
        );
        assert_changed_from(previous.as_ref(), &image, &path);
        previous = Some(image);
    }
}

/// Runs the window at `WIDTH`×`HEIGHT` for three frames with `extra` arguments, saving what
/// it shows (the panel included: `--screenshot-panel`) to `path`; asserts a clean run and
/// returns the screenshot.
fn panel_screenshot(path: &Path, extra: &[&str]) -> RgbaImage {
    panel_screenshot_with_hooks(path, "", extra)
}

/// [`panel_screenshot`] with the test hooks `hooks` (`window_with_hooks`).
fn panel_screenshot_with_hooks(path: &Path, hooks: &str, extra: &[&str]) -> RgbaImage {
    let size = [WIDTH.to_string(), HEIGHT.to_string()];
    let mut args = vec![
        "--width",
        &size[0],
        "--height",
        &size[1],
        "--screenshot-panel",
        "--frames",
        "3",
        "--screenshot",
        path.to_str().unwrap(),
    ];
    args.extend(extra);
    assert_clean(&window_with_hooks(hooks, &args));
    load(path)
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_hidden_panel_leaves_the_window_exactly_the_offscreen_render() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("panel-hidden");
    let expected = offscreen(&[], WIDTH, HEIGHT);
    // Hidden from the start, and hidden with F1 after it was drawn; the screenshot is what
    // the window shows (--screenshot-panel), so a panel drawn while hidden would be in it.
    for (name, hide) in [("no-ui", &["--no-ui"][..]), ("f1", &["--keys", "f1"][..])] {
        let image = panel_screenshot(&dir.join(format!("{name}.png")), hide);
        assert_eq!(
            max_difference(&image, &expected),
            0,
            "{name}: the window with the panel hidden must equal the offscreen render exactly"
        );
    }
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_shown_panel_takes_its_column_and_the_scene_is_drawn_beside_it() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("panel-shown");
    let image = panel_screenshot(&dir.join("shown.png"), &[]);
    // The scene of the area's size, drawn from the column's edge on.
    let expected = offscreen(&[], AREA, HEIGHT);
    let background = *expected.get_pixel(0, 0);
    let panel = (0..HEIGHT)
        .flat_map(|y| (0..COLUMN - 20).map(move |x| (x, y)))
        .filter(|&(x, y)| *image.get_pixel(x, y) != background)
        .count();
    assert!(
        panel as f64 > 0.5 * f64::from((COLUMN - 20) * HEIGHT),
        "the panel fills its column"
    );
    // Within the window tests' tolerance: the area's pixels are interpolated from another
    // origin than the offscreen render's, which may round one channel by one.
    let beside: Vec<(u32, u32)> = (0..HEIGHT)
        .flat_map(|y| (COLUMN..WIDTH).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (p, q) = (image.get_pixel(x, y).0, expected.get_pixel(x - COLUMN, y).0);
            p.iter().zip(q).any(|(a, b)| a.abs_diff(b) > TOLERANCE)
        })
        .collect();
    assert!(
        beside.is_empty(),
        "right of the panel the window is the scene of that area; differs at {beside:?}"
    );
}

/// The window keeps the panel's pixels between egui runs and copies them over the scene
/// (`ui::renderer`); the `panel-redraw` test hook draws its triangles over the scene every frame instead,
/// as before. Both must show the same bytes (the frame-time line, which would show each run's
/// own timing, held at 0 in both: the `panel-without-frame-time` hook): after a click that
/// changes what the panel shows (a kept column that is not drawn again would show the old
/// number), and with a colour picker open, which reaches over the scene (the copy must give
/// way to drawing, or the picker would be cut off at the column's edge).
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_kept_panel_shows_what_drawing_it_every_frame_shows() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("panel-kept");
    let size = [WIDTH.to_string(), HEIGHT.to_string()];
    // Thirty more frames: egui's animations (the picker fades in) come to rest.
    let settle = ",x".repeat(30);
    let shot = |name: &str, keys: &str, hooks: &str| {
        let keys = format!("{keys}{settle}");
        let hooks = format!("panel-without-frame-time;{hooks}");
        panel_screenshot_with_hooks(&dir.join(format!("{name}.png")), &hooks, &["--keys", &keys])
    };
    let differences = |a: &RgbaImage, b: &RgbaImage| -> Vec<(u32, u32)> {
        a.enumerate_pixels()
            .filter(|&(x, y, pixel)| pixel != b.get_pixel(x, y))
            .map(|(x, y, _)| (x, y))
            .collect()
    };
    let untouched = shot("untouched", "x", "");
    for (name, click) in [("changed", "ui:kd.g:1"), ("picker", "ui:kd")] {
        let kept = shot(&format!("{name}-kept"), click, "");
        let redrawn = shot(&format!("{name}-redrawn"), click, "panel-redraw");
        let differing = differences(&kept, &redrawn);
        assert!(
            differing.is_empty(),
            "{name}: the kept panel and the redrawn one differ at {} pixels, first {:?}",
            differing.len(),
            &differing[..differing.len().min(5)]
        );
        // What the case is about did happen.
        let changed = differences(&untouched, &kept);
        let beyond_column = changed.iter().filter(|&&(x, _)| x >= PANEL_RIGHT).count();
        let in_column = changed.iter().filter(|&&(x, _)| x < PANEL_RIGHT).count();
        assert!(
            in_column > 50,
            "{name}: the click changed the panel ({in_column} pixels)"
        );
        if name == "picker" {
            assert!(
                beyond_column > 1000,
                "the open picker is drawn over the scene ({beyond_column} pixels right of the panel)"
            );
        }
    }
    // `P` with the picker open: the panel is drawn in the scene's pass then, so the frame
    // read back for the scene alone is drawn without it — once.
    let shots = dir.join("picker-p");
    std::fs::create_dir_all(&shots).unwrap();
    let keys = format!("ui:kd{settle},p");
    let summary = assert_clean(&window(&[
        "--width",
        &size[0],
        "--height",
        &size[1],
        "--frames",
        "3",
        "--keys",
        &keys,
        "--screenshot-dir",
        shots.to_str().unwrap(),
    ]));
    assert_eq!(summary["panel_left_out"], 1.0);
    assert_matches(
        &shots.join("vkphong-001.png"),
        &offscreen(&[], AREA, HEIGHT),
    );
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_real_drag_on_the_panel_does_not_orbit_but_one_beside_it_does() {
    let _display = require_x11();
    let _exclusive = INPUT_FOCUS.write();
    let dir = scratch("panel-xdotool");
    let output = drive_retrying_refused(|| {
        let mut child = vkphong()
            .args([
                "window",
                "--sync-validate",
                "--width",
                &WIDTH.to_string(),
                "--height",
                &HEIGHT.to_string(),
                "--no-light-marker",
                "--screenshot-dir",
            ])
            .arg(&dir)
            .stderr(Stdio::piped())
            .spawn()
            .expect("vkphong starts");
        let driven = std::panic::catch_unwind(|| drag_on_and_beside_the_panel(&dir));
        let output = wait_for_exit(&mut child, Duration::from_secs(30));
        eprintln!("{}", String::from_utf8_lossy(&output.stderr));
        (driven, output)
    });
    assert_clean(&output);
    // Before the drags, and after the drag along the panel's heading: the scene has not
    // moved (a press on the panel that also started an orbit turns it by 1 rad here too).
    let unmoved = offscreen(&[], AREA, HEIGHT);
    assert_matches(&dir.join("vkphong-001.png"), &unmoved);
    assert_matches(&dir.join("vkphong-002.png"), &unmoved);
    // 100 px right beside the panel: 1 rad about the up axis.
    let eye = format!("{},0,{}", -4.0 * 1f32.sin(), 4.0 * 1f32.cos());
    let expected = offscreen(&["--eye", &eye], AREA, HEIGHT);
    assert!(differing_fraction(&load(&dir.join("vkphong-003.png")), &expected) < 0.002);
}

/// Presses P, drags 100 px on the panel, presses P, drags 100 px beside it, presses P, then
/// Esc.
fn drag_on_and_beside_the_panel(dir: &Path) {
    let xdotool = |args: &[&str]| {
        let output = Command::new("xdotool")
            .args(args)
            .output()
            .expect("xdotool is installed (.ci/install-deps)");
        assert!(
            output.status.success(),
            "xdotool {args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    };
    let window = xdotool_window_id();
    let wait_for = |name: &str| wait_for_file(&dir.join(name), Duration::from_secs(20));
    let drag = |from: u32, y: u32| {
        xdotool(&[
            "mousemove",
            "--window",
            &window,
            &from.to_string(),
            &y.to_string(),
        ]);
        std::thread::sleep(Duration::from_millis(200));
        xdotool(&["mousedown", "1"]);
        for step in 1..=4 {
            let x = (from + 25 * step).to_string();
            xdotool(&["mousemove", "--window", &window, &x, &y.to_string()]);
            std::thread::sleep(Duration::from_millis(50));
        }
        xdotool(&["mouseup", "1"]);
        std::thread::sleep(Duration::from_millis(200));
    };
    xdotool(&["windowfocus", "--sync", &window]);
    // A first screenshot: the window has drawn (and laid out the panel) before the drags.
    xdotool(&["key", "p"]);
    wait_for("vkphong-001.png");
    // On the panel, along its "Material" heading (no widget there, but the panel's area:
    // egui has the pointer).
    drag(20, 48);
    xdotool(&["key", "p"]);
    wait_for("vkphong-002.png");
    drag(400, 240);
    xdotool(&["key", "p"]);
    wait_for("vkphong-003.png");
    xdotool(&["key", "Escape"]);
}
