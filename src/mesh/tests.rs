//! Tests of the built-in shapes, normals and framing.

use glam::Vec2;

use super::*;
use crate::scene::Camera;

pub(crate) fn position(mesh: &Mesh, index: u32) -> Vec3 {
    Vec3::from_array(mesh.vertices[index as usize].position)
}

fn triangles_of(mesh: &Mesh) -> Vec<[Vec3; 3]> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]].map(|i| position(mesh, i)))
        .collect()
}

/// The geometric normal (b − a) × (c − a), twice the area long.
fn winding_normal([a, b, c]: [Vec3; 3]) -> Vec3 {
    (b - a).cross(c - a)
}

/// Asserts that each triangle of a shape around the origin with non-negligible area winds
/// counter-clockwise seen from outside; returns how many triangles were checked.
fn assert_outward(mesh: &Mesh) -> usize {
    let mut checked = 0;
    for (t, corners) in triangles_of(mesh).into_iter().enumerate() {
        let normal = winding_normal(corners);
        if normal.length() < 1e-6 {
            continue;
        }
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        assert!(
            normal.dot(centroid) > 0.0,
            "triangle {t} {corners:?} winds inward"
        );
        checked += 1;
    }
    checked
}

pub(crate) fn assert_unit_normals(mesh: &Mesh) {
    for (i, vertex) in mesh.vertices.iter().enumerate() {
        let normal = Vec3::from_array(vertex.normal);
        assert!(
            normal.is_finite() && (normal.length() - 1.0).abs() < 1e-5,
            "normal {i} is {normal}"
        );
    }
}

/// Where the default camera puts a point, in normalised device coordinates (y up), on a
/// square image. The oracle's own matrices, so a mistake in the renderer's cannot hide a
/// wrong winding here.
fn to_ndc(point: Vec3) -> Vec2 {
    use crate::check::oracle::matrices;
    let camera = Camera::default();
    let clip = matrices::projection(&camera, 1, 1)
        * matrices::view(&camera)
        * point.as_dvec3().extend(1.0);
    (Vec2::new(clip.x as f32, clip.y as f32)) / clip.w as f32
}

/// Twice the signed area of a triangle on screen: positive when counter-clockwise.
fn screen_area(corners: [Vec3; 3]) -> f32 {
    let [a, b, c] = corners.map(to_ndc);
    (b - a).perp_dot(c - a)
}

#[test]
fn triangle_faces_the_camera_counter_clockwise() {
    let mesh = triangle();
    mesh.validate().unwrap();
    assert_eq!(mesh.triangle_count(), 1);
    let corners = triangles_of(&mesh)[0];
    assert!(corners.iter().all(|p| p.z == 0.0));
    assert!(winding_normal(corners)
        .normalize()
        .abs_diff_eq(Vec3::Z, 1e-6));
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    assert!(screen_area(corners) > 0.0, "clockwise on screen");
    // It fills a good part of the view, without leaving it.
    let on_screen = corners.map(to_ndc);
    assert!(on_screen.iter().all(|p| p.abs().max_element() < 1.0));
    assert!(
        screen_area(corners) > 0.5 * 4.0 * 0.5,
        "covers less than a quarter"
    );
}

#[test]
fn triangles_lean_different_ways_and_face_the_camera() {
    let mesh = triangles();
    mesh.validate().unwrap();
    let all = triangles_of(&mesh);
    assert!((4..=6).contains(&all.len()));
    assert_eq!(
        mesh.vertices.len(),
        3 * all.len(),
        "triangles share vertices"
    );
    let eye = Camera::default().eye;
    let mut normals = Vec::new();
    for (t, corners) in all.iter().enumerate() {
        let normal = winding_normal(*corners).normalize();
        for &i in &mesh.indices[3 * t..3 * t + 3] {
            let stored = Vec3::from_array(mesh.vertices[i as usize].normal);
            assert!(
                stored.abs_diff_eq(normal, 1e-5),
                "triangle {t}: {stored} != {normal}"
            );
        }
        let tilt = normal.angle_between(Vec3::Z).to_degrees();
        assert!((20.0..=50.0).contains(&tilt), "triangle {t} tilts {tilt}°");
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        assert!(normal.dot(eye - centroid) > 0.0, "triangle {t} faces away");
        assert!(
            screen_area(*corners) > 0.0,
            "triangle {t} is clockwise on screen"
        );
        let on_screen = corners.map(to_ndc);
        assert!(
            on_screen.iter().all(|p| p.abs().max_element() < 1.0),
            "{t} is cut off"
        );
        normals.push(normal);
    }
    for (i, a) in normals.iter().enumerate() {
        for b in &normals[i + 1..] {
            assert!(
                a.angle_between(*b).to_degrees() > 10.0,
                "{a} and {b} look alike"
            );
        }
    }
    // Their screen bounding boxes are disjoint, so they do not overlap at all.
    let boxes: Vec<(Vec2, Vec2)> = all
        .iter()
        .map(|c| {
            let p = c.map(to_ndc);
            (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]))
        })
        .collect();
    for (i, a) in boxes.iter().enumerate() {
        for (j, b) in boxes.iter().enumerate().skip(i + 1) {
            let apart = a.1.x < b.0.x || b.1.x < a.0.x || a.1.y < b.0.y || b.1.y < a.0.y;
            assert!(apart, "triangles {i} and {j} overlap on screen");
        }
    }
}

