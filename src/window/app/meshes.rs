//! Loading a mesh while the window runs: a file dropped on it, or a path typed into the
//! panel's Mesh field (winit delivers no drops on Wayland yet, winit issue #1881).
//!
//! Owns nothing: an `App` method kept apart from the event handling.

use winit::event_loop::ActiveEventLoop;

use super::App;

impl App {
    /// Loads the OBJ file at `path` (dropped on the window, typed into the panel) as the
    /// scene's mesh. A file that does not load is no failure of the window: its error goes to
    /// the log (a warning), the title and the panel, and the last good mesh draws on.
    pub(super) fn load_mesh(&mut self, event_loop: &ActiveEventLoop, path: &std::path::Path) {
        match self.view.load_mesh(path) {
            Ok(()) => {
                log::info!(
                    "loaded {} ({} triangles)",
                    path.display(),
                    self.view.scene.mesh.triangle_count()
                );
                self.mesh_error = None;
                let uploaded = match self.presenter.as_mut() {
                    Some(presenter) => presenter.set_mesh(&self.view.scene.mesh),
                    None => Ok(()),
                };
                if let Err(error) = uploaded {
                    self.fail(event_loop, error);
                }
            }
            Err(error) => {
                log::warn!("mesh not loaded: {error}");
                self.mesh_error = Some(error.to_string());
            }
        }
        if let Some(panel) = self.panel.as_mut() {
            panel.show_mesh_error(self.mesh_error.clone());
        }
        self.show_title();
    }
}
