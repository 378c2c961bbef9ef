//! The SPIR-V that `build.rs` compiled from `shaders/`, embedded in the binary.
//!
//! SPIR-V is a stream of 32-bit words; `include_bytes!` only promises byte alignment, so the
//! words are copied out with [`ash::util::read_spv`], which also checks the magic number.

/// `shaders/vertextransform.vert`.
pub const VERTEXTRANSFORM_VERT: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/vertextransform.vert.spv"));
/// `shaders/phong.frag`.
pub const PHONG_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/phong.frag.spv"));
/// `shaders/flat.frag`.
pub const FLAT_FRAG: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/flat.frag.spv"));

/// Which fragment shader a pipeline uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Shading {
    /// `phong.frag`: the course program.
    #[default]
    Phong,
    /// `flat.frag`: constant colour (the diffuse colour), for measuring the cost of the Phong
    /// equation.
    Flat,
}

impl Shading {
    /// The fragment shader's SPIR-V.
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
