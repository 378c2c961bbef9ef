//! The frame breakdown the panel shows (and the summary line reports), from the code
//! `vkphong bench` times its frames with (`vkphong::frame_time`): the host's steps, each timed
//! back to back, account for the frame time; the GPU's time, from timestamps, fits in it;
//! cluster culling submits fewer triangles than the mesh has.

use crate::harness::*;

/// What "other" may hold, the time no step accounts for (the event loop between frames, the
/// frame's bookkeeping): a quarter of a millisecond and 3 % of the frame. Missing the panel's
/// egui time would leave about 0.4 ms there, missing the present most of the frame.
fn other_allowed(frame_ms: f64) -> f64 {
    0.25 + 0.03 * frame_ms
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn the_frame_steps_add_up_to_the_frame_time_and_the_gpu_time_fits_in_it() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let args = [
        "--frames",
        "120",
        "--present-mode",
        "immediate",
        "--cluster-cull",
        "on",
    ];
    let output = window(&args);
    let summary = assert_clean(&output);
    let frame_ms = summary["frame_ms"];
    let steps = [
        "record_submit_ms",
        "fence_wait_ms",
        "acquire_ms",
        "present_ms",
        "panel_ms",
    ];
    for step in steps {
        assert!(
            summary[step] >= 0.0,
            "{step} = {} in {summary:?}",
            summary[step]
        );
    }
    // Every frame records, submits, presents and (with the panel shown) runs the panel.
    for step in ["record_submit_ms", "present_ms", "panel_ms"] {
        assert!(summary[step] > 0.0, "{step} = 0 in {summary:?}");
    }
    let host: f64 = steps.iter().map(|step| summary[*step]).sum();
    let other = summary["other_ms"];
    assert!(
        (host + other - frame_ms).abs() < 0.01,
        "the steps {host} ms and other {other} ms are not the frame's {frame_ms} ms"
    );
    assert!(
        (-0.01..=other_allowed(frame_ms)).contains(&other),
        "the steps leave {other} ms of a {frame_ms} ms frame unaccounted for (at most {} ms): {summary:?}",
        other_allowed(frame_ms)
    );
    // lavapipe's queue has timestamps; the GPU draws one frame at a time.
    let gpu_ms = summary["gpu_ms"];
    assert!(
        gpu_ms > 0.0 && gpu_ms <= 1.05 * frame_ms + 0.1,
        "GPU time {gpu_ms} ms of a {frame_ms} ms frame: {summary:?}"
    );
    // The default sphere, 20,000 triangles; from the default camera cluster culling leaves
    // out the clusters on its far side.
    let (triangles, submitted) = (summary["triangles"], summary["submitted_triangles"]);
    assert_eq!(triangles, 20_000.0, "{summary:?}");
    assert!(
        submitted > 0.0 && submitted < 0.75 * triangles,
        "{submitted} of {triangles} triangles submitted with --cluster-cull on"
    );
}
