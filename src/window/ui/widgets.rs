//! The panel's contents: what a student can change, and the numbers the shader receives.
//!
//! Owns nothing. [`show`] lays the panel out against the [`Scene`] and edits it in place,
//! exactly as the keys do (`controls::ViewState::apply`): the next frame writes the uniforms
//! and picks the pipeline from the scene, whoever changed it. Each slider's rectangle is
//! recorded under a name (`kd.g`, `n`, `light.x`, …) for the test mode's `ui:NAME` clicks.
//!
//! The sliders only clamp what they edit ([`SliderClamping::Edits`]): a light colour of 2
//! given on the command line stays 2 until the slider is touched, so the window keeps drawing
//! what `vkphong render` draws.

use std::collections::HashMap;
use std::ops::RangeInclusive;
use std::path::PathBuf;

use egui::{Color32, DragValue, Rect, RichText, Slider, SliderClamping, TextEdit, Ui};
use glam::Vec3;

use crate::frame_time::FrameBreakdown;
use crate::scene::{CullMode, DebugView, NormalMatrixMode, Scene, ShadingModel};
use crate::uniforms::PhongUniforms;

/// The panel's width in points.
pub const WIDTH: f32 = 300.0;

/// The narrowest scene beside the panel, in points: in a narrower window the panel folds.
pub const MIN_SCENE_WIDTH: f32 = 200.0;

/// The name of the whole panel's rectangle among the widgets'.
pub const PANEL: &str = "panel";

/// The panel's mesh field: the path typed in, the load it asks for, the last load's error.
#[derive(Debug, Default)]
pub struct MeshField {
    /// What the field holds.
    pub path: String,
    /// A load asked for (Load, or Enter in the field), not yet taken by the window.
    pub requested: Option<PathBuf>,
    /// Why the last mesh asked for (dropped or typed) did not load.
    pub error: Option<String>,
}

/// Where the panel went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A column on the left, the scene beside it.
    Beside,
    /// Folded into a note over the scene's corner (the window is too narrow for both): the
    /// scene has the whole window.
    Folded,
}

/// The whole panel: a fixed-width column on the left, scrolling when the window is short;
/// folded into a note when the window is too narrow for it and the scene beside it.
pub fn show(
    context: &egui::Context,
    (scene, mesh): (&mut Scene, &mut MeshField),
    breakdown: &FrameBreakdown,
    rects: &mut HashMap<String, Rect>,
) -> Layout {
    if context.content_rect().width() < WIDTH + MIN_SCENE_WIDTH {
        let note = folded_note(context);
        rects.clear();
        rects.insert(PANEL.to_string(), note);
        return Layout::Folded;
    }
    let panel = egui::SidePanel::left("vkphong-parameters")
        .resizable(false)
        .exact_width(WIDTH)
        .show(context, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.label(RichText::new("F1 hides this panel").weak());
                super::breakdown::show(ui, breakdown);
                let mut rows = Rows { ui, rects };
                rows.mesh(mesh);
                rows.material(scene);
                rows.light(scene);
                rows.modes(scene);
                readout(rows.ui, &PhongUniforms::new(scene));
            });
        });
    rects.insert(PANEL.to_string(), panel.response.rect);
    Layout::Beside
}

/// The folded panel: a note in the top-left corner that says why, and how to hide it.
fn folded_note(context: &egui::Context) -> Rect {
    let needed = ((WIDTH + MIN_SCENE_WIDTH) * context.pixels_per_point()).ceil();
    egui::Area::new(egui::Id::new("vkphong-folded"))
        .fixed_pos(egui::pos2(0.0, 0.0))
        .show(context, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_max_width(WIDTH.min(context.content_rect().width() - 16.0).max(60.0));
                ui.label(format!(
                    "Panel folded: the window is too narrow for it beside the scene \
                     (widen it to {needed} px). F1 hides this note."
                ));
            });
        })
        .response
        .rect
}

/// Adds rows to the panel, recording the sliders' rectangles.
struct Rows<'a> {
    ui: &'a mut Ui,
    rects: &'a mut HashMap<String, Rect>,
}

