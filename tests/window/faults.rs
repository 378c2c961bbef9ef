//! Faults in a real window, injected through the test hooks a test build of `vkphong window`
//! reads from `VKPHONG_TEST_HOOKS` (`vkphong::window::test_hooks`, `vkphong::vulkan::faults`): a lost surface is replaced and the
//! window draws on, exactly as the offscreen renderer does; a GPU that holds a frame back
//! stalls the window, which then draws on; a failing allocation at start, or a failing
//! swapchain depth image at start or at a resize, is a clear error that leaves nothing behind.

use crate::harness::*;

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_lost_surface_is_replaced_and_the_window_draws_on_exactly() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let expected = offscreen(&["--shading", "blinn-phong"], 160, 120);
    // Acquire: the call is not made. Present: it is made and its result replaced.
    for call in ["acquire:2", "present:2"] {
        let dir = scratch(&format!("surface-lost-{}", call.replace(':', "-")));
        let shot = dir.join("after-loss.png");
        let hooks = format!("inject-surface-loss={call}");
        let output = window_with_hooks(
            &hooks,
            &[
                "--shading",
                "blinn-phong",
                "--width",
                "160",
                "--height",
                "120",
                "--frames",
                "6",
                "--screenshot",
                shot.to_str().unwrap(),
            ],
        );
        let summary = assert_clean(&output);
        assert_eq!(summary["surfaces_recreated"], 1.0, "{call}: {summary:?}");
        // The first swapchain, and one for the new surface.
        assert_eq!(summary["rebuilds"], 2.0, "{call}: {summary:?}");
        assert_eq!(summary["frames"], 6.0, "{call}: {summary:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            stderr.contains("surface was lost") && stderr.contains("created a new surface"),
            "{call}: {stderr}"
        );
        assert_matches(&shot, &expected);
    }
}

/// A window frame whose submission the GPU does not finish for 3 s (`inject-gpu-hang=3`:
/// it waits for a timeline semaphore a thread signals after 3 s), with the window's fence
/// waits timing out after 1 s. On lavapipe the window never reaches its own wait: Mesa's
/// software WSI waits for the frame inside `vkQueuePresentKHR`, with no timeout, so the
/// window stalls there for the 3 s and then draws on. What this proves: a long stall breaks
/// nothing — the frames after it are exact, synchronization validation finds nothing, every
/// allocation is freed. What it cannot: that a frame the GPU never finishes ends in the
/// window's timeout error on this driver (docs/reliability.md).
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_window_frame_the_gpu_holds_back_stalls_the_window_then_it_draws_on_exactly() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let expected = offscreen(&[], 160, 120);
    let dir = scratch("gpu-hold");
    let shot = dir.join("after-hold.png");
    // `p` saves a numbered screenshot of that frame: frame 0, before the held frame 3, and
    // frame 6, after it.
    let output = window_with_hooks(
        "inject-gpu-hang=3",
        &[
            "--width",
            "160",
            "--height",
            "120",
            "--frames",
            "8",
            "--keys",
            "p,x,x,x,x,x,p",
            "--screenshot-dir",
            dir.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
        ],
    );
    let summary = assert_clean(&output);
    assert_eq!(summary["frames"], 8.0, "{summary:?}");
    // The hold was real, and inside the frames, as seen from outside the window: the
    // screenshot after the held frame was written 3 s after the one before it.
    let written = |name: &str| {
        (std::fs::metadata(dir.join(name)).and_then(|m| m.modified()))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let stall = (written("vkphong-002.png").duration_since(written("vkphong-001.png")))
        .expect("the second screenshot is the later one");
    assert!(
        stall.as_secs_f64() >= 2.9,
        "frames 0 to 6 took {stall:?}: no frame was held back ({summary:?})"
    );
    assert_matches(&dir.join("vkphong-002.png"), &expected);
    assert_matches(&shot, &expected);
}

