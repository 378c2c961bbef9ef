//! What the keys and the mouse do to the scene: plain data, no Vulkan, no window.
//!
//! Owns nothing. Real input (winit events) and scripted input (`--keys`) both end up as an
//! [`Action`] through [`action_for_key`], and [`ViewState::apply`] is the one place an action
//! changes the scene, so a test that scripts keys exercises the same code a person does.

use std::path::Path;

use glam::{Quat, Vec3};
use winit::keyboard::{Key, NamedKey};

use crate::error::Result;
use crate::scene::{CullMode, MeshSource, Scene, SphereDetail, Terms};

mod meshes;

pub use meshes::MeshCycle;

/// The controls, as printed at start and shown in `--help`.
pub const CONTROLS: &str = "\
Controls:
  mouse drag (left button)   orbit the camera around the target
  mouse wheel                zoom in / out
  arrows or W A S D          move the light left / right / up / down (as seen on screen)
  Q / E  (PageDown / PageUp) move the light towards / away from the camera
  1 2 3 4                    ambient only / diffuse only / specular only / all terms
  + / -                      shininess ×2 / ÷2
  G                          next shading model (phong, gouraud, blinn-phong, flat)
  V                          next debug view (shaded, normal, n-dot-l, r-dot-v, depth)
  N                          next scene (triangle, triangles, sphere, cube, then the
                             OBJ files loaded: --mesh, dropped on the window, or typed
                             into the panel's mesh field)
  C                          back-face culling on / off
  R                          reload the shaders now (they also reload when a file changes)
  P                          save a screenshot PNG of the scene (the panel left out,
                             unless the window was started with --screenshot-panel)
  T                          --exercise N: your image / the expected one / the difference
  F1                         hide / show the parameter panel (sliders for the material,
                             the light and the modes; the uniforms the shader receives)
  Esc                        quit (closing the window does too)";

/// How far one light key press moves the light, in world units.
pub const LIGHT_STEP: f32 = 0.25;
/// Camera distance factor per wheel notch towards the target.
pub const ZOOM_PER_NOTCH: f32 = 0.9;
/// Orbit angle per dragged pixel, radians.
pub const ORBIT_PER_PIXEL: f32 = 0.01;

/// Something the user asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Sum only these Phong terms.
    SetTerms(Terms),
    /// Multiply the shininess by this (2 or ½).
    ScaleShininess(f32),
    /// Move the light by this many [`LIGHT_STEP`]s along the camera's right, up and
    /// backward (towards the viewer) axes.
    MoveLight(Vec3),
    /// Orbit by a mouse drag of this many pixels (x right, y down).
    Orbit {
        /// Pixels dragged to the right.
        dx: f32,
        /// Pixels dragged down.
        dy: f32,
    },
    /// Wheel notches; positive zooms in.
    Zoom(f32),
    /// Switch to the next built-in scene.
    NextScene,
    /// Back-face culling on ↔ off.
    ToggleCull,
    /// The next [`crate::ShadingModel`] (phong → gouraud → blinn-phong → flat → phong).
    NextShadingModel,
    /// The next [`crate::DebugView`] (shaded → normal → n-dot-l → r-dot-v → depth → shaded).
    NextView,
    /// Compile the shader sources again and rebuild the pipelines from them.
    ReloadShaders,
    /// Save a screenshot of the next frame.
    Screenshot,
    /// Hide or show the parameter panel.
    TogglePanel,
    /// `--exercise N`: the student's image → the expected one → the difference.
    NextExerciseView,
    /// Leave.
    Quit,
}

