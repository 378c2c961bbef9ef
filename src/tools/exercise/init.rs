//! `vkphong exercise init DIR`: the shader track's starting files, compiled into the binary,
//! written into a folder of the student's choosing, so that an installed `vkphong` (no
//! checkout anywhere) can start the exercises: `vkphong exercise init course && cd course &&
//! vkphong exercise check 1`.
//!
//! What it writes is the shader track's part of the repository's `exercises/` without the
//! solutions (README.md, each exercise's README.md, hints.md and the file to edit) and
//! `docs/tour.md`, the course the READMEs link to (its pictures stay in the repository). A
//! file that is already there is kept: it may hold the student's work. The Vulkan track's
//! exercises are programs built with cargo inside vkphong's source, so they need a checkout.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// One file `init` writes: its path under the folder, and its text.
#[derive(Clone, Copy, Debug)]
pub struct StartingFile {
    /// Relative, with `/` separators, e.g. `exercises/1-diffuse/lighting.glsl`.
    pub path: &'static str,
    /// The file as the repository holds it.
    pub text: &'static str,
}

/// `starting_file!("exercises/…")`: the path and the text of one file of the repository.
macro_rules! starting_file {
    ($path:literal) => {
        StartingFile {
            path: $path,
            text: include_str!(concat!("../../../", $path)),
        }
    };
}

/// Every file `init` writes, in the order it writes them.
pub const STARTING_FILES: &[StartingFile] = &[
    starting_file!("exercises/1-diffuse/README.md"),
    starting_file!("exercises/1-diffuse/hints.md"),
    starting_file!("exercises/1-diffuse/lighting.glsl"),
    starting_file!("exercises/2-specular/README.md"),
    starting_file!("exercises/2-specular/hints.md"),
    starting_file!("exercises/2-specular/lighting.glsl"),
    starting_file!("exercises/3-light-behind/README.md"),
    starting_file!("exercises/3-light-behind/hints.md"),
    starting_file!("exercises/3-light-behind/lighting.glsl"),
    starting_file!("exercises/4-normal-matrix/README.md"),
    starting_file!("exercises/4-normal-matrix/hints.md"),
    starting_file!("exercises/4-normal-matrix/vertextransform.vert"),
    starting_file!("exercises/5-blinn-phong/README.md"),
    starting_file!("exercises/5-blinn-phong/hints.md"),
    starting_file!("exercises/5-blinn-phong/lighting.glsl"),
    starting_file!("exercises/6-attenuation/README.md"),
    starting_file!("exercises/6-attenuation/hints.md"),
    starting_file!("exercises/6-attenuation/lighting.glsl"),
    starting_file!("exercises/7-directional/README.md"),
    starting_file!("exercises/7-directional/hints.md"),
    starting_file!("exercises/7-directional/lighting.glsl"),
    starting_file!("exercises/8-two-lights/README.md"),
    starting_file!("exercises/8-two-lights/hints.md"),
    starting_file!("exercises/8-two-lights/lighting.glsl"),
    starting_file!("exercises/9-gouraud/README.md"),
    starting_file!("exercises/9-gouraud/hints.md"),
    starting_file!("exercises/9-gouraud/vertextransform.vert"),
    starting_file!("exercises/README.md"),
    starting_file!("docs/tour.md"),
];

/// What [`init`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Initialized {
    /// The files it wrote.
    pub written: Vec<PathBuf>,
    /// The files that were there already, left as they were.
    pub kept: Vec<PathBuf>,
}

/// Writes [`STARTING_FILES`] under `dir` (created if missing), keeping every file that is
/// already there.
pub fn init(dir: &Path) -> Result<Initialized> {
    let mut done = Initialized::default();
    for file in STARTING_FILES {
        let path = file
            .path
            .split('/')
            .fold(dir.to_path_buf(), |path, part| path.join(part));
        if path.exists() {
            done.kept.push(path);
            continue;
        }
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |cause| Error::Io { path, cause }
        };
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder).map_err(io(folder))?;
        }
        std::fs::write(&path, file.text).map_err(io(&path))?;
        done.written.push(path);
    }
    Ok(done)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::exercise::EXERCISES;

    /// The list is, file for file, `exercises/README.md` and the folder of every exercise
    /// of [`EXERCISES`] (the shader track): a file added there is written by `init` too, or
    /// this fails.
    #[test]
    fn every_starting_file_of_the_repository_is_embedded() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut on_disk = vec![
            "exercises/README.md".to_string(),
            "docs/tour.md".to_string(),
        ];
        for exercise in &EXERCISES {
            let folder = exercise.folder(Path::new(""));
            for entry in std::fs::read_dir(root.join(&folder)).unwrap() {
                let name = entry.unwrap().file_name().to_string_lossy().into_owned();
                on_disk.push(format!("exercises/{}/{name}", exercise.slug));
            }
        }
        on_disk.sort();
        let mut embedded: Vec<String> = STARTING_FILES.iter().map(|f| f.path.to_string()).collect();
        embedded.sort();
        assert_eq!(embedded, on_disk);
    }

    #[test]
    fn init_writes_every_file_and_keeps_the_students_own() {
        let dir = std::env::temp_dir().join(format!("vkphong-init-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = init(&dir).unwrap();
        assert_eq!(first.written.len(), STARTING_FILES.len());
        assert!(first.kept.is_empty());
        let edited = dir.join("exercises/1-diffuse/lighting.glsl");
        std::fs::write(&edited, "my work").unwrap();
        let second = init(&dir).unwrap();
        assert!(second.written.is_empty());
        assert_eq!(second.kept.len(), STARTING_FILES.len());
        assert_eq!(std::fs::read_to_string(&edited).unwrap(), "my work");
        let readme = std::fs::read_to_string(dir.join("exercises/README.md")).unwrap();
        let embedded = STARTING_FILES
            .iter()
            .find(|f| f.path == "exercises/README.md");
        assert_eq!(Some(readme.as_str()), embedded.map(|f| f.text));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
