//! The parameter panel: egui widgets over the scene, for the material, the light and the
//! modes, with a readout of the uniforms as the shader receives them.
//!
//! Owns, on the host: the [`egui::Context`] (widget state, fonts), the `egui_winit::State`
//! that turns winit events into egui input, and the panel's last tessellated triangles
//! ([`PanelFrame`]). On the device: nothing here; [`renderer::UiRenderer`] (owned by the
//! presenter) records those triangles into the scene's rendering pass, or keeps them drawn
//! in an image of its own, as [`kept::KeptPanel`] decides each frame.
//!
//! Data flow of a frame with the panel shown: winit events → [`Panel::on_window_event`] (egui
//! sees them first; what it consumes never reaches the camera) → [`Panel::update`] runs the
//! widgets against the [`Scene`] (they edit it in place, as the keys do) and tessellates →
//! the presenter copies the panel's kept pixels over the scene after its pass, drawing them
//! again first if egui ran since (or, when the panel reaches over the scene, records the
//! panel's triangles after the scene's draws in the same pass: `renderer`).
//!
//! egui is run only when something could have changed what it shows: an input event, a
//! repaint egui asked for (an animation), or a change of the numbers it displays. Otherwise
//! the last frame's triangles are drawn again, with no layout or tessellation.

mod breakdown;
pub mod kept;
pub mod renderer;
mod widgets;

use std::collections::HashMap;
use std::time::{Duration, Instant};

use egui::epaint::ClippedPrimitive;
use egui::{Pos2, Rect, TexturesDelta, ViewportId};
use winit::event::WindowEvent;
use winit::window::Window;

#[cfg(feature = "test-hooks")]
use crate::error::{Error, Result};
use crate::frame_time::FrameBreakdown;
use crate::scene::Scene;
use crate::uniforms::PhongUniforms;

/// What the panel displays besides the scene: compared frame to frame to know whether egui
/// must run again.
#[derive(Clone, Copy, PartialEq)]
struct Shown {
    uniforms: [u8; std::mem::size_of::<PhongUniforms>()],
    modes: (u8, u8, u8, u8),
    breakdown: FrameBreakdown,
    screen: (u32, u32),
}

impl Shown {
    fn new(scene: &Scene, breakdown: &FrameBreakdown, screen: (u32, u32)) -> Self {
        Self {
            uniforms: bytemuck::cast(PhongUniforms::new(scene)),
            modes: (
                scene.shading_model as u8,
                scene.view as u8,
                scene.normal_matrix_mode as u8,
                scene.cull as u8,
            ),
            breakdown: *breakdown,
            screen,
        }
    }
}

/// The panel's triangles for the presenter, and the texture changes to apply before drawing
/// them (the font atlas at first, new glyphs later).
#[derive(Default)]
pub struct PanelFrame {
    /// egui's tessellated output, in points.
    pub primitives: Vec<ClippedPrimitive>,
    /// Physical pixels per point.
    pub pixels_per_point: f32,
    /// Textures to upload (and free) before the panel is drawn: the presenter's next
    /// `draw_frame` applies and clears them.
    pub textures: TexturesDelta,
    /// Which egui run made `primitives` (a new run, new triangles): the presenter keeps the
    /// panel's pixels from one run to the next (`renderer::UiRenderer`).
    pub generation: u64,
    /// The panel's column in physical pixels, from the left edge, when everything egui drew
    /// lies inside it and is opaque there, so that its pixels can be kept and copied; `None`
    /// when something reaches over the scene (an open colour picker, a tooltip) or the column
    /// does not end on a pixel edge: then the triangles are drawn over the scene every frame.
    pub column: Option<u32>,
    /// The pixel columns the panel takes on the left, which the scene is drawn beside; 0 when
    /// the panel is folded into a note over the scene (the window is too narrow for both).
    pub scene_left: u32,
}

impl PanelFrame {
    /// [`PanelFrame::column`] for `primitives` in a panel whose rectangle is `panel` (points).
    fn column_of(
        primitives: &[ClippedPrimitive],
        panel: Rect,
        pixels_per_point: f32,
    ) -> Option<u32> {
        let right = panel.right() * pixels_per_point;
        let whole_pixels = right.fract() == 0.0 && right >= 1.0 && panel.left() <= 0.0;
        // egui's anti-aliasing feathers every edge half a pixel outwards, to zero coverage:
        // geometry that far outside the column leaves the pixels beyond it unchanged.
        let feathered = panel.expand(0.5 / pixels_per_point);
        let inside = primitives.iter().all(|clipped| {
            let drawn = match &clipped.primitive {
                egui::epaint::Primitive::Mesh(mesh) => mesh.calc_bounds(),
                // A paint callback could draw anywhere: not kept.
                egui::epaint::Primitive::Callback(_) => return false,
            };
            // Drawn only where the geometry and its clip rectangle meet.
            let drawn = drawn.intersect(clipped.clip_rect);
            !drawn.is_positive() || feathered.contains_rect(drawn)
        });
        (whole_pixels && inside).then_some(right as u32)
    }
}

