//! The shipped SPIR-V's manifest: which GLSL each `shaders/spirv/*.spv` was compiled from.
//!
//! Not a module of the library: `build.rs` and `tests/commands/spirv.rs` both include this
//! file with `#[path]`, so that the build and the test that keeps `shaders/spirv/` current
//! agree on one hash, one file format and one set of compiler flags.
//!
//! `shaders/spirv/SOURCES` has one line per file of `shaders/` (each stage file and each
//! `#include`d `.glsl`): its FNV-1a 64-bit hash in hex, two spaces, its name. FNV-1a is a
//! change detector here, not a security measure: it tells a build without a shader compiler
//! that the GLSL is no longer what the shipped SPIR-V was made from, and it needs no crate in
//! every user's build.

use std::path::Path;

/// The manifest's file name, inside `shaders/spirv/`.
pub const MANIFEST: &str = "SOURCES";

/// The flags every compile of a stage file gets, in `build.rs` (glslc or the shaderc crate's
/// equivalent options) and at run time (`src/shader_compiler.rs`): Vulkan 1.1 SPIR-V, warnings
/// as errors. `#include "x.glsl"` resolves beside the including file in every case.
pub const GLSLC_FLAGS: [&str; 2] = ["--target-env=vulkan1.1", "-Werror"];

/// FNV-1a, 64 bits.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &byte in bytes {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// Whether a file of `shaders/` is GLSL the SPIR-V depends on: a stage file or an include.
pub fn is_glsl_source(name: &str) -> bool {
    [".vert", ".frag", ".glsl"]
        .iter()
        .any(|extension| name.ends_with(extension))
}

/// The manifest `dir` (the `shaders/` folder) calls for now, sorted by name.
pub fn manifest_of(dir: &Path) -> Result<String, String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|entry| entry.ok())
        .filter(|entry| entry.path().is_file())
        .filter_map(|entry| entry.file_name().into_string().ok())
        .filter(|name| is_glsl_source(name))
        .collect();
    names.sort();
    let mut manifest = String::new();
    for name in names {
        let path = dir.join(&name);
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        manifest.push_str(&format!("{:016x}  {name}\n", fnv1a64(&bytes)));
    }
    Ok(manifest)
}

/// The lines of `expected` and `actual` that differ, as the names of the files they are about
/// (changed, added or removed), sorted.
pub fn changed_files(expected: &str, actual: &str) -> Vec<String> {
    let lines = |text: &str| -> std::collections::BTreeSet<String> {
        text.lines().map(str::to_string).collect()
    };
    let (expected, actual) = (lines(expected), lines(actual));
    let mut names: Vec<String> = expected
        .symmetric_difference(&actual)
        .filter_map(|line| line.split_once("  ").map(|(_, name)| name.to_string()))
        .collect();
    names.sort();
    names.dedup();
    names
}

/// Checks that `dir` (the `shaders/` folder) still holds the GLSL that `dir/spirv/`'s SPIR-V
/// was compiled from; the error names each file that changed, appeared or went away.
pub fn check(dir: &Path) -> Result<(), String> {
    let shipped = dir.join("spirv");
    let manifest_path = shipped.join(MANIFEST);
    let recorded = std::fs::read_to_string(&manifest_path)
        .map_err(|e| format!("{}: {e}", manifest_path.display()))?;
    let changed = changed_files(&recorded, &manifest_of(dir)?);
    if changed.is_empty() {
        return Ok(());
    }
    let names: Vec<String> = changed
        .iter()
        .map(|name| dir.join(name).display().to_string())
        .collect();
    Err(format!(
        "error: {} changed since the SPIR-V in {} was compiled, and this build has no shader \
         compiler to compile it again.\nInstall glslc (Debian/Ubuntu: apt-get install glslc), \
         set VKPHONG_GLSLC to a glslc binary, or build with the feature build-glslang; \
         `make spirv` then updates {}.",
        names.join(", "),
        shipped.display(),
        shipped.display()
    ))
}
