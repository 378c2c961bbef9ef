//! What is drawn: mesh, camera, model transform, light, material and which Phong terms.
//!
//! Plain data, no Vulkan. The GPU renderer and the CPU oracle both read a [`Scene`], and both
//! derive their matrices from the functions here, so there is one definition of the CTM and of
//! the normal matrix in the whole crate.

use glam::{Mat3, Mat4, Vec3};

use crate::error::{Error, Result};
use crate::mesh::Mesh;

/// A perspective camera (vertical field of view), looking from `eye` at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position in world space (`EyePosition` in `phong.frag`).
    pub eye: Vec3,
    /// The point the camera looks at.
    pub target: Vec3,
    /// Which way is up on screen.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y_degrees: f32,
    /// Near clipping distance (> 0).
    pub near: f32,
    /// Far clipping distance (> near).
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            eye: Vec3::new(0.0, 0.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 60.0,
            near: 0.1,
            far: 10.0,
        }
    }
}

impl Camera {
    /// World → eye space (right-handed, looking down −Z).
    pub fn view(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Eye → clip space, with Vulkan's depth range 0..1 and OpenGL's y-up NDC.
    ///
    /// The renderer flips y with a negative viewport height (core since Vulkan 1.1), so the
    /// same matrix works for the GPU and for the CPU oracle, and counter-clockwise triangles
    /// are front faces as in OpenGL.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y_degrees.to_radians(), aspect, self.near, self.far)
    }
}

/// The model transform: `model = T · Rz · Ry · Rx · S` (rotation angles in degrees, applied
/// X first, then Y, then Z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Per-axis scale. Non-uniform scale is where the inverse transpose matters.
    pub scale: Vec3,
    /// Rotation about X, Y, Z in degrees.
    pub rotate_degrees: Vec3,
    /// Translation.
    pub translate: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            scale: Vec3::ONE,
            rotate_degrees: Vec3::ZERO,
            translate: Vec3::ZERO,
        }
    }
}

impl Transform {
    /// The model matrix `T · Rz · Ry · Rx · S`.
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotate_degrees;
        Mat4::from_translation(self.translate)
            * Mat4::from_rotation_z(r.z.to_radians())
            * Mat4::from_rotation_y(r.y.to_radians())
            * Mat4::from_rotation_x(r.x.to_radians())
            * Mat4::from_scale(self.scale)
    }
}

/// A point light plus the ambient light of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// `LightPosition`, world space.
    pub position: Vec3,
    /// `LightColor` (Ip).
    pub color: Vec3,
    /// `AmbientLightColor` (Ia).
    pub ambient: Vec3,
}

impl Default for Light {
    fn default() -> Self {
        Self {
            position: Vec3::new(2.0, 2.0, 2.0),
            color: Vec3::ONE,
            ambient: Vec3::ONE,
        }
    }
}

/// Phong material coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// `AmbientColor` (ka).
    pub ambient: Vec3,
    /// `DiffuseColor` (kd).
    pub diffuse: Vec3,
    /// `SpecularColor` (ks).
    pub specular: Vec3,
    /// `Shininess` (n), ≥ 0.
    pub shininess: f32,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.1),
            diffuse: Vec3::new(0.8, 0.3, 0.2),
            specular: Vec3::splat(0.5),
            shininess: 32.0,
        }
    }
}

/// Which terms of the Phong sum are added (the `TermMask` uniform).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Terms {
    /// Ia·ka.
    pub ambient: bool,
    /// Ip·kd·(N·L).
    pub diffuse: bool,
    /// Ip·ks·(R·V)^n.
    pub specular: bool,
}

impl Terms {
    /// All three terms: the full Phong model.
    pub const ALL: Terms = Terms {
        ambient: true,
        diffuse: true,
        specular: true,
    };
    /// Ambient term only.
    pub const AMBIENT: Terms = Terms {
        ambient: true,
        diffuse: false,
        specular: false,
    };
    /// Diffuse term only.
    pub const DIFFUSE: Terms = Terms {
        ambient: false,
        diffuse: true,
        specular: false,
    };
    /// Specular term only.
    pub const SPECULAR: Terms = Terms {
        ambient: false,
        diffuse: false,
        specular: true,
    };

