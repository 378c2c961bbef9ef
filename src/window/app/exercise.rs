//! `--exercise N` in the app: the student's file compiled at start and on save, the image
//! the scene's area shows (the difference's student half drawn by the presenter's engine).
//!
//! Owns nothing: `App` methods kept apart from the event handling ([`ExerciseView`] owns
//! the exercise's state).
//!
//! [`ExerciseView`]: crate::window::exercise::ExerciseView

use super::App;
use crate::error::Result;
use crate::window::presenter::area;

impl App {
    /// Compiles the student's file and swaps it in; on error the last good program draws on
    /// and the title says why.
    pub(super) fn compile_exercise(&mut self) {
        let (Some(exercise), Some(presenter)) = (self.exercise.as_mut(), self.presenter.as_mut())
        else {
            return;
        };
        if let Some(program) = exercise.compile() {
            if let Err(error) = presenter.set_program(program, &self.view.scene) {
                log::warn!("{error}");
                exercise.error = Some(error.to_string());
            }
        }
        self.show_title();
    }

    /// Once per frame: the student's file again if it was saved, and the image the scene's
    /// area shows (the live scene, the expected image or the difference) for this view.
    pub(super) fn exercise_frame(&mut self) -> Result<()> {
        if self.exercise.as_mut().is_some_and(|e| e.poll()) {
            self.compile_exercise();
        }
        let (Some(exercise), Some(presenter)) = (self.exercise.as_mut(), self.presenter.as_mut())
        else {
            return Ok(());
        };
        let (_, window) = presenter.sizes();
        if window.width == 0 || window.height == 0 {
            return Ok(());
        }
        let size = area::scene_area(window, self.scene_left).extent;
        let student = |scene: &_, width, height| presenter.render_offscreen(scene, width, height);
        match exercise.image(&self.view.scene, (size.width, size.height), student)? {
            Some(image) => presenter.set_overlay(image.as_ref()),
            None => Ok(()),
        }
    }
}
