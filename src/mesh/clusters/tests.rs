//! Tests of the drawing order and the cluster cone test.
//!
//! The cone test is checked against its definition, computed here in f64 from the corners:
//! a culled cluster must have no triangle whose front (counter-clockwise) side faces the eye.

use glam::DVec3;
use proptest::prelude::*;

use super::*;
use crate::mesh::{cube, uv_sphere};

/// Each triangle as its corners' vertices, rotated so the smallest (by bits) comes first:
/// equal for the same triangle with the same winding, whatever its corners' indices.
fn oriented_triangles(mesh: &Mesh) -> Vec<[[u32; 6]; 3]> {
    let key = |i: u32| -> [u32; 6] {
        let v = mesh.vertices[i as usize];
        let p = v.position.map(f32::to_bits);
        let n = v.normal.map(f32::to_bits);
        [p[0], p[1], p[2], n[0], n[1], n[2]]
    };
    let mut triangles: Vec<[[u32; 6]; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let corners = [key(t[0]), key(t[1]), key(t[2])];
            let first = (0..3).min_by_key(|&k| corners[k]).unwrap_or(0);
            [0, 1, 2].map(|k| corners[(first + k) % 3])
        })
        .collect();
    triangles.sort_unstable();
    triangles
}

#[test]
fn reordering_keeps_every_triangle_and_its_winding() {
    for mesh in [uv_sphere(40, 30).unwrap(), cube()] {
        let order = GpuOrder::new(&mesh);
        assert_eq!(order.mesh.vertices.len(), mesh.vertices.len());
        assert_eq!(oriented_triangles(&order.mesh), oriented_triangles(&mesh));
        order.mesh.validate().unwrap();
    }
}

#[test]
fn clusters_cover_the_index_buffer_in_order() {
    let order = GpuOrder::new(&uv_sphere(100, 100).unwrap());
    assert!(
        order.clusters.len() > 100,
        "{} clusters",
        order.clusters.len()
    );
    let mut next = 0;
    for cluster in &order.clusters {
        assert_eq!(cluster.first_index, next);
        assert!(cluster.index_count > 0 && cluster.index_count % 3 == 0);
        assert!(cluster.index_count as usize <= 3 * CLUSTER_TRIANGLES);
        next += cluster.index_count;
    }
    assert_eq!(next as usize, order.mesh.indices.len());
}

#[test]
fn the_vertex_cache_order_shades_fewer_vertices_per_triangle() {
    let sphere = uv_sphere(316, 316).unwrap();
    let (before, after) = (acmr(&sphere), acmr(&GpuOrder::new(&sphere).mesh));
    assert!(after < 0.7 * before, "ACMR {before} → {after}");
}

/// Whether a triangle's front side faces `eye`, in f64 from its corners.
fn faces(mesh: &Mesh, triangle: &[u32], eye: DVec3) -> bool {
    let p = |i: u32| Vec3::from_array(mesh.vertices[i as usize].position).as_dvec3();
    let (a, b, c) = (p(triangle[0]), p(triangle[1]), p(triangle[2]));
    (b - a).cross(c - a).dot(eye - a) > 0.0
}

/// Culled clusters hold back faces only, and from outside a sphere some are culled.
fn check_culling(order: &GpuOrder, eye: Vec3) -> usize {
    let mut culled = 0;
    for cluster in order.clusters.iter().filter(|c| !can_face(c, eye)) {
        culled += 1;
        let range =
            cluster.first_index as usize..(cluster.first_index + cluster.index_count) as usize;
        for triangle in order.mesh.indices[range].chunks_exact(3) {
            assert!(
                !faces(&order.mesh, triangle, eye.as_dvec3()),
                "a culled cluster at {:?} has a triangle facing the eye {eye}",
                cluster.cone_apex
            );
        }
    }
    culled
}

#[test]
fn culled_clusters_face_away_from_the_eye() {
    let order = GpuOrder::new(&uv_sphere(100, 100).unwrap());
    // Outside, near and far: more than a third of the clusters go.
    for eye in [
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::new(1.5, 0.3, 0.4),
        Vec3::new(0.0, 40.0, 0.0),
    ] {
        let culled = check_culling(&order, eye);
        assert!(
            3 * culled > order.clusters.len(),
            "{culled} culled from {eye}"
        );
    }
    // Inside the sphere every triangle faces away: culling may take any, and must be right.
    check_culling(&order, Vec3::new(0.1, -0.2, 0.3));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn no_eye_culls_a_front_face(x in -4.0f32..4.0, y in -4.0f32..4.0, z in -4.0f32..4.0) {
        static ORDER: std::sync::OnceLock<GpuOrder> = std::sync::OnceLock::new();
        let order = ORDER.get_or_init(|| GpuOrder::new(&uv_sphere(60, 40).unwrap()));
        check_culling(order, Vec3::new(x, y, z));
    }
}

/// The eye at which a property run found a culled cluster holding a front face, nearly edge-on
/// (the cosine between its normal and the eye direction 0.004), when the margin was 1e-3.
#[test]
fn the_eye_a_property_run_reported_culls_no_front_face() {
    let order = GpuOrder::new(&uv_sphere(60, 40).unwrap());
    check_culling(&order, Vec3::new(3.6396363, -1.4484237, -1.95323));
}

#[test]
fn visible_ranges_merge_neighbours_and_keep_index_order() {
    let order = GpuOrder::new(&uv_sphere(100, 100).unwrap());
    let eye = Vec3::new(0.0, 0.0, 3.0);
    let mut ranges = Vec::new();
    visible_ranges(&order.clusters, eye, &mut ranges);
    let visible: u32 = order
        .clusters
        .iter()
        .filter(|c| can_face(c, eye))
        .map(|c| c.index_count)
        .sum();
    assert_eq!(ranges.iter().map(|r| r.count).sum::<u32>(), visible);
    for pair in ranges.windows(2) {
        assert!(pair[0].first + pair[0].count < pair[1].first, "{pair:?}");
    }
    assert!(
        ranges.len() < order.clusters.len() / 2,
        "{} ranges",
        ranges.len()
    );
}
