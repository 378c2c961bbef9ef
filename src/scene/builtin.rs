//! The built-in scenes: which mesh each draws and whether it culls back faces.
//!
//! `vkphong render --scene NAME` and the window's `N` key both get their mesh here, through
//! [`SceneKind::build`].

use std::path::PathBuf;

use crate::error::Result;
use crate::mesh::{self, Mesh};
use crate::names::{self, Named};
use crate::scene::CullMode;

/// The built-in scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SceneKind {
    /// One triangle facing the camera ("Phong shading in the middle of a triangle").
    Triangle,
    /// Several differently oriented triangles.
    Triangles,
    /// A UV sphere of radius 1.5 with analytic normals (`--segments`, `--rings`).
    Sphere,
    /// A flat-faced cube.
    Cube,
}

/// How finely the built-in sphere is divided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SphereDetail {
    /// Segments around.
    pub segments: u32,
    /// Rings from pole to pole.
    pub rings: u32,
}

impl Default for SphereDetail {
    fn default() -> Self {
        Self {
            segments: 100,
            rings: 100,
        }
    }
}

impl Named for SceneKind {
    /// In the order the window's `N` cycles them.
    const ALL: &'static [Self] = &[
        SceneKind::Triangle,
        SceneKind::Triangles,
        SceneKind::Sphere,
        SceneKind::Cube,
    ];

    fn name(self) -> &'static str {
        match self {
            SceneKind::Triangle => "triangle",
            SceneKind::Triangles => "triangles",
            SceneKind::Sphere => "sphere",
            SceneKind::Cube => "cube",
        }
    }

    fn help(self) -> &'static str {
        match self {
            SceneKind::Triangle => {
                "One triangle facing the camera (\"Phong shading in the middle of a triangle\")"
            }
            SceneKind::Triangles => "Several differently oriented triangles",
            SceneKind::Sphere => {
                "A UV sphere of radius 1.5 with analytic normals (`--segments`, `--rings`)"
            }
            SceneKind::Cube => "A flat-faced cube",
        }
    }
}

names::impl_from_str_and_display!(SceneKind);

impl SceneKind {
    /// The next scene in [`Named::ALL`], wrapping around.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }

    /// The scene's mesh, and its culling: none for the open triangle scenes (their backs
    /// are meant to be seen), back faces for the closed meshes.
    pub fn build(self, sphere: SphereDetail) -> Result<(Mesh, CullMode)> {
        Ok(match self {
            SceneKind::Triangle => (mesh::triangle(), CullMode::None),
            SceneKind::Triangles => (mesh::triangles(), CullMode::None),
            SceneKind::Sphere => (
                mesh::uv_sphere(sphere.segments, sphere.rings)?,
                CullMode::Back,
            ),
            SceneKind::Cube => (mesh::cube(), CullMode::Back),
        })
    }
}

/// Where a scene's mesh came from: what the window's title calls it, and where `N` goes next.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum MeshSource {
    /// A built-in scene.
    Builtin(SceneKind),
    /// A Wavefront OBJ file.
    File(PathBuf),
}

impl MeshSource {
    /// The scene's name (`sphere`) or the file's path.
    pub fn name(&self) -> String {
        match self {
            MeshSource::Builtin(kind) => kind.name().to_string(),
            MeshSource::File(path) => path.display().to_string(),
        }
    }

    /// The built-in scene after this one: the first for a file.
    pub fn next_builtin(&self) -> SceneKind {
        match self {
            MeshSource::Builtin(kind) => kind.next(),
            MeshSource::File(_) => SceneKind::ALL[0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_cycles_through_every_scene_and_a_file_starts_at_the_first() {
        let mut kind = SceneKind::Triangle;
        for expected in SceneKind::ALL.iter().cycle().skip(1).take(4) {
            kind = kind.next();
            assert_eq!(kind, *expected);
        }
        let file = MeshSource::File("teapot.obj".into());
        assert_eq!(file.next_builtin(), SceneKind::Triangle);
        assert_eq!(file.name(), "teapot.obj");
        assert_eq!(MeshSource::Builtin(SceneKind::Cube).name(), "cube");
    }
}
