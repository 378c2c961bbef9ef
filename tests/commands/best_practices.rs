//! The Khronos layer's best-practices checks on the offscreen scenes: every warning they give
//! must be one that docs/reliability.md lists as deliberate, with its reason.
//!
//! The checks are switched on through the layer's `VK_LAYER_ENABLES` setting
//! (`VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT`) in the environment of `vkphong
//! render`, which prints each validation message on stderr.

use crate::harness;

use std::collections::BTreeSet;

/// Offscreen scenes covering every mesh kind, shading model, debug view and cull mode.
const SCENES: [&[&str]; 6] = [
    &["--scene", "triangle", "--shading", "flat"],
    &["--scene", "triangles", "--view", "depth", "--cull", "back"],
    &[
        "--scene",
        "cube",
        "--shading",
        "gouraud",
        "--view",
        "normal",
    ],
    &[
        "--scene",
        "sphere",
        "--segments",
        "8",
        "--rings",
        "4",
        "--view",
        "r-dot-v",
    ],
    &[
        "--mesh",
        "assets/models/teapot.obj",
        "--shading",
        "blinn-phong",
    ],
    &[
        "--mesh",
        "assets/models/spot.obj",
        "--view",
        "n-dot-l",
        "--terms",
        "diffuse",
    ],
];

/// The message ids (`[ UNASSIGNED-BestPractices-… ]`) in one run's stderr.
fn message_ids(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter(|line| line.contains(": validation layer: "))
        .filter_map(|line| {
            let (_, rest) = line.split_once("[ ")?;
            let (id, _) = rest.split_once(" ]")?;
            Some(id.to_string())
        })
        .collect()
}

/// Runs `vkphong ARGS` with the best-practices checks on; returns the message ids it printed,
/// failing on a validation error or an unsuccessful exit.
fn run_checked(args: &[&str]) -> BTreeSet<String> {
    let output = harness::output_retrying_refused(|| {
        let mut command = crate::common::vkphong_command();
        command
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("VKPHONG_VALIDATION", "1")
            .env(
                "VK_LAYER_ENABLES",
                "VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT",
            );
        command
    });
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{args:?}: {stderr}");
    assert!(!stderr.contains("Validation Error"), "{args:?}: {stderr}");
    message_ids(&stderr).into_iter().collect()
}

/// Fails unless the checks ran and every id seen is explained in docs/reliability.md.
fn assert_documented(seen: &BTreeSet<String>) {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reliability.md"))
        .unwrap();
    // Proof that the checks were on: enabling VK_EXT_debug_utils always draws this one.
    assert!(
        seen.contains("UNASSIGNED-BestPractices-vkCreateInstance-specialuse-extension-debugging"),
        "best-practices checks did not run: {seen:?}"
    );
    let undocumented: Vec<&String> = seen.iter().filter(|id| !docs.contains(*id)).collect();
    assert!(
        undocumented.is_empty(),
        "best-practices warnings not explained in docs/reliability.md: {undocumented:?}"
    );
}

#[test]
fn offscreen_best_practices_warnings_are_all_documented() {
    let out = std::env::temp_dir().join(format!("vkphong-bp-{}.png", std::process::id()));
    let out = out.to_str().unwrap();
    let mut seen = BTreeSet::new();
    for scene in SCENES {
        let mut args = vec!["render", "--width", "64", "--height", "48", "--out", out];
        args.extend(scene);
        seen.extend(run_checked(&args));
    }
    let _ = std::fs::remove_file(out);
    assert_documented(&seen);
}

/// A window run with a resize storm (swapchain recreation) and every shading model and view
/// cycled by keys. Needs a display, like the window tests: `#[ignore]`d, `make test` runs it
/// under Xvfb; without a display it fails and says so.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn window_best_practices_warnings_are_all_documented() {
    let _display = harness::require_x11();
    let args = [
        "window",
        "--validate",
        "--frames",
        "40",
        "--resize-storm",
        "3",
        "--width",
        "200",
        "--height",
        "150",
        "--keys",
        "g,g,g,v,v,v,v",
    ];
    assert_documented(&run_checked(&args));
}
