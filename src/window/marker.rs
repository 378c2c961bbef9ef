//! The light marker: a small octahedron drawn at the light's position, in the light's colour.
//!
//! Owns nothing (the presenter uploads the mesh once and draws it with the flat shader after
//! the scene, in the same rendering pass, so it is depth-tested against the scene: a light
//! behind the object is hidden by it).
//!
//! With the default options the light, at (2, 2, 2), lies outside the default camera's 60°
//! view, so a fresh window shows exactly what `vkphong render` writes; `--no-light-marker`
//! hides the marker wherever the light is.

use crate::mesh::{Mesh, Vertex};

/// Half the marker's width, in world units.
pub const SIZE: f32 = 0.08;

/// A unit octahedron: six corners on the axes, eight faces wound counter-clockwise seen from
/// outside.
pub fn mesh() -> Mesh {
    let corners: [[f32; 3]; 6] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let vertices = corners
        .iter()
        .map(|&position| Vertex {
            position,
            normal: position,
        })
        .collect();
    let indices = vec![
        0, 2, 4, // +x +y +z
        2, 1, 4, // -x +y +z
        1, 3, 4, // -x -y +z
        3, 0, 4, // +x -y +z
        2, 0, 5, // +x +y -z
        1, 2, 5, // -x +y -z
        3, 1, 5, // -x -y -z
        0, 3, 5, // +x -y -z
    ];
    Mesh { vertices, indices }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn every_face_winds_counter_clockwise_seen_from_outside() {
        let mesh = mesh();
        assert!(mesh.validate().is_ok());
        for face in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|i| Vec3::from(mesh.vertices[face[i] as usize].position));
            let normal = (b - a).cross(c - a);
            assert!(normal.dot(a + b + c) > 0.0, "face {face:?} faces inwards");
        }
    }
}
