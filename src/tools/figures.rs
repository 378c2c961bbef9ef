//! The pictures in the documentation, rendered by vkphong itself (`vkphong figure NAME`).
//!
//! Each figure is a row of panels rendered with the ordinary [`Renderer`], so the pictures in
//! the README and in `docs/tour.md` are exactly what the renderer draws; `make docs`
//! regenerates them all, and a test fails when a checked-in picture no longer matches.

use glam::Vec3;
use image::RgbaImage;

use crate::error::Result;
use crate::mesh;
use crate::renderer::Renderer;
use crate::scene::{CullMode, DebugView, NormalMatrixMode, Scene, ShadingModel, Terms};

/// Which figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Figure {
    /// Ambient, diffuse, specular, and their sum, on the sphere (the course report's figure).
    Terms,
    /// Phong, Gouraud, Blinn-Phong and flat shading of a coarse sphere.
    Shading,
    /// A squashed sphere lit with normals carried by (M⁻¹)ᵀ (right) and by mat3(model)
    /// (wrong).
    NormalMatrix,
    /// The debug views: shaded, normal, N·L, R·V, depth.
    Views,
}

impl Figure {
    /// Every figure, in the order `make docs` renders them.
    pub const ALL: [Figure; 4] = [
        Figure::Terms,
        Figure::Shading,
        Figure::NormalMatrix,
        Figure::Views,
    ];

    /// The figure's name on the command line and its file name, `docs/NAME.png`.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Terms => "terms",
            Figure::Shading => "shading",
            Figure::NormalMatrix => "normal-matrix",
            Figure::Views => "views",
        }
    }

    /// The `vkphong render` options that build each panel's mesh (the panels' scenes hold
    /// the mesh itself, not how it was made).
    fn mesh_options(self) -> &'static str {
        match self {
            Figure::Shading => "--scene sphere --segments 16 --rings 12",
            Figure::Terms | Figure::NormalMatrix | Figure::Views => "--scene sphere",
        }
    }

    /// One `vkphong render` command per panel, left to right, that renders exactly that
    /// panel (`vkphong figure NAME --print-commands`). A test runs them and compares.
    pub fn commands(self, width: u32, height: u32) -> Result<Vec<String>> {
        Ok(self
            .panels()?
            .iter()
            .enumerate()
            .map(|(index, scene)| {
                format!(
                    "vkphong render {} {} --width {width} --height {height} --out {}-{}.png",
                    self.mesh_options(),
                    scene_options(scene),
                    self.name(),
                    index + 1
                )
            })
            .collect())
    }

    /// The scenes of the panels, left to right.
    pub fn panels(self) -> Result<Vec<Scene>> {
        let with = |base: &Scene, change: &dyn Fn(&mut Scene)| {
            let mut scene = base.clone();
            change(&mut scene);
            scene
        };
        Ok(match self {
            Figure::Terms => {
                let base = terms_scene()?;
                [Terms::AMBIENT, Terms::DIFFUSE, Terms::SPECULAR, Terms::ALL]
                    .into_iter()
                    .map(|terms| with(&base, &|s| s.terms = terms))
                    .collect()
            }
            Figure::Shading => {
                let base = coarse_sphere_scene()?;
                ShadingModel::ALL
                    .into_iter()
                    .map(|model| with(&base, &|s| s.shading_model = model))
                    .collect()
            }
            Figure::NormalMatrix => {
                let base = squashed_sphere_scene()?;
                [NormalMatrixMode::InverseTranspose, NormalMatrixMode::Model]
                    .into_iter()
                    .map(|mode| with(&base, &|s| s.normal_matrix_mode = mode))
                    .collect()
            }
            Figure::Views => {
                let mut base = terms_scene()?;
                // Near and far hug the sphere, so the depth view spans most of the greys.
                base.camera.near = 2.4;
                base.camera.far = 4.2;
                DebugView::ALL
                    .into_iter()
                    .map(|view| with(&base, &|s| s.view = view))
                    .collect()
            }
        })
    }
}

/// The scene of the terms figure: the sphere, seen whole, lit from the upper right, with a
/// stronger ambient reflectance and a grey background than the defaults so that the ambient
/// panel and the unlit (black) parts stand out.
pub fn terms_scene() -> Result<Scene> {
    let mut scene = Scene::new(mesh::uv_sphere(100, 100)?);
    scene.cull = CullMode::Back;
    scene.camera.eye = crate::scene::camera::COMMAND_LINE_EYE;
    scene.material.ambient = Vec3::new(0.25, 0.1, 0.07);
    scene.background = Vec3::new(0.32, 0.34, 0.38);
    Ok(scene)
}

