//! The scene's switches: face culling, the normal matrix, the shading model and the debug view.

use crate::names::{self, Named};

/// Which triangles are discarded before shading (`--cull`). Front faces are
/// counter-clockwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CullMode {
    /// Draw both faces.
    #[default]
    None,
    /// Discard back faces, those that face away from the camera (counter-clockwise = front).
    Back,
}

impl Named for CullMode {
    const ALL: &'static [Self] = &[CullMode::None, CullMode::Back];

    fn name(self) -> &'static str {
        match self {
            CullMode::None => "none",
            CullMode::Back => "back",
        }
    }

    fn help(self) -> &'static str {
        match self {
            CullMode::None => "Draw both faces",
            CullMode::Back => {
                "Discard back faces, those that face away from the camera (counter-clockwise = front)"
            }
        }
    }
}

/// Whether the renderer skips, on the CPU, clusters of triangles that all face away from the
/// camera (`--cluster-cull`; `crate::mesh::clusters`). Only with [`CullMode::Back`]: the
/// image is the same either way, only the work differs. `Auto` culls from
/// [`ClusterCull::AUTO_TRIANGLES`] triangles on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ClusterCull {
    /// For meshes of 50,000 triangles or more, where it pays.
    #[default]
    Auto,
    /// For every mesh.
    On,
    /// Never: every triangle goes to the pipeline, which culls back faces itself.
    Off,
}

impl Named for ClusterCull {
    const ALL: &'static [Self] = &[ClusterCull::Auto, ClusterCull::On, ClusterCull::Off];

    fn name(self) -> &'static str {
        match self {
            ClusterCull::Auto => "auto",
            ClusterCull::On => "on",
            ClusterCull::Off => "off",
        }
    }

    fn help(self) -> &'static str {
        match self {
            ClusterCull::Auto => "For meshes of 50,000 triangles or more, where it pays",
            ClusterCull::On => "For every mesh",
            ClusterCull::Off => {
                "Never: every triangle goes to the pipeline, which culls back faces itself"
            }
        }
    }
}

impl ClusterCull {
    /// The mesh size from which `auto` culls clusters (docs/performance.md has the
    /// measurements behind it).
    pub const AUTO_TRIANGLES: usize = 50_000;

    /// Whether to cull the clusters of a mesh of `triangles` triangles drawn with `cull`.
    pub fn applies(self, cull: CullMode, triangles: usize) -> bool {
        cull == CullMode::Back
            && match self {
                ClusterCull::Auto => triangles >= Self::AUTO_TRIANGLES,
                ClusterCull::On => true,
                ClusterCull::Off => false,
            }
    }
}

/// How normals are carried from model space to world space (`--normal-matrix`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum NormalMatrixMode {
    /// (M⁻¹)ᵀ of the model matrix's upper 3×3: correct under any invertible transform.
    #[default]
    InverseTranspose,
    /// `mat3(model)`: the common mistake, wrong under non-uniform scale. Kept to show why.
    Model,
}

impl Named for NormalMatrixMode {
    const ALL: &'static [Self] = &[NormalMatrixMode::InverseTranspose, NormalMatrixMode::Model];

    fn name(self) -> &'static str {
        match self {
            NormalMatrixMode::InverseTranspose => "inverse-transpose",
            NormalMatrixMode::Model => "model",
        }
    }

    fn help(self) -> &'static str {
        match self {
            NormalMatrixMode::InverseTranspose => {
                "(M⁻¹)ᵀ of the model matrix's upper 3×3: correct under any invertible transform"
            }
            NormalMatrixMode::Model => {
                "`mat3(model)`: the common mistake, wrong under non-uniform scale. Kept to show why"
            }
        }
    }
}

/// Where and with which normal the lighting equation is evaluated (`--shading`).
///
/// Each model is a specialization of the same two shaders (`SHADING_MODEL`, constant id 0 in
/// `shaders/lighting.glsl`), so each has its own pipeline and no fragment branches on it at
/// run time. Not to be confused with [`crate::shaders::FragmentShader::Flat`], the benchmark's
/// constant-colour fragment shader, which evaluates no lighting at all.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ShadingModel {
    /// Per fragment, with the interpolated and renormalised vertex normal: the course program.
    #[default]
    Phong,
    /// Per vertex, in the vertex shader; the fragments get the colour interpolated
    /// (perspective-correct, GLSL's default `smooth`). A highlight that falls between
    /// vertices is lost or smeared.
    Gouraud,
    /// Like Phong, with the half-vector specular Ip·ks·(N·H)^n, H = normalize(L + V).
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

    /// [`Named::name`], for callers that do not import [`Named`].
    pub fn name(self) -> &'static str {
        Named::name(self)
    }
}

