use super::test_scenes::{triangles_scene, uv_sphere, BIG_TRIANGLE};
use super::*;
use crate::mesh::{Mesh, Vertex};
use crate::scene::CullMode;
use glam::DVec2;

fn near(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-6
}

/// Lights and material with distinct components, so a swapped factor shows.
fn lighting() -> (Light, Material) {
    let light = Light {
        position: Vec3::new(0.0, 0.0, 3.0),
        color: Vec3::new(0.9, 0.8, 0.7),
        ambient: Vec3::new(0.2, 0.3, 0.4),
    };
    let material = Material {
        ambient: Vec3::new(0.1, 0.2, 0.3),
        diffuse: Vec3::new(0.5, 0.4, 0.3),
        specular: Vec3::new(0.25, 0.5, 0.75),
        shininess: 7.0,
    };
    (light, material)
}

#[test]
fn phong_head_on_is_the_sum_of_the_coefficients() {
    let (light, material) = lighting();
    let eye = Vec3::new(0.0, 0.0, 5.0);
    // An unnormalised normal: the equation normalises it.
    let color = phong(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::ZERO,
        eye,
        &light,
        &material,
        Terms::ALL,
    );
    let expected = light.ambient * material.ambient
        + light.color * material.diffuse
        + light.color * material.specular;
    assert!(near(color, expected), "{color} != {expected}");
}

#[test]
fn phong_terms_alone() {
    let (light, material) = lighting();
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let at = |terms| phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, terms);
    assert!(near(at(Terms::AMBIENT), light.ambient * material.ambient));
    assert!(near(at(Terms::DIFFUSE), light.color * material.diffuse));
    assert!(near(at(Terms::SPECULAR), light.color * material.specular));
    let none = Terms {
        ambient: false,
        diffuse: false,
        specular: false,
    };
    assert_eq!(at(none), Vec3::ZERO);
}

#[test]
fn phong_diffuse_follows_the_cosine() {
    let (mut light, material) = lighting();
    // 60° from the normal: N·L = 1/2.
    light.position = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos()) * 4.0;
    let color = phong(
        Vec3::Z,
        Vec3::ZERO,
        Vec3::new(0.0, 0.0, 5.0),
        &light,
        &material,
        Terms::DIFFUSE,
    );
    assert!(near(color, light.color * material.diffuse * 0.5), "{color}");
}

#[test]
fn phong_light_behind_the_surface_is_ambient_only() {
    let (mut light, material) = lighting();
    light.position = Vec3::new(0.5, 0.0, -3.0);
    let color = phong(
        Vec3::Z,
        Vec3::ZERO,
        Vec3::new(0.0, 0.0, 5.0),
        &light,
        &material,
        Terms::ALL,
    );
    assert!(near(color, light.ambient * material.ambient), "{color}");
}

#[test]
fn phong_no_specular_when_the_reflection_points_away_from_the_eye() {
    let (mut light, material) = lighting();
    // L at 45° towards +x reflects to 45° towards −x; the eye is on the +x side.
    light.position = Vec3::new(2.0, 0.0, 2.0);
    let eye = Vec3::new(3.0, 0.0, 0.5);
    let specular = phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, Terms::SPECULAR);
    assert_eq!(specular, Vec3::ZERO);
    let all = phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, Terms::ALL);
    let cos45 = std::f32::consts::FRAC_1_SQRT_2;
    let expected = light.ambient * material.ambient + light.color * material.diffuse * cos45;
    assert!(near(all, expected), "{all} != {expected}");
}

#[test]
fn phong_shininess_raises_the_cosine_to_the_power_n() {
    let (light, mut material) = lighting();
    // Light along the normal, so R = N; the eye 45° off: R·V = cos 45°.
    let eye = Vec3::new(4.0, 0.0, 4.0);
    for n in [0.0, 1.0, 8.0, 64.0] {
        material.shininess = n;
        let color = phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, Terms::SPECULAR);
        let expected = light.color * material.specular * std::f32::consts::FRAC_1_SQRT_2.powf(n);
        assert!(near(color, expected), "n = {n}: {color} != {expected}");
    }
}

#[test]
fn unorm8_clamps_and_rounds() {
    assert_eq!(to_unorm8(Vec3::new(-1.0, 0.5, 2.0)), [0, 128, 255]);
    assert_eq!(
        to_unorm8(Vec3::new(1.0 / 255.0, 0.4 / 255.0, 254.6 / 255.0)),
        [1, 0, 255]
    );
    assert_eq!(to_unorm8(Vec3::new(f32::NAN, 0.0, 1.0)), [0, 0, 255]);
}

fn covered_count(reference: &Reference) -> usize {
    reference
        .triangle_ids
        .iter()
        .filter(|&&id| id != BACKGROUND)
        .count()
}

