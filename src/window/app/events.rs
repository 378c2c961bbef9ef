//! winit's callbacks: each window event becomes an [`Action`], a resize, a redraw or an exit.

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

use super::{App, PIXELS_PER_NOTCH};
use crate::window::controls::{self, Action};

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none() {
            if let Err(error) = self.open(event_loop) {
                self.fail(event_loop, error);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        // The panel sees every event first; what it uses (a click or drag on a widget, the
        // wheel over it, typing into a number) does not also move the camera or the light.
        let used_by_panel = match (self.panel.as_mut(), self.window.as_ref()) {
            (Some(panel), Some(window)) => panel.on_window_event(window, &event),
            _ => false,
        };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => self.resized(size),
            WindowEvent::KeyboardInput {
                event,
                is_synthetic: false,
                ..
            } if event.state == ElementState::Pressed => {
                match controls::action_for_key(&event.logical_key) {
                    // F1 hides the panel even while one of its fields has the keyboard.
                    Some(Action::TogglePanel) if !event.repeat => {
                        self.act(event_loop, Action::TogglePanel)
                    }
                    _ if used_by_panel => {}
                    // Holding a key repeats it: fine for moving the light, not for toggles.
                    Some(action @ Action::MoveLight(_)) => self.act(event_loop, action),
                    Some(action) if !event.repeat => self.act(event_loop, action),
                    _ => {}
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                // A press on the panel starts no orbit, nor one left of the scene's area; a
                // release anywhere ends one.
                self.dragging =
                    state == ElementState::Pressed && !used_by_panel && self.cursor_on_scene();
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, false, Some(last)) = (self.dragging, used_by_panel, self.cursor) {
                    let (dx, dy) = ((position.x - last.x) as f32, (position.y - last.y) as f32);
                    self.act(event_loop, Action::Orbit { dx, dy });
                }
                self.cursor = Some(position);
            }
            WindowEvent::MouseWheel { delta, .. } if !used_by_panel && self.cursor_on_scene() => {
                let notches = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(position) => {
                        (position.y / PIXELS_PER_NOTCH) as f32
                    }
                };
                self.act(event_loop, Action::Zoom(notches));
            }
            // X11, Windows and macOS deliver dropped files; Wayland does not yet (winit
            // issue #1881): the panel's mesh field loads by path everywhere.
            WindowEvent::DroppedFile(path) => self.load_mesh(event_loop, &path),
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let minimised = self.presenter.as_ref().is_some_and(|p| {
            let (_, window) = p.sizes();
            window.width == 0 || window.height == 0
        });
        // A minimised window sleeps until an event wakes it; the test script keeps going.
        if minimised && self.script.is_empty() {
            event_loop.set_control_flow(ControlFlow::Wait);
        } else if let Some(window) = &self.window {
            window.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.shut_down();
    }
}
