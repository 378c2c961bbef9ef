//! Compiling GLSL at run time, for live shader reload: `shaders/*.vert|frag` → SPIR-V words.
//!
//! Owns nothing. [`compile_glsl`] runs `glslc`, the command-line compiler of the shaderc
//! project (the same glslang front end that `build.rs` links through the `shaderc` crate),
//! with the flags `build.rs` uses: Vulkan 1.1 target, warnings are errors, `#include "…"`
//! resolved beside the including file. Errors come back as [`Diagnostic`]s that print as
//! `file:line: message`, the way a C compiler's do.
//!
//! Why a subprocess and not the `shaderc` crate in process: the crate is already a
//! build-dependency, but as a normal dependency cargo builds it as a second unit (build
//! dependencies are built without debug info, normal ones with it), and that unit compiles
//! glslang, the slowest part of a build, from source a second time in every fresh target
//! directory and profile, CI included (docs/performance.md#numbers-behind-code-comments).
//! `glslc` is one Debian package (`.ci/install-deps` installs it); set `VKPHONG_GLSLC` to use
//! another binary.
//!
//! ```no_run
//! use std::path::Path;
//! use vkphong::shader_compiler;
//!
//! match shader_compiler::compile_program(Path::new("shaders")) {
//!     Ok(program) => println!("{} vertex words", program.vertex().len()),
//!     Err(error) => eprintln!("{error}"), // shaders/phong.frag:42: error: …
//! }
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::shaders::{self, Diagnostic, ShaderError, ShaderProgram, ShaderStage};

/// The course program's vertex shader, relative to a shader directory.
pub const VERTEX_SHADER: &str = "vertextransform.vert";
/// The course program's fragment shader, relative to a shader directory.
pub const FRAGMENT_SHADER: &str = "phong.frag";
/// Every file [`compile_program`] reads, relative to a shader directory: what a file watch
/// for live reload watches (the two stages and the `lighting.glsl` both include).
pub const PROGRAM_SOURCES: [&str; 3] = [VERTEX_SHADER, FRAGMENT_SHADER, "lighting.glsl"];

/// The `shaders/` directory of the checkout this crate was built from, for the tests. The
/// binary never uses it: an installed `vkphong` may run on a machine where that folder does
/// not exist, so the window's live reload takes `--shaders DIR` or `./shaders`
/// ([`crate::window::LiveShaders::choose`]).
pub fn source_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")
}

/// The compiler to run: `$VKPHONG_GLSLC`, or `glslc` from `PATH`.
pub fn compiler() -> PathBuf {
    std::env::var_os("VKPHONG_GLSLC")
        .filter(|s| !s.is_empty())
        .map_or_else(|| PathBuf::from("glslc"), PathBuf::from)
}

/// Compiles one `.vert` or `.frag` file to SPIR-V words.
///
/// Errors name the file as `path` is written (pass `shaders/phong.frag`, get
/// `shaders/phong.frag:42: …`) and an included file by its path beside the includer.
pub fn compile_glsl(path: &Path) -> Result<Vec<u32>, ShaderError> {
    compile_glsl_with(&compiler(), path)
}

/// [`compile_glsl`] with a chosen `glslc` binary.
pub fn compile_glsl_with(compiler: &Path, path: &Path) -> Result<Vec<u32>, ShaderError> {
    let shown = path.display().to_string();
    let Some(stage) = ShaderStage::from_path(path) else {
        return Err(ShaderError::UnknownStage { path: shown });
    };
    let output = Command::new(compiler)
        .arg(format!("-fshader-stage={}", stage.glslc_name()))
        // The same target and strictness as build.rs.
        .arg("--target-env=vulkan1.1")
        .arg("-Werror")
        .args(["-o", "-"])
        .arg(path)
        .output()
        .map_err(|cause| ShaderError::CompilerMissing {
            compiler: compiler.display().to_string(),
            cause,
        })?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        let mut diagnostics = parse_diagnostics(&stderr, &shown);
        if diagnostics.is_empty() {
            diagnostics.push(Diagnostic {
                file: shown.clone(),
                line: None,
                message: format!("the compiler failed ({}) without a message", output.status),
            });
        }
        return Err(ShaderError::Compile {
            path: shown,
            diagnostics,
        });
    }
    spirv_words(&output.stdout, stage)
}

