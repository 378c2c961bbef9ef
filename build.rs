//! Compiles every GLSL shader in `shaders/` to SPIR-V at build time with glslang.
//!
//! One `.spv` per shader lands in `OUT_DIR` and is embedded by `src/shaders.rs` with
//! `include_bytes!`. A GLSL error fails the build and prints `shaders/FILE:LINE: error: …`,
//! the way a C compiler would. `*.glsl` files are not compiled on their own: they are
//! `#include`d (GL_GOOGLE_include_directive), resolved beside the including file.
//!
//! glslang comes one of three ways, chosen here:
//! - the `build-glslang` feature (on by default): the `shaderc` crate, in process. It builds
//!   glslang from source, unless the checkout's `.ci/choose-shaderc` pointed it at Debian's
//!   static libraries;
//! - without that feature: the system's `glslc` (shaderc's command-line compiler, the same
//!   glslang front end; `VKPHONG_GLSLC` names another binary), with the same target,
//!   strictness and include rule. `cargo install vkphong --no-default-features --features
//!   window,cli` then needs no source build of glslang where `glslc` is installed;
//! - on docs.rs (`DOCS_RS` set): no compiler at all. The documentation does not run the
//!   shaders, so each `.spv` is an empty file, and the build needs neither glslang nor network.

use std::path::{Path, PathBuf};

fn main() {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-env-changed=DOCS_RS");
    println!("cargo:rerun-if-env-changed=VKPHONG_GLSLC");
    // Which way this checkout builds glslang (`.ci/choose-shaderc` writes it into the
    // git-ignored .cargo/config.toml): `vkphong info` prints it.
    println!("cargo:rerun-if-env-changed=VKPHONG_SHADERC_BUILD");
    let shaderc_build = if std::env::var_os("DOCS_RS").is_some() {
        "none: a docs.rs build, whose shaders are empty".to_string()
    } else if cfg!(feature = "build-glslang") {
        std::env::var("VKPHONG_SHADERC_BUILD")
            .unwrap_or_else(|_| "built from source by shaderc-sys".to_string())
    } else {
        format!(
            "the system's {} (no build-glslang feature)",
            glslc().display()
        )
    };
    println!("cargo:rustc-env=VKPHONG_SHADERC_BUILD={shaderc_build}");
    if let Err(message) = compile_all(Path::new("shaders"), &out_dir) {
        eprintln!("{message}");
        std::process::exit(1);
    }
}

/// The command-line compiler used without the `build-glslang` feature.
fn glslc() -> PathBuf {
    std::env::var_os("VKPHONG_GLSLC")
        .filter(|v| !v.is_empty())
        .map_or_else(|| PathBuf::from("glslc"), PathBuf::from)
}

fn compile_all(dir: &Path, out_dir: &Path) -> Result<(), String> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| shader_kind(path).is_some())
        .collect();
    entries.sort();
    let compile = compiler()?;
    let mut errors = Vec::new();
    for path in &entries {
        println!("cargo:rerun-if-changed={}", path.display());
        let spirv = compile(path);
        let written = spirv.and_then(|words| {
            let file_name = path
                .file_name()
                .ok_or_else(|| format!("{}: no file name", path.display()))?;
            let out = out_dir.join(format!("{}.spv", file_name.to_string_lossy()));
            std::fs::write(&out, words).map_err(|e| format!("{}: {e}", out.display()))
        });
        if let Err(message) = written {
            errors.push(message);
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("\n"))
    }
}

/// A shader file → its SPIR-V bytes, by the way `main`'s doc comment describes.
type Compile = Box<dyn Fn(&Path) -> Result<Vec<u8>, String>>;

fn compiler() -> Result<Compile, String> {
    if std::env::var_os("DOCS_RS").is_some() {
        return Ok(Box::new(|_| Ok(Vec::new())));
    }
    #[cfg(feature = "build-glslang")]
    {
        let compiler = shaderc::Compiler::new()
            .map_err(|e| format!("cannot create the shaderc compiler: {e}"))?;
        Ok(Box::new(move |path| compile_one(&compiler, path)))
    }
    #[cfg(not(feature = "build-glslang"))]
    Ok(Box::new(|path| compile_with_glslc(&glslc(), path)))
}

/// Runs `glslc` with the flags [`compile_one`] gives the shaderc crate (and that
/// src/shader_compiler.rs gives it at run time).
#[cfg(not(feature = "build-glslang"))]
fn compile_with_glslc(glslc: &Path, path: &Path) -> Result<Vec<u8>, String> {
    let output = std::process::Command::new(glslc)
        .arg("--target-env=vulkan1.1")
        .arg("-Werror")
        .args(["-o", "-"])
        .arg(path)
        .output()
        .map_err(|e| {
            format!(
                "cannot run {} to compile the shaders: {e}\nInstall glslc (Debian: apt-get install glslc), \
                 set VKPHONG_GLSLC to a glslc binary, or build with the default feature \
                 build-glslang (which builds glslang from source).",
                glslc.display()
            )
        })?;
    if output.status.success() {
        Ok(output.stdout)
    } else {
        Err(format!(
            "shader compilation failed:\n{}",
            String::from_utf8_lossy(&output.stderr).trim_end()
        ))
    }
}

/// The pipeline stage a file is for, by its extension (as glslc infers it too).
#[derive(Clone, Copy)]
enum Stage {
    Vertex,
    Fragment,
}

fn shader_kind(path: &Path) -> Option<Stage> {
    match path.extension()?.to_str()? {
        "vert" => Some(Stage::Vertex),
        "frag" => Some(Stage::Fragment),
        _ => None,
    }
}

#[cfg(feature = "build-glslang")]
fn compile_one(compiler: &shaderc::Compiler, path: &Path) -> Result<Vec<u8>, String> {
    let source = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let kind = match shader_kind(path) {
        Some(Stage::Vertex) => shaderc::ShaderKind::Vertex,
        Some(Stage::Fragment) => shaderc::ShaderKind::Fragment,
        None => return Err(format!("{}: unknown stage", path.display())),
    };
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
    Ok(artifact.as_binary_u8().to_vec())
}