#[test]
fn sphere_counts() {
    for (segments, rings) in [(3, 2), (4, 2), (7, 5), (32, 16)] {
        let mesh = uv_sphere(segments, rings).unwrap();
        let (s, r) = (segments as usize, rings as usize);
        assert_eq!(mesh.vertices.len(), (s + 1) * (r + 1));
        assert_eq!(mesh.triangle_count(), 2 * s * r);
        mesh.validate().unwrap();
    }
}

#[test]
fn sphere_vertices_follow_the_formula() {
    // S = 4, R = 2: index j·5 + i. Row 0 is the north pole, row 1 the equator (φ = 0,
    // 90°, 180°, 270°, 360°), row 2 the south pole.
    let mesh = uv_sphere(4, 2).unwrap();
    let expected = [
        (0, [0.0, 1.5, 0.0]),
        (3, [0.0, 1.5, 0.0]),
        (5, [1.5, 0.0, 0.0]),
        (6, [0.0, 0.0, 1.5]),
        (7, [-1.5, 0.0, 0.0]),
        (8, [0.0, 0.0, -1.5]),
        (9, [1.5, 0.0, 0.0]),
        (10, [0.0, -1.5, 0.0]),
        (14, [0.0, -1.5, 0.0]),
    ];
    for (index, want) in expected {
        let got = position(&mesh, index);
        assert!(
            got.abs_diff_eq(Vec3::from_array(want), 1e-6),
            "vertex {index}: {got}"
        );
    }
    assert_eq!(&mesh.indices[..6], &[0, 1, 5, 1, 6, 5]);
    // Every vertex of a less regular sphere, and its normal = position / radius.
    let (segments, rings) = (5, 3);
    let mesh = uv_sphere(segments, rings).unwrap();
    for j in 0..=rings {
        for i in 0..=segments {
            let theta = std::f32::consts::PI * j as f32 / rings as f32;
            let phi = std::f32::consts::TAU * i as f32 / segments as f32;
            let unit = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let vertex = mesh.vertices[(j * (segments + 1) + i) as usize];
            let at = format!("vertex ({j}, {i})");
            assert!(
                Vec3::from_array(vertex.position).abs_diff_eq(1.5 * unit, 1e-5),
                "{at}"
            );
            assert!(
                Vec3::from_array(vertex.normal).abs_diff_eq(unit, 1e-6),
                "{at}"
            );
        }
    }
    assert_unit_normals(&mesh);
}

#[test]
fn sphere_winds_outward() {
    for (segments, rings) in [(3, 2), (4, 2), (24, 12)] {
        let mesh = uv_sphere(segments, rings).unwrap();
        // All but the zero-area triangle per quad in the two polar rings are checked.
        let (s, r) = (segments as usize, rings as usize);
        assert_eq!(assert_outward(&mesh), 2 * s * r - 2 * s);
    }
}

#[test]
fn sphere_rejects_bad_sizes() {
    for (segments, rings) in [(2, 8), (8, 1), (0, 0), (u32::MAX, 2), (65_535, 65_535)] {
        let result = uv_sphere(segments, rings);
        assert!(
            matches!(result, Err(Error::InvalidInput(_))),
            "{segments}×{rings} was accepted"
        );
    }
}

#[test]
fn cube_is_flat_and_winds_outward() {
    let mesh = cube();
    mesh.validate().unwrap();
    assert_eq!(mesh.vertices.len(), 24);
    assert_eq!(mesh.triangle_count(), 12);
    assert_eq!(assert_outward(&mesh), 12);
    assert_unit_normals(&mesh);
    assert!(mesh
        .vertices
        .iter()
        .all(|v| v.position.iter().all(|x| x.abs() == 1.0)));
    // Each triangle's vertices carry exactly its face normal.
    for (t, corners) in triangles_of(&mesh).into_iter().enumerate() {
        let normal = winding_normal(corners).normalize();
        for &i in &mesh.indices[3 * t..3 * t + 3] {
            assert_eq!(Vec3::from_array(mesh.vertices[i as usize].normal), normal);
        }
    }
}

mod normals;
pub(crate) use normals::bounds;
