//! The SPIR-V that `build.rs` compiled from `shaders/`, embedded in the binary, and the
//! [`ShaderProgram`] a pipeline is built from, and what can be wrong with a shader
//! ([`ShaderError`]).
//!
//! SPIR-V is a stream of 32-bit words; `include_bytes!` only promises byte alignment, so the
//! words are copied out with [`ash::util::read_spv`], which also checks the magic number.

use std::fmt;

use crate::names::{self, Named};

/// `shaders/vertextransform.vert` (with `shaders/lighting.glsl` included).
pub const VERTEXTRANSFORM_VERT: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/vertextransform.vert.spv"));
/// `shaders/phong.frag` (with `shaders/lighting.glsl` included).
pub const PHONG_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/phong.frag.spv"));
/// `shaders/flat.frag`: a constant colour, for the benchmark.
pub const FLAT_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/flat.frag.spv"));

/// Which fragment shader a pipeline uses.
///
/// `Flat` is the benchmark's constant colour, not flat *shading*: flat shading is
/// [`crate::ShadingModel::Flat`], a specialization of the course program.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FragmentShader {
    /// `phong.frag`: the course program, specialised by the shading model and the view
    /// (`--shading`, `--view`).
    #[default]
    Phong,
    /// `flat.frag`: constant colour (the diffuse colour), for measuring the cost of the Phong
    /// equation.
    Flat,
}

impl Named for FragmentShader {
    const ALL: &'static [Self] = &[FragmentShader::Phong, FragmentShader::Flat];

    fn name(self) -> &'static str {
        match self {
            FragmentShader::Phong => "phong",
            FragmentShader::Flat => "flat",
        }
    }

    fn help(self) -> &'static str {
        match self {
            FragmentShader::Phong => {
                "`phong.frag`: the course program, specialised by the shading model and the view \
                 (`--shading`, `--view`)"
            }
            FragmentShader::Flat => {
                "`flat.frag`: constant colour (the diffuse colour), for measuring the cost of the \
                 Phong equation"
            }
        }
    }
}

names::impl_from_str_and_display!(FragmentShader);

/// `flat.frag` as SPIR-V words, decoded from [`FLAT_FRAG`] the first time a pipeline
/// asks for it and kept for the life of the process.
pub fn flat_fragment() -> &'static [u32] {
    static WORDS: std::sync::OnceLock<Vec<u32>> = std::sync::OnceLock::new();
    WORDS.get_or_init(|| words(FLAT_FRAG).expect("build.rs wrote valid SPIR-V"))
}

/// Decodes embedded SPIR-V bytes into words.
pub fn words(bytes: &[u8]) -> std::io::Result<Vec<u32>> {
    ash::util::read_spv(&mut std::io::Cursor::new(bytes))
}

/// The first word of every SPIR-V module.
pub const SPIRV_MAGIC: u32 = 0x0723_0203;

/// The course program as SPIR-V words: the vertex stage and the Phong fragment stage.
///
/// The renderer starts with [`ShaderProgram::embedded`] (what `build.rs` compiled); live
/// reload replaces it with one that [`crate::shader_compiler::compile_program`] compiled at
/// run time. The benchmark's constant-colour fragment shader is not part of it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShaderProgram {
    vertex: Vec<u32>,
    fragment: Vec<u32>,
}

impl ShaderProgram {
    /// `vertextransform.vert` and `phong.frag` as compiled at build time.
    pub fn embedded() -> Self {
        let decode = |bytes| words(bytes).expect("build.rs wrote valid SPIR-V");
        Self {
            vertex: decode(VERTEXTRANSFORM_VERT),
            fragment: decode(PHONG_FRAG),
        }
    }

