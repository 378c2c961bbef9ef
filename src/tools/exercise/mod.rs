//! `vkphong exercise`: the shader track's exercises, which the CPU oracle checks.
//!
//! Each exercise (folder `exercises/N-name/` of the repository; the list is [`EXERCISES`],
//! in `catalogue.rs` with the scenes of each) is one file of the course program —
//! `lighting.glsl` or `vertextransform.vert` — with one piece left out or wrong, a README
//! with the task, and the hints that [`hints`] reveals one at a time. [`check`] compiles the student's file with the course's
//! other files at run time (`program::compile`, as live reload does), draws the exercise's
//! scenes with it ([`Renderer::set_program`]), compares each image with the oracle's
//! ([`crate::check::oracle`], [`crate::check::compare`]) and, where it fails, says in words
//! what is wrong ([`diagnose`]) and writes the actual, expected and difference PNGs.
//!
//! A live view of an exercise needs the same two things the check does: the student's file,
//! [`Exercise::starting_shader`], and the program built around it, [`Exercise::compile`]
//! (then [`Exercise::scenes`] and [`crate::check::oracle::render_reference`] for the
//! expected image).
//!
//! ```no_run
//! use std::path::Path;
//! use vkphong::tools::exercise::{self, CheckOptions, Exercise};
//!
//! let mut renderer = vkphong::Renderer::new(&vkphong::ContextOptions::from_env())?;
//! let exercise = Exercise::find(1)?;
//! let options = CheckOptions::new(exercise.starting_shader(Path::new(".")), "target/ex1".into());
//! let report = exercise::check(&mut renderer, exercise, &options)?;
//! print!("{report}");
//! # Ok::<(), vkphong::Error>(())
//! ```

mod catalogue;
pub mod diagnose;
pub mod hints;
pub mod init;
pub(crate) mod program;
mod report;
pub mod vulkan;

use std::path::{Path, PathBuf};

use crate::check::compare::{self, Tolerance};
use crate::check::oracle;
use crate::error::{Error, Result};
use crate::scene::{Scene, ShadingModel};
use crate::shaders::ShaderProgram;
use crate::Renderer;

pub use catalogue::{SceneSet, ATTENUATION, EXERCISES};
pub use report::{Images, Report, SceneOutcome};

/// One exercise: which file the student edits and which shading model its scenes use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Exercise {
    /// 1, 2, …: the order to do them in.
    pub number: u32,
    /// The folder's name under `exercises/`, e.g. `1-diffuse`.
    pub slug: &'static str,
    /// One line: what to do.
    pub title: &'static str,
    /// The file of the course program the exercise is about (its name in `shaders/`).
    pub file: &'static str,
    /// The shading model of the exercise's scenes.
    pub shading_model: ShadingModel,
    /// Which scenes the check draws.
    pub scene_set: SceneSet,
}

impl Exercise {
    /// Exercise `number`, or an error that lists the exercises.
    pub fn find(number: u32) -> Result<&'static Exercise> {
        EXERCISES
            .iter()
            .find(|e| e.number == number)
            .ok_or_else(|| {
                Error::InvalidInput(format!(
                    "there is no exercise {number}; the exercises are 1 to {} (`vkphong exercise list`)",
                    EXERCISES.len()
                ))
            })
    }

    /// `ROOT/exercises/SLUG`: the exercise's folder in a checkout at `root`.
    pub fn folder(&self, root: &Path) -> PathBuf {
        root.join("exercises").join(self.slug)
    }

    /// The file the student edits, in a checkout at `root`.
    pub fn starting_shader(&self, root: &Path) -> PathBuf {
        self.folder(root).join(self.file)
    }

    /// The reference solution, in a checkout at `root`.
    pub fn solution(&self, root: &Path) -> PathBuf {
        root.join("exercises/solutions")
            .join(self.slug)
            .join(self.file)
    }

    /// The scenes the check draws, by name (also the prefix of their PNGs). The course's
    /// lights: a sphere lit from the front, from the side, from behind, and stretched by a
    /// non-uniform scale. The exercises that build another light model have three scenes
    /// of that model each.
    pub fn scenes(&self) -> Result<Vec<(&'static str, Scene)>> {
        catalogue::scenes(self)
    }

    /// The program to draw with: the course's shaders with `student` (a file of the
    /// exercise's kind, [`Exercise::file`]) in place of the course's own. What `check`
    /// compiles, and what a live view of the exercise would.
    pub fn compile(&self, student: &Path) -> Result<ShaderProgram> {
        program::compile(self.file, student)
    }
}

