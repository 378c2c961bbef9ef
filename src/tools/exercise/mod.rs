//! `vkphong exercise`: small shader exercises that the CPU oracle checks.
//!
//! Each exercise (folder `exercises/N-name/` of the repository) is one file of the course
//! program — `lighting.glsl` or `vertextransform.vert` — with one piece left out or wrong,
//! and a README with the task. [`check`] compiles the student's file with the course's
//! other files at run time ([`program::compile`], as live reload does), draws the exercise's
//! scenes with it ([`Renderer::set_program`]), compares each image with the oracle's
//! ([`crate::check::oracle`], [`crate::check::compare`]) and, where it fails, says in words
//! what is wrong ([`diagnose`]) and writes the actual, expected and difference PNGs.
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

pub mod diagnose;
pub mod program;
mod report;
pub mod vulkan;

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::check::compare::{self, Tolerance};
use crate::check::oracle;
use crate::error::{Error, Result};
use crate::scene::{CullMode, Scene, ShadingModel};
use crate::{mesh, Renderer};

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
}

/// Every exercise, in order.
pub const EXERCISES: [Exercise; 5] = [
    exercise(1, "1-diffuse", "add the diffuse term", "lighting.glsl"),
    exercise(2, "2-specular", "add the specular term", "lighting.glsl"),
    exercise(
        3,
        "3-light-behind",
        "a light behind the surface gives ambient only",
        "lighting.glsl",
    ),
    exercise(
        4,
        "4-normal-matrix",
        "normals under a non-uniform scale",
        "vertextransform.vert",
    ),
    Exercise {
        shading_model: ShadingModel::BlinnPhong,
        ..exercise(
            5,
            "5-blinn-phong",
            "Blinn-Phong with the half vector",
            "lighting.glsl",
        )
    },
];

const fn exercise(
    number: u32,
    slug: &'static str,
    title: &'static str,
    file: &'static str,
) -> Exercise {
    Exercise {
        number,
        slug,
        title,
        file,
        shading_model: ShadingModel::Phong,
    }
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

    /// The scenes the check draws: a sphere lit from the front; lit from the side and a
    /// little behind (a lit crescent, most of what the camera sees faces away from the
    /// light); lit from behind with a low shininess (where a highlight on the dark side would
    /// be bright); and stretched (a non-uniform scale).
    pub fn scenes(&self) -> Result<Vec<(&'static str, Scene)>> {
        let mut sphere = Scene::new(mesh::uv_sphere(48, 32)?);
        sphere.cull = CullMode::Back;
        sphere.shading_model = self.shading_model;
        sphere.camera.eye = Vec3::new(0.0, 0.0, 4.5);
        let front = sphere.clone();
        let mut side = sphere.clone();
        side.light.position = Vec3::new(4.0, 1.5, -1.0);
        let mut back = sphere.clone();
        back.light.position = Vec3::new(2.0, 1.0, -4.0);
        back.material.shininess = 8.0;
        let mut stretched = sphere;
        stretched.model.scale = Vec3::new(1.5, 0.6, 1.0);
        stretched.model.rotate_degrees = Vec3::new(0.0, 0.0, 35.0);
        Ok(vec![
            ("front-light", front),
            ("side-light", side),
            ("back-light", back),
            ("stretched", stretched),
        ])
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
    let program = program::compile(exercise.file, &options.shader)?;
    renderer.set_program(program)?;
    let mut outcomes = Vec::new();
    for (name, scene) in exercise.scenes()? {
        let actual = renderer.render(&scene, options.width, options.height)?;
        let expected = oracle::render_reference(&scene, options.width, options.height);
        let comparison = compare::compare(&actual, &expected, Tolerance::STRICT);
        let mut outcome = SceneOutcome {
            name,
            comparison,
            findings: Vec::new(),
            images: None,
        };
        if !outcome.passed() {
            outcome.findings = diagnose::diagnose(&scene, &actual, &expected);
            let prefix = options.out_dir.join(name);
            outcome.images = Some(Images::write(&prefix, &actual, &expected)?);
        }
        outcomes.push(outcome);
    }
    Ok(Report {
        exercise: *exercise,
        shader: options.shader.clone(),
        outcomes,
    })
}
