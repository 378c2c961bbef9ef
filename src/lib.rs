//! vkphong: triangles lit by the Phong reflection model, in explicit Vulkan.
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod cli;
pub mod compare;
pub mod error;
pub mod mesh;
pub mod oracle;
pub mod output;
pub mod renderer;
pub mod scene;
pub mod shaders;
pub mod uniforms;
pub mod vulkan;
pub mod window;

pub use error::{Error, Result};
pub use mesh::{Mesh, Vertex};
pub use renderer::Renderer;
pub use scene::{Camera, CullMode, Light, Material, NormalMatrixMode, Scene, Terms, Transform};
pub use vulkan::context::{ContextOptions, TeardownReport};