#[test]
fn big_triangle_covers_its_area_and_its_outline_is_edge() {
    let scene = triangles_scene(&[BIG_TRIANGLE]);
    let reference = render_reference(&scene, 64, 64);
    assert_eq!(reference.triangle_id(32, 32), Some(0));
    assert_eq!(reference.class(32, 32), PixelClass::Interior);
    assert_eq!(reference.triangle_id(0, 0), None);
    assert_eq!(reference.class(0, 0), PixelClass::Interior);
    assert_eq!(reference.image.get_pixel(0, 0).0, [13, 13, 20, 255]);

    // Base and height are 2 / tan 30° · 32 ≈ 36.95 pixels.
    let area = 0.5 * (64.0 / 3f64.sqrt()).powi(2);
    let covered = covered_count(&reference) as f64;
    assert!(
        (covered - area).abs() < 40.0,
        "covered {covered}, area {area}"
    );

    // The first covered pixel of a row lies on the left edge; so does its left neighbour.
    let first = (0..64)
        .find(|&x| reference.triangle_id(x, 40).is_some())
        .unwrap();
    assert_eq!(reference.class(first, 40), PixelClass::Edge);
    assert_eq!(reference.class(first - 1, 40), PixelClass::Edge);
    assert_eq!(reference.class(first + 3, 40), PixelClass::Interior);
    assert!(reference.edge_count() < 300, "{}", reference.edge_count());
}

#[test]
fn covered_pixels_match_phong_at_the_ray_hit() {
    let scene = triangles_scene(&[BIG_TRIANGLE]);
    let reference = render_reference(&scene, 64, 64);
    let (x, y) = (32, 32);
    let world = ray_hit(&scene, 64, 64, x, y, DVec3::ZERO, DVec3::Z);
    let expected = to_unorm8(phong(
        Vec3::Z,
        world.as_vec3(),
        scene.camera.eye,
        &scene.light,
        &scene.material,
        Terms::ALL,
    ));
    assert_eq!(reference.image.get_pixel(x, y).0[..3], expected);
}

/// Where the ray through the centre of pixel (x, y) meets a plane (model = identity).
fn ray_hit(
    scene: &Scene,
    width: u32,
    height: u32,
    x: u32,
    y: u32,
    point: DVec3,
    normal: DVec3,
) -> DVec3 {
    let unproject = (matrices::projection(&scene.camera, width, height)
        * matrices::view(&scene.camera))
    .inverse();
    let ndc_x = (f64::from(x) + 0.5) / f64::from(width) * 2.0 - 1.0;
    let ndc_y = 1.0 - (f64::from(y) + 0.5) / f64::from(height) * 2.0;
    let at_depth = |z: f64| unproject.project_point3(DVec3::new(ndc_x, ndc_y, z));
    let (origin, direction) = (at_depth(0.0), at_depth(1.0) - at_depth(0.0));
    origin + direction * (point - origin).dot(normal) / direction.dot(normal)
}

/// Every covered Interior pixel is within 1 of Phong evaluated at the ray's hit point.
fn assert_matches_ray_cast(scene: &Scene, reference: &Reference, normal: Vec3, point: DVec3) {
    let (width, height) = reference.image.dimensions();
    let mut checked = 0;
    for (x, y, pixel) in reference.image.enumerate_pixels() {
        if reference.triangle_id(x, y).is_none() || reference.class(x, y) != PixelClass::Interior {
            continue;
        }
        let world = ray_hit(scene, width, height, x, y, point, normal.as_dvec3());
        let color = phong(
            normal,
            world.as_vec3(),
            scene.camera.eye,
            &scene.light,
            &scene.material,
            scene.terms,
        );
        let expected = to_unorm8(color);
        let error = (0..3)
            .map(|c| pixel[c].abs_diff(expected[c]))
            .max()
            .unwrap();
        assert!(
            error <= 1,
            "pixel ({x}, {y}) is {pixel:?}, ray cast gives {expected:?}"
        );
        checked += 1;
    }
    assert!(checked > 100, "only {checked} pixels checked");
}

#[test]
fn tilted_quad_interpolates_perspective_correctly() {
    // A 3 × 3 quad through the origin, tilted 60° back: depth spans 1.7 to 4.3.
    let (s, c) = 60f32.to_radians().sin_cos();
    let normal = Vec3::new(0.0, s, c);
    let corner = |u: f32, v: f32| Vertex {
        position: [u, v * c, -v * s],
        normal: normal.to_array(),
    };
    let mesh = Mesh {
        vertices: vec![
            corner(-1.5, -1.5),
            corner(1.5, -1.5),
            corner(1.5, 1.5),
            corner(-1.5, 1.5),
        ],
        indices: vec![0, 1, 2, 0, 2, 3],
    };
    let mut scene = Scene::new(mesh);
    scene.light.position = Vec3::new(0.5, 1.5, 1.0);
    let reference = render_reference(&scene, 64, 64);
    assert_matches_ray_cast(&scene, &reference, normal, DVec3::ZERO);
    // The shared diagonal runs through the centre: adjacent triangles, no edge there.
    assert_eq!(reference.class(32, 32), PixelClass::Interior);
    assert_eq!(reference.class(31, 31), PixelClass::Interior);
}

