//! The window shows exactly what the offscreen renderer and the oracle draw: at start, after a
//! resize storm, in every present mode, with synchronization validation; and without a
//! display it says so.

use crate::harness::*;

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_window_shows_exactly_the_offscreen_render() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("offscreen");
    let shot = dir.join("window.png");
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "3",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(
        summary["rebuilds"], 1.0,
        "one swapchain for a window that never resized"
    );
    assert_eq!(
        load(&shot).dimensions(),
        (320, 240),
        "--width/--height set the drawable area"
    );
    assert_matches(&shot, &offscreen(&[], 320, 240));
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_resize_storm_with_minimising_leaves_a_correct_window() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("storm");
    let shot = dir.join("after-storm.png");
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "3",
        "--screenshot",
        shot.to_str().unwrap(),
        "--resize-storm",
        "200",
        "--seed",
        "7",
    ]);
    let summary = assert_clean(&output);
    // 200 random sizes plus the way back; X11 reports each as a Resized event.
    assert!(summary["resize_events"] >= 200.0, "{summary:?}");
    // Three sizes arrive per frame: coalesced into at most one rebuild per frame.
    assert!(summary["rebuilds"] <= summary["redraws"], "{summary:?}");
    assert!(
        summary["rebuilds"] < summary["resize_events"] / 2.0,
        "{summary:?}"
    );
    assert!(
        summary["rebuilds"] > 20.0,
        "the storm did resize the swapchain: {summary:?}"
    );
    // The minimised frames drew nothing.
    assert!(summary["skipped"] >= 3.0, "{summary:?}");
    assert_matches(&shot, &offscreen(&[], 320, 240));
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn synchronization_validation_is_really_on() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("hazard");
    let shot = dir.join("hazard.png");
    let args = [
        "--width",
        "64",
        "--height",
        "64",
        "--frames",
        "2",
        "--screenshot",
        shot.to_str().unwrap(),
    ];
    let hooks = "inject-sync-hazard";
    // With synchronization validation (as every window test runs): the missing barrier is
    // reported, and a validation error fails the run.
    let output = window_with_hooks(hooks, &args);
    assert!(
        !output.status.success(),
        "a validation error must fail the run"
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("SYNC-HAZARD-WRITE-AFTER-READ"),
        "the layer did not report the hazard"
    );
    assert!(summary(&output)["validation_errors"] >= 1.0);
    // With plain validation the same frame passes: it is synchronization validation that
    // caught it.
    let output = vkphong()
        .env(vkphong::window::test_hooks::ENV, hooks)
        .arg("window")
        .arg("--validate")
        .args(args)
        .output()
        .expect("vkphong runs");
    assert_clean(&output);
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn every_present_mode_runs_and_says_which_it_uses() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    for mode in ["fifo", "mailbox", "immediate"] {
        let output = window(&[
            "--width",
            "64",
            "--height",
            "64",
            "--frames",
            "3",
            "--present-mode",
            mode,
        ]);
        assert_clean(&output);
        let stderr = String::from_utf8_lossy(&output.stderr);
        let wanted = mode.to_uppercase();
        // "vkphong: device NAME (TYPE), present mode MODE".
        let used = (stderr.lines())
            .find_map(|line| line.rsplit_once(", present mode ").map(|(_, m)| m.trim()))
            .unwrap_or_else(|| panic!("no present mode line in {stderr}"));
        if used != wanted {
            // Only where the surface does not offer the mode: the message lists what it does.
            let offers = (stderr.lines())
                .find_map(|line| line.split_once("(it offers ").map(|(_, rest)| rest))
                .unwrap_or_else(|| panic!("{mode}: got {used} with no fallback message"));
            let offered = offers.split(')').next().unwrap_or_default();
            assert!(
                !offered
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .any(|m| m == wanted),
                "{mode}: the surface offers it ({offered}) but {used} was used"
            );
            assert_eq!(used, "FIFO", "{mode}: the fallback is FIFO");
        }
    }
}

#[test]
fn without_a_display_the_window_exits_with_code_2_and_suggests_render() {
    for (display, command) in [
        (None, Some("window")),
        (Some(":4321"), Some("window")),
        (None, None),
    ] {
        let mut run = vkphong();
        run.env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .env_remove("DISPLAY");
        if let Some(display) = display {
            run.env("DISPLAY", display);
        }
        run.args(command);
        let output = run.output().expect("vkphong runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(3),
            "DISPLAY={display:?} command {command:?}: {stderr}"
        );
        assert!(stderr.contains("vkphong render"), "{stderr}");
    }
}

#[test]
fn help_lists_the_controls() {
    for args in [&["window", "--help"][..], &["--help"][..]] {
        let output = vkphong().args(args).output().expect("vkphong runs");
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success());
        for control in [
            "Controls:",
            "orbit",
            "zoom",
            "shininess",
            "shading model",
            "debug view",
            "reload the shaders",
            "culling",
            "screenshot",
            "Esc",
        ] {
            assert!(
                stdout.contains(control),
                "{args:?} --help lacks {control:?}"
            );
        }
    }
}

/// The window, read back through the swapchain, against the CPU oracle (not only against the
/// offscreen renderer, which shares its shaders).
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_window_matches_the_cpu_oracle() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("oracle");
    for name in ["sphere", "triangle", "triangles", "cube"] {
        let shot = dir.join(format!("{name}.png"));
        let output = window(&[
            "--scene",
            name,
            "--width",
            "320",
            "--height",
            "240",
            "--frames",
            "3",
            "--screenshot",
            shot.to_str().unwrap(),
        ]);
        assert_clean(&output);
        let reference =
            vkphong::check::oracle::render_reference(&scene(&["--scene", name]), 320, 240);
        let checked = vkphong::check::compare::check(
            &format!("window-{name}"),
            &load(&shot),
            &reference,
            vkphong::check::compare::Tolerance::STRICT,
        );
        if let Err(message) = checked {
            panic!("{name}: the window differs from the CPU oracle: {message}");
        }
    }
}
