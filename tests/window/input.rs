//! Input: scripted keys and drags, and real X11 keys and mouse through xdotool, change the
//! image as the offscreen renderer predicts.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use image::RgbaImage;

use crate::harness::*;

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn scripted_keys_change_the_image_as_the_offscreen_renderer_predicts() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("keys");
    let keys = "1,p,2,p,3,p,4,+,p,-,-,p,right,p,wheel:1,p,n,p";
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--keys",
        keys,
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 8.0);
    // What each `p` should have captured, stated independently of the key handling code.
    let expected: [&[&str]; 8] = [
        &["--terms", "ambient"],
        &["--terms", "diffuse"],
        &["--terms", "specular"],
        &["--shininess", "64"],
        &["--shininess", "16"],
        &["--shininess", "16", "--light", "2.25,2,2"],
        &[
            "--shininess",
            "16",
            "--light",
            "2.25,2,2",
            "--eye",
            "0,0,3.6",
        ],
        &[
            "--shininess",
            "16",
            "--light",
            "2.25,2,2",
            "--eye",
            "0,0,3.6",
            "--scene",
            "cube",
        ],
    ];
    let mut previous: Option<RgbaImage> = None;
    for (number, args) in expected.iter().enumerate() {
        let path = dir.join(format!("vkphong-{:03}.png", number + 1));
        assert_matches(&path, &offscreen(args, 320, 240));
        let image = load(&path);
        assert_changed_from(previous.as_ref(), &image, &path);
        previous = Some(image);
    }
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_culling_key_hides_back_faces() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("cull");
    // The triangle seen from behind: drawn without culling, gone with it. (From there the
    // light is in view: no marker, to compare with the offscreen render.)
    let output = window(&[
        "--scene",
        "triangle",
        "--eye",
        "0,0,-3",
        "--width",
        "320",
        "--height",
        "240",
        "--no-light-marker",
        "--frames",
        "1",
        "--keys",
        "p,c,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    assert_clean(&output);
    let args = ["--scene", "triangle", "--eye", "0,0,-3"];
    let not_culled = offscreen(&[&args[..], &["--cull", "none"]].concat(), 320, 240);
    let culled = offscreen(&[&args[..], &["--cull", "back"]].concat(), 320, 240);
    assert!(
        max_difference(&not_culled, &culled) > TOLERANCE,
        "the back face must be visible without culling"
    );
    assert_matches(&dir.join("vkphong-001.png"), &not_culled);
    assert_matches(&dir.join("vkphong-002.png"), &culled);
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_scripted_drag_orbits_the_camera() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("drag");
    // 157.08 px at 0.01 rad/px: a quarter turn, so the eye goes from +Z round to −X.
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--no-light-marker",
        "--keys",
        "drag:157.07964:0,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    assert_clean(&output);
    let actual = load(&dir.join("vkphong-001.png"));
    let expected = offscreen(&["--eye", "-4,0,0"], 320, 240);
    // The orbit's eye is (−4, 0, ~1e-7), not exactly −4,0,0: allow a few silhouette pixels.
    let fraction = differing_fraction(&actual, &expected);
    assert!(
        fraction < 0.002,
        "{:.3}% of the pixels differ",
        fraction * 100.0
    );
    assert!(
        max_difference(&actual, &offscreen(&[], 320, 240)) > TOLERANCE,
        "the drag changed nothing"
    );
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_light_marker_is_drawn_at_the_light() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("marker");
    // A light between the camera and the sphere, slightly up and right: in view.
    let light = ["--light", "0.5,0.5,2.5"];
    let with = dir.join("with.png");
    let without = dir.join("without.png");
    let common = [
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "2",
        "--screenshot",
    ];
    assert_clean(&window(
        &[&light[..], &common[..], &[with.to_str().unwrap()]].concat(),
    ));
    assert_clean(&window(
        &[
            &light[..],
            &common[..],
            &[without.to_str().unwrap(), "--no-light-marker"],
        ]
        .concat(),
    ));
    let expected = offscreen(&light, 320, 240);
    assert_matches(&without, &expected);
    // Where the light projects: eye (0,0,4), 60° vertical fov, light 1.5 in front of it.
    let (width, height) = (320.0f32, 240.0f32);
    let focal = (height / 2.0) / 30f32.to_radians().tan();
    let (x, y) = (
        width / 2.0 + focal * 0.5 / 1.5,
        height / 2.0 - focal * 0.5 / 1.5,
    );
    let pixel = load(&with).get_pixel(x as u32, y as u32).0;
    assert_eq!(
        pixel,
        [255, 255, 255, 255],
        "the marker, in the white light's colour, at ({x}, {y})"
    );
    assert_ne!(expected.get_pixel(x as u32, y as u32).0, pixel);
    assert!(
        differing_fraction(&load(&with), &expected) < 0.05,
        "the marker is small"
    );
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn real_x11_keys_and_mouse_drive_the_window() {
    let _display = require_x11();
    let _exclusive = INPUT_FOCUS.write();
    let dir = scratch("xdotool");
    let output = drive_retrying_refused(|| {
        let mut child = vkphong()
            .args([
                "window",
                "--sync-validate",
                "--width",
                "320",
                "--height",
                "240",
                // At 320 px the panel would cover the drag (panel.rs drags beside it).
                "--no-ui",
                "--screenshot-dir",
            ])
            .arg(&dir)
            .stderr(Stdio::piped())
            .spawn()
            .expect("vkphong starts");
        let driven = std::panic::catch_unwind(|| drive_with_xdotool(&dir));
        let output = wait_for_exit(&mut child, Duration::from_secs(30));
        eprintln!("{}", String::from_utf8_lossy(&output.stderr));
        (driven, output)
    });
    assert_clean(&output);
    assert_matches(
        &dir.join("vkphong-001.png"),
        &offscreen(&["--terms", "ambient"], 320, 240),
    );
    let dragged = load(&dir.join("vkphong-002.png"));
    // 100 px right: 1 rad about the up axis.
    let eye = format!("{},0,{}", -4.0 * 1f32.sin(), 4.0 * 1f32.cos());
    let expected = offscreen(&["--terms", "ambient", "--eye", &eye], 320, 240);
    assert!(differing_fraction(&dragged, &expected) < 0.002);
    assert!(max_difference(&dragged, &load(&dir.join("vkphong-001.png"))) > 0);
}

/// Finds the window, focuses it, presses 1 and P, drags, presses P, then Esc.
fn drive_with_xdotool(dir: &Path) {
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
        String::from_utf8_lossy(&output.stdout).trim().to_string()
    };
    let window = xdotool_window_id();
    let wait_for = |name: &str| wait_for_file(&dir.join(name), Duration::from_secs(20));
    xdotool(&["windowfocus", "--sync", &window]);
    xdotool(&["key", "--delay", "100", "1", "p"]);
    wait_for("vkphong-001.png");
    xdotool(&["mousemove", "--window", &window, "100", "120"]);
    xdotool(&["mousedown", "1"]);
    for x in [125, 150, 175, 200] {
        xdotool(&["mousemove", "--window", &window, &x.to_string(), "120"]);
        std::thread::sleep(Duration::from_millis(50));
    }
    xdotool(&["mouseup", "1"]);
    std::thread::sleep(Duration::from_millis(200));
    xdotool(&["key", "p"]);
    wait_for("vkphong-002.png");
    xdotool(&["key", "Escape"]);
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn g_and_v_cycle_the_shading_models_and_views_as_the_offscreen_renderer_predicts() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("models-and-views");
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--keys",
        "g,p,g,p,g,p,g,p,v,p,v,p,v,p,v,p,v,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 9.0);
    // What each `p` should show, as command-line options of the offscreen renderer: G walks
    // phong → gouraud → blinn-phong → flat → phong, then V shaded → normal → … → shaded.
    let expected: [&[&str]; 9] = [
        &["--shading", "gouraud"],
        &["--shading", "blinn-phong"],
        &["--shading", "flat"],
        &["--shading", "phong"],
        &["--view", "normal"],
        &["--view", "n-dot-l"],
        &["--view", "r-dot-v"],
        &["--view", "depth"],
        &["--view", "shaded"],
    ];
    let images = offscreen_each(&expected, 320, 240);
    let mut previous = offscreen(&[], 320, 240);
    for (number, (args, image)) in expected.iter().zip(&images).enumerate() {
        let path = dir.join(format!("vkphong-{:03}.png", number + 1));
        assert_matches(&path, image);
        // Each key changed the image: no model or view silently fell back to another.
        assert!(
            max_difference(&previous, image) > TOLERANCE,
            "{args:?} looks like the image before it"
        );
        previous = image.clone();
    }
}
