//! What is drawn: mesh, camera, model transform, light, material and which Phong terms.
//!
//! Plain data, no Vulkan. The GPU renderer and the CPU oracle both read a [`Scene`]; the
//! renderer's matrices come from [`Scene::ctm`] and [`Scene::normal_matrix`].
//!
//! | module | what |
//! |---|---|
//! | [`camera`] | [`Camera`]: eye, target, up, field of view, near and far; view and projection |
//! | `transform` | [`Transform`]: the model matrix `T · Rz · Ry · Rx · S` |
//! | `material` | [`Light`], [`Material`], [`Terms`] |
//! | `lights` | [`LightModel`]: attenuation, a directional light, two point lights (the exercises) |
//! | `builtin` | [`SceneKind`]: the built-in scenes' meshes and culling; [`MeshSource`] |
//! | `modes` | [`CullMode`], [`ClusterCull`], [`NormalMatrixMode`], [`ShadingModel`], [`DebugView`] |

pub(crate) mod builtin;
pub mod camera;
pub(crate) mod lights;
pub(crate) mod material;
pub(crate) mod modes;
pub(crate) mod transform;

use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};

pub use builtin::{MeshSource, SceneKind, SphereDetail};
pub use camera::Camera;
pub use lights::LightModel;
pub use material::{Light, Material, Terms};
pub use modes::{ClusterCull, CullMode, DebugView, NormalMatrixMode, ShadingModel};
pub use transform::Transform;

use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// Everything needed to draw one image.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Scene {
    /// The triangles, shared: cloning a scene (an animation does, per frame) copies a
    /// pointer, and the renderer recognises the mesh it uploaded by identity
    /// ([`Arc::ptr_eq`]) instead of comparing every vertex.
    pub mesh: Arc<Mesh>,
    /// The camera.
    pub camera: Camera,
    /// The model transform.
    pub model: Transform,
    /// The light.
    pub light: Light,
    /// Which lights shine: the course's one point light ([`LightModel::Point`]), or a model
    /// that only the shader exercises use.
    pub light_model: LightModel,
    /// The material.
    pub material: Material,
    /// Which Phong terms are summed.
    pub terms: Terms,
    /// Face culling.
    pub cull: CullMode,
    /// Whether back-facing clusters are skipped before the pipeline (same image, less work).
    pub cluster_cull: ClusterCull,
    /// Clear colour, linear 0..1 (stored unconverted in the UNORM target).
    pub background: Vec3,
    /// Which normal matrix to use.
    pub normal_matrix_mode: NormalMatrixMode,
    /// Where the lighting equation is evaluated, and with which normal.
    pub shading_model: ShadingModel,
    /// The shaded colour or one quantity of the equation.
    pub view: DebugView,
}

impl Scene {
    /// A scene with default camera, light and material around `mesh`.
    pub fn new(mesh: Mesh) -> Self {
        Self {
            mesh: Arc::new(mesh),
            camera: Camera::default(),
            model: Transform::default(),
            light: Light::default(),
            light_model: LightModel::Point,
            material: Material::default(),
            terms: Terms::ALL,
            cull: CullMode::None,
            cluster_cull: ClusterCull::Auto,
            background: Vec3::new(0.05, 0.05, 0.08),
            normal_matrix_mode: NormalMatrixMode::InverseTranspose,
            shading_model: ShadingModel::Phong,
            view: DebugView::Shaded,
        }
    }

    /// The current transformation matrix, `CTM = projection · view · model`.
    pub fn ctm(&self, aspect: f32) -> Mat4 {
        self.camera.projection(aspect) * self.camera.view() * self.model.matrix()
    }

    /// The matrix that carries normals to world space: (M⁻¹)ᵀ of the model's upper 3×3 (or
    /// `mat3(model)` when [`NormalMatrixMode::Model`] is chosen on purpose).
    pub fn normal_matrix(&self) -> Mat3 {
        let upper = Mat3::from_mat4(self.model.matrix());
        match self.normal_matrix_mode {
            NormalMatrixMode::InverseTranspose => upper.inverse().transpose(),
            NormalMatrixMode::Model => upper,
        }
    }

    /// Checks every number for range and finiteness, and the mesh, so bad input becomes an
    /// error message here instead of a NaN image or a driver crash later.
    pub fn validate(&self) -> Result<()> {
        self.validate_parameters()?;
        self.check_magnitudes()?;
        self.mesh.validate()
    }

