//! The shader track's exercises, in order, and the scenes each one is checked with.

use glam::Vec3;

use super::Exercise;
use crate::error::Result;
use crate::mesh;
use crate::scene::{CullMode, LightModel, Scene, ShadingModel};

/// Which scenes an exercise is checked with: the course's light, or the light model the
/// exercise builds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneSet {
    /// The course's point light ([`LightModel::Point`]) from the front, the side and behind,
    /// and a stretched sphere.
    Course,
    /// The same four without the specular term (the file has none yet).
    DiffuseOnly,
    /// Lit from the front only, where no highlight can fall on the side facing away from
    /// the light (so that the N·L ≤ 0 rule, the next exercise's, does not show yet).
    FrontLit,
    /// The point light dimmed with distance ([`LightModel::Attenuated`]).
    Attenuated,
    /// A directional light ([`LightModel::Directional`]).
    Directional,
    /// Two point lights ([`LightModel::TwoPoints`]).
    TwoPoints,
}

/// Every exercise of the shader track, in order.
pub const EXERCISES: [Exercise; 9] = [
    Exercise {
        scene_set: SceneSet::DiffuseOnly,
        ..exercise(1, "1-diffuse", "add the diffuse term", "lighting.glsl")
    },
    Exercise {
        scene_set: SceneSet::FrontLit,
        ..exercise(
            2,
            "2-specular",
            "add the specular term Ip·ks·(R·V)^n",
            "lighting.glsl",
        )
    },
    exercise(
        3,
        "3-light-behind",
        "a light behind the surface gives ambient only",
        "lighting.glsl",
    ),
    exercise(
        4,
        "4-normal-matrix",
        "build the normal matrix (M⁻¹)ᵀ yourself",
        "vertextransform.vert",
    ),
    Exercise {
        shading_model: ShadingModel::BlinnPhong,
        ..exercise(
            5,
            "5-blinn-phong",
            "Blinn-Phong with the half vector",
            "lighting.glsl",
        )
    },
    Exercise {
        scene_set: SceneSet::Attenuated,
        ..exercise(
            6,
            "6-attenuation",
            "a point light that dims with distance",
            "lighting.glsl",
        )
    },
    Exercise {
        scene_set: SceneSet::Directional,
        ..exercise(7, "7-directional", "a directional light", "lighting.glsl")
    },
    Exercise {
        scene_set: SceneSet::TwoPoints,
        ..exercise(
            8,
            "8-two-lights",
            "two point lights from a uniform array",
            "lighting.glsl",
        )
    },
    Exercise {
        shading_model: ShadingModel::Gouraud,
        ..exercise(
            9,
            "9-gouraud",
            "Gouraud shading in the vertex shader",
            "vertextransform.vert",
        )
    },
];

const fn exercise(
    number: u32,
    slug: &'static str,
    title: &'static str,
    file: &'static str,
) -> Exercise {
    Exercise {
        number,
        slug,
        title,
        file,
        shading_model: ShadingModel::Phong,
        scene_set: SceneSet::Course,
    }
}

/// The attenuation constants (a, b, c) of exercise 6's scenes: the quadratic term
/// dominates, so dividing by d instead of d² shows.
pub const ATTENUATION: Vec3 = Vec3::new(0.2, 0.3, 0.25);

/// The scenes of `exercise` (see [`Exercise::scenes`]).
pub(super) fn scenes(exercise: &Exercise) -> Result<Vec<(&'static str, Scene)>> {
    let mut sphere = Scene::new(mesh::uv_sphere(48, 32)?);
    sphere.cull = CullMode::Back;
    sphere.shading_model = exercise.shading_model;
    sphere.camera.eye = Vec3::new(0.0, 0.0, 4.5);
    let mut stretched = sphere.clone();
    stretched.model.scale = Vec3::new(1.5, 0.6, 1.0);
    stretched.model.rotate_degrees = Vec3::new(0.0, 0.0, 35.0);
    Ok(match exercise.scene_set {
        SceneSet::Course => course_scenes(sphere, stretched),
        SceneSet::DiffuseOnly => {
            let mut scenes = course_scenes(sphere, stretched);
            for (_, scene) in &mut scenes {
                scene.terms.specular = false;
            }
            scenes
        }
        SceneSet::FrontLit => {
            let mut above = sphere.clone();
            above.light.position = Vec3::new(-0.5, 3.0, 3.0);
            vec![
                ("front-light", sphere),
                ("from-above", above),
                ("stretched", stretched),
            ]
        }
        SceneSet::Attenuated => {
            let attenuated = |position: Vec3, brightness: f32| {
                let mut s = sphere.clone();
                s.light.position = position;
                s.light.color = Vec3::splat(brightness);
                s.light_model = LightModel::Attenuated {
                    constants: ATTENUATION,
                };
                s
            };
            vec![
                ("near-light", attenuated(Vec3::new(1.2, 0.8, 1.6), 1.5)),
                ("far-light", attenuated(Vec3::new(3.0, 2.0, 4.0), 8.0)),
                ("side-light", attenuated(Vec3::new(2.4, 0.0, 0.3), 3.0)),
            ]
        }
        SceneSet::Directional => {
            let directional = |mut s: Scene, direction: Vec3| {
                // Far from where the light comes from: a shader that still uses the point
                // light's L shows it.
                s.light.position = Vec3::new(-1.0, -2.0, 2.0);
                s.light_model = LightModel::Directional { direction };
                s
            };
            vec![
                (
                    "from-above",
                    directional(sphere.clone(), Vec3::new(-1.0, -1.5, -1.2)),
                ),
                ("from-left", directional(sphere, Vec3::new(3.0, -0.4, -1.0))),
                (
                    "stretched",
                    directional(stretched, Vec3::new(-0.6, -1.0, -0.8)),
                ),
            ]
        }
        SceneSet::TwoPoints => {
            let two = |mut s: Scene, positions: [Vec3; 2], colors: [Vec3; 2]| {
                // The course's LightPosition and LightColor hold the first light.
                s.light.position = positions[0];
                s.light.color = colors[0];
                s.light_model = LightModel::TwoPoints { positions, colors };
                s
            };
            let warm = Vec3::new(1.0, 0.75, 0.45);
            let cool = Vec3::new(0.35, 0.55, 1.0);
            let left_right = [Vec3::new(-3.0, 1.5, 2.5), Vec3::new(3.0, -1.0, 2.0)];
            let front_back = [Vec3::new(1.5, 2.0, 3.0), Vec3::new(-4.0, 0.5, -1.5)];
            vec![
                ("left-right", two(sphere.clone(), left_right, [warm, cool])),
                ("front-back", two(sphere, front_back, [cool, warm])),
                ("stretched", two(stretched, left_right, [cool, warm])),
            ]
        }
    })
}

/// A sphere lit from the front; from the side and a little behind (a lit crescent: most of
/// what the camera sees faces away from the light); from behind with a low shininess (where
/// a highlight on the dark side would be bright); and stretched (a non-uniform scale).
fn course_scenes(sphere: Scene, stretched: Scene) -> Vec<(&'static str, Scene)> {
    let front = sphere.clone();
    let mut side = sphere.clone();
    side.light.position = Vec3::new(4.0, 1.5, -1.0);
    let mut back = sphere;
    back.light.position = Vec3::new(2.0, 1.0, -4.0);
    back.material.shininess = 8.0;
    vec![
        ("front-light", front),
        ("side-light", side),
        ("back-light", back),
        ("stretched", stretched),
    ]
}