    /// The bit mask the shader tests: ambient = 1, diffuse = 2, specular = 4.
    pub fn mask(self) -> u32 {
        u32::from(self.ambient) | u32::from(self.diffuse) << 1 | u32::from(self.specular) << 2
    }
}

impl Default for Terms {
    fn default() -> Self {
        Terms::ALL
    }
}

/// Which triangles are discarded before shading. Front faces are counter-clockwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CullMode {
    /// Draw both sides.
    #[default]
    None,
    /// Discard triangles that face away from the camera.
    Back,
}

/// How normals are carried from model space to world space (`--normal-matrix`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum NormalMatrixMode {
    /// (M⁻¹)ᵀ of the model matrix's upper 3×3: correct under any invertible transform.
    #[default]
    InverseTranspose,
    /// `mat3(model)`: the common mistake, wrong under non-uniform scale. Kept to show why.
    Model,
}

/// Where and with which normal the lighting equation is evaluated (`--shading`).
///
/// Each model is a specialization of the same two shaders (`SHADING_MODEL`, constant id 0 in
/// `shaders/lighting.glsl`), so each has its own pipeline and no fragment branches on it at
/// run time. Not to be confused with [`crate::shaders::Shading::Flat`], the benchmark's
/// constant-colour fragment shader, which evaluates no lighting at all.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum ShadingModel {
    /// Per fragment, with the interpolated and renormalised vertex normal: the course program.
    #[default]
    Phong,
    /// Per vertex, in the vertex shader; the fragments get the colour interpolated
    /// (perspective-correct, GLSL's default `smooth`). A highlight that falls between
    /// vertices is lost or smeared.
    Gouraud,
    /// Like Phong, with the half-vector specular Ip·ks·(N·H)^n, H = normalize(L + V).
    #[value(name = "blinn-phong")]
    BlinnPhong,
    /// Per fragment, with one normal per triangle: the triangle's world-space geometric normal
    /// on its counter-clockwise (front) side, from the screen-space derivatives of the world
    /// position. The vertex normals, and so the normal matrix, play no part.
    Flat,
}

impl ShadingModel {
    /// Every model, in the order `G` cycles them in the window.
    pub const ALL: [ShadingModel; 4] = [
        ShadingModel::Phong,
        ShadingModel::Gouraud,
        ShadingModel::BlinnPhong,
        ShadingModel::Flat,
    ];

    /// The value of the `SHADING_MODEL` specialization constant.
    pub fn constant(self) -> u32 {
        self as u32
    }

    /// The next model in [`ShadingModel::ALL`], wrapping around.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }

    /// The name the command line uses (`blinn-phong`).
    pub fn name(self) -> &'static str {
        match self {
            ShadingModel::Phong => "phong",
            ShadingModel::Gouraud => "gouraud",
            ShadingModel::BlinnPhong => "blinn-phong",
            ShadingModel::Flat => "flat",
        }
    }
}

/// What the fragment colour shows (`--view`): the shaded colour or one quantity of the
/// lighting equation, as a grey level (or a colour for the normal).
///
/// The quantities are those of the chosen [`ShadingModel`], evaluated where it evaluates
/// them: per vertex and interpolated for Gouraud, with the face normal for flat.
/// The specialization constant `DEBUG_VIEW` (constant id 1) selects it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum DebugView {
    /// The lit colour, the sum of the chosen [`Terms`].
    #[default]
    Shaded,
    /// The unit world-space normal N as a colour: 0.5·N + 0.5 (x → red, y → green, z → blue).
    Normal,
    /// max(N·L, 0) as grey: the diffuse cosine.
    #[value(name = "n-dot-l")]
    NDotL,
    /// The specular cosine that is raised to the power n, as grey: max(R·V, 0) (for
    /// Blinn-Phong max(N·H, 0)) where N·L > 0, and 0 where the light is behind the surface.
    #[value(name = "r-dot-v")]
    RDotV,
    /// Linear depth as grey: (w − near) / (far − near), where w = 1 / `gl_FragCoord.w` is the
    /// fragment's distance from the eye along the view direction (−z in eye space). Black at
    /// the near plane, white at the far plane; the same for every shading model. (The depth
    /// buffer itself holds the non-linear z/w.)
    Depth,
}

