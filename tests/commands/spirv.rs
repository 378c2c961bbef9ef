//! The SPIR-V the package ships in `shaders/spirv/` (what a build without a shader compiler
//! embeds, see build.rs) is what `shaders/` compiles to now, and its manifest names the GLSL
//! of `shaders/` now. `make spirv` (`VKPHONG_UPDATE_SPIRV=1` on these tests) rewrites both
//! from glslc's output; review the diff.
//!
//! The mistake each catches: a shader edited without `make spirv`, which would give a user
//! who installs with a Rust toolchain alone the old shaders, or a build that fails.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../shaders/spirv/manifest.rs"]
mod manifest;

fn shaders() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")
}

fn updating() -> bool {
    std::env::var_os("VKPHONG_UPDATE_SPIRV").is_some()
}

const STALE: &str = "run `make spirv` and commit shaders/spirv/";

#[test]
fn the_manifest_names_the_glsl_in_shaders_now() {
    let current = manifest::manifest_of(&shaders()).unwrap();
    let path = shaders().join("spirv").join(manifest::MANIFEST);
    if updating() {
        std::fs::write(&path, &current).unwrap();
        return;
    }
    let recorded = std::fs::read_to_string(&path).unwrap();
    assert!(
        current.lines().count() >= 4,
        "the stage files and lighting.glsl: {current}"
    );
    assert_eq!(
        manifest::changed_files(&recorded, &current),
        Vec::<String>::new(),
        "these files of shaders/ are not what shaders/spirv/ was compiled from: {STALE}"
    );
    manifest::check(&shaders()).unwrap();
}

/// Each stage file compiled by glslc, with build.rs's flags, from the crate root (so the
/// paths are build.rs's): its bytes.
fn glslc(stage_file: &str) -> Vec<u8> {
    let compiler = std::env::var_os("VKPHONG_GLSLC").unwrap_or_else(|| "glslc".into());
    let output = Command::new(&compiler)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(manifest::GLSLC_FLAGS)
        .args(["-o", "-"])
        .arg(format!("shaders/{stage_file}"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler:?} (make deps installs glslc): {e}"));
    assert!(
        output.status.success(),
        "{stage_file}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output.stdout
}

#[test]
fn each_shipped_spirv_is_what_glslc_compiles_now() {
    let mut stage_files: Vec<String> = std::fs::read_dir(shaders())
        .unwrap()
        .filter_map(|entry| entry.unwrap().file_name().into_string().ok())
        .filter(|name| name.ends_with(".vert") || name.ends_with(".frag"))
        .collect();
    stage_files.sort();
    assert_eq!(
        stage_files,
        ["flat.frag", "phong.frag", "vertextransform.vert"]
    );
    for stage_file in &stage_files {
        let compiled = glslc(stage_file);
        let path = shaders().join("spirv").join(format!("{stage_file}.spv"));
        if updating() {
            std::fs::write(&path, &compiled).unwrap();
            continue;
        }
        let shipped = std::fs::read(&path).unwrap_or_else(|e| panic!("{path:?}: {e}: {STALE}"));
        assert_eq!(
            &shipped[..4],
            &[0x03, 0x02, 0x23, 0x07],
            "SPIR-V's magic number"
        );
        assert!(
            shipped == compiled,
            "{stage_file}: the shipped SPIR-V ({} bytes) is not what glslc compiles now ({} bytes): {STALE}",
            shipped.len(),
            compiled.len()
        );
    }
    let shipped: Vec<String> = std::fs::read_dir(shaders().join("spirv"))
        .unwrap()
        .filter_map(|entry| entry.unwrap().file_name().into_string().ok())
        .filter(|name| name.ends_with(".spv"))
        .collect();
    assert_eq!(
        shipped.len(),
        stage_files.len(),
        "no .spv without its GLSL: {shipped:?}"
    );
}

/// What a build without a compiler does with a changed shader: the check fails and names the
/// file, and it passes on an unchanged copy.
#[test]
fn a_changed_shader_fails_the_check_with_its_name() {
    let copy = tempfile::tempdir().unwrap();
    std::fs::create_dir(copy.path().join("spirv")).unwrap();
    crate::common::copy_shaders_into(copy.path());
    let manifest_path = Path::new("spirv").join(manifest::MANIFEST);
    std::fs::copy(
        shaders().join(&manifest_path),
        copy.path().join(&manifest_path),
    )
    .unwrap();
    manifest::check(copy.path()).expect("an unchanged copy passes");

    let lighting = copy.path().join("lighting.glsl");
    let mut text = std::fs::read_to_string(&lighting).unwrap();
    text.push_str("\n// an edit\n");
    std::fs::write(&lighting, text).unwrap();
    let error = manifest::check(copy.path()).unwrap_err();
    assert!(error.contains("lighting.glsl changed"), "{error}");
    assert!(!error.contains("phong.frag"), "{error}");
    assert!(error.contains("apt-get install glslc"), "{error}");

    std::fs::write(copy.path().join("extra.frag"), "void main() {}\n").unwrap();
    let error = manifest::check(copy.path()).unwrap_err();
    assert!(error.contains("extra.frag"), "{error}");
}