/// Compiles `dir/vertextransform.vert` and `dir/phong.frag` into a program.
pub fn compile_program(dir: &Path) -> Result<ShaderProgram, ShaderError> {
    let vertex = compile_glsl(&dir.join(VERTEX_SHADER))?;
    let fragment = compile_glsl(&dir.join(FRAGMENT_SHADER))?;
    ShaderProgram::new(vertex, fragment)
}

/// The compiler's output as SPIR-V words ([`shaders::words`]: whole words, magic number
/// first).
fn spirv_words(bytes: &[u8], stage: ShaderStage) -> Result<Vec<u32>, ShaderError> {
    shaders::words(bytes).map_err(|error| ShaderError::InvalidSpirv {
        stage,
        reason: format!("the compiler's output ({} bytes): {error}", bytes.len()),
    })
}

/// Reads glslang's messages (`FILE:LINE: error: …`) from compiler output. Lines without a
/// location are attributed to `fallback_file`; the closing "N errors generated." is dropped.
pub fn parse_diagnostics(text: &str, fallback_file: &str) -> Vec<Diagnostic> {
    text.lines()
        .map(str::trim_end)
        .filter(|line| !line.is_empty() && !line.ends_with(" generated."))
        .map(|line| {
            located(line).unwrap_or_else(|| Diagnostic {
                file: fallback_file.to_string(),
                line: None,
                message: line.to_string(),
            })
        })
        .collect()
}

/// `FILE:LINE: MESSAGE`, where LINE is the first all-digit field between colons.
fn located(line: &str) -> Option<Diagnostic> {
    let mut start = 0;
    while let Some(offset) = line[start..].find(':') {
        let colon = start + offset;
        let rest = &line[colon + 1..];
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        if digits > 0 && rest[digits..].starts_with(':') && colon > 0 {
            return Some(Diagnostic {
                file: line[..colon].to_string(),
                line: rest[..digits].parse().ok(),
                message: rest[digits + 1..].trim_start().to_string(),
            });
        }
        start = colon + 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::SPIRV_MAGIC;

    #[test]
    fn glslang_messages_become_file_line_diagnostics() {
        let text = "shaders/phong.frag:42: error: 'colour' : undeclared identifier\n\
                    shaders/lighting.glsl:7: warning: something\n\
                    glslc: error: cannot open input file: 'x.frag'\n\
                    2 errors generated.\n";
        let diagnostics = parse_diagnostics(text, "shaders/phong.frag");
        assert_eq!(diagnostics.len(), 3, "{diagnostics:?}");
        assert_eq!(
            diagnostics[0].to_string(),
            "shaders/phong.frag:42: error: 'colour' : undeclared identifier"
        );
        assert_eq!(diagnostics[1].file, "shaders/lighting.glsl");
        assert_eq!(diagnostics[1].line, Some(7));
        assert_eq!(diagnostics[2].line, None);
        assert_eq!(diagnostics[2].file, "shaders/phong.frag");
    }

    #[test]
    fn the_program_sources_exist_and_the_summary_is_one_line() {
        for name in PROGRAM_SOURCES {
            assert!(source_dir().join(name).is_file(), "{name}");
        }
        let error = ShaderError::Compile {
            path: "a.frag".into(),
            diagnostics: parse_diagnostics("a.frag:1: error: x\na.frag:2: error: y\n", "a.frag"),
        };
        assert_eq!(error.summary(), "a.frag:1: error: x");
        assert_eq!(error.to_string().lines().count(), 2);
    }

    #[test]
    fn non_spirv_output_is_rejected() {
        assert!(spirv_words(&[1, 2, 3], ShaderStage::Vertex).is_err());
        assert!(spirv_words(&[0; 8], ShaderStage::Fragment).is_err());
        let magic = SPIRV_MAGIC.to_le_bytes();
        assert_eq!(
            spirv_words(&magic, ShaderStage::Fragment).unwrap(),
            vec![SPIRV_MAGIC]
        );
    }
}