    /// [`Scene::validate`] without the mesh: what is checked per frame, when only the
    /// camera, light, material or switches can have changed.
    pub fn validate_parameters(&self) -> Result<()> {
        let vectors = [
            ("eye", self.camera.eye),
            ("target", self.camera.target),
            ("up", self.camera.up),
            ("scale", self.model.scale),
            ("rotate", self.model.rotate_degrees),
            ("translate", self.model.translate),
            ("light", self.light.position),
            ("light-color", self.light.color),
            ("ambient-light", self.light.ambient),
            ("ambient", self.material.ambient),
            ("diffuse", self.material.diffuse),
            ("specular", self.material.specular),
            ("background", self.background),
        ];
        let vectors = vectors.into_iter().chain(self.light_model.vectors());
        for (name, v) in vectors {
            if !v.is_finite() {
                return Err(invalid(format!("--{name} must be finite, got {v}")));
            }
        }
        for (name, x) in [
            ("fov", self.camera.fov_y_degrees),
            ("near", self.camera.near),
            ("far", self.camera.far),
            ("shininess", self.material.shininess),
        ] {
            if !x.is_finite() {
                return Err(invalid(format!("--{name} must be finite, got {x}")));
            }
        }
        let c = &self.camera;
        if !(c.fov_y_degrees > 0.0 && c.fov_y_degrees < 180.0) {
            return Err(invalid(format!(
                "--fov must be between 0 and 180 degrees, got {}",
                c.fov_y_degrees
            )));
        }
        if !(c.near > 0.0 && c.far > c.near) {
            return Err(invalid(format!(
                "need 0 < near < far, got near {} far {}",
                c.near, c.far
            )));
        }
        if (c.target - c.eye).length_squared() == 0.0 {
            return Err(invalid("--eye and --target must differ".to_string()));
        }
        if (c.target - c.eye).cross(c.up).length_squared() == 0.0 {
            return Err(invalid(
                "--up must not be parallel to the view direction (eye → target)".to_string(),
            ));
        }
        if self.material.shininess < 0.0 {
            return Err(invalid(format!(
                "--shininess must be >= 0, got {}",
                self.material.shininess
            )));
        }
        let determinant = Mat3::from_mat4(self.model.matrix()).determinant();
        if determinant == 0.0 || !determinant.is_finite() {
            return Err(invalid(format!(
                "the model matrix is singular (scale {}); every scale component must be non-zero",
                self.model.scale
            )));
        }
        Ok(())
    }

    /// Values that pass every check in [`Scene::validate`] one by one can still overflow f32
    /// together (found by tests/gpu/properties.rs): a 1e-37° field of view, a target 1e30 away, a
    /// scale of 1e20 beside 1e-20. These bounds keep every matrix finite at any aspect ratio
    /// an image can have and every squared length the shaders take (of world positions,
    /// light and eye vectors, transformed normals) finite and non-zero.
    fn check_magnitudes(&self) -> Result<()> {
        const MAX_COORDINATE: f32 = 1e18;
        const SCALE_RANGE: std::ops::RangeInclusive<f32> = 1e-6..=1e6;
        if !self
            .model
            .scale
            .abs()
            .to_array()
            .iter()
            .all(|s| SCALE_RANGE.contains(s))
        {
            return Err(invalid(format!(
                "--scale components must be between 1e-6 and 1e6 in size, got {}",
                self.model.scale
            )));
        }
        for (name, v) in [
            ("eye", self.camera.eye),
            ("target", self.camera.target),
            ("light", self.light.position),
            ("translate", self.model.translate),
        ] {
            if v.abs().max_element() > MAX_COORDINATE {
                return Err(invalid(format!("--{name} must be within ±1e18, got {v}")));
            }
        }
        let (min, max) = self.mesh.bounds();
        let model = self.model.matrix();
        let corners = (0..8).map(|i| {
            let pick = |bit: usize, lo: f32, hi: f32| if i & bit == 0 { lo } else { hi };
            Vec3::new(
                pick(1, min.x, max.x),
                pick(2, min.y, max.y),
                pick(4, min.z, max.z),
            )
        });
        if corners
            .map(|corner| model.transform_point3(corner))
            .any(|p| !p.is_finite() || p.abs().max_element() > MAX_COORDINATE)
        {
            return Err(invalid(format!(
                "the model transform puts the mesh (bounds {min} to {max}) beyond ±1e18"
            )));
        }
        // An image is at most 65536 pixels on a side (lavapipe allows 16384), so its aspect
        // ratio is within 1/65536 … 65536; only the x scale of the projection depends on it.
        let view = self.camera.view();
        if !view.is_finite()
            || ![1.0 / 65536.0, 65536.0]
                .iter()
                .all(|&a| self.ctm(a).is_finite())
        {
            let c = &self.camera;
            return Err(invalid(format!(
                "the camera gives no finite projection (eye {}, target {}, up {}, fov {}, near \
                 {}, far {}); use a wider --fov or less extreme distances",
                c.eye, c.target, c.up, c.fov_y_degrees, c.near, c.far
            )));
        }
        Ok(())
    }
}

fn invalid(message: String) -> Error {
    Error::InvalidInput(message)
}
