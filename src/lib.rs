//! vkphong: triangles lit by the Phong reflection model, in explicit Vulkan.
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod compare;
pub mod error;
pub mod mesh;
pub mod oracle;
pub mod scene;

pub use error::{Error, Result};
pub use mesh::{Mesh, Vertex};
pub use scene::{Camera, CullMode, Light, Material, NormalMatrixMode, Scene, Terms, Transform};
