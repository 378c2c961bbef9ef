//! The light marker: a small octahedron drawn at the light's position, in the light's colour.
//!
//! Owns nothing (the presenter uploads the mesh once and draws it with the flat shader after
//! the scene, in the same rendering pass, so it is depth-tested against the scene: a light
//! behind the object is hidden by it).
//!
//! With the default options the light, at (2, 2, 2), lies outside the default camera's 60°
//! view, so a fresh window shows exactly what `vkphong render` writes; `--no-light-marker`
//! hides the marker wherever the light is.

use ash::vk;
use glam::{Mat3, Mat4, Vec3};

use crate::error::Result;
use crate::mesh::{Mesh, Vertex};
use crate::scene::{CullMode, Scene};
use crate::shaders::FragmentShader;
use crate::uniforms::{NormalTransform, PerDraw, PhongUniforms};
use crate::vulkan::frames::MAX_FRAMES_IN_FLIGHT;
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::shading::ShadingResources;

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

/// The light marker's pipeline: constant colour, seen from any side, whatever the scene's
/// shading.
pub fn marker_key(color_format: vk::Format) -> PipelineKey {
    PipelineKey {
        fragment_shader: FragmentShader::Flat,
        model: Default::default(),
        view: Default::default(),
        cull: CullMode::None,
        color_format,
    }
}

/// The light marker's descriptor set for frame slot `frame`: the sets after the scene's.
pub fn marker_set(frame: usize) -> usize {
    MAX_FRAMES_IN_FLIGHT + frame
}

/// The marker's uniforms: the flat shader paints it in the light's colour.
pub fn write_marker_uniforms(
    shading: &mut ShadingResources,
    set: usize,
    scene: &Scene,
) -> Result<()> {
    let mut uniforms = PhongUniforms::new(scene);
    // Bright enough to see even for a dim light.
    let color = scene.light.color.clamp(Vec3::splat(0.2), Vec3::ONE);
    uniforms.diffuse_color = color.to_array();
    let frame = &mut shading.frames[set];
    frame.phong.write(bytemuck::bytes_of(&uniforms))?;
    let identity = NormalTransform::from_matrix(Mat3::IDENTITY);
    frame.normal_transform.write(bytemuck::bytes_of(&identity))
}

/// The marker's matrices: the marker mesh scaled to [`SIZE`] at the light.
pub fn marker_per_draw(scene: &Scene, aspect: f32) -> PerDraw {
    let model = Mat4::from_translation(scene.light.position) * Mat4::from_scale(Vec3::splat(SIZE));
    let camera = &scene.camera;
    PerDraw::from_matrices(camera.projection(aspect) * camera.view() * model, model)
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
