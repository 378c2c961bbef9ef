//! What `N` cycles through: the built-in scenes, then every OBJ file loaded so far (the
//! `--mesh` one, those dropped onto the window or loaded by path in the panel).
//!
//! Owns the loaded meshes, on the host: a file is read and fitted once, and `N` comes back to
//! it without reading it again.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::Result;
use crate::mesh::{self, Mesh};
use crate::names::Named;
use crate::scene::{CullMode, MeshSource, SceneKind, SphereDetail};

/// A mesh for the scene, and the culling that goes with it.
pub type Chosen = (Arc<Mesh>, CullMode);

/// Where in the cycle the scene is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum At {
    Builtin(SceneKind),
    Loaded(usize),
}

/// The built-in scenes and the loaded files, in `N`'s order.
pub struct MeshCycle {
    at: At,
    /// Each file once, in the order first loaded.
    loaded: Vec<(PathBuf, Arc<Mesh>)>,
    sphere: SphereDetail,
}

impl MeshCycle {
    /// Starts at `source`, whose mesh is `mesh` (already loaded, for a file); `sphere` is the
    /// built-in sphere's detail.
    pub fn new(source: &MeshSource, mesh: &Arc<Mesh>, sphere: SphereDetail) -> Self {
        let (at, loaded) = match source {
            MeshSource::Builtin(kind) => (At::Builtin(*kind), Vec::new()),
            MeshSource::File(path) => (At::Loaded(0), vec![(path.clone(), Arc::clone(mesh))]),
        };
        Self { at, loaded, sphere }
    }

    /// The scene's name (`sphere`) or the file's path, for the title.
    pub fn name(&self) -> String {
        match self.at {
            At::Builtin(kind) => kind.name().to_string(),
            At::Loaded(i) => self.loaded[i].0.display().to_string(),
        }
    }

    /// The next in the cycle: the built-in scenes in order, then the loaded files, then the
    /// first built-in scene again.
    pub fn advance(&mut self) -> Result<Chosen> {
        let last_builtin = SceneKind::ALL[SceneKind::ALL.len() - 1];
        let next = match self.at {
            At::Builtin(kind) if kind == last_builtin && !self.loaded.is_empty() => At::Loaded(0),
            At::Builtin(kind) => At::Builtin(kind.next()),
            At::Loaded(i) if i + 1 < self.loaded.len() => At::Loaded(i + 1),
            At::Loaded(_) => At::Builtin(SceneKind::ALL[0]),
        };
        let chosen = self.build(next)?;
        self.at = next;
        Ok(chosen)
    }

    /// Reads the OBJ file at `path` and fits it into [-1, 1] as `--mesh` does, adds it to
    /// the cycle (a file loaded before is read again: it may have changed) and moves there.
    /// On error the cycle is unchanged.
    pub fn load(&mut self, path: &Path) -> Result<Chosen> {
        let mut mesh = mesh::load_obj(path)?;
        mesh::fit_to_unit(&mut mesh)?;
        let mesh = Arc::new(mesh);
        let index = match self.loaded.iter().position(|(p, _)| p == path) {
            Some(index) => {
                self.loaded[index].1 = Arc::clone(&mesh);
                index
            }
            None => {
                self.loaded.push((path.to_path_buf(), Arc::clone(&mesh)));
                self.loaded.len() - 1
            }
        };
        self.at = At::Loaded(index);
        Ok((mesh, CullMode::Back))
    }

    fn build(&self, at: At) -> Result<Chosen> {
        match at {
            At::Builtin(kind) => {
                let (mesh, cull) = kind.build(self.sphere)?;
                Ok((Arc::new(mesh), cull))
            }
            // A file is culled as `--mesh` culls it.
            At::Loaded(i) => Ok((Arc::clone(&self.loaded[i].1), CullMode::Back)),
        }
    }
}