#[test]
fn triangle_through_the_near_plane_renders_its_visible_part() {
    // A floor whose far corners are 9 units ahead and whose near corner is behind the eye.
    let floor = [[-3.0, -0.5, -6.0], [3.0, -0.5, -6.0], [0.0, -0.5, 6.0]];
    let mut scene = triangles_scene(&[floor]);
    for v in &mut std::sync::Arc::make_mut(&mut scene.mesh).vertices {
        v.normal = [0.0, 1.0, 0.0];
    }
    let reference = render_reference(&scene, 64, 64);
    assert_eq!(
        reference.triangle_id(32, 63),
        Some(0),
        "the floor just below the eye"
    );
    assert!(covered_count(&reference) > 300);
    assert_matches_ray_cast(&scene, &reference, Vec3::Y, DVec3::new(0.0, -0.5, 0.0));

    // Pulling the far plane in clips the distant floor away.
    let hit_distance = |y| {
        scene.camera.eye.z as f64
            - ray_hit(&scene, 64, 64, 32, y, DVec3::new(0.0, -0.5, 0.0), DVec3::Y).z
    };
    let row = (33..64).find(|&y| hit_distance(y) < 7.0).unwrap();
    assert!(hit_distance(row) > 5.5);
    assert_eq!(reference.triangle_id(32, row), Some(0));
    scene.camera.far = 5.0;
    assert_eq!(render_reference(&scene, 64, 64).triangle_id(32, row), None);
}

#[test]
fn back_face_culling_discards_clockwise_triangles() {
    let [a, b, c] = BIG_TRIANGLE;
    let mut clockwise = triangles_scene(&[[a, c, b]]);
    clockwise.cull = CullMode::Back;
    let culled = render_reference(&clockwise, 32, 32);
    assert_eq!(covered_count(&culled), 0);
    assert_eq!(culled.edge_count(), 0);
    clockwise.cull = CullMode::None;
    assert!(covered_count(&render_reference(&clockwise, 32, 32)) > 100);

    let mut counter_clockwise = triangles_scene(&[BIG_TRIANGLE]);
    counter_clockwise.cull = CullMode::Back;
    assert!(covered_count(&render_reference(&counter_clockwise, 32, 32)) > 100);
}

#[test]
fn nearer_triangle_wins_in_either_order() {
    let shift = |z: f32| BIG_TRIANGLE.map(|[x, y, _]| [x, y, z]);
    for (triangles, nearer) in [
        ([shift(-0.5), shift(0.5)], 1),
        ([shift(0.5), shift(-0.5)], 0),
    ] {
        let reference = render_reference(&triangles_scene(&triangles), 64, 64);
        assert_eq!(reference.triangle_id(32, 32), Some(nearer));
        assert_eq!(reference.class(32, 32), PixelClass::Interior);
    }
}

#[test]
fn almost_coplanar_overlap_is_a_near_tie() {
    // Behind by 1e-4 world units the second triangle is ~1e-6 deeper in NDC, within
    // DEPTH_TIE; behind by 0.01 it is ~1e-4 deeper and clearly hidden.
    for (behind, class) in [(1e-4, PixelClass::Tie), (0.01, PixelClass::Interior)] {
        let moved = BIG_TRIANGLE.map(|[x, y, z]| [x + 0.3, y, z - behind]);
        let reference = render_reference(&triangles_scene(&[BIG_TRIANGLE, moved]), 64, 64);
        assert_eq!(reference.triangle_id(34, 32), Some(0), "behind by {behind}");
        assert_eq!(reference.class(34, 32), class, "behind by {behind}");
        // Lower left, only the first triangle covers the pixel.
        assert_eq!(reference.triangle_id(17, 48), Some(0));
        assert_eq!(reference.class(17, 48), PixelClass::Interior);
    }
}

#[test]
fn sphere_silhouette_is_edge_and_its_face_interior() {
    let scene = Scene::new(uv_sphere(16, 32));
    let size = 128;
    let reference = render_reference(&scene, size, size);
    let centre = size / 2;
    assert!(reference.triangle_id(centre, centre).is_some());
    // Radius: tan(asin(1/3)) / tan 30° · 64 ≈ 39 pixels.
    let radius = 39.2;
    for (x, y) in (0..size).flat_map(|y| (0..size).map(move |x| (x, y))) {
        let r = (pixel_centre(x, y) - DVec2::splat(f64::from(centre))).length();
        if r < radius - 2.0 {
            assert_eq!(
                reference.class(x, y),
                PixelClass::Interior,
                "({x}, {y}) inside the disc"
            );
            assert!(reference.triangle_id(x, y).is_some());
        } else if r > radius + 2.0 {
            assert_eq!(
                reference.class(x, y),
                PixelClass::Interior,
                "({x}, {y}) outside the disc"
            );
            assert!(reference.triangle_id(x, y).is_none());
        }
    }
    let first = (0..size)
        .find(|&x| reference.triangle_id(x, centre).is_some())
        .unwrap();
    assert_ne!(reference.class(first, centre), PixelClass::Interior);
    let fraction = reference.edge_count() as f64 / f64::from(size * size);
    assert!(
        fraction > 0.01 && fraction < 0.06,
        "edge fraction {fraction}"
    );
}
