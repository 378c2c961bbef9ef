//! The camera: where the eye is, where it looks, and the view and projection matrices.

use glam::{Mat4, Vec3};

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

/// Where [`Camera::default`] (and so [`crate::Scene::new`]) puts the eye. From 3 units away
/// the built-in sphere (radius 1.5) fills the default 60° view's height exactly, touching its
/// top and bottom: as many pixels as a whole sphere can cover, which is what the benchmark's
/// scenes measure and what the image tests and their oracle scenes are drawn from.
pub const DEFAULT_EYE: Vec3 = Vec3::new(0.0, 0.0, 3.0);

/// Where the command line's `--eye` starts (`vkphong render`, `vkphong window`): one unit
/// farther back than [`DEFAULT_EYE`], so that the whole sphere shows with a margin around it,
/// also in a window a little narrower than it is tall. The two stay apart because each is the
/// viewpoint of images that must not change: the benchmark's and the tests' for the library,
/// the README's and the course's commands for the command line.
pub const COMMAND_LINE_EYE: Vec3 = Vec3::new(0.0, 0.0, 4.0);

impl Default for Camera {
    fn default() -> Self {
        Self {
            eye: DEFAULT_EYE,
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
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// Eye → clip space, with Vulkan's depth range 0..1 and OpenGL's y-up NDC.
    ///
    /// The renderer flips y with a negative viewport height (core since Vulkan 1.1), so the
    /// same matrix works for the GPU and for the CPU oracle, and counter-clockwise triangles
    /// are front faces as in OpenGL. That pair — depth 0..1, y up — is what glam files under
    /// its DirectX convention; its `vulkan` one flips y in the matrix instead.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(
            self.fov_y_degrees.to_radians(),
            aspect,
            self.near,
            self.far,
        )
    }
}
