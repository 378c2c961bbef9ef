//! Tests of vertex normals, zero-area triangles, framing and `Mesh::validate`'s normal check.

use super::{assert_unit_normals, position};
use crate::mesh::*;
use glam::Vec3;

fn mesh_from(positions: &[[f32; 3]], indices: &[u32]) -> Mesh {
    Mesh {
        vertices: positions
            .iter()
            .map(|&position| Vertex {
                position,
                normal: [7.0, -3.0, 0.5],
            })
            .collect(),
        indices: indices.to_vec(),
    }
}

fn normal_of(mesh: &Mesh, index: usize) -> Vec3 {
    Vec3::from_array(mesh.vertices[index].normal)
}

#[test]
fn flat_quad_gets_plus_z() {
    let quad = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let mut mesh = mesh_from(&quad, &[0, 1, 2, 0, 2, 3]);
    compute_normals(&mut mesh);
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    // The other winding is the other side.
    let mut mesh = mesh_from(&quad, &[0, 2, 1, 0, 3, 2]);
    compute_normals(&mut mesh);
    assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, -1.0]));
}

#[test]
fn shared_vertex_normal_is_weighted_by_area() {
    // The apex (vertex 0) joins a triangle of area 2 facing +Z and one of area 1/2
    // facing +X: the sum is (1, 0, 4), where an unweighted mean would give (1, 0, 1).
    let positions = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [0.0, 2.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let mut mesh = mesh_from(&positions, &[0, 1, 2, 0, 3, 4]);
    compute_normals(&mut mesh);
    let apex = normal_of(&mesh, 0);
    assert!(
        apex.abs_diff_eq(Vec3::new(1.0, 0.0, 4.0).normalize(), 1e-6),
        "{apex}"
    );
    assert_eq!(normal_of(&mesh, 1), Vec3::Z);
    assert_eq!(normal_of(&mesh, 3), Vec3::X);
}

#[test]
fn compute_normals_never_gives_nan() {
    // Vertex 3 is unused, triangle 0 1 2 has zero area, 9 is out of range, and the last
    // triangle's cross product (1e60) overflows f32 but not the f64 sums.
    let positions = [
        [0.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
        [2.0, 2.0, 2.0],
        [5.0, 5.0, 5.0],
        [0.0, 1e30, 0.0],
        [0.0, 0.0, 1e30],
    ];
    let mut mesh = mesh_from(&positions, &[0, 1, 2, 0, 1, 9, 0, 4, 5]);
    compute_normals(&mut mesh);
    assert_unit_normals(&mesh);
    assert_eq!(normal_of(&mesh, 1), Vec3::Z);
    assert_eq!(normal_of(&mesh, 3), Vec3::Z);
    assert_eq!(normal_of(&mesh, 4), Vec3::X);
}

pub(crate) fn bounds(mesh: &Mesh) -> (Vec3, Vec3) {
    mesh.vertices
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(min, max), v| {
            let p = Vec3::from_array(v.position);
            (min.min(p), max.max(p))
        })
}

#[test]
fn fit_to_unit_centres_and_scales() {
    // Box x 1..5, y −1..0, z 10..11: centre (3, −0.5, 10.5), largest half-extent 2.
    let positions = [[1.0, -1.0, 10.0], [5.0, 0.0, 11.0], [2.0, -0.5, 10.2]];
    let mut mesh = mesh_from(&positions, &[0, 1, 2]);
    fit_to_unit(&mut mesh).unwrap();
    let (min, max) = bounds(&mesh);
    assert!(
        min.abs_diff_eq(Vec3::new(-1.0, -0.25, -0.25), 1e-6),
        "{min}"
    );
    assert!(max.abs_diff_eq(Vec3::new(1.0, 0.25, 0.25), 1e-6), "{max}");
    assert!(position(&mesh, 2).abs_diff_eq(Vec3::new(-0.5, 0.0, -0.15), 1e-6));
    assert_eq!(normal_of(&mesh, 0), Vec3::new(7.0, -3.0, 0.5));
}

#[test]
fn fit_to_unit_refuses_a_point_and_an_empty_mesh() {
    let mut point = mesh_from(&[[3.0, 4.0, 5.0]; 3], &[0, 1, 2]);
    let before = point.clone();
    let message = fit_to_unit(&mut point).unwrap_err().to_string();
    assert!(
        message.contains("zero extent") && message.contains("all 3 vertices"),
        "{message}"
    );
    assert_eq!(point, before, "a failed fit changed the mesh");
    let mut empty = Mesh::default();
    assert!(fit_to_unit(&mut empty).is_err());
    assert_eq!(empty, Mesh::default());
    // A flat mesh (zero extent along one axis only) fits.
    let mut flat = mesh_from(
        &[[0.0, 0.0, 2.0], [4.0, 0.0, 2.0], [0.0, 1.0, 2.0]],
        &[0, 1, 2],
    );
    fit_to_unit(&mut flat).unwrap();
    assert_eq!(bounds(&flat).1, Vec3::new(1.0, 0.25, 0.0));
}

#[test]
fn zero_area_triangles_are_dropped_and_counted() {
    // 0 1 2 is a proper triangle; 0 0 1 repeats an index, 3 4 5 has coincident corners,
    // 0 1 6 collinear ones (6 is on the line through 0 and 1); 0 1 9 is out of range and is
    // left for validate to reject.
    let positions = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [5.0, 5.0, 5.0],
        [5.0, 5.0, 5.0],
        [5.0, 5.0, 5.0],
        [3.0, 0.0, 0.0],
    ];
    let indices = [0, 1, 2, 0, 0, 1, 3, 4, 5, 0, 1, 6, 0, 1, 9];
    let mut mesh = mesh_from(&positions, &indices);
    assert_eq!(drop_zero_area_triangles(&mut mesh), 3);
    assert_eq!(mesh.indices, [0, 1, 2, 0, 1, 9]);
    assert_eq!(mesh.vertices.len(), positions.len());
    assert_eq!(drop_zero_area_triangles(&mut mesh), 0);
    // A sliver of tiny but non-zero area stays.
    let mut sliver = mesh_from(&[[0.0; 3], [1.0, 0.0, 0.0], [0.5, 1e-30, 0.0]], &[0, 1, 2]);
    assert_eq!(drop_zero_area_triangles(&mut sliver), 0);
}

#[test]
fn validate_rejects_normals_the_shader_cannot_normalise() {
    let corners = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let mut mesh = mesh_from(&corners, &[0, 1, 2]);
    mesh.validate().unwrap();
    for normal in [
        [0.0; 3],
        [1e-20, 0.0, 0.0],
        [0.0, -1e-7, 1e-8],
        [2e6, 0.0, 0.0],
    ] {
        mesh.vertices[1].normal = normal;
        let message = mesh.validate().unwrap_err().to_string();
        assert!(message.contains("vertex 1 has a normal"), "{message}");
    }
    // Short or long but within 1e-6 … 1e6 is fine.
    mesh.vertices[1].normal = [0.0, 2e-6, 0.0];
    mesh.validate().unwrap();
    mesh.vertices[1].normal = [0.0, 9e5, 0.0];
    mesh.validate().unwrap();
}