impl Rows<'_> {
    fn material(&mut self, scene: &mut Scene) {
        self.ui.heading("Material");
        let material = &mut scene.material;
        self.color("ka (AmbientColor)", "ka", &mut material.ambient);
        self.color("kd (DiffuseColor)", "kd", &mut material.diffuse);
        self.color("ks (SpecularColor)", "ks", &mut material.specular);
        self.ui.label("n (Shininess)");
        let shininess = SliderRange {
            text: "n",
            slider: 0.0..=1024.0,
            typed: 0.0..=1e6,
            logarithmic: true,
            speed: 0.5,
        };
        self.slider("n", &mut material.shininess, shininess);
    }

    fn light(&mut self, scene: &mut Scene) {
        self.ui.heading("Light");
        let light = &mut scene.light;
        self.ui.label("LightPosition (world)");
        for (axis, value) in ["x", "y", "z"].into_iter().zip(light.position.as_mut()) {
            let range = SliderRange {
                text: axis,
                slider: -10.0..=10.0,
                typed: -1e3..=1e3,
                logarithmic: false,
                speed: 0.02,
            };
            self.slider(&format!("light.{axis}"), value, range);
        }
        self.color("Ip (LightColor)", "light", &mut light.color);
        self.color("Ia (AmbientLightColor)", "ambient", &mut light.ambient);
    }

    fn modes(&mut self, scene: &mut Scene) {
        let ui = &mut *self.ui;
        ui.heading("Terms");
        ui.horizontal(|ui| {
            for (on, name) in [
                (&mut scene.terms.ambient, "ambient"),
                (&mut scene.terms.diffuse, "diffuse"),
                (&mut scene.terms.specular, "specular"),
            ] {
                let response = ui.checkbox(on, name);
                self.rects.insert(name.to_string(), response.rect);
            }
        });
        ui.heading("Shading model");
        ui.horizontal_wrapped(|ui| {
            for model in ShadingModel::ALL {
                let response = ui.selectable_value(&mut scene.shading_model, model, model.name());
                self.rects.insert(model.name().to_string(), response.rect);
            }
        });
        ui.heading("Debug view");
        ui.horizontal_wrapped(|ui| {
            for view in DebugView::ALL {
                let response = ui.selectable_value(&mut scene.view, view, view.name());
                self.rects.insert(view.name().to_string(), response.rect);
            }
        });
        ui.heading("Normal matrix");
        let modes = [
            (NormalMatrixMode::InverseTranspose, "inverse-transpose"),
            (NormalMatrixMode::Model, "mat3(model)"),
        ];
        ui.horizontal(|ui| {
            for (mode, name) in modes {
                let response = ui.selectable_value(&mut scene.normal_matrix_mode, mode, name);
                self.rects.insert(name.to_string(), response.rect);
            }
        });
        ui.heading("Culling");
        ui.horizontal(|ui| {
            for (mode, name) in [(CullMode::None, "none"), (CullMode::Back, "back")] {
                let response = ui.selectable_value(&mut scene.cull, mode, name);
                self.rects.insert(format!("cull.{name}"), response.rect);
            }
        });
    }

    /// The mesh: a path and a Load button (what dropping a file on the window does, where
    /// the window system delivers no drops), and the last load's error.
    fn mesh(&mut self, field: &mut MeshField) {
        self.ui.heading("Mesh");
        let rects = &mut *self.rects;
        self.ui.horizontal(|ui| {
            let edit = TextEdit::singleline(&mut field.path)
                .hint_text("path/to/model.obj")
                .desired_width(190.0);
            let edit = ui.add(edit);
            rects.insert("mesh.path".to_string(), edit.rect);
            let entered = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            let load = ui.button("Load");
            rects.insert("mesh.load".to_string(), load.rect);
            let path = field.path.trim();
            if (load.clicked() || entered) && !path.is_empty() {
                field.requested = Some(PathBuf::from(path));
            }
        });
        match &field.error {
            Some(error) => {
                let text = format!("not loaded: {error}");
                self.ui
                    .label(RichText::new(text).color(Color32::from_rgb(255, 128, 128)));
            }
            None => {
                self.ui
                    .label(RichText::new("or drop an .obj file on the window").weak());
            }
        }
    }

    /// A colour: a picker (its button named `name`, the sliders `name.r` …) and one slider
    /// per channel, 0..1.
    fn color(&mut self, label: &str, name: &str, color: &mut Vec3) {
        self.ui.horizontal(|ui| {
            ui.label(label);
            // The scene's colours are the bytes the UNORM swapchain holds, i.e. sRGB-encoded
            // already: the picker must show them as such, not as linear values.
            let mut bytes = (color.clamp(Vec3::ZERO, Vec3::ONE) * 255.0)
                .round()
                .to_array();
            let mut srgb = bytes.map(|v| v as u8);
            let response = ui.color_edit_button_srgb(&mut srgb);
            self.rects.insert(name.to_string(), response.rect);
            if response.changed() {
                bytes = srgb.map(f32::from);
                *color = Vec3::from_array(bytes) / 255.0;
            }
        });
        for (channel, value) in ["r", "g", "b"].into_iter().zip(color.as_mut()) {
            self.slider(
                &format!("{name}.{channel}"),
                value,
                SliderRange::channel(channel),
            );
        }
    }

    /// A slider without its own number box (its rectangle is then the rail alone, so that a
    /// scripted click at an end gives the range's end), and beside it an editable number that
    /// accepts values in `typed`, beyond the slider's range.
    fn slider(&mut self, name: &str, value: &mut f32, range: SliderRange) {
        self.ui.horizontal(|ui| {
            ui.label(range.text);
            let slider = Slider::new(value, range.slider)
                .show_value(false)
                .logarithmic(range.logarithmic)
                .clamping(SliderClamping::Edits);
            let response = ui.add(slider);
            self.rects.insert(name.to_string(), response.rect);
            let number = DragValue::new(value)
                .speed(range.speed)
                .range(range.typed)
                .clamp_existing_to_range(false)
                .max_decimals(3);
            ui.add(number);
        });
    }
}