/// The action a key stands for, if any (letters in either case).
pub fn action_for_key(key: &Key) -> Option<Action> {
    let light = |x, y, z| Some(Action::MoveLight(Vec3::new(x, y, z)));
    match key {
        Key::Named(named) => match named {
            NamedKey::ArrowLeft => light(-1.0, 0.0, 0.0),
            NamedKey::ArrowRight => light(1.0, 0.0, 0.0),
            NamedKey::ArrowUp => light(0.0, 1.0, 0.0),
            NamedKey::ArrowDown => light(0.0, -1.0, 0.0),
            NamedKey::PageDown => light(0.0, 0.0, 1.0),
            NamedKey::PageUp => light(0.0, 0.0, -1.0),
            NamedKey::Escape => Some(Action::Quit),
            NamedKey::F1 => Some(Action::TogglePanel),
            _ => None,
        },
        Key::Character(text) => match text.to_lowercase().as_str() {
            "1" => Some(Action::SetTerms(Terms::AMBIENT)),
            "2" => Some(Action::SetTerms(Terms::DIFFUSE)),
            "3" => Some(Action::SetTerms(Terms::SPECULAR)),
            "4" => Some(Action::SetTerms(Terms::ALL)),
            // `=` is `+` without shift on most layouts.
            "+" | "=" => Some(Action::ScaleShininess(2.0)),
            "-" | "_" => Some(Action::ScaleShininess(0.5)),
            "a" => light(-1.0, 0.0, 0.0),
            "d" => light(1.0, 0.0, 0.0),
            "w" => light(0.0, 1.0, 0.0),
            "s" => light(0.0, -1.0, 0.0),
            "q" => light(0.0, 0.0, 1.0),
            "e" => light(0.0, 0.0, -1.0),
            "n" => Some(Action::NextScene),
            "c" => Some(Action::ToggleCull),
            "g" => Some(Action::NextShadingModel),
            "v" => Some(Action::NextView),
            "r" => Some(Action::ReloadShaders),
            "p" => Some(Action::Screenshot),
            "t" => Some(Action::NextExerciseView),
            _ => None,
        },
        _ => None,
    }
}

/// What an action changed, so the caller knows what to redo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    /// Nothing visible (or not a scene change).
    None,
    /// Uniforms or pipeline state changed.
    Scene,
    /// The mesh changed: upload the new one.
    Mesh,
}

/// What the title shows before the scene, if anything went wrong.
#[derive(Clone, Copy, Debug, Default)]
pub struct Errors<'a> {
    /// The shader error live reload is showing (the old pipelines draw on).
    pub shader: Option<&'a str>,
    /// Why the last mesh asked for did not load (the last good one draws on).
    pub mesh: Option<&'a str>,
}

/// The scene the window shows and where its mesh came from.
pub struct ViewState {
    /// What is drawn.
    pub scene: Scene,
    /// The name shown in the title.
    pub scene_name: String,
    meshes: MeshCycle,
}

impl ViewState {
    /// Shows `scene`, whose mesh came from `source`; `N` builds the sphere with `sphere`'s
    /// detail.
    pub fn new(scene: Scene, source: MeshSource, sphere: SphereDetail) -> Self {
        let meshes = MeshCycle::new(&source, &scene.mesh, sphere);
        Self {
            scene,
            scene_name: meshes.name(),
            meshes,
        }
    }

    /// Replaces mesh and culling with the OBJ file at `path`, fitted as `--mesh` fits it, and
    /// adds it to `N`'s cycle. On error (the loader's message, with the file and line) the
    /// scene is unchanged.
    pub fn load_mesh(&mut self, path: &Path) -> Result<()> {
        let (mesh, cull) = self.meshes.load(path)?;
        self.scene.mesh = mesh;
        self.scene.cull = cull;
        self.scene_name = self.meshes.name();
        Ok(())
    }

    /// Changes the scene as `action` asks. Screenshot, shader reload and Quit are the
    /// window's business.
    pub fn apply(&mut self, action: Action) -> Result<Effect> {
        let scene = &mut self.scene;
        match action {
            Action::SetTerms(terms) => scene.terms = terms,
            Action::ScaleShininess(factor) => {
                let n = scene.material.shininess * factor;
                // Doubling 0 would stay 0 forever: start again from 1.
                scene.material.shininess = if n == 0.0 && factor > 1.0 {
                    1.0
                } else {
                    n.min(1e6)
                };
            }
            Action::MoveLight(steps) => {
                let (right, up, back) = camera_axes(scene);
                scene.light.position +=
                    LIGHT_STEP * (steps.x * right + steps.y * up + steps.z * back);
            }
            Action::Orbit { dx, dy } => orbit(scene, dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL),
            Action::Zoom(notches) => zoom(scene, ZOOM_PER_NOTCH.powf(notches)),
            Action::NextScene => {
                self.next_scene()?;
                return Ok(Effect::Mesh);
            }
            Action::ToggleCull => {
                scene.cull = match scene.cull {
                    CullMode::None => CullMode::Back,
                    CullMode::Back => CullMode::None,
                }
            }
            // A new specialization of the same shaders: the pipeline key changes, and the
            // frame picks (or builds) the pipeline for it.
            Action::NextShadingModel => scene.shading_model = scene.shading_model.next(),
            Action::NextView => scene.view = scene.view.next(),
            Action::Screenshot
            | Action::TogglePanel
            | Action::ReloadShaders
            | Action::NextExerciseView
            | Action::Quit => return Ok(Effect::None),
        }
        Ok(Effect::Scene)
    }

