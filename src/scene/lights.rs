//! The light models beyond the course's single point light, for the shader exercises that
//! build them (attenuation with distance, a directional light, two point lights).
//!
//! The course program's shaders ignore these; the renderer still fills their uniform members
//! (`Attenuation`, `LightDirection`, `LightPositions`, `LightColors`, appended at the end of
//! `PhongUniforms`) so that a student's `lighting.glsl` can read them, and the oracle
//! evaluates the model the scene names.

use glam::Vec3;

/// Which lights shine on the scene, besides the ambient light (always [`super::Light::ambient`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum LightModel {
    /// The course's: one point light, [`super::Light::position`] and
    /// [`super::Light::color`], as bright at every distance.
    #[default]
    Point,
    /// The course's point light dimmed with the distance d to it:
    /// Ip / (a + b·d + c·d²), with `constants` = (a, b, c).
    Attenuated {
        /// (a, b, c): constant, linear and quadratic.
        constants: Vec3,
    },
    /// A light infinitely far away: every point gets the same L, the unit vector against
    /// `direction` (the way the light travels; need not be unit length), with colour
    /// [`super::Light::color`].
    Directional {
        /// The direction the light travels.
        direction: Vec3,
    },
    /// Two point lights; [`super::Light::position`] and [`super::Light::color`] are not used.
    TwoPoints {
        /// World-space positions.
        positions: [Vec3; 2],
        /// Colours (Ip of each).
        colors: [Vec3; 2],
    },
}

impl LightModel {
    /// (a, b, c) for the `Attenuation` uniform: (1, 0, 0), no dimming, unless attenuated.
    pub fn attenuation(&self) -> Vec3 {
        match *self {
            LightModel::Attenuated { constants } => constants,
            _ => Vec3::X,
        }
    }

    /// `LightDirection`: zero unless directional.
    pub fn direction(&self) -> Vec3 {
        match *self {
            LightModel::Directional { direction } => direction,
            _ => Vec3::ZERO,
        }
    }

    /// Every vector and number the model holds, by its name, for validation.
    pub fn vectors(&self) -> Vec<(&'static str, Vec3)> {
        match *self {
            LightModel::Point => Vec::new(),
            LightModel::Attenuated { constants } => vec![("attenuation", constants)],
            LightModel::Directional { direction } => vec![("light-direction", direction)],
            LightModel::TwoPoints { positions, colors } => vec![
                ("light-positions[0]", positions[0]),
                ("light-positions[1]", positions[1]),
                ("light-colors[0]", colors[0]),
                ("light-colors[1]", colors[1]),
            ],
        }
    }
}