impl DebugView {
    /// Every view, in the order `V` cycles them in the window.
    pub const ALL: [DebugView; 5] = [
        DebugView::Shaded,
        DebugView::Normal,
        DebugView::NDotL,
        DebugView::RDotV,
        DebugView::Depth,
    ];

    /// The value of the `DEBUG_VIEW` specialization constant.
    pub fn constant(self) -> u32 {
        self as u32
    }

    /// The next view in [`DebugView::ALL`], wrapping around.
    pub fn next(self) -> Self {
        Self::ALL[(self as usize + 1) % Self::ALL.len()]
    }

    /// The name the command line uses (`n-dot-l`).
    pub fn name(self) -> &'static str {
        match self {
            DebugView::Shaded => "shaded",
            DebugView::Normal => "normal",
            DebugView::NDotL => "n-dot-l",
            DebugView::RDotV => "r-dot-v",
            DebugView::Depth => "depth",
        }
    }
}

/// Everything needed to draw one image.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The triangles.
    pub mesh: Mesh,
    /// The camera.
    pub camera: Camera,
    /// The model transform.
    pub model: Transform,
    /// The light.
    pub light: Light,
    /// The material.
    pub material: Material,
    /// Which Phong terms are summed.
    pub terms: Terms,
    /// Face culling.
    pub cull: CullMode,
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
            mesh,
            camera: Camera::default(),
            model: Transform::default(),
            light: Light::default(),
            material: Material::default(),
            terms: Terms::ALL,
            cull: CullMode::None,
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

    /// Checks every number for range and finiteness, so bad input becomes an error message
    /// here instead of a NaN image or a driver crash later.
    pub fn validate(&self) -> Result<()> {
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
        self.check_magnitudes()?;
        self.mesh.validate()
    }

    /// Values that pass every check in [`Scene::validate`] one by one can still overflow f32
    /// together (found by tests/properties.rs): a 1e-37° field of view, a target 1e30 away, a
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The value each GLSL constant in `shaders/lighting.glsl` gives a model or a view.
    fn glsl_constant(name: &str) -> Option<u32> {
        let source = include_str!("../shaders/lighting.glsl");
        let prefix = format!("const uint {name} = ");
        let line = source.lines().find(|l| l.starts_with(&prefix))?;
        line[prefix.len()..].trim_end_matches("u;").parse().ok()
    }

    #[test]
    fn specialization_values_match_the_glsl_constants() {
        let models = [
            (ShadingModel::Phong, "PHONG"),
            (ShadingModel::Gouraud, "GOURAUD"),
            (ShadingModel::BlinnPhong, "BLINN_PHONG"),
            (ShadingModel::Flat, "FLAT"),
        ];
        for (model, name) in models {
            assert_eq!(glsl_constant(name), Some(model.constant()), "{name}");
        }
        let views = [
            (DebugView::Shaded, "VIEW_SHADED"),
            (DebugView::Normal, "VIEW_NORMAL"),
            (DebugView::NDotL, "VIEW_N_DOT_L"),
            (DebugView::RDotV, "VIEW_R_DOT_V"),
            (DebugView::Depth, "VIEW_DEPTH"),
        ];
        for (view, name) in views {
            assert_eq!(glsl_constant(name), Some(view.constant()), "{name}");
        }
    }

    #[test]
    fn next_cycles_through_every_value() {
        let mut model = ShadingModel::Phong;
        for expected in ShadingModel::ALL.iter().cycle().skip(1).take(4) {
            model = model.next();
            assert_eq!(model, *expected);
        }
        let mut view = DebugView::Shaded;
        for _ in 0..DebugView::ALL.len() {
            view = view.next();
        }
        assert_eq!(view, DebugView::Shaded);
        assert_eq!(ShadingModel::BlinnPhong.name(), "blinn-phong");
        assert_eq!(DebugView::RDotV.name(), "r-dot-v");
    }
}