    /// Replaces mesh and culling with the next scene's ([`MeshCycle::advance`]); everything
    /// else stays.
    fn next_scene(&mut self) -> Result<()> {
        let (mesh, cull) = self.meshes.advance()?;
        self.scene.mesh = mesh;
        self.scene.cull = cull;
        self.scene_name = self.meshes.name();
        Ok(())
    }

    /// The window title: scene, shading model, debug view, terms, shininess, culling, frame
    /// time and rate; first, if there are any, the shader error that live reload is showing
    /// and the last mesh load's error.
    pub fn title(&self, frame_ms: f64, errors: Errors) -> String {
        let terms = self.scene.terms;
        let names: Vec<&str> = [
            (terms.ambient, "ambient"),
            (terms.diffuse, "diffuse"),
            (terms.specular, "specular"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect();
        let cull = match self.scene.cull {
            CullMode::None => "off",
            CullMode::Back => "back",
        };
        let fps = if frame_ms > 0.0 {
            1000.0 / frame_ms
        } else {
            0.0
        };
        let shader = (errors.shader).map_or(String::new(), |e| format!("shader error: {e} · "));
        let mesh = (errors.mesh).map_or(String::new(), |e| format!("mesh not loaded: {e} · "));
        let error = shader + &mesh;
        format!(
            "vkphong — {error}{} · {} · {} view · {} · n = {} · culling {} · {:.2} ms ({:.0} fps)",
            self.scene_name,
            self.scene.shading_model.name(),
            self.scene.view.name(),
            names.join("+"),
            self.scene.material.shininess,
            cull,
            frame_ms,
            fps
        )
    }
}

/// The camera's right, up and backward unit vectors (backward points from target to eye).
fn camera_axes(scene: &Scene) -> (Vec3, Vec3, Vec3) {
    let camera = &scene.camera;
    let back = (camera.eye - camera.target).normalize();
    let right = camera.up.cross(back).normalize();
    let up = back.cross(right);
    (right, up, back)
}

/// Turns the eye about the target: `yaw` about the camera's up vector, then `pitch` towards
/// the up pole (a drag down lifts the eye), stopping 5° short of either pole so the view
/// never flips over.
fn orbit(scene: &mut Scene, yaw: f32, pitch: f32) {
    let camera = &mut scene.camera;
    let up = camera.up.normalize();
    let offset = Quat::from_axis_angle(up, -yaw) * (camera.eye - camera.target);
    let right = up.cross(offset).normalize();
    let limit = 5f32.to_radians();
    // The angle between the up vector and the eye, seen from the target: 0 at the top pole.
    let elevation = offset.normalize().dot(up).clamp(-1.0, 1.0).acos();
    let wanted = (elevation - pitch).clamp(limit, std::f32::consts::PI - limit);
    // A positive turn about up × offset tips the offset away from up.
    camera.eye = camera.target + Quat::from_axis_angle(right, wanted - elevation) * offset;
}

/// Moves the eye towards the target by `factor` of its distance, staying between the near
/// and far planes.
fn zoom(scene: &mut Scene, factor: f32) {
    let camera = &mut scene.camera;
    let offset = camera.eye - camera.target;
    let distance = offset.length();
    let closest = camera.near * 2.0;
    // max(): with near and far close together the range could otherwise be empty.
    let farthest = (camera.far * 0.9).max(closest);
    let wanted = (distance * factor).clamp(closest, farthest);
    camera.eye = camera.target + offset * (wanted / distance);
}

#[cfg(test)]
mod tests;
