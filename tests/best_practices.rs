//! The Khronos layer's best-practices checks on the offscreen scenes: every warning they give
//! must be one that docs/reliability.md lists as deliberate, with its reason.
//!
//! The checks are switched on through the layer's `VK_LAYER_ENABLES` setting
//! (`VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT`) in the environment of `vkphong
//! render`, which prints each validation message on stderr.

use std::collections::BTreeSet;
use std::process::Command;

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
        .filter(|line| line.starts_with("vkphong: validation"))
        .filter_map(|line| {
            let (_, rest) = line.split_once("[ ")?;
            let (id, _) = rest.split_once(" ]")?;
            Some(id.to_string())
        })
        .collect()
}

#[test]
fn best_practices_warnings_are_all_documented() {
    let root = env!("CARGO_MANIFEST_DIR");
    let docs = std::fs::read_to_string(format!("{root}/docs/reliability.md")).unwrap();
    let out = std::env::temp_dir().join(format!("vkphong-bp-{}.png", std::process::id()));
    let mut seen = BTreeSet::new();
    for scene in SCENES {
        let output = Command::new(env!("CARGO_BIN_EXE_vkphong"))
            .args(["render", "--width", "64", "--height", "48", "--out"])
            .arg(&out)
            .args(scene)
            .current_dir(root)
            .env("VKPHONG_VALIDATION", "1")
            .env(
                "VK_LAYER_ENABLES",
                "VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT",
            )
            .output()
            .expect("run vkphong");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{scene:?}: {stderr}");
        assert!(!stderr.contains("Validation Error"), "{scene:?}: {stderr}");
        seen.extend(message_ids(&stderr));
    }
    let _ = std::fs::remove_file(&out);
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
