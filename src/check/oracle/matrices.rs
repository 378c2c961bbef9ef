//! The oracle's own matrices, in f64, built from the scene's raw parameters by their textbook
//! definitions. Nothing here calls the renderer's matrix functions (`Scene::ctm`,
//! `Transform::matrix`, `Scene::normal_matrix`, `Camera::view`/`projection`) or glam's
//! matrix constructors: a mistake in those must show up as a difference between the GPU image
//! and the oracle's, not be copied into both.
//!
//! Conventions, as the course and the renderer define them:
//!
//! - `model = T · Rz · Ry · Rx · S`: scale first, then rotate about X, then Y, then Z, then
//!   translate (angles in degrees, counter-clockwise looking down the axis at the origin).
//! - The view matrix is a right-handed look-at: the eye at the origin looking down −Z, +Y up.
//! - The projection maps eye-space depth −near … −far to Vulkan's NDC depth 0 … 1, with NDC
//!   +y up; the viewport then flips y so that row 0 is the top of the image.
//! - Normals go to world space by (M⁻¹)ᵀ of the model's upper 3×3, written out with
//!   cofactors.

use glam::{DMat3, DMat4, DVec2, DVec3, DVec4, Vec3};

use crate::scene::{Camera, NormalMatrixMode, Scene, Transform};

/// A 4×4 matrix written as its rows, the way a textbook prints it.
pub fn from_rows(rows: [[f64; 4]; 4]) -> DMat4 {
    let column = |j: usize| DVec4::new(rows[0][j], rows[1][j], rows[2][j], rows[3][j]);
    DMat4::from_cols(column(0), column(1), column(2), column(3))
}

