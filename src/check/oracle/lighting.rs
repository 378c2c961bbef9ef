//! The lighting equation of every [`ShadingModel`] and [`DebugView`]: `shaders/lighting.glsl`
//! written out again in Rust, in f64.
//!
//! The rasterizer in the parent module decides *where* this is evaluated (per vertex for
//! Gouraud, per pixel otherwise) and *with which normal* (the interpolated one, or the face
//! normal for flat); this function is the equation itself.

use glam::DVec3;

use crate::scene::{DebugView, Light, Material, ShadingModel, Terms};

/// Where a surface point is, which way it faces, and who looks at it.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// The unit normal N (or zero, where it is degenerate).
    pub normal: DVec3,
    /// World-space position.
    pub position: DVec3,
    /// World-space eye position.
    pub eye: DVec3,
}

/// The colour at `point`, or the quantity `view` asks for, as `lighting()` in
/// `shaders/lighting.glsl` computes it. [`DebugView::Depth`] is not a lighting quantity (the
/// rasterizer computes it); here it gives the shaded colour.
pub fn lighting(
    model: ShadingModel,
    view: DebugView,
    point: SurfacePoint,
    light: &Light,
    material: &Material,
    terms: Terms,
) -> DVec3 {
    let n = point.normal;
    let l = (light.position.as_dvec3() - point.position).normalize_or_zero();
    let v = (point.eye - point.position).normalize_or_zero();
    let n_dot_l = n.dot(l);

    // The cosine the specular term raises to the power n.
    let specular_cosine = if model == ShadingModel::BlinnPhong {
        let h = (l + v).normalize_or_zero();
        n.dot(h)
    } else {
        let r = (2.0 * n_dot_l * n - l).normalize_or_zero();
        r.dot(v)
    };

    match view {
        DebugView::Normal => return 0.5 * n + 0.5,
        DebugView::NDotL => return DVec3::splat(n_dot_l.max(0.0)),
        DebugView::RDotV if n_dot_l > 0.0 => return DVec3::splat(specular_cosine.max(0.0)),
        DebugView::RDotV => return DVec3::ZERO,
        DebugView::Shaded | DebugView::Depth => {}
    }

    let light_color = light.color.as_dvec3();
    let mut color = DVec3::ZERO;
    if terms.ambient {
        color += light.ambient.as_dvec3() * material.ambient.as_dvec3();
    }
    if n_dot_l > 0.0 {
        if terms.diffuse {
            color += light_color * material.diffuse.as_dvec3() * n_dot_l;
        }
        if terms.specular && specular_cosine > 0.0 {
            let highlight = specular_cosine.powf(f64::from(material.shininess));
            color += light_color * material.specular.as_dvec3() * highlight;
        }
    }
    color
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn point_at_origin(eye: DVec3) -> SurfacePoint {
        SurfacePoint {
            normal: DVec3::Z,
            position: DVec3::ZERO,
            eye,
        }
    }

    #[test]
    fn blinn_phong_uses_the_half_vector() {
        // Light straight above, eye 60° off: R·V = cos 60° = 0.5, N·H = cos 30°.
        let light = Light {
            position: Vec3::new(0.0, 0.0, 10.0),
            ..Light::default()
        };
        let (s, c) = 60f64.to_radians().sin_cos();
        let point = point_at_origin(DVec3::new(s, 0.0, c) * 5.0);
        let material = Material::default();
        let at = |model| {
            lighting(
                model,
                DebugView::RDotV,
                point,
                &light,
                &material,
                Terms::ALL,
            )
        };
        assert!((at(ShadingModel::Phong).x - 0.5).abs() < 1e-9);
        assert!((at(ShadingModel::BlinnPhong).x - 30f64.to_radians().cos()).abs() < 1e-9);
    }

    #[test]
    fn debug_views_show_the_quantities() {
        let light = Light {
            position: Vec3::new(3.0, 0.0, 3.0),
            ..Light::default()
        };
        let point = point_at_origin(DVec3::new(0.0, 0.0, 5.0));
        let material = Material::default();
        let at = |view| {
            lighting(
                ShadingModel::Phong,
                view,
                point,
                &light,
                &material,
                Terms::ALL,
            )
        };
        assert_eq!(at(DebugView::Normal), DVec3::new(0.5, 0.5, 1.0));
        assert!((at(DebugView::NDotL).x - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        // R points 45° to −x, V is straight up: R·V = cos 45°.
        assert!((at(DebugView::RDotV).y - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        // Lit from behind: no specular cosine.
        let behind = Light {
            position: Vec3::new(0.0, 0.0, -3.0),
            ..light
        };
        let r_dot_v = lighting(
            ShadingModel::Phong,
            DebugView::RDotV,
            point,
            &behind,
            &material,
            Terms::ALL,
        );
        assert_eq!(r_dot_v, DVec3::ZERO);
    }
}
