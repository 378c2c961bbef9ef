//! The model transform: scale, rotation and translation, and the model matrix they make.

use glam::{Mat4, Vec3};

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
