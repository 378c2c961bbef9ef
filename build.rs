//! Compiles every GLSL shader in `shaders/` to SPIR-V at build time with shaderc (glslang).
//!
//! One `.spv` per shader lands in `OUT_DIR` and is embedded by `src/shaders.rs` with
//! `include_bytes!`. A GLSL error fails the build and prints `shaders/FILE:LINE: error: …`,
//! the way a C compiler would. `*.glsl` files are not compiled on their own: they are
//! `#include`d (GL_GOOGLE_include_directive), resolved beside the including file.

use std::path::{Path, PathBuf};

fn main() {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=shaders");
    // Which way this checkout builds glslang (`.ci/choose-shaderc` writes it into the
    // git-ignored .cargo/config.toml): `vkphong info` prints it.
    println!("cargo:rerun-if-env-changed=VKPHONG_SHADERC_BUILD");
    let shaderc_build = std::env::var("VKPHONG_SHADERC_BUILD")
        .unwrap_or_else(|_| "built from source by shaderc-sys".to_string());
    println!("cargo:rustc-env=VKPHONG_SHADERC_BUILD={shaderc_build}");
    if let Err(message) = compile_all(Path::new("shaders"), &out_dir) {
        eprintln!("{message}");
        std::process::exit(1);
    }
}

fn compile_all(dir: &Path, out_dir: &Path) -> Result<(), String> {
    let compiler =
        shaderc::Compiler::new().map_err(|e| format!("cannot create the shaderc compiler: {e}"))?;
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| shader_kind(path).is_some())
        .collect();
    entries.sort();
    let mut errors = Vec::new();
    for path in &entries {
        println!("cargo:rerun-if-changed={}", path.display());
        if let Err(message) = compile_one(&compiler, path, out_dir) {
            errors.push(message);
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("\n"))
    }
}

fn shader_kind(path: &Path) -> Option<shaderc::ShaderKind> {
    match path.extension()?.to_str()? {
        "vert" => Some(shaderc::ShaderKind::Vertex),
        "frag" => Some(shaderc::ShaderKind::Fragment),
        _ => None,
    }
}

fn compile_one(compiler: &shaderc::Compiler, path: &Path, out_dir: &Path) -> Result<(), String> {
    let source = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let kind = shader_kind(path).ok_or_else(|| format!("{}: unknown stage", path.display()))?;
    let mut options = shaderc::CompileOptions::new()
        .map_err(|e| format!("cannot create shaderc options: {e}"))?;
    options.set_target_env(
        shaderc::TargetEnv::Vulkan,
        shaderc::EnvVersion::Vulkan1_1 as u32,
    );
    options.set_warnings_as_errors();
    // `#include "lighting.glsl"` resolves beside the including file, as a C compiler's
    // quoted include does. The runtime compiler (src/shader_compiler.rs, glslc) uses the same
    // target, the same warnings-as-errors and the same include rule.
    options.set_include_callback(|requested, _kind, requesting, _depth| {
        let path = Path::new(requesting)
            .parent()
            .unwrap_or(Path::new(""))
            .join(requested);
        let content = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot include {}: {e}", path.display()))?;
        Ok(shaderc::ResolvedInclude {
            resolved_name: path.display().to_string(),
            content,
        })
    });
    // glslang reports errors as "NAME:LINE: error: …" using the name given here, so pass the
    // path relative to the crate root: the message then reads like a compiler's.
    let name = path.display().to_string();
    let artifact = compiler
        .compile_into_spirv(&source, kind, &name, "main", Some(&options))
        .map_err(|e| format!("shader compilation failed:\n{e}"))?;
    let file_name = path
        .file_name()
        .ok_or_else(|| format!("{}: no file name", path.display()))?;
    let out = out_dir.join(format!("{}.spv", file_name.to_string_lossy()));
    std::fs::write(&out, artifact.as_binary_u8()).map_err(|e| format!("{}: {e}", out.display()))
}
