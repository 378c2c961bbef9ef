//! The SPIR-V that `build.rs` compiled from `shaders/`, embedded in the binary, and the
//! [`ShaderProgram`] a pipeline is built from.
//!
//! SPIR-V is a stream of 32-bit words; `include_bytes!` only promises byte alignment, so the
//! words are copied out with [`ash::util::read_spv`], which also checks the magic number.

use crate::shader_compiler::ShaderError;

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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Shading {
    /// `phong.frag`: the course program, specialised by [`crate::ShadingModel`] and
    /// [`crate::DebugView`].
    #[default]
    Phong,
    /// `flat.frag`: constant colour (the diffuse colour), for measuring the cost of the Phong
    /// equation.
    Flat,
}

impl Shading {
    /// The fragment shader's build-time SPIR-V. For [`Shading::Phong`] a pipeline uses the
    /// renderer's current [`ShaderProgram`] instead, which starts out as these bytes.
    pub fn fragment_spirv(self) -> &'static [u8] {
        match self {
            Shading::Phong => PHONG_FRAG,
            Shading::Flat => FLAT_FRAG,
        }
    }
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
        for (stage, code) in [("vertex", &vertex), ("fragment", &fragment)] {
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