/// A slider's ranges and label.
struct SliderRange {
    text: &'static str,
    /// What the slider spans.
    slider: RangeInclusive<f32>,
    /// What may be typed into the number beside it.
    typed: RangeInclusive<f32>,
    logarithmic: bool,
    /// Change per dragged pixel on the number.
    speed: f32,
}

impl SliderRange {
    fn channel(text: &'static str) -> Self {
        Self {
            text,
            slider: 0.0..=1.0,
            typed: 0.0..=1e3,
            logarithmic: false,
            speed: 0.005,
        }
    }
}

/// The uniform block as the fragment shader reads it (`PhongUniforms` in lighting.glsl).
fn readout(ui: &mut Ui, uniforms: &PhongUniforms) {
    ui.heading("Uniforms (as the shader gets them)");
    let vec3 = |v: [f32; 3]| format!("{:.3} {:.3} {:.3}", v[0], v[1], v[2]);
    let rows = [
        ("AmbientLightColor", vec3(uniforms.ambient_light_color)),
        ("LightPosition", vec3(uniforms.light_position)),
        ("LightColor", vec3(uniforms.light_color)),
        ("EyePosition", vec3(uniforms.eye_position)),
        ("AmbientColor", vec3(uniforms.ambient_color)),
        ("DiffuseColor", vec3(uniforms.diffuse_color)),
        ("SpecularColor", vec3(uniforms.specular_color)),
        ("Shininess", format!("{}", uniforms.shininess)),
        ("TermMask", format!("{:03b}", uniforms.term_mask)),
        ("NearPlane", format!("{}", uniforms.near_plane)),
        ("FarPlane", format!("{}", uniforms.far_plane)),
    ];
    egui::Grid::new("uniforms").striped(true).show(ui, |ui| {
        for (name, value) in rows {
            ui.label(RichText::new(name).monospace());
            ui.label(RichText::new(value).monospace().color(Color32::LIGHT_GRAY));
            ui.end_row();
        }
    });
}

#[cfg(test)]
mod tests;
