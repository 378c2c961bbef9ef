//! The student's shader program: their one file beside the course's other two, compiled at
//! run time as live reload compiles `shaders/` ([`shader_compiler::compile_program`]).
//!
//! An exercise folder holds only the file the student edits, so the program is assembled in
//! a scratch folder under the system's temporary directory (removed afterwards): the
//! student's file, plus the course's `vertextransform.vert`, `phong.frag` and
//! `lighting.glsl` as this binary was built with them, for the files the exercise does not
//! touch. The compiler's messages name the scratch folder; they are rewritten to name the
//! student's file, so an error reads `exercises/1-diffuse/lighting.glsl:97: error: …`.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::shader_compiler;
use crate::shaders::{ShaderError, ShaderProgram};

/// The course's shader sources, as this binary was built with them.
const COURSE_SOURCES: [(&str, &str); 3] = [
    (
        shader_compiler::VERTEX_SHADER,
        include_str!("../../../shaders/vertextransform.vert"),
    ),
    (
        shader_compiler::FRAGMENT_SHADER,
        include_str!("../../../shaders/phong.frag"),
    ),
    (
        "lighting.glsl",
        include_str!("../../../shaders/lighting.glsl"),
    ),
];

/// Compiles the course program with `student` in place of the course's `file_name`
/// (one of [`shader_compiler::PROGRAM_SOURCES`]).
pub fn compile(file_name: &str, student: &Path) -> Result<ShaderProgram> {
    let source = std::fs::read_to_string(student).map_err(|source| Error::Io {
        path: student.display().to_string(),
        cause: source,
    })?;
    let scratch = Scratch::new()?;
    for (name, course) in COURSE_SOURCES {
        let text = if name == file_name { &source } else { course };
        scratch.write(name, text)?;
    }
    let compiled = shader_compiler::compile_program(&scratch.dir);
    compiled.map_err(|error| Error::Shader(rename(error, &scratch.dir, file_name, student)))
}

/// The compiler's messages with the scratch folder's files renamed: the student's file by
/// the path they gave, the course's files as `shaders/NAME`.
fn rename(error: ShaderError, scratch: &Path, file_name: &str, student: &Path) -> ShaderError {
    let shown = |file: &str| -> String {
        let Ok(name) = Path::new(file).strip_prefix(scratch) else {
            return file.to_string();
        };
        if name == Path::new(file_name) {
            student.display().to_string()
        } else {
            format!("shaders/{}", name.display())
        }
    };
    match error {
        ShaderError::Compile {
            path,
            mut diagnostics,
        } => {
            for diagnostic in &mut diagnostics {
                diagnostic.file = shown(&diagnostic.file);
            }
            ShaderError::Compile {
                path: shown(&path),
                diagnostics,
            }
        }
        other => other,
    }
}

/// A folder of its own under the temporary directory (tempfile's: a name no other process or
/// thread picks), removed on drop.
struct Scratch {
    dir: PathBuf,
    folder: Option<tempfile::TempDir>,
}

impl Scratch {
    fn new() -> Result<Self> {
        let folder = (tempfile::Builder::new()
            .prefix("vkphong-exercise-")
            .tempdir())
        .map_err(|source| Error::Io {
            path: std::env::temp_dir().display().to_string(),
            cause: source,
        })?;
        let dir = folder.path().to_path_buf();
        Ok(Self {
            dir,
            folder: Some(folder),
        })
    }

    fn write(&self, name: &str, text: &str) -> Result<()> {
        let path = self.dir.join(name);
        std::fs::write(&path, text).map_err(|source| Error::Io {
            path: path.display().to_string(),
            cause: source,
        })
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // Only our own scratch files; a failure to remove them loses nothing of the user's.
        if let Some(Err(error)) = self.folder.take().map(tempfile::TempDir::close) {
            log::warn!("could not remove {}: {error}", self.dir.display());
        }
    }
}