impl Named for ShadingModel {
    const ALL: &'static [Self] = &ShadingModel::ALL;

    fn name(self) -> &'static str {
        match self {
            ShadingModel::Phong => "phong",
            ShadingModel::Gouraud => "gouraud",
            ShadingModel::BlinnPhong => "blinn-phong",
            ShadingModel::Flat => "flat",
        }
    }

    fn help(self) -> &'static str {
        match self {
            ShadingModel::Phong => {
                "Per fragment, with the interpolated and renormalised vertex normal: the course \
                 program"
            }
            ShadingModel::Gouraud => {
                "Per vertex, in the vertex shader; the fragments get the colour interpolated \
                 (perspective-correct, GLSL's default `smooth`). A highlight that falls between \
                 vertices is lost or smeared"
            }
            ShadingModel::BlinnPhong => {
                "Like Phong, with the half-vector specular Ip·ks·(N·H)^n, H = normalize(L + V)"
            }
            ShadingModel::Flat => {
                "Per fragment, with one normal per triangle: the triangle's world-space geometric \
                 normal on its counter-clockwise (front) side, from the screen-space derivatives \
                 of the world position. The vertex normals, and so the normal matrix, play no part"
            }
        }
    }
}

/// What the fragment colour shows (`--view`): the shaded colour or one quantity of the
/// lighting equation, as a grey level (or a colour for the normal).
///
/// The quantities are those of the chosen [`ShadingModel`], evaluated where it evaluates
/// them: per vertex and interpolated for Gouraud, with the face normal for flat.
/// The specialization constant `DEBUG_VIEW` (constant id 1) selects it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DebugView {
    /// The lit colour, the sum of the chosen terms (`--terms`).
    #[default]
    Shaded,
    /// The unit world-space normal N as a colour: 0.5·N + 0.5 (x → red, y → green, z → blue).
    Normal,
    /// max(N·L, 0) as grey: the diffuse cosine.
    NDotL,
    /// The specular cosine that is raised to the power n, as grey: max(R·V, 0) (for
    /// Blinn-Phong max(N·H, 0)) where N·L > 0, and 0 where the light is behind the surface.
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

    /// [`Named::name`], for callers that do not import [`Named`].
    pub fn name(self) -> &'static str {
        Named::name(self)
    }
}

impl Named for DebugView {
    const ALL: &'static [Self] = &DebugView::ALL;

    fn name(self) -> &'static str {
        match self {
            DebugView::Shaded => "shaded",
            DebugView::Normal => "normal",
            DebugView::NDotL => "n-dot-l",
            DebugView::RDotV => "r-dot-v",
            DebugView::Depth => "depth",
        }
    }

    fn help(self) -> &'static str {
        match self {
            DebugView::Shaded => "The lit colour, the sum of the chosen terms (`--terms`)",
            DebugView::Normal => {
                "The unit world-space normal N as a colour: 0.5·N + 0.5 (x → red, y → green, z → \
                 blue)"
            }
            DebugView::NDotL => "max(N·L, 0) as grey: the diffuse cosine",
            DebugView::RDotV => {
                "The specular cosine that is raised to the power n, as grey: max(R·V, 0) (for \
                 Blinn-Phong max(N·H, 0)) where N·L > 0, and 0 where the light is behind the \
                 surface"
            }
            DebugView::Depth => {
                "Linear depth as grey: (w − near) / (far − near), where w = 1 / `gl_FragCoord.w` \
                 is the fragment's distance from the eye along the view direction (−z in eye \
                 space). Black at the near plane, white at the far plane; the same for every \
                 shading model. (The depth buffer itself holds the non-linear z/w.)"
            }
        }
    }
}

names::impl_from_str_and_display!(
    CullMode,
    ClusterCull,
    NormalMatrixMode,
    ShadingModel,
    DebugView,
);

#[cfg(test)]
mod tests {
    use super::*;

    /// The value each GLSL constant in `shaders/lighting.glsl` gives a model or a view.
    fn glsl_constant(name: &str) -> Option<u32> {
        let source = include_str!("../../shaders/lighting.glsl");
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
