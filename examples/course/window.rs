//! The window and its event loop for the window stages (`examples/02-present.rs` …
//! `examples/05-depth-and-phong.rs`). Not Vulkan: winit owns the main loop and calls back for
//! each event, and this file turns that into what vulkan-tutorial's GLFW loop is —
//! `while (!glfwWindowShouldClose(window)) { glfwPollEvents(); drawFrame(); }` — ending early
//! after `--frames N` (`checks`). Each stage implements [`Stage`] and calls [`run`]; included
//! with `#[path = "course/window.rs"] mod window;`.

#![allow(dead_code)] // not every stage reads every field

use std::error::Error;

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// What a stage is told for each frame.
pub struct Frame<'a> {
    pub window: &'a Window,
    /// Frames drawn before this one.
    pub number: u64,
    /// The last frame `--frames` asks for.
    pub last: bool,
}

/// A window stage: its Vulkan objects, made once the window exists.
pub trait Stage: Sized {
    /// Draws one frame; false when nothing was drawn (the next call draws the same frame).
    fn draw(&mut self, frame: Frame) -> Result<bool>;
    /// Destroys every Vulkan object, before the window goes.
    fn close(self);
}

/// Opens a `width`×`height` window titled `title`, makes the stage with `create`, draws
/// until Escape, closing the window or `frames` frames; returns the number of frames drawn.
pub fn run<S: Stage>(
    title: &str,
    resizable: bool,
    frames: Option<u64>,
    create: impl FnOnce(&Window) -> Result<S>,
) -> Result<u64> {
    let event_loop = EventLoop::new()?;
    // Poll: draw continuously instead of sleeping until the next input event.
    event_loop.set_control_flow(ControlFlow::Poll);
    let attributes = Window::default_attributes()
        .with_title(title)
        .with_inner_size(PhysicalSize::new(640, 480))
        .with_resizable(resizable);
    let mut app = App {
        attributes: Some(attributes),
        create: Some(create),
        limit: frames,
        window: None,
        stage: None,
        frames: 0,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    // The stage's objects first, the window after: the surface must not outlive its window.
    if let Some(stage) = app.stage.take() {
        stage.close();
    }
    drop(app.window.take());
    match app.error {
        Some(error) => Err(error),
        None => Ok(app.frames),
    }
}

struct App<S, F> {
    attributes: Option<winit::window::WindowAttributes>,
    create: Option<F>,
    /// `--frames`: how many frames to draw before the loop ends by itself.
    limit: Option<u64>,
    window: Option<Window>,
    stage: Option<S>,
    frames: u64,
    /// The first error; the loop stops and `run` returns it.
    error: Option<Box<dyn Error>>,
}

impl<S: Stage, F: FnOnce(&Window) -> Result<S>> ApplicationHandler for App<S, F> {
    /// Called when the application may create windows (once, on desktop systems).
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        let (Some(attributes), Some(create)) = (self.attributes.take(), self.create.take()) else {
            return;
        };
        let created = event_loop
            .create_window(attributes)
            .map_err(Box::<dyn Error>::from)
            .and_then(|window| Ok((create(&window)?, window)));
        match created {
            Ok((stage, window)) => {
                self.stage = Some(stage);
                self.window = Some(window);
            }
            Err(error) => self.fail(event_loop, error),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::KeyboardInput { event, .. } if is_escape_press(&event) => {
                event_loop.exit()
            }
            WindowEvent::RedrawRequested => {
                if let Err(error) = self.redraw(event_loop) {
                    self.fail(event_loop, error);
                }
            }
            _ => {}
        }
    }

    /// After each batch of events: ask for the next frame.
    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(window) = &self.window {
            window.request_redraw();
        }
    }
}

fn is_escape_press(event: &KeyEvent) -> bool {
    event.logical_key == Key::Named(NamedKey::Escape) && event.state == ElementState::Pressed
}

impl<S: Stage, F> App<S, F> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: Box<dyn Error>) {
        self.error.get_or_insert(error);
        event_loop.exit();
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let (Some(window), Some(stage)) = (&self.window, &mut self.stage) else {
            return Ok(());
        };
        let last = self.limit.is_some_and(|n| self.frames + 1 >= n);
        let frame = Frame {
            window,
            number: self.frames,
            last,
        };
        if !stage.draw(frame)? {
            return Ok(());
        }
        self.frames += 1;
        if last {
            event_loop.exit();
        }
        Ok(())
    }
}
