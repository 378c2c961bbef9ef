//! The benchmark's scenes: spheres of 20k, 200k and 2M triangles and a full-screen quad.

use glam::Vec3;
use serde::Serialize;

use std::path::Path;

use crate::error::Result;
use crate::mesh::{self, Mesh, Vertex};
use crate::scene::{CullMode, Scene};

/// The benchmark scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum BenchScene {
    /// UV sphere, S = R = 100: 20,000 triangles.
    #[cfg_attr(feature = "cli", value(name = "sphere-20k"))]
    Sphere20k,
    /// UV sphere, S = R = 316: 199,712 triangles.
    #[cfg_attr(feature = "cli", value(name = "sphere-200k"))]
    Sphere200k,
    /// UV sphere, S = R = 1000: 2,000,000 triangles.
    #[cfg_attr(feature = "cli", value(name = "sphere-2m"))]
    Sphere2m,
    /// Two triangles covering the whole target.
    Fullscreen,
}

impl BenchScene {
    /// Every scene, in table order.
    pub const ALL: [BenchScene; 4] = [
        BenchScene::Fullscreen,
        BenchScene::Sphere20k,
        BenchScene::Sphere200k,
        BenchScene::Sphere2m,
    ];

    /// The name used in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            BenchScene::Sphere20k => "sphere-20k",
            BenchScene::Sphere200k => "sphere-200k",
            BenchScene::Sphere2m => "sphere-2m",
            BenchScene::Fullscreen => "fullscreen",
        }
    }

    /// Builds the scene for a target of `aspect` = width / height.
    pub fn build(self, aspect: f32) -> Result<Scene> {
        let segments = match self {
            BenchScene::Sphere20k => 100,
            BenchScene::Sphere200k => 316,
            BenchScene::Sphere2m => 1000,
            BenchScene::Fullscreen => return Ok(fullscreen_scene(aspect)),
        };
        let mut scene = Scene::new(mesh::uv_sphere(segments, segments)?);
        scene.cull = CullMode::Back;
        Ok(scene)
    }
}

/// A user's mesh as a bench row (`vkphong bench --mesh PATH`): the OBJ file loaded and fitted
/// to the unit cube, as `vkphong render --mesh` does, back faces culled, with the bench's
/// camera, light and material. Returns the row's name (the file name) and the scene.
pub fn mesh_scene(path: &Path) -> Result<(String, Scene)> {
    let mut mesh = mesh::load_obj(path)?;
    mesh::fit_to_unit(&mut mesh)?;
    let mut scene = Scene::new(mesh);
    scene.cull = CullMode::Back;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    Ok((name, scene))
}

/// A quad in the z = 0 plane that covers the bench camera's whole view (with a 1% margin),
/// facing the camera: every pixel runs the fragment shader once.
fn fullscreen_scene(aspect: f32) -> Scene {
    let camera = crate::scene::Camera::default();
    let half_height = camera.eye.z * (camera.fov_y_degrees.to_radians() / 2.0).tan() * 1.01;
    let half_width = half_height * aspect;
    let corner = |x: f32, y: f32| Vertex {
        position: [x * half_width, y * half_height, 0.0],
        normal: Vec3::Z.to_array(),
    };
    let mesh = Mesh {
        vertices: vec![
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        ],
        indices: vec![0, 1, 2, 0, 2, 3],
    };
    let mut scene = Scene::new(mesh);
    scene.cull = CullMode::Back;
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_spheres_have_the_specified_sizes() {
        for (kind, segments) in [
            (BenchScene::Sphere20k, 100usize),
            (BenchScene::Sphere200k, 316),
        ] {
            let scene = kind.build(16.0 / 9.0).unwrap();
            assert_eq!(scene.mesh.triangle_count(), 2 * segments * segments);
            assert_eq!(scene.mesh.vertices.len(), (segments + 1) * (segments + 1));
            assert_eq!(scene.cull, CullMode::Back);
            assert_eq!(scene.camera.eye, Vec3::new(0.0, 0.0, 3.0));
            assert_eq!(scene.light.position, Vec3::new(2.0, 2.0, 2.0));
            assert_eq!(scene.material.shininess, 32.0);
        }
    }

    #[test]
    fn fullscreen_quad_covers_every_pixel() {
        let aspect = 16.0 / 9.0;
        let scene = BenchScene::Fullscreen.build(aspect).unwrap();
        let reference = crate::check::oracle::render_reference(&scene, 64, 36);
        assert!(reference
            .triangle_ids
            .iter()
            .all(|&id| id != crate::check::oracle::BACKGROUND));
    }
}
