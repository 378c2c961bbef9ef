//! The lighting equation of every [`ShadingModel`] and [`DebugView`]: `shaders/lighting.glsl`
//! written out again in Rust, in f64.
//!
//! The rasterizer in the parent module decides *where* this is evaluated (per vertex for
//! Gouraud, per pixel otherwise) and *with which normal* (the interpolated one, or the face
//! normal for flat); this function is the equation itself.

use glam::DVec3;

use crate::scene::{DebugView, Light, LightModel, Material, ShadingModel, Terms};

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
/// `shaders/lighting.glsl` computes it for the course's point light, and as the shader
/// exercises' `lighting()` does for the other [`LightModel`]s: the ambient term once, then
/// each light's diffuse and specular terms, each under its own N·L > 0 and cosine > 0.
/// The debug views show the first light's quantities. [`DebugView::Depth`] is not a
/// lighting quantity (the rasterizer computes it); here it gives the shaded colour.
pub fn lighting(
    model: ShadingModel,
    view: DebugView,
    point: SurfacePoint,
    light: &Light,
    light_model: &LightModel,
    material: &Material,
    terms: Terms,
) -> DVec3 {
    let n = point.normal;
    let v = (point.eye - point.position).normalize_or_zero();
    let (sources, count) = incoming(light, light_model, point.position);
    let first = sources[0];
    let n_dot_l = n.dot(first.l);
    match view {
        DebugView::Normal => return 0.5 * n + 0.5,
        DebugView::NDotL => return DVec3::splat(n_dot_l.max(0.0)),
        DebugView::RDotV if n_dot_l > 0.0 => {
            return DVec3::splat(specular_cosine(model, n, first.l, v).max(0.0))
        }
        DebugView::RDotV => return DVec3::ZERO,
        DebugView::Shaded | DebugView::Depth => {}
    }
    let mut color = DVec3::ZERO;
    if terms.ambient {
        color += light.ambient.as_dvec3() * material.ambient.as_dvec3();
    }
    for source in &sources[..count] {
        color += reflected(model, n, v, *source, material, terms);
    }
    color
}

/// Light arriving at a point: the unit vector L towards its source, and its intensity Ip
/// there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incoming {
    /// The unit vector towards the light.
    pub l: DVec3,
    /// Ip at the point (after attenuation).
    pub intensity: DVec3,
}

/// The lights of `light_model` at `position`: the first `count` entries of the array.
pub fn incoming(
    light: &Light,
    light_model: &LightModel,
    position: DVec3,
) -> ([Incoming; 2], usize) {
    let point_light = |at: DVec3, color: DVec3| Incoming {
        l: (at - position).normalize_or_zero(),
        intensity: color,
    };
    let course = point_light(light.position.as_dvec3(), light.color.as_dvec3());
    match *light_model {
        LightModel::Point => ([course; 2], 1),
        LightModel::Attenuated { constants } => {
            let d = (light.position.as_dvec3() - position).length();
            let factor = attenuation(constants.as_dvec3(), d);
            let dimmed = Incoming {
                intensity: course.intensity * factor,
                ..course
            };
            ([dimmed; 2], 1)
        }
        LightModel::Directional { direction } => {
            let directional = Incoming {
                l: (-direction.as_dvec3()).normalize_or_zero(),
                intensity: light.color.as_dvec3(),
            };
            ([directional; 2], 1)
        }
        LightModel::TwoPoints { positions, colors } => {
            let light = |i: usize| point_light(positions[i].as_dvec3(), colors[i].as_dvec3());
            ([light(0), light(1)], 2)
        }
    }
}

/// 1 / (a + b·d + c·d²) for `constants` = (a, b, c) at distance `d`.
pub fn attenuation(constants: DVec3, d: f64) -> f64 {
    1.0 / (constants.x + constants.y * d + constants.z * d * d)
}

/// The cosine the specular term raises to the power n: Blinn-Phong's N·H, else Phong's R·V.
fn specular_cosine(model: ShadingModel, n: DVec3, l: DVec3, v: DVec3) -> f64 {
    if model == ShadingModel::BlinnPhong {
        let h = (l + v).normalize_or_zero();
        n.dot(h)
    } else {
        let r = (2.0 * n.dot(l) * n - l).normalize_or_zero();
        r.dot(v)
    }
}

