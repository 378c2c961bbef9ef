//! The pictures in the documentation, rendered by vkphong itself (`vkphong figure`).
//!
//! Each figure is a row of panels rendered with the ordinary [`Renderer`], so the pictures in
//! the README are exactly what the renderer draws; `make docs` regenerates them.

use glam::Vec3;
use image::RgbaImage;

use crate::error::Result;
use crate::mesh;
use crate::renderer::Renderer;
use crate::scene::{CullMode, Scene, Terms};

/// Which figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Figure {
    /// Ambient, diffuse, specular, and their sum, on the sphere (the course report's figure).
    Terms,
}

/// The scene of the terms figure: the sphere, seen whole, lit from the upper right, with a
/// stronger ambient reflectance and a grey background than the defaults so that the ambient
/// panel and the unlit (black) parts stand out.
pub fn terms_scene() -> Result<Scene> {
    let mut scene = Scene::new(mesh::uv_sphere(100, 100)?);
    scene.cull = CullMode::Back;
    scene.camera.eye = Vec3::new(0.0, 0.0, 4.0);
    scene.material.ambient = Vec3::new(0.25, 0.1, 0.07);
    scene.background = Vec3::new(0.32, 0.34, 0.38);
    Ok(scene)
}

/// Renders `figure` as panels of `width × height`, side by side.
pub fn render(
    renderer: &mut Renderer,
    figure: Figure,
    width: u32,
    height: u32,
) -> Result<RgbaImage> {
    let panels = match figure {
        Figure::Terms => {
            let base = terms_scene()?;
            [Terms::AMBIENT, Terms::DIFFUSE, Terms::SPECULAR, Terms::ALL]
                .into_iter()
                .map(|terms| Scene {
                    terms,
                    ..base.clone()
                })
                .collect::<Vec<_>>()
        }
    };
    let mut row = RgbaImage::new(width * panels.len() as u32, height);
    for (index, scene) in panels.iter().enumerate() {
        let panel = renderer.render(scene, width, height)?;
        image::imageops::replace(&mut row, &panel, i64::from(width) * index as i64, 0);
    }
    Ok(row)
}
