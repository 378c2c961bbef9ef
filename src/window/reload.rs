//! Live shader reload: notice that a shader source changed, compile it, report how it went.
//!
//! Owns nothing Vulkan. [`LiveReload`] knows the directory the runtime compiler reads
//! (`--shaders DIR`, or `./shaders` when it holds the course shaders: [`LiveShaders`]), the last
//! seen version of each of its [`PROGRAM_SOURCES`] ([`crate::watch`]), and whether the last
//! compile failed.
//! Swapping the program in is the caller's job (a closure, so this is testable without a
//! device): the window's presenter waits for its frames in flight and calls
//! [`crate::vulkan::shading::ShadingResources::set_program`], which keeps the old pipelines on error.
//!
//! The watch is a poll, once per frame, of three files' modification time and length (the rule
//! of [`crate::watch`], shared by every watcher of vkphong): a few microseconds, no extra
//! thread or crate. Per frame rather than every few hundred
//! milliseconds so that the test mode is deterministic: a change made before frame k is
//! compiled before frame k is drawn. Editors that save by writing a new file and renaming it
//! over the old one are noticed too (the new file has its own time).

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::shader_compiler::{self, PROGRAM_SOURCES};
use crate::shaders::ShaderError;
use crate::shaders::ShaderProgram;
use crate::watch::Watch;

/// Where the window's live reload gets its shaders.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LiveShaders {
    /// No live reload: the shaders compiled into the binary draw all the time.
    Off,
    /// Watch this directory, starting with the shaders compiled into the binary: what the
    /// window does in a checkout, where `./shaders` holds the course shaders.
    Watch(PathBuf),
    /// Compile this directory at start (`--shaders DIR`), then watch it.
    CompileAndWatch(PathBuf),
}

impl LiveShaders {
    /// The command line's rule: `--shaders DIR` if given; else `./shaders` if it holds every
    /// file of [`PROGRAM_SOURCES`] (the binary runs in a checkout); else off. An installed
    /// binary run elsewhere thus never watches the folder it was built in.
    pub fn choose(explicit: Option<PathBuf>) -> Self {
        if let Some(dir) = explicit {
            return LiveShaders::CompileAndWatch(dir);
        }
        let local = PathBuf::from("shaders");
        if PROGRAM_SOURCES
            .iter()
            .all(|name| local.join(name).is_file())
        {
            LiveShaders::Watch(local)
        } else {
            LiveShaders::Off
        }
    }

    /// The directory to watch, if any.
    pub fn dir(&self) -> Option<&Path> {
        match self {
            LiveShaders::Off => None,
            LiveShaders::Watch(dir) | LiveShaders::CompileAndWatch(dir) => Some(dir),
        }
    }
}

/// The shader sources being watched, and the outcome of the last reload.
pub struct LiveReload {
    dir: PathBuf,
    sources: Watch,
    error: Option<String>,
    /// Successful reloads so far.
    pub reloads: u64,
    /// Failed reloads so far (compile errors, or a pipeline that could not be built).
    pub failures: u64,
}

/// What became of one reload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The new program draws from now on.
    Reloaded,
    /// The old program keeps drawing; the message says why (possibly several lines).
    Failed(String),
}

impl LiveReload {
    /// Starts watching `dir`: what is there now counts as seen.
    pub fn new(dir: PathBuf) -> Self {
        let mut sources = Watch::new(PROGRAM_SOURCES.iter().map(|name| dir.join(name)));
        sources.mark_seen();
        Self {
            dir,
            sources,
            error: None,
            reloads: 0,
            failures: 0,
        }
    }

    /// The directory the shaders are compiled from.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether a watched file was saved since the last call, by [`crate::watch`]'s rule (a
    /// file that is missing is being saved: nothing until it is back).
    pub fn poll(&mut self) -> bool {
        self.sources.changed()
    }