    /// A program from SPIR-V words, checked for the magic number (anything more is the
    /// validation layer's job when the pipeline is created).
    pub fn new(vertex: Vec<u32>, fragment: Vec<u32>) -> Result<Self, ShaderError> {
        for (stage, code) in [
            (ShaderStage::Vertex, &vertex),
            (ShaderStage::Fragment, &fragment),
        ] {
            if code.len() < 5 || code[0] != SPIRV_MAGIC {
                return Err(ShaderError::InvalidSpirv {
                    stage,
                    reason: format!(
                        "{} words, first word {:#010x}; SPIR-V starts with {SPIRV_MAGIC:#010x}",
                        code.len(),
                        code.first().copied().unwrap_or(0)
                    ),
                });
            }
        }
        Ok(Self { vertex, fragment })
    }

    /// The vertex stage's SPIR-V.
    pub fn vertex(&self) -> &[u32] {
        &self.vertex
    }

    /// The fragment stage's SPIR-V.
    pub fn fragment(&self) -> &[u32] {
        &self.fragment
    }
}

impl Default for ShaderProgram {
    fn default() -> Self {
        Self::embedded()
    }
}

/// The two stages of the course program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShaderStage {
    /// `*.vert`.
    Vertex,
    /// `*.frag`.
    Fragment,
}

impl ShaderStage {
    /// The stage a file's extension names (`.vert`, `.frag`), the convention of glslang and
    /// of `build.rs`.
    pub fn from_path(path: &std::path::Path) -> Option<Self> {
        match path.extension()?.to_str()? {
            "vert" => Some(Self::Vertex),
            "frag" => Some(Self::Fragment),
            _ => None,
        }
    }

    /// The short name glslc's `-fshader-stage=` takes.
    pub fn glslc_name(self) -> &'static str {
        match self {
            Self::Vertex => "vert",
            Self::Fragment => "frag",
        }
    }
}

impl fmt::Display for ShaderStage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Vertex => "vertex",
            Self::Fragment => "fragment",
        })
    }
}

/// One message of the compiler about one place in a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file, as the compiler names it (an included file by its resolved path).
    pub file: String,
    /// 1-based line, when the compiler gave one.
    pub line: Option<u32>,
    /// The rest: `error: 'foo' : undeclared identifier`.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

/// Why a shader could not be compiled. Nothing here is fatal: live reload prints it and
/// keeps drawing with the last good pipeline.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ShaderError {
    /// The compiler binary could not be started.
    #[error("cannot run the GLSL compiler {compiler:?}: {cause} (VKPHONG_GLSLC names another)")]
    CompilerMissing {
        /// What was run.
        compiler: String,
        /// Why it did not start (in the message, so not also a `source()`).
        cause: std::io::Error,
    },
    /// The file name does not say which stage it is.
    #[error("{path}: unknown shader stage; use .vert or .frag")]
    UnknownStage {
        /// The file.
        path: String,
    },
    /// glslang rejected the source. Displays one `file:line: message` per line.
    #[error("{}", display_lines(.diagnostics))]
    Compile {
        /// The file that was compiled.
        path: String,
        /// What the compiler said, in order.
        diagnostics: Vec<Diagnostic>,
    },
    /// Words that are not a SPIR-V module.
    #[error("{stage} shader is not SPIR-V: {reason}")]
    InvalidSpirv {
        /// Which stage.
        stage: ShaderStage,
        /// What is wrong.
        reason: String,
    },
}

impl ShaderError {
    /// The first line of the message, e.g. `shaders/phong.frag:41: error: …`: short enough
    /// for a window title.
    pub fn summary(&self) -> String {
        self.to_string()
            .lines()
            .next()
            .unwrap_or_default()
            .to_string()
    }

    /// The compiler's diagnostics (empty unless this is [`ShaderError::Compile`]).
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            ShaderError::Compile { diagnostics, .. } => diagnostics,
            _ => &[],
        }
    }
}

fn display_lines(diagnostics: &[Diagnostic]) -> String {
    let lines: Vec<String> = diagnostics.iter().map(ToString::to_string).collect();
    lines.join("\n")
}
