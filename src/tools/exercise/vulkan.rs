//! The Vulkan track of `vkphong exercise` (exercises 10 to 14): each exercise is a Vulkan
//! program of the course (`exercises/N-NAME/main.rs`, an `[[example]]` of the crate) with one
//! thing missing or wrong. [`check`] builds the student's program with cargo
//! ([`run::build`]), runs it with the validation layer and synchronization validation on and
//! a timeout ([`run::run`]), compares the image it wrote with the CPU oracle's
//! ([`crate::check::oracle`]) and explains in words what is wrong: each message of the layer
//! (its VUID or hazard, in plain words: [`explain`]), the region of the image that differs, a
//! hang caught by the timeout, and for exercise 11 the uniform member whose offset differs
//! between the shader's block (read from the SPIR-V) and the bytes the program uploaded
//! ([`layout`]).
//!
//! The verdict rests on the layer's own messages and on the oracle's picture only: nothing
//! reads the student's source.

pub mod explain;
pub mod layout;
mod report;
pub mod run;

use std::path::{Path, PathBuf};
use std::time::Duration;

use glam::Vec3;

use crate::check::compare::{self, Tolerance};
use crate::check::oracle;
use crate::error::{Error, Result};
use crate::mesh;
use crate::scene::{CullMode, Scene};

pub use report::VulkanReport;

/// One exercise of the Vulkan track.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VulkanExercise {
    /// 10, 11, …: the order to do them in.
    pub number: u32,
    /// The folder's name under `exercises/`, e.g. `12-barrier`.
    pub slug: &'static str,
    /// One line: what to do.
    pub title: &'static str,
    /// The files of the folder the student edits.
    pub files: &'static [&'static str],
    /// Whether the program opens a window: it then needs a display, and runs with the
    /// course's switches `--frames 40 --resize 480x320 --screenshot OUT.png`.
    pub window: bool,
}

/// Every exercise of the Vulkan track, in order.
pub const VULKAN_EXERCISES: [VulkanExercise; 5] = [
    exercise(
        10,
        "10-push-constant",
        "CTM and Model as push constants",
        &["transform.vert", "main.rs"],
    ),
    exercise(
        11,
        "11-uniform",
        "add a uniform: LightColor, in GLSL and its std140 mirror",
        &["phong.frag", "main.rs"],
    ),
    exercise(
        12,
        "12-barrier",
        "the barrier between the draw and the readback copy",
        &["main.rs"],
    ),
    exercise(13, "13-depth", "enable the depth test", &["main.rs"]),
    VulkanExercise {
        window: true,
        ..exercise(
            14,
            "14-frames-in-flight",
            "frames in flight: the fence reset",
            &["main.rs"],
        )
    },
];

const fn exercise(
    number: u32,
    slug: &'static str,
    title: &'static str,
    files: &'static [&'static str],
) -> VulkanExercise {
    VulkanExercise {
        number,
        slug,
        title,
        files,
        window: false,
    }
}

impl VulkanExercise {
    /// Exercise `number` of the Vulkan track, if there is one.
    pub fn find(number: u32) -> Option<&'static VulkanExercise> {
        VULKAN_EXERCISES.iter().find(|e| e.number == number)
    }

    /// `ROOT/exercises/SLUG`.
    pub fn folder(&self, root: &Path) -> PathBuf {
        root.join("exercises").join(self.slug)
    }

    /// The `[[example]]` that builds the starting program (or, with `solution`, the
    /// reference solution in `exercises/solutions/SLUG/`).
    pub fn example(&self, solution: bool) -> String {
        let name = format!("ex{}", self.slug);
        if solution {
            name + "-solution"
        } else {
            name
        }
    }

    /// How long the program may run before the check calls it hung.
    pub fn timeout(&self) -> Duration {
        Duration::from_secs(if self.window { 15 } else { 20 })
    }

    /// The scene the program draws, built here from the parameters its README states (not
    /// with the program's code): the course's 48 × 32 sphere seen from (0, 0, 4.5), back
    /// faces culled, the light at (2, 2, 3); exercise 11's light is orange, exercise 13
    /// culls nothing.
    pub fn scene(&self) -> Result<Scene> {
        let mut scene = Scene::new(mesh::uv_sphere(48, 32)?);
        scene.cull = CullMode::Back;
        scene.camera.eye = Vec3::new(0.0, 0.0, 4.5);
        scene.light.position = Vec3::new(2.0, 2.0, 3.0);
        match self.number {
            11 => scene.light.color = layout::LIGHT_COLOR,
            13 => scene.cull = CullMode::None,
            _ => {}
        }
        Ok(scene)
    }
}

/// What [`check`] needs besides the exercise.
#[derive(Clone, Debug)]
pub struct VulkanCheckOptions {
    /// The checkout: where `cargo build` runs and the exercise folders are.
    pub root: PathBuf,
    /// Check the reference solution instead of the student's program.
    pub solution: bool,
    /// Run this program instead of building one (its shaders are beside `source`).
    pub binary: Option<PathBuf>,
    /// The folder of the program's GLSL files (exercise 11): the exercise's folder unless
    /// `binary` was built elsewhere.
    pub source: Option<PathBuf>,
    /// Where the image and the PNGs of a failing check go (created if missing).
    pub out_dir: PathBuf,
}