/// The panel's host side: egui and its input.
pub struct Panel {
    context: egui::Context,
    input: egui_winit::State,
    /// Shown (drawn, and given input) or hidden (F1 toggles).
    visible: bool,
    frame: PanelFrame,
    /// Something egui must see happened since it last ran.
    dirty: bool,
    /// What the last run displayed.
    shown: Option<Shown>,
    /// When egui asked to run again (an animation), if it did.
    repaint_at: Option<Instant>,
    /// Where each named widget was in the last run: the panel's own rectangle for presses
    /// on it, every widget's for the test hooks' clicks.
    rects: HashMap<String, Rect>,
    /// A scripted click's release, sent in the egui run after its press (test hook): where,
    /// and [`Panel::runs`] when it was pressed.
    #[cfg(feature = "test-hooks")]
    release: Option<(Pos2, u64)>,
    /// egui runs so far (a scripted click waits for the first).
    pub runs: u64,
    /// The cursor, in points, as the latest event put it.
    cursor: Option<Pos2>,
    /// Whether [`PanelFrame::column`] may be set.
    keep_pixels: bool,
    /// The mesh field's path, request and error.
    mesh: widgets::MeshField,
    /// The window's size in physical pixels, as the latest `Resized` event gave it (egui-winit
    /// also asks for a run on that event; this holds even if it did not): asking winit every
    /// frame is a round trip to the X server, which waits there for the server to take the
    /// last frame's image.
    screen: (u32, u32),
}

impl Panel {
    /// A panel for `window`, shown or not; `keep_pixels`: its column may be kept and copied
    /// ([`PanelFrame::column`]) rather than drawn every frame.
    pub fn new(window: &Window, visible: bool, keep_pixels: bool) -> Self {
        let context = egui::Context::default();
        let input = egui_winit::State::new(
            context.clone(),
            ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        Self {
            context,
            input,
            visible,
            frame: PanelFrame::default(),
            dirty: true,
            shown: None,
            repaint_at: None,
            rects: HashMap::new(),
            #[cfg(feature = "test-hooks")]
            release: None,
            runs: 0,
            cursor: None,
            keep_pixels,
            mesh: widgets::MeshField::default(),
            screen: window.inner_size().into(),
        }
    }

    /// Whether the panel is drawn.
    #[cfg(feature = "test-hooks")]
    pub fn visible(&self) -> bool {
        self.visible
    }

    /// Shows a hidden panel, hides a shown one.
    pub fn toggle(&mut self) {
        self.visible = !self.visible;
        self.dirty = true;
    }

    /// Gives `event` to egui first. Returns whether egui used it (a click or drag on a
    /// widget, typing into a field): then it must not also move the camera.
    pub fn on_window_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        if let WindowEvent::Resized(size) = event {
            self.screen = (*size).into();
        }
        // egui-winit asks for a repaint on every RedrawRequested; the panel redraws its last
        // triangles instead, and runs egui only when something egui sees has changed.
        if !self.visible || matches!(event, WindowEvent::RedrawRequested) {
            return false;
        }
        let response = self.input.on_window_event(window, event);
        self.dirty |= response.repaint;
        match event {
            WindowEvent::CursorMoved { position, .. } => {
                let scale = window.scale_factor();
                self.cursor = Some(Pos2::new(
                    (position.x / scale) as f32,
                    (position.y / scale) as f32,
                ));
            }
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            _ => {}
        }
        // egui judges a press by where the pointer was in its last run, which may be a frame
        // behind the cursor: a press is also the panel's when it lands on the panel as last
        // laid out.
        let pressed_on_panel = matches!(
            event,
            WindowEvent::MouseInput {
                state: winit::event::ElementState::Pressed,
                ..
            }
        ) && self
            .cursor
            .zip(self.rects.get(widgets::PANEL))
            .is_some_and(|(pos, panel)| panel.contains(pos));
        response.consumed || pressed_on_panel
    }

    /// Runs the widgets against `scene` if anything egui shows could have changed, and
    /// returns the triangles to draw this frame (`None` when hidden).
    pub fn update(
        &mut self,
        window: &Window,
        scene: &mut Scene,
        breakdown: &FrameBreakdown,
    ) -> Option<&mut PanelFrame> {
        if !self.visible {
            return None;
        }
        let shown = Shown::new(scene, breakdown, self.screen);
        let due = self.repaint_at.is_some_and(|at| Instant::now() >= at);
        if self.dirty || due || self.shown != Some(shown) {
            self.run(window, scene, breakdown);
            // The widgets may have changed the scene; this run already drew the new values.
            self.shown = Some(Shown::new(scene, breakdown, self.screen));
        }
        Some(&mut self.frame)
    }

    /// This frame's triangles after [`Panel::update`] (`None` when hidden).
    pub fn frame(&mut self) -> Option<&mut PanelFrame> {
        self.visible.then_some(&mut self.frame)
    }