/// Allocations made while the window starts, before its first frame: in the presenter's
/// creation (uniform buffers: the first, and the last of the four sets; the light marker's
/// mesh), in the upload of the scene's mesh after it, and the panel's kept image in the first
/// frame. Each failure is a clear error and a non-zero exit, and the summary line still
/// reports the teardown of what had been built: no validation error, no leak.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_failing_allocation_while_the_window_starts_is_reported_with_its_teardown() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    for (failure, what) in [
        ("PhongUniforms:0", "PhongUniforms (256 bytes)"),
        ("NormalTransform:3", "NormalTransform (48 bytes)"),
        ("vertices:0", "vertices (144 bytes)"),
        ("indices:1", "indices ("),
        ("panel column:0", "panel column ("),
    ] {
        // Wide enough for the panel beside the scene: narrower, it folds into a note drawn
        // over the scene, and no kept column is made.
        let hooks = format!("inject-allocation-failure={failure}");
        let output = window_with_hooks(
            &hooks,
            &["--width", "640", "--height", "240", "--frames", "3"],
        );
        assert!(!output.status.success(), "{failure}: the run must fail");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            stderr.contains(&format!(
                "vkphong: error: GPU memory allocation failed for the {what}"
            )),
            "{failure}: {stderr}"
        );
        let summary = summary(&output);
        assert_eq!(summary["validation_errors"], 0.0, "{failure}: {summary:?}");
        assert_eq!(summary["leaked_allocations"], 0.0, "{failure}: {summary:?}");
        assert_eq!(summary["frames"], 0.0, "{failure}: nothing was presented");
    }
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn a_failing_swapchain_depth_image_is_a_clear_error_and_leaves_nothing_behind() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    // The first depth image (window start), and the fourth (a resize of the storm).
    for (nth, storm) in [("0", None), ("3", Some("20"))] {
        let dir = scratch(&format!("depth-failure-{nth}"));
        let shot = dir.join("never.png");
        let failure = format!("window depth:{nth}");
        let mut args = vec![
            "--width",
            "160",
            "--height",
            "120",
            "--frames",
            "5",
            "--screenshot",
            shot.to_str().unwrap(),
        ];
        if let Some(count) = storm {
            args.extend(["--resize-storm", count]);
        }
        let output = window_with_hooks(&format!("inject-allocation-failure={failure}"), &args);
        assert!(!output.status.success(), "{failure}: the run must fail");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            stderr.contains("vkphong: error: GPU memory allocation failed for the window depth (")
                && stderr.contains("bytes): Out of memory"),
            "{failure}: {stderr}"
        );
        // Torn down all the same: no validation error (the layer reports leaked Vulkan
        // objects as errors when the device is destroyed) and no live allocation.
        let summary = summary(&output);
        assert_eq!(summary["validation_errors"], 0.0, "{failure}: {summary:?}");
        assert_eq!(summary["leaked_allocations"], 0.0, "{failure}: {summary:?}");
        // The swapchains made before the failing one.
        assert_eq!(
            summary["rebuilds"],
            nth.parse::<f64>().unwrap(),
            "{summary:?}"
        );
        assert!(!shot.exists(), "{failure}: no screenshot of a failed run");
    }
}

/// The binary these tests spawn is a test build (Cargo.toml's dev-dependency on vkphong with
/// `test-hooks`): it reads `VKPHONG_TEST_HOOKS`, and refuses a hook it does not know, so the
/// hooks the tests above set do reach the window. Needs no display: the hooks are read
/// before the window opens.
#[test]
fn the_spawned_binary_reads_the_test_hooks() {
    let output = vkphong()
        .env(vkphong::window::test_hooks::ENV, "no-such-hook")
        .args(["window", "--frames", "1"])
        .output()
        .expect("vkphong runs");
    assert!(
        !output.status.success(),
        "an unknown hook must fail the run"
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("VKPHONG_TEST_HOOKS: \"no-such-hook\": no such test hook"),
        "{stderr}"
    );
}