/// The terms scene with a coarse sphere (16 segments, 12 rings): coarse enough that where the
/// equation is evaluated shows — Gouraud's highlight follows the mesh, flat shows the facets.
pub fn coarse_sphere_scene() -> Result<Scene> {
    Ok(Scene {
        mesh: std::sync::Arc::new(mesh::uv_sphere(16, 12)?),
        ..terms_scene()?
    })
}

/// The sphere squashed to (1, 0.35, 0.6) and turned 35° about z, lit from above: under this
/// non-uniform scale `mat3(model)` tilts the normals away from the surface's true normals.
pub fn squashed_sphere_scene() -> Result<Scene> {
    let mut scene = terms_scene()?;
    scene.model.scale = Vec3::new(1.0, 0.35, 0.6);
    scene.model.rotate_degrees = Vec3::new(0.0, 0.0, 35.0);
    scene.light.position = Vec3::new(1.5, 2.5, 2.0);
    scene.camera.eye = Vec3::new(0.0, 0.0, 2.5);
    Ok(scene)
}

/// The command-line options that turn `vkphong render`'s defaults into `scene` (all but
/// the mesh): every option whose value differs from the default of `Scene::new`, plus
/// `--cull`, whose default depends on the mesh. Numbers print in Rust's shortest form that
/// parses back to the same `f32`, so the command reproduces the scene bit for bit.
pub fn scene_options(scene: &Scene) -> String {
    let defaults = Scene::new(crate::mesh::Mesh::default());
    let mut options = Vec::new();
    let mut vector = |name: &str, value: Vec3, default: Vec3| {
        if value != default {
            options.push(format!("--{name} {},{},{}", value.x, value.y, value.z));
        }
    };
    let (camera, default_camera) = (&scene.camera, &defaults.camera);
    vector("eye", camera.eye, default_camera.eye);
    vector("target", camera.target, default_camera.target);
    vector("up", camera.up, default_camera.up);
    vector("scale", scene.model.scale, defaults.model.scale);
    vector(
        "rotate",
        scene.model.rotate_degrees,
        defaults.model.rotate_degrees,
    );
    vector("translate", scene.model.translate, defaults.model.translate);
    vector("light", scene.light.position, defaults.light.position);
    vector("light-color", scene.light.color, defaults.light.color);
    vector("ambient-light", scene.light.ambient, defaults.light.ambient);
    vector("ambient", scene.material.ambient, defaults.material.ambient);
    vector("diffuse", scene.material.diffuse, defaults.material.diffuse);
    vector(
        "specular",
        scene.material.specular,
        defaults.material.specular,
    );
    vector("background", scene.background, defaults.background);
    let mut scalar = |name: &str, value: f32, default: f32| {
        if value != default {
            options.push(format!("--{name} {value}"));
        }
    };
    scalar("fov", camera.fov_y_degrees, default_camera.fov_y_degrees);
    scalar("near", camera.near, default_camera.near);
    scalar("far", camera.far, default_camera.far);
    scalar(
        "shininess",
        scene.material.shininess,
        defaults.material.shininess,
    );
    if scene.terms != defaults.terms {
        let Terms {
            ambient,
            diffuse,
            specular,
        } = scene.terms;
        let names = [
            (ambient, "ambient"),
            (diffuse, "diffuse"),
            (specular, "specular"),
        ];
        let on: Vec<&str> = names
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, n)| *n)
            .collect();
        options.push(format!("--terms {}", on.join(",")));
    }
    if scene.shading_model != defaults.shading_model {
        options.push(format!("--shading {}", scene.shading_model.name()));
    }
    if scene.view != defaults.view {
        options.push(format!("--view {}", scene.view.name()));
    }
    if scene.normal_matrix_mode != defaults.normal_matrix_mode {
        options.push("--normal-matrix model".to_string());
    }
    options.push(match scene.cull {
        CullMode::None => "--cull none".to_string(),
        CullMode::Back => "--cull back".to_string(),
    });
    options.join(" ")
}

/// Renders `figure` as panels of `width × height`, side by side.
pub fn render(
    renderer: &mut Renderer,
    figure: Figure,
    width: u32,
    height: u32,
) -> Result<RgbaImage> {
    let panels = figure.panels()?;
    let mut row = RgbaImage::new(width * panels.len() as u32, height);
    for (index, scene) in panels.iter().enumerate() {
        let panel = renderer.render(scene, width, height)?;
        image::imageops::replace(&mut row, &panel, i64::from(width) * index as i64, 0);
    }
    Ok(row)
}