/// What [`check`] needs besides the exercise.
#[derive(Clone, Debug)]
pub struct CheckOptions {
    /// The student's file (a `lighting.glsl` or `vertextransform.vert`).
    pub shader: PathBuf,
    /// Where the PNGs of a failing scene go (created if missing).
    pub out_dir: PathBuf,
    /// Image width of each scene.
    pub width: u32,
    /// Image height of each scene.
    pub height: u32,
}

impl CheckOptions {
    /// 160×120 images: enough pixels for every region, quick on a CPU driver.
    pub fn new(shader: PathBuf, out_dir: PathBuf) -> Self {
        Self {
            shader,
            out_dir,
            width: 160,
            height: 120,
        }
    }
}

/// Compiles the student's shader, draws every scene of `exercise` with it and judges each
/// against the oracle. A shader that does not compile is an [`Error::Shader`] naming
/// `file:line`; a wrong image is a failing [`Report`], not an error. The renderer keeps the
/// student's program afterwards.
pub fn check(
    renderer: &mut Renderer,
    exercise: &Exercise,
    options: &CheckOptions,
) -> Result<Report> {
    let program = exercise.compile(&options.shader)?;
    renderer.set_program(program)?;
    let mut outcomes: Vec<(SceneOutcome, bool, bool)> = Vec::new();
    for (name, scene) in exercise.scenes()? {
        let actual = renderer.render(&scene, options.width, options.height)?;
        let expected = oracle::render_reference(&scene, options.width, options.height);
        let comparison = compare::compare(&actual, &expected, Tolerance::STRICT);
        let mut explained = false;
        let mut outcome = SceneOutcome {
            name,
            comparison,
            findings: Vec::new(),
            images: None,
        };
        if !outcome.passed() {
            let (findings, known) = diagnose::explain(&scene, &actual, &expected);
            outcome.findings = findings;
            explained = known;
            let prefix = options.out_dir.join(name);
            outcome.images = Some(Images::write(&prefix, &actual, &expected)?);
        }
        // Where a known mistake explains the image, the sentence about stretched scenes
        // below would only distract.
        let unexplained = !outcome.passed() && !explained;
        outcomes.push((outcome, diagnose::stretched(&scene), unexplained));
    }
    Ok(Report {
        exercise: *exercise,
        shader: options.shader.clone(),
        outcomes: only_stretched_fail(outcomes),
    })
}

/// The outcomes, each with whether its scene is stretched and whether no known mistake
/// explains it. Where every failing scene, and only those, has a non-uniform scale (where
/// the normal matrix matters, and where a normal it carries is not unit length), an
/// unexplained one gets a sentence saying so.
fn only_stretched_fail(outcomes: Vec<(SceneOutcome, bool, bool)>) -> Vec<SceneOutcome> {
    let only = outcomes.iter().any(|(o, _, _)| !o.passed())
        && outcomes
            .iter()
            .all(|(o, stretched, _)| o.passed() != *stretched);
    outcomes
        .into_iter()
        .map(|(mut outcome, _, unexplained)| {
            if only && unexplained {
                outcome.findings.push(
                    "only the scenes with a non-uniform scale fail: there the normals need \
                     (M⁻¹)ᵀ, the transpose of the inverse (not mat3(Model), not the inverse \
                     alone), and a normal it carries is not unit length: normalise N before \
                     lighting()"
                        .to_string(),
                );
            }
            outcome
        })
        .collect()
}