    fn run(&mut self, window: &Window, scene: &mut Scene, breakdown: &FrameBreakdown) {
        let raw = self.input.take_egui_input(window);
        let rects = &mut self.rects;
        let mut layout = widgets::Layout::Beside;
        let mesh = &mut self.mesh;
        let output = self.context.run(raw, |context| {
            layout = widgets::show(context, (scene, mesh), breakdown, rects);
        });
        self.input
            .handle_platform_output(window, output.platform_output);
        let delay = output
            .viewport_output
            .get(&ViewportId::ROOT)
            .map_or(Duration::MAX, |v| v.repaint_delay);
        self.repaint_at = Instant::now().checked_add(delay);
        self.frame.primitives = self
            .context
            .tessellate(output.shapes, output.pixels_per_point);
        self.frame.pixels_per_point = output.pixels_per_point;
        self.frame.generation += 1;
        let beside = layout == widgets::Layout::Beside;
        let panel = self.rects.get(widgets::PANEL).filter(|_| beside);
        // Whole pixels: the scene starts where nothing of the panel's column is left.
        self.frame.scene_left = panel.map_or(0, |panel| {
            (panel.right() * output.pixels_per_point).ceil() as u32
        });
        // A folded note does not fill a column from top to bottom: it is drawn over the scene.
        let keep = self.keep_pixels;
        self.frame.column = panel.filter(|_| keep).and_then(|&panel| {
            PanelFrame::column_of(&self.frame.primitives, panel, output.pixels_per_point)
        });
        self.frame.textures.append(output.textures_delta);
        self.dirty = false;
        self.runs += 1;
    }

    /// The path the mesh field asked to load (Load, or Enter), once.
    pub fn take_mesh_request(&mut self) -> Option<std::path::PathBuf> {
        self.mesh.requested.take()
    }

    /// Shows why the last mesh did not load (`None`: it did), from the next frame on.
    pub fn show_mesh_error(&mut self, error: Option<String>) {
        if self.mesh.error != error {
            self.mesh.error = error;
            self.dirty = true;
        }
    }

    /// Test hook: `text` typed on the keyboard, for the field that has egui's focus (a click
    /// on it gave it): egui gets it in its next run.
    #[cfg(feature = "test-hooks")]
    pub fn type_text(&mut self, text: &str) {
        let events = &mut self.input.egui_input_mut().events;
        events.push(egui::Event::Text(text.to_string()));
        self.dirty = true;
    }

    /// Test hook: whether a scripted click's release has not reached egui yet. The next
    /// click waits for it: egui folds the events of one run together, so a release and the
    /// next click's move and press in the same run would drag the first widget to the second
    /// one's place.
    #[cfg(feature = "test-hooks")]
    pub fn clicking(&self) -> bool {
        self.release.is_some()
    }

    /// Test hook: a click (press, then release in the next egui run) on the widget `name`, at
    /// `fraction` of its width from the left (a slider's ends give its range's ends).
    #[cfg(feature = "test-hooks")]
    pub fn click(&mut self, name: &str, fraction: f32) -> Result<()> {
        if !self.visible {
            return Err(Error::InvalidInput(format!(
                "test mode: ui:{name} — the panel is hidden"
            )));
        }
        let Some(rect) = self.rects.get(name) else {
            let mut known: Vec<&str> = self.rects.keys().map(String::as_str).collect();
            known.sort_unstable();
            return Err(Error::InvalidInput(format!(
                "test mode: ui:{name} — no such widget on the panel (it has: {})",
                known.join(", ")
            )));
        };
        // One point inside the widget's edges, so that both ends are reachable.
        let x = (rect.left() + fraction.clamp(0.0, 1.0) * rect.width())
            .clamp(rect.left() + 1.0, rect.right() - 1.0);
        let pos = Pos2::new(x, rect.center().y);
        if !self.context.content_rect().contains(pos) {
            return Err(Error::InvalidInput(format!(
                "test mode: ui:{name} — the widget is outside the window (at {pos:?}); make the window taller"
            )));
        }
        let events = &mut self.input.egui_input_mut().events;
        events.push(egui::Event::PointerMoved(pos));
        events.push(pointer(pos, true));
        self.release = Some((pos, self.runs));
        self.dirty = true;
        Ok(())
    }

    /// Test hook, before the frame's [`Panel::update`]: a scripted click's release once egui
    /// ran with its press (a press and its release in one run would not click).
    #[cfg(feature = "test-hooks")]
    pub fn release_scripted_click(&mut self) {
        if let Some((pos, pressed_at)) = self.release {
            if self.runs > pressed_at {
                self.input.egui_input_mut().events.push(pointer(pos, false));
                self.release = None;
                self.dirty = true;
            }
        }
    }
}

impl Drop for Panel {
    fn drop(&mut self) {
        // Textures egui made that no frame drew are dropped with the window (egui asserts in
        // debug builds that every texture change was applied or cleared on purpose).
        self.frame.textures.clear();
    }
}

#[cfg(feature = "test-hooks")]
fn pointer(pos: Pos2, pressed: bool) -> egui::Event {
    egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::default(),
    }
}