    /// Compiles the sources and hands the program to `install`, which swaps it in (and
    /// leaves the old one in place when it fails). Logs the outcome: on error a warning with one
    /// `file:line: message` line per compiler diagnostic.
    pub fn reload(&mut self, install: impl FnOnce(ShaderProgram) -> Result<()>) -> Outcome {
        // Whatever is compiled now is what the watch has seen.
        self.sources.mark_seen();
        let (outcome, title) = match shader_compiler::compile_program(&self.dir) {
            Ok(program) => match install(program) {
                Ok(()) => (Outcome::Reloaded, None),
                Err(error) => {
                    let message = format!("building the pipeline failed: {error}");
                    let title = message.lines().next().map(str::to_string);
                    (Outcome::Failed(message), title)
                }
            },
            Err(error) => (
                Outcome::Failed(error.to_string()),
                Some(self.title_summary(&error)),
            ),
        };
        self.error = title;
        match &outcome {
            Outcome::Reloaded => {
                self.reloads += 1;
                log::info!("shaders reloaded from {}", self.dir.display());
            }
            Outcome::Failed(message) => {
                self.failures += 1;
                // One record: the compiler's `file:line: error` lines follow the first as
                // they are, each on its own line.
                log::warn!("shader reload failed; the last good shaders keep drawing:\n{message}");
            }
        }
        outcome
    }

    /// For the window title: the first error of the last reload, while it stands.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// [`ShaderError::summary`] with the directory left out: `phong.frag:41: error: …`.
    fn title_summary(&self, error: &ShaderError) -> String {
        let prefix = format!("{}{}", self.dir.display(), std::path::MAIN_SEPARATOR);
        error.summary().replace(&prefix, "")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vkphong-watch-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for name in PROGRAM_SOURCES {
            let from = shader_compiler::source_dir().join(name);
            std::fs::copy(from, dir.join(name)).unwrap();
        }
        dir
    }

    #[test]
    fn the_watch_sees_writes_and_renames_waits_out_removals_and_sees_nothing_else() {
        let dir = scratch("poll");
        let mut watch = LiveReload::new(dir.clone());
        assert!(!watch.poll(), "unchanged files");
        std::fs::write(dir.join("unwatched.txt"), "x").unwrap();
        assert!(!watch.poll(), "a file that is not a shader source");
        let path = dir.join("lighting.glsl");
        let mut source = std::fs::read_to_string(&path).unwrap();
        source.push_str("\n// edited\n");
        std::fs::write(&path, &source).unwrap();
        assert!(watch.poll(), "a write");
        assert!(!watch.poll(), "seen once");
        // An editor's save: a new file renamed over the old one.
        let temporary = dir.join("phong.frag.swp");
        std::fs::copy(dir.join("phong.frag"), &temporary).unwrap();
        std::fs::write(&temporary, "// shorter\n").unwrap();
        std::fs::rename(&temporary, dir.join("phong.frag")).unwrap();
        assert!(watch.poll(), "a rename");
        // A removal is a save in progress: nothing until the file is back.
        let vertex = dir.join("vertextransform.vert");
        let source = std::fs::read_to_string(&vertex).unwrap();
        std::fs::remove_file(&vertex).unwrap();
        assert!(!watch.poll(), "a file missing");
        std::fs::write(&vertex, source + "// saved again\n").unwrap();
        assert!(watch.poll(), "the file back");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_failed_reload_keeps_its_error_for_the_title_until_one_succeeds() {
        let dir = scratch("failure");
        std::fs::remove_file(dir.join("phong.frag")).unwrap();
        let mut watch = LiveReload::new(dir.clone());
        // No phong.frag (or no glslc at all): an error, and `install` is never called.
        let outcome = watch.reload(|_| panic!("nothing to install"));
        assert!(matches!(outcome, Outcome::Failed(_)), "{outcome:?}");
        let error = watch.error().unwrap().to_string();
        assert!(!error.contains('\n'), "one line: {error}");
        assert_eq!((watch.reloads, watch.failures), (0, 1));
        // A program the device refuses is a failure too, with the device's reason.
        std::fs::copy(
            shader_compiler::source_dir().join("phong.frag"),
            dir.join("phong.frag"),
        )
        .unwrap();
        // (Needs glslc, as the first half does not: the failure above is one either way.)
        if shader_compiler::compile_program(&dir).is_ok() {
            let refused = watch.reload(|_| Err(Error::InvalidInput("refused".to_string())));
            assert!(matches!(&refused, Outcome::Failed(m) if m.contains("refused")));
            assert!(watch.error().unwrap().contains("refused"));
            assert_eq!(watch.reload(|_| Ok(())), Outcome::Reloaded);
            assert_eq!(watch.error(), None);
            assert_eq!((watch.reloads, watch.failures), (1, 2));
        }
        std::fs::remove_dir_all(dir).unwrap();
    }
}
