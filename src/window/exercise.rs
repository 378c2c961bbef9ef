//! `vkphong window --exercise N`: a shader exercise live in the window.
//!
//! Owns, on the host: which exercise, the student's file and its last seen version ([`crate::watch`]), what
//! the scene's area shows ([`Shown`]), the image last made for it. Nothing on the device:
//! the difference image's student half is drawn by the window's own engine
//! (`Presenter::render_offscreen`), which draws with the student's program already.
//!
//! The window draws with the course program, the student's file in place of the course's
//! ([`Exercise::compile`], as `vkphong exercise check` compiles it), and compiles it again
//! whenever the file is saved (polled once per frame, as live reload polls `shaders/`). `T`
//! toggles the area between the student's image (the live window), the expected one and
//! their difference. The expected image is the CPU oracle's image of the current view
//! ([`oracle::render_reference`]) — what the check compares with — not the course shader's:
//! the course shader is what the student is rebuilding, so it cannot judge the rebuild.

use std::path::{Path, PathBuf};

use image::RgbaImage;

use crate::check::oracle;
use crate::error::Result;
use crate::scene::Scene;
use crate::shaders::ShaderProgram;
use crate::tools::exercise::Exercise;
use crate::uniforms::{PerDraw, PhongUniforms};
use crate::watch::Watch;

/// What the scene's area shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// The student's program, live.
    Student,
    /// The CPU oracle's image of the same view.
    Expected,
    /// |student − expected| per channel.
    Difference,
}

impl Shown {
    /// What `T` shows next.
    pub fn next(self) -> Self {
        match self {
            Self::Student => Self::Expected,
            Self::Expected => Self::Difference,
            Self::Difference => Self::Student,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Student => "your image",
            Self::Expected => "the expected image",
            Self::Difference => "the difference",
        }
    }
}

/// The view's key: what the image shown was made for.
type Key = (Vec<u8>, u32, u32);

/// A shader exercise shown live.
pub struct ExerciseView {
    exercise: &'static Exercise,
    student: PathBuf,
    saved: Watch,
    /// What the area shows.
    pub shown: Shown,
    /// The last compile error of the student's file (the last good program draws on).
    pub error: Option<String>,
    /// What the overlay shows now, and for which view.
    made: Option<(Shown, Key)>,
}

impl ExerciseView {
    /// Exercise `number`, the student's file in the checkout at `root`; the scene to start
    /// with is the exercise's first.
    pub fn new(number: u32, root: &Path) -> Result<(Self, Scene)> {
        let exercise = Exercise::find(number)?;
        let student = exercise.starting_shader(root);
        let scene = exercise
            .scenes()?
            .into_iter()
            .next()
            .map(|(_, scene)| scene)
            .ok_or(crate::error::Error::Internal("an exercise without scenes"))?;
        let view = Self {
            exercise,
            saved: Watch::new([student.clone()]),
            student,
            shown: Shown::Student,
            error: None,
            made: None,
        };
        Ok((view, scene))
    }

    /// The title's line: the exercise, what the area shows, the key.
    pub fn title(&self) -> String {
        format!(
            "exercise {} ({}): {} — T: yours / expected / difference",
            self.exercise.number,
            self.student.display(),
            self.shown.name()
        )
    }

    /// Whether the student's file changed since the last compile.
    pub fn poll(&mut self) -> bool {
        self.saved.changed()
    }

    /// Compiles the student's file; on error keeps the message (the last good program draws
    /// on) and returns `None`.
    pub fn compile(&mut self) -> Option<ShaderProgram> {
        self.saved.mark_seen();
        match self.exercise.compile(&self.student) {
            Ok(program) => {
                log::info!(
                    "exercise {}: compiled {} (watched: saving it compiles it again; T: yours / expected / difference)",
                    self.exercise.number,
                    self.student.display()
                );
                self.error = None;
                // The window draws the new program: the difference is made again.
                self.made = None;
                Some(program)
            }
            Err(error) => {
                log::warn!("{error}");
                self.error = Some(error.to_string().lines().next().unwrap_or("").to_string());
                None
            }
        }
    }

    /// The image the area should show for `scene` at `width`×`height`, when it changed:
    /// `Some(None)` for the live scene, `Some(Some(image))` for an image, `None` when what is
    /// shown already fits. `student` draws the scene with the student's program (the
    /// window's engine, offscreen).
    pub fn image(
        &mut self,
        scene: &Scene,
        (width, height): (u32, u32),
        student: impl FnOnce(&Scene, u32, u32) -> Result<RgbaImage>,
    ) -> Result<Option<Option<RgbaImage>>> {
        let key = view_key(scene, width, height);
        if self.made.as_ref() == Some(&(self.shown, key.clone())) {
            return Ok(None);
        }
        self.made = Some((self.shown, key));
        let expected = || oracle::render_reference(scene, width, height).image;
        let image = match self.shown {
            Shown::Student => None,
            Shown::Expected => Some(expected()),
            Shown::Difference => Some(difference(&student(scene, width, height)?, &expected())),
        };
        Ok(Some(image))
    }
}

/// |a − b| per colour channel, opaque.
pub fn difference(a: &RgbaImage, b: &RgbaImage) -> RgbaImage {
    RgbaImage::from_fn(a.width(), a.height(), |x, y| {
        let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
        image::Rgba([
            p[0].abs_diff(q[0]),
            p[1].abs_diff(q[1]),
            p[2].abs_diff(q[2]),
            255,
        ])
    })
}

/// Everything the image depends on: the uniforms, the matrices, the mesh, the modes, the size.
fn view_key(scene: &Scene, width: u32, height: u32) -> Key {
    let mut key = bytemuck::bytes_of(&PhongUniforms::new(scene)).to_vec();
    let per_draw = PerDraw::new(scene, width as f32 / height as f32);
    key.extend_from_slice(bytemuck::bytes_of(&per_draw));
    key.extend_from_slice(&(std::sync::Arc::as_ptr(&scene.mesh) as usize).to_le_bytes());
    key.extend([
        scene.shading_model as u8,
        scene.view as u8,
        scene.normal_matrix_mode as u8,
        scene.cull as u8,
    ]);
    (key, width, height)
}
