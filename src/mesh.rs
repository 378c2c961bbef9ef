//! Triangle meshes: the vertex format, built-in scenes, and OBJ loading.
//!
//! (Generators and the OBJ loader: see below.)

use bytemuck::{Pod, Zeroable};

use crate::error::{Error, Result};

/// One vertex as the vertex shader reads it: `layout(location = 0) in vec3 Vertex;
/// layout(location = 1) in vec3 Normal;`. 24 bytes, tightly packed.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Model-space position.
    pub position: [f32; 3],
    /// Model-space normal (need not be unit length; the shader normalises).
    pub normal: [f32; 3],
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 24);
const _: () = assert!(std::mem::offset_of!(Vertex, normal) == 12);

/// An indexed triangle list (32-bit indices, counter-clockwise front faces).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks that the mesh can be drawn: at least one triangle, indices in range, finite data.
    pub fn validate(&self) -> Result<()> {
        if self.indices.is_empty() || self.indices.len() % 3 != 0 {
            return Err(Error::InvalidInput(format!(
                "mesh has no triangles ({} indices)",
                self.indices.len()
            )));
        }
        let count = self.vertices.len();
        if let Some(bad) = self.indices.iter().find(|&&i| i as usize >= count) {
            return Err(Error::InvalidInput(format!(
                "mesh index {bad} is out of range ({count} vertices)"
            )));
        }
        if self
            .vertices
            .iter()
            .any(|v| v.position.iter().chain(&v.normal).any(|x| !x.is_finite()))
        {
            return Err(Error::InvalidInput(
                "mesh has non-finite vertex data".to_string(),
            ));
        }
        Ok(())
    }
}