/// One light's diffuse and specular terms; nothing where the light is behind the surface.
fn reflected(
    model: ShadingModel,
    n: DVec3,
    v: DVec3,
    source: Incoming,
    material: &Material,
    terms: Terms,
) -> DVec3 {
    let n_dot_l = n.dot(source.l);
    let mut color = DVec3::ZERO;
    if n_dot_l > 0.0 {
        if terms.diffuse {
            color += source.intensity * material.diffuse.as_dvec3() * n_dot_l;
        }
        let specular_cosine = specular_cosine(model, n, source.l, v);
        if terms.specular && specular_cosine > 0.0 {
            let highlight = specular_cosine.powf(f64::from(material.shininess));
            color += source.intensity * material.specular.as_dvec3() * highlight;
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
                &LightModel::Point,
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
                &LightModel::Point,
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
            &LightModel::Point,
            &material,
            Terms::ALL,
        );
        assert_eq!(r_dot_v, DVec3::ZERO);
    }

    /// One surface point facing +z at the origin, seen from straight above, under `model`.
    fn shaded(light: &Light, light_model: LightModel, terms: Terms) -> DVec3 {
        let point = point_at_origin(DVec3::new(0.0, 0.0, 5.0));
        lighting(
            ShadingModel::Phong,
            DebugView::Shaded,
            point,
            light,
            &light_model,
            &Material::default(),
            terms,
        )
    }

    #[test]
    fn attenuation_divides_by_a_plus_b_d_plus_c_d_squared() {
        assert!((attenuation(DVec3::new(1.0, 0.0, 0.0), 7.0) - 1.0).abs() < 1e-12);
        // d = 2: 0.5 + 0.25·2 + 0.25·4 = 2.
        assert!((attenuation(DVec3::new(0.5, 0.25, 0.25), 2.0) - 0.5).abs() < 1e-12);
        // The light 3 above the point: diffuse and specular dimmed by 1/(1 + 9), ambient not.
        let light = Light {
            position: Vec3::new(0.0, 0.0, 3.0),
            ..Light::default()
        };
        let constants = Vec3::new(1.0, 0.0, 1.0);
        let dimmed = shaded(&light, LightModel::Attenuated { constants }, Terms::DIFFUSE);
        let full = shaded(&light, LightModel::Point, Terms::DIFFUSE);
        assert!((dimmed - full / 10.0).length() < 1e-12, "{dimmed} {full}");
        let ambient = |model| shaded(&light, model, Terms::AMBIENT);
        assert_eq!(
            ambient(LightModel::Attenuated { constants }),
            ambient(LightModel::Point)
        );
    }

    #[test]
    fn a_directional_light_comes_from_against_its_direction_at_every_point() {
        let light = Light::default();
        let direction = Vec3::new(0.0, -3.0, -3.0);
        let model = LightModel::Directional { direction };
        let (sources, count) = incoming(&light, &model, DVec3::new(5.0, -2.0, 1.0));
        assert_eq!(count, 1);
        let towards = DVec3::new(0.0, 1.0, 1.0).normalize();
        assert!((sources[0].l - towards).length() < 1e-12);
        // Same L elsewhere, and N·L = cos 45° on the +z-facing point.
        let elsewhere = incoming(&light, &model, DVec3::new(-9.0, 4.0, 0.0)).0[0];
        assert_eq!(elsewhere.l, sources[0].l);
        let diffuse = shaded(&light, model, Terms::DIFFUSE);
        let expected = Material::default().diffuse.as_dvec3() * std::f64::consts::FRAC_1_SQRT_2;
        assert!((diffuse - expected).length() < 1e-12, "{diffuse}");
        // Travelling upwards it is behind the surface: nothing.
        let behind = LightModel::Directional {
            direction: -direction,
        };
        assert_eq!(shaded(&light, behind, Terms::DIFFUSE), DVec3::ZERO);
    }

    #[test]
    fn two_lights_add_their_terms_and_the_ambient_term_once() {
        let light = Light::default();
        let positions = [Vec3::new(2.0, 0.0, 3.0), Vec3::new(-1.0, 1.0, 2.0)];
        let colors = [Vec3::new(1.0, 0.5, 0.2), Vec3::new(0.1, 0.4, 0.9)];
        let one = |i: usize, terms| {
            let alone = Light {
                position: positions[i],
                color: colors[i],
                ..light
            };
            shaded(&alone, LightModel::Point, terms)
        };
        let both = shaded(
            &light,
            LightModel::TwoPoints { positions, colors },
            Terms::ALL,
        );
        let expected = one(0, Terms::ALL) + one(1, Terms::ALL) - one(0, Terms::AMBIENT);
        assert!((both - expected).length() < 1e-12, "{both} {expected}");
        // The course's light is not one of the two.
        assert_ne!(
            one(0, Terms::ALL),
            shaded(&light, LightModel::Point, Terms::ALL)
        );
    }
}
