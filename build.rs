//! Turns every GLSL shader in `shaders/` into SPIR-V at build time.
//!
//! One `.spv` per shader lands in `OUT_DIR` and is embedded by `src/shaders.rs` with
//! `include_bytes!`. `*.glsl` files are not compiled on their own: they are `#include`d
//! (GL_GOOGLE_include_directive), resolved beside the including file.
//!
//! The SPIR-V comes the first of these ways that applies:
//! 1. the `build-glslang` feature: the `shaderc` crate compiles in process. It builds glslang
//!    from source, unless the checkout's `.ci/choose-shaderc` pointed it at Debian's static
//!    libraries;
//! 2. a `glslc` (shaderc's command-line compiler, the same glslang front end): the one
//!    `VKPHONG_GLSLC` names, or `glslc` on `PATH` when it runs. `make` installs it, so a
//!    student's shader edit fails the build with `shaders/FILE:LINE: error: …`, the way a C
//!    compiler would;
//! 3. no compiler (a machine with a Rust toolchain alone, docs.rs, or `VKPHONG_SHADERS=shipped`):
//!    the SPIR-V the package ships in `shaders/spirv/`, after checking that `shaders/` still
//!    holds the GLSL it was made from (`shaders/spirv/SOURCES`). A GLSL file that changed
//!    since fails the build and says so. `make spirv` compiles them again and rewrites the
//!    manifest; `tests/commands/spirv.rs` fails while they are stale.

use std::path::{Path, PathBuf};

#[path = "shaders/spirv/manifest.rs"]
mod manifest;

fn main() {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=shaders");
    for variable in ["DOCS_RS", "VKPHONG_GLSLC", "VKPHONG_SHADERS", "PATH"] {
        println!("cargo:rerun-if-env-changed={variable}");
    }
    // Which way this checkout builds glslang (`.ci/choose-shaderc` writes it into the
    // git-ignored .cargo/config.toml): `vkphong info` prints it.
    println!("cargo:rerun-if-env-changed=VKPHONG_SHADERC_BUILD");
    let source = choose_source();
    println!(
        "cargo:rustc-env=VKPHONG_SHADERC_BUILD={}",
        source.describe()
    );
    let result = match &source {
        Source::Shipped => copy_shipped(Path::new("shaders"), &out_dir),
        _ => compile_all(Path::new("shaders"), &out_dir, &source),
    };
    if let Err(message) = result {
        eprintln!("{message}");
        std::process::exit(1);
    }
}

/// Where this build's SPIR-V comes from (the module comment's three ways).
enum Source {
    #[cfg_attr(not(feature = "build-glslang"), allow(dead_code))]
    Shaderc,
    Glslc(PathBuf),
    Shipped,
}

impl Source {
    /// The line `vkphong info` prints as the shader compiler of this build.
    fn describe(&self) -> String {
        match self {
            Source::Shaderc => std::env::var("VKPHONG_SHADERC_BUILD")
                .unwrap_or_else(|_| "the shaderc crate, glslang built from source".to_string()),
            Source::Glslc(glslc) => format!("the system's {}", glslc.display()),
            Source::Shipped => "none: the SPIR-V shipped in shaders/spirv/".to_string(),
        }
    }
}

fn choose_source() -> Source {
    let forced_shipped = std::env::var("VKPHONG_SHADERS").is_ok_and(|v| v == "shipped");
    if forced_shipped || std::env::var_os("DOCS_RS").is_some() {
        return Source::Shipped;
    }
    if cfg!(feature = "build-glslang") {
        return Source::Shaderc;
    }
    // A compiler the user names is used, and its failure to run is an error; `glslc` from
    // PATH only when it answers.
    if let Some(named) = std::env::var_os("VKPHONG_GLSLC").filter(|v| !v.is_empty()) {
        return Source::Glslc(PathBuf::from(named));
    }
    let runs = std::process::Command::new("glslc")
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success());
    if runs {
        Source::Glslc(PathBuf::from("glslc"))
    } else {
        Source::Shipped
    }
}

/// The stage files of `dir`, sorted.
fn stage_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| shader_kind(path).is_some())
        .collect();
    entries.sort();
    Ok(entries)
}

fn spv_name(path: &Path) -> Result<String, String> {
    let file_name = path
        .file_name()
        .ok_or_else(|| format!("{}: no file name", path.display()))?;
    Ok(format!("{}.spv", file_name.to_string_lossy()))
}

fn compile_all(dir: &Path, out_dir: &Path, source: &Source) -> Result<(), String> {
    let compile = compiler(source)?;
    let mut errors = Vec::new();
    for path in &stage_files(dir)? {
        println!("cargo:rerun-if-changed={}", path.display());
        let written = compile(path).and_then(|words| {
            let out = out_dir.join(spv_name(path)?);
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

/// Copies `dir/spirv/NAME.spv` for each stage file of `dir`, once the manifest says that
/// `dir` holds the GLSL they were compiled from.
fn copy_shipped(dir: &Path, out_dir: &Path) -> Result<(), String> {
    manifest::check(dir)?;
    let shipped = dir.join("spirv");
    for path in stage_files(dir)? {
        let name = spv_name(&path)?;
        let from = shipped.join(&name);
        let to = out_dir.join(&name);
        std::fs::copy(&from, &to).map_err(|e| format!("{}: {e}", from.display()))?;
    }
    Ok(())
}

/// A shader file → its SPIR-V bytes.
type Compile = Box<dyn Fn(&Path) -> Result<Vec<u8>, String>>;

fn compiler(source: &Source) -> Result<Compile, String> {
    match source {
        #[cfg(feature = "build-glslang")]
        Source::Shaderc => {
            let compiler = shaderc::Compiler::new()
                .map_err(|e| format!("cannot create the shaderc compiler: {e}"))?;
            Ok(Box::new(move |path| compile_one(&compiler, path)))
        }
        Source::Glslc(glslc) => {
            let glslc = glslc.clone();
            Ok(Box::new(move |path| compile_with_glslc(&glslc, path)))
        }
        _ => Err("no shader compiler chosen".to_string()),
    }
}

/// Runs `glslc` with [`manifest::GLSLC_FLAGS`], the flags [`compile_one`] gives the shaderc
/// crate (and that src/shader_compiler.rs gives it at run time).
fn compile_with_glslc(glslc: &Path, path: &Path) -> Result<Vec<u8>, String> {
    let output = std::process::Command::new(glslc)
        .args(manifest::GLSLC_FLAGS)
        .args(["-o", "-"])
        .arg(path)
        .output()
        .map_err(|e| {
            format!(
                "cannot run {} (VKPHONG_GLSLC) to compile the shaders: {e}\nSet VKPHONG_GLSLC \
                 to a glslc binary, or leave it unset to use glslc from PATH or, without one, \
                 the SPIR-V shipped in shaders/spirv/.",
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