fn f64s(v: Vec3) -> DVec3 {
    DVec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// Translation by `t`: the last column is (t, 1).
pub fn translation(t: DVec3) -> DMat4 {
    from_rows([
        [1.0, 0.0, 0.0, t.x],
        [0.0, 1.0, 0.0, t.y],
        [0.0, 0.0, 1.0, t.z],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Scale by `s` along the axes.
pub fn scaling(s: DVec3) -> DMat4 {
    from_rows([
        [s.x, 0.0, 0.0, 0.0],
        [0.0, s.y, 0.0, 0.0],
        [0.0, 0.0, s.z, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Rotation by `degrees` about X: y → z.
pub fn rotation_x(degrees: f64) -> DMat4 {
    let (s, c) = degrees.to_radians().sin_cos();
    from_rows([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, -s, 0.0],
        [0.0, s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Rotation by `degrees` about Y: z → x.
pub fn rotation_y(degrees: f64) -> DMat4 {
    let (s, c) = degrees.to_radians().sin_cos();
    from_rows([
        [c, 0.0, s, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [-s, 0.0, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Rotation by `degrees` about Z: x → y.
pub fn rotation_z(degrees: f64) -> DMat4 {
    let (s, c) = degrees.to_radians().sin_cos();
    from_rows([
        [c, -s, 0.0, 0.0],
        [s, c, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// `T · Rz · Ry · Rx · S`.
pub fn model(transform: &Transform) -> DMat4 {
    let r = f64s(transform.rotate_degrees);
    translation(f64s(transform.translate))
        * rotation_z(r.z)
        * rotation_y(r.y)
        * rotation_x(r.x)
        * scaling(f64s(transform.scale))
}

/// World → eye: the rows are the camera's right (s), up (u) and backward (−f) axes, and the
/// last column moves the eye to the origin.
pub fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> DMat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    from_rows([
        [s.x, s.y, s.z, -s.dot(eye)],
        [u.x, u.y, u.z, -u.dot(eye)],
        [-f.x, -f.y, -f.z, f.dot(eye)],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Eye → clip, vertical field of view in degrees. w_clip = −z_eye; z_clip / w_clip is 0 at
/// z_eye = −near and 1 at z_eye = −far; NDC y is up (the viewport flips it).
pub fn perspective(fov_y_degrees: f64, aspect: f64, near: f64, far: f64) -> DMat4 {
    let focal = 1.0 / (fov_y_degrees.to_radians() / 2.0).tan();
    let a = far / (near - far);
    let b = near * far / (near - far);
    from_rows([
        [focal / aspect, 0.0, 0.0, 0.0],
        [0.0, focal, 0.0, 0.0],
        [0.0, 0.0, a, b],
        [0.0, 0.0, -1.0, 0.0],
    ])
}

/// The camera's view matrix.
pub fn view(camera: &Camera) -> DMat4 {
    look_at(f64s(camera.eye), f64s(camera.target), f64s(camera.up))
}

/// The camera's projection for an image `width` × `height`.
pub fn projection(camera: &Camera, width: u32, height: u32) -> DMat4 {
    let aspect = f64::from(width) / f64::from(height);
    let (near, far) = (f64::from(camera.near), f64::from(camera.far));
    perspective(f64::from(camera.fov_y_degrees), aspect, near, far)
}

/// `CTM = projection · view · model`.
pub fn ctm(scene: &Scene, width: u32, height: u32) -> DMat4 {
    projection(&scene.camera, width, height) * view(&scene.camera) * model(&scene.model)
}

/// The upper-left 3×3 of a 4×4 matrix.
pub fn upper_3x3(m: DMat4) -> DMat3 {
    DMat3::from_cols(
        m.x_axis.truncate(),
        m.y_axis.truncate(),
        m.z_axis.truncate(),
    )
}

/// (M⁻¹)ᵀ by cofactors: M⁻¹ = adj(M) / det M and adj(M) = cof(M)ᵀ, so (M⁻¹)ᵀ = cof(M) / det M.
/// For M with columns a, b, c the cofactor matrix has columns b × c, c × a, a × b, and
/// det M = a · (b × c).
pub fn inverse_transpose(m: DMat3) -> DMat3 {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let cofactors = DMat3::from_cols(b.cross(c), c.cross(a), a.cross(b));
    let determinant = a.dot(b.cross(c));
    cofactors * (1.0 / determinant)
}

/// The matrix that carries the scene's normals to world space, by its normal-matrix mode.
pub fn normal_matrix(scene: &Scene) -> DMat3 {
    let upper = upper_3x3(model(&scene.model));
    match scene.normal_matrix_mode {
        NormalMatrixMode::InverseTranspose => inverse_transpose(upper),
        NormalMatrixMode::Model => upper,
    }
}

/// NDC (x, y; y up) → pixel coordinates (row 0 at the top): the viewport the renderer sets,
/// with its negative height.
pub fn viewport(ndc: DVec2, width: u32, height: u32) -> DVec2 {
    let (width, height) = (f64::from(width), f64::from(height));
    DVec2::new((ndc.x + 1.0) / 2.0 * width, (1.0 - ndc.y) / 2.0 * height)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).abs().max_element() < 1e-12
    }

    #[test]
    fn rotations_turn_each_axis_the_right_way() {
        let turn = |m: DMat4, p: DVec3| m.transform_point3(p);
        assert!(close(turn(rotation_x(90.0), DVec3::Y), DVec3::Z));
        assert!(close(turn(rotation_y(90.0), DVec3::Z), DVec3::X));
        assert!(close(turn(rotation_z(90.0), DVec3::X), DVec3::Y));
    }

    #[test]
    fn model_applies_scale_then_x_then_y_then_z_then_translation() {
        let transform = Transform {
            scale: Vec3::new(2.0, 3.0, 4.0),
            rotate_degrees: Vec3::new(90.0, 90.0, 90.0),
            translate: Vec3::new(10.0, 20.0, 30.0),
        };
        // By hand: S(1,1,1) = (2,3,4); Rx90 (y→z, z→−y): (2,−4,3); Ry90 (z→x, x→−z):
        // (3,−4,−2); Rz90 (x→y, y→−x): (4,3,−2); + T = (14,23,28).
        let p = model(&transform).transform_point3(DVec3::ONE);
        assert!(close(p, DVec3::new(14.0, 23.0, 28.0)), "{p}");
    }

    #[test]
    fn inverse_transpose_times_transpose_is_the_identity() {
        let m = upper_3x3(model(&Transform {
            scale: Vec3::new(1.0, 0.35, 0.6),
            rotate_degrees: Vec3::new(10.0, 20.0, 35.0),
            translate: Vec3::ZERO,
        }));
        let product = inverse_transpose(m).transpose() * m;
        let error = (product - DMat3::IDENTITY).to_cols_array();
        assert!(error.iter().all(|e| e.abs() < 1e-12), "{product}");
    }

    #[test]
    fn look_at_puts_the_eye_at_the_origin_and_the_target_down_minus_z() {
        let eye = DVec3::new(1.0, 2.0, 3.0);
        let view = look_at(eye, DVec3::new(1.0, 2.0, -1.0), DVec3::Y);
        assert!(close(view.transform_point3(eye), DVec3::ZERO));
        let target = view.transform_point3(DVec3::new(1.0, 2.0, -1.0));
        assert!(close(target, DVec3::new(0.0, 0.0, -4.0)), "{target}");
        let above = view.transform_point3(DVec3::new(1.0, 3.0, 3.0));
        assert!(close(above, DVec3::Y), "{above}");
    }

    #[test]
    fn perspective_maps_near_and_far_to_depth_zero_and_one() {
        let p = perspective(90.0, 2.0, 0.5, 8.0);
        let ndc = |z: f64, y: f64| p.project_point3(DVec3::new(0.0, y, z));
        assert!(ndc(-0.5, 0.0).z.abs() < 1e-12);
        assert!((ndc(-8.0, 0.0).z - 1.0).abs() < 1e-12);
        // 90° vertical fov: a point at 45° above the axis is at the top, NDC y = +1.
        assert!((ndc(-2.0, 2.0).y - 1.0).abs() < 1e-12);
        let right = p.project_point3(DVec3::new(4.0, 0.0, -2.0));
        assert!((right.x - 1.0).abs() < 1e-12, "aspect 2: {right}");
    }

    #[test]
    fn viewport_puts_ndc_up_at_row_zero() {
        assert_eq!(viewport(DVec2::new(-1.0, 1.0), 64, 32), DVec2::ZERO);
        assert_eq!(
            viewport(DVec2::new(1.0, -1.0), 64, 32),
            DVec2::new(64.0, 32.0)
        );
    }
}