/// Builds (unless given a binary), runs and judges the program of `exercise`. A program that
/// does not build is an [`Error::ProgramDoesNotBuild`] (cargo printed why); everything the
/// program does wrong once built is in the failing [`VulkanReport`].
pub fn check(exercise: &VulkanExercise, options: &VulkanCheckOptions) -> Result<VulkanReport> {
    let program = match &options.binary {
        Some(path) => path.clone(),
        None => run::build(&options.root, &exercise.example(options.solution))?,
    };
    let source = match (&options.source, options.solution) {
        (Some(dir), _) => dir.clone(),
        (None, true) => options.root.join("exercises/solutions").join(exercise.slug),
        (None, false) => exercise.folder(&options.root),
    };
    std::fs::create_dir_all(&options.out_dir).map_err(|cause| Error::Io {
        path: options.out_dir.display().to_string(),
        cause,
    })?;
    let image_path = options.out_dir.join("image.png");
    let uniforms_path = options.out_dir.join("uniforms.bin");
    let _ = std::fs::remove_file(&image_path);
    let mut args = vec![image_path.display().to_string()];
    if exercise.window {
        // The course's switches: a scripted resize halfway, the last frame's screenshot.
        args = ["--frames", "40", "--resize", "480x320", "--screenshot"]
            .map(String::from)
            .to_vec();
        args.push(image_path.display().to_string());
    }
    if exercise.number == 11 {
        args.extend([
            "--uniforms".to_string(),
            uniforms_path.display().to_string(),
        ]);
    }
    let ran = run::run(&program, &args, exercise.timeout())?;
    let mut report = VulkanReport::new(*exercise, program, ran);
    if exercise.number == 11 {
        let shader = source.join("phong.frag");
        report.findings.extend(layout::diagnose(
            &shader,
            &uniforms_path,
            &exercise.scene()?,
        ));
    }
    if report.run.finished_cleanly() || image_path.is_file() {
        judge_image(exercise, &image_path, &options.out_dir, &mut report)?;
    }
    Ok(report)
}

/// Compares the program's image with the oracle's and says where they differ.
fn judge_image(
    exercise: &VulkanExercise,
    image_path: &Path,
    out_dir: &Path,
    report: &mut VulkanReport,
) -> Result<()> {
    let Ok(image) = image::open(image_path) else {
        report.findings.push(format!(
            "the program wrote no image at {} (see its output above)",
            image_path.display()
        ));
        return Ok(());
    };
    let actual = image.to_rgba8();
    let scene = exercise.scene()?;
    let expected = oracle::render_reference(&scene, actual.width(), actual.height());
    let comparison = compare::compare(&actual, &expected, Tolerance::STRICT);
    if !comparison.passed(Tolerance::STRICT) {
        report
            .findings
            .extend(explain::image_findings(exercise, &actual, &expected));
        let prefix = out_dir.join("image");
        report.images = Some(super::Images::write(&prefix, &actual, &expected)?);
    }
    report.comparison = Some(comparison);
    Ok(())
}

/// Which program `--shader PATH` names for a Vulkan exercise: none means the starting
/// program; the exercise's folder (or a file in it) too; its folder under
/// `exercises/solutions/` (or a file in it) the reference solution. Another path is an
/// error: the programs are `[[example]]`s of the checkout, built where they are.
pub fn choose_program(
    exercise: &VulkanExercise,
    root: &Path,
    given: Option<&Path>,
) -> Result<bool> {
    let Some(path) = given else {
        return Ok(false);
    };
    let folder = if path.is_dir() {
        path
    } else {
        path.parent().unwrap_or(path)
    };
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let solutions = root.join("exercises/solutions").join(exercise.slug);
    if same(folder, &exercise.folder(root)) {
        Ok(false)
    } else if same(folder, &solutions) {
        Ok(true)
    } else {
        Err(Error::InvalidInput(format!(
            "{}: exercise {} is a program of this checkout, built where it is: edit {} \
             (or pass --shader {} for the reference solution)",
            path.display(),
            exercise.number,
            exercise.folder(Path::new("")).display(),
            Path::new("exercises/solutions")
                .join(exercise.slug)
                .display()
        )))
    }
}

/// How a watch tells each check's outcome: a report, or a program that does not build.
pub type Checked<'a> = &'a dyn Fn(Result<&VulkanReport, &Error>);

/// Checks once, then again after every save of one of the exercise's files (the rule of
/// [`crate::watch`]), handing each outcome to `checked`. Returns whether the last check
/// passed; with `exit_on_pass` it returns at the first pass, else only when a check fails to
/// run at all.
pub fn watch(
    exercise: &VulkanExercise,
    options: &VulkanCheckOptions,
    poll: Duration,
    exit_on_pass: bool,
    checked: Checked<'_>,
) -> Result<bool> {
    let mut files = crate::watch::Watch::new(watched_files(exercise, options));
    loop {
        if !files.changed() {
            std::thread::sleep(poll);
            continue;
        }
        let passed = match check(exercise, options) {
            Ok(report) => {
                checked(Ok(&report));
                report.passed()
            }
            // A program that does not build: cargo printed why, and the watch goes on.
            Err(error @ Error::ProgramDoesNotBuild { .. }) => {
                checked(Err(&error));
                false
            }
            Err(error) => return Err(error),
        };
        if passed && exit_on_pass {
            return Ok(true);
        }
    }
}

/// The files of the exercise's folder (or its solution's) that the student edits.
pub fn watched_files(exercise: &VulkanExercise, options: &VulkanCheckOptions) -> Vec<PathBuf> {
    let folder = match options.solution {
        true => options.root.join("exercises/solutions").join(exercise.slug),
        false => exercise.folder(&options.root),
    };
    exercise.files.iter().map(|f| folder.join(f)).collect()
}
