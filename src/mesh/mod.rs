//! Triangle meshes: the vertex format, built-in shapes, and OBJ loading.
//!
//! Plain data, no Vulkan: a [`Mesh`] is what the renderer copies into its vertex and index
//! buffers and what the CPU oracle rasterises. Every shape here winds its front faces
//! counter-clockwise seen from outside (or from the default camera at (0, 0, 3)), matching
//! the renderer's front-face convention.
//!
//! - Built-in shapes: [`triangle`], [`triangles`], [`uv_sphere`], [`cube`].
//! - Files: [`load_obj`] (Wavefront OBJ through `tobj`, with a line-numbered pre-scan).
//! - Helpers: [`compute_normals`] (area-weighted vertex normals), [`fit_to_unit`].

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Quat, Vec3};

use crate::error::{Error, Result};

/// One vertex as the vertex shader reads it: `layout(location = 0) in vec3 Vertex;
/// layout(location = 1) in vec3 Normal;`. 24 bytes, tightly packed.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Model-space position.
    pub position: [f32; 3],
    /// Model-space normal (need not be unit length; the shader normalises).
    pub normal: [f32; 3],
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 24);
const _: () = assert!(std::mem::offset_of!(Vertex, normal) == 12);

/// An indexed triangle list (32-bit indices, counter-clockwise front faces).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks that the mesh can be drawn: at least one triangle, indices in range, finite data.
    pub fn validate(&self) -> Result<()> {
        if self.indices.is_empty() || self.indices.len() % 3 != 0 {
            return Err(Error::InvalidInput(format!(
                "mesh has no triangles ({} indices)",
                self.indices.len()
            )));
        }
        let count = self.vertices.len();
        if let Some(bad) = self.indices.iter().find(|&&i| i as usize >= count) {
            return Err(Error::InvalidInput(format!(
                "mesh index {bad} is out of range ({count} vertices)"
            )));
        }
        if self
            .vertices
            .iter()
            .any(|v| v.position.iter().chain(&v.normal).any(|x| !x.is_finite()))
        {
            return Err(Error::InvalidInput(
                "mesh has non-finite vertex data".to_string(),
            ));
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Built-in shapes
// ---------------------------------------------------------------------------------------------

pub(crate) fn vertex(position: Vec3, normal: Vec3) -> Vertex {
    Vertex {
        position: position.to_array(),
        normal: normal.to_array(),
    }
}

/// One triangle in the z = 0 plane, facing the default camera: normal +Z, counter-clockwise
/// seen from +Z, and big enough to fill much of the 60° view from (0, 0, 3). This is the
/// course report's "Phong shading in the middle of a triangle".
pub fn triangle() -> Mesh {
    let corners = [
        Vec3::new(-1.2, -1.0, 0.0),
        Vec3::new(1.2, -1.0, 0.0),
        Vec3::new(0.0, 1.2, 0.0),
    ];
    Mesh {
        vertices: corners.map(|p| vertex(p, Vec3::Z)).to_vec(),
        indices: vec![0, 1, 2],
    }
}

/// How [`triangles`] lays out its triangles: centre in the z = 0 plane, the direction (in the
/// xy-plane) the face normal leans towards, how far it leans from +Z in degrees, and a spin
/// about the normal in degrees so that no two look alike.
const TILTED_TRIANGLES: [([f32; 2], [f32; 2], f32, f32); 5] = [
    ([0.0, 0.0], [1.0, 0.0], 25.0, 0.0),
    ([-1.1, 0.9], [-1.0, 1.0], 40.0, 30.0),
    ([1.1, 0.9], [0.0, 1.0], 50.0, 200.0),
    ([-1.1, -0.9], [0.0, -1.0], 30.0, 100.0),
    ([1.1, -0.9], [1.0, -1.0], 45.0, 250.0),
];

/// Circumradius of each triangle of [`triangles`].
const TILTED_TRIANGLE_RADIUS: f32 = 0.55;

/// Five separate equilateral triangles spread over the default view, each leaning 25–50° away
/// from the camera axis in its own direction. Each carries its own flat face normal, computed
/// from its winding, so one light shades each of them differently. All are counter-clockwise
/// seen from the default camera.
pub fn triangles() -> Mesh {
    let mut mesh = Mesh::default();
    for (centre, lean, tilt_degrees, spin_degrees) in TILTED_TRIANGLES {
        let lean = Vec3::new(lean[0], lean[1], 0.0).normalize();
        // A positive rotation about Z × lean turns +Z towards `lean`.
        let rotation = Quat::from_axis_angle(Vec3::Z.cross(lean), tilt_degrees.to_radians())
            * Quat::from_rotation_z(spin_degrees.to_radians());
        let centre = Vec3::new(centre[0], centre[1], 0.0);
        // Corners at 90°, 210°, 330° run counter-clockwise about +Z before the rotation.
        let corners = [90.0f32, 210.0, 330.0].map(|degrees| {
            let (sin, cos) = degrees.to_radians().sin_cos();
            centre + rotation * (TILTED_TRIANGLE_RADIUS * Vec3::new(cos, sin, 0.0))
        });
        let normal = (corners[1] - corners[0])
            .cross(corners[2] - corners[0])
            .normalize();
        let first = mesh.vertices.len() as u32;
        mesh.vertices.extend(corners.map(|p| vertex(p, normal)));
        mesh.indices.extend([first, first + 1, first + 2]);
    }
    mesh
}

/// Radius of [`uv_sphere`].
const SPHERE_RADIUS: f64 = 1.5;

/// A latitude–longitude sphere of radius 1.5 at the origin, with `segments` columns around
/// the Y axis and `rings` rows from the north (+Y) to the south pole.
///
/// Vertex (j, i), for j in 0..=rings and i in 0..=segments, has index `j·(segments+1) + i`
/// and sits at θ = π·j/rings, φ = 2π·i/segments: position 1.5·(sin θ cos φ, cos θ,
/// sin θ sin φ), normal that unit vector. Column `segments` repeats column 0 (the seam) and
/// each pole is a row of coincident vertices, so there are exactly 2·segments·rings
/// triangles, of which the ones touching a pole with two corners have zero area. Angles are
/// evaluated in f64 and rounded once to f32.
///
/// Errors with [`Error::InvalidInput`] unless `segments >= 3` and `rings >= 2`, or when the
/// vertex count does not fit a 32-bit index or the memory cannot be reserved.
pub fn uv_sphere(segments: u32, rings: u32) -> Result<Mesh> {
    use std::f64::consts::{PI, TAU};

    if segments < 3 || rings < 2 {
        return Err(Error::InvalidInput(format!(
            "a UV sphere needs segments >= 3 and rings >= 2, got {segments} segments and \
             {rings} rings"
        )));
    }
    let vertex_count = (u64::from(segments) + 1) * (u64::from(rings) + 1);
    if vertex_count > u64::from(u32::MAX) {
        return Err(Error::InvalidInput(format!(
            "a UV sphere of {segments} segments and {rings} rings has {vertex_count} vertices, \
             more than 32-bit indices can address"
        )));
    }
    let index_count = 6 * u64::from(segments) * u64::from(rings);
    let mut mesh = reserve_mesh(vertex_count, index_count)?;

    for j in 0..=rings {
        let theta = PI * f64::from(j) / f64::from(rings);
        for i in 0..=segments {
            let phi = TAU * f64::from(i) / f64::from(segments);
            let (sin_theta, cos_theta) = theta.sin_cos();
            let (sin_phi, cos_phi) = phi.sin_cos();
            let unit = DVec3::new(sin_theta * cos_phi, cos_theta, sin_theta * sin_phi);
            mesh.vertices
                .push(vertex((SPHERE_RADIUS * unit).as_vec3(), unit.as_vec3()));
        }
    }
    // Both triangles of quad (j, i) use a → b (one step in φ) and a → c (one step in θ).
    // ∂p/∂θ × ∂p/∂φ = −sin θ · p points inward, so (b − a) × (c − a) ∝ ∂p/∂φ × ∂p/∂θ points
    // outward: the order a, b, c is counter-clockwise seen from outside.
    let columns = segments + 1;
    for j in 0..rings {
        for i in 0..segments {
            let a = j * columns + i;
            let b = a + 1;
            let c = a + columns;
            let d = c + 1;
            mesh.indices.extend([a, b, c, b, d, c]);
        }
    }
    Ok(mesh)
}

/// An empty mesh with room for the given counts, or an error instead of an allocation abort
/// when the memory is not there.
fn reserve_mesh(vertex_count: u64, index_count: u64) -> Result<Mesh> {
    let too_big = || {
        Error::InvalidInput(format!(
            "a mesh of {vertex_count} vertices and {index_count} indices does not fit in memory"
        ))
    };
    let vertex_count = usize::try_from(vertex_count).map_err(|_| too_big())?;
    let index_count = usize::try_from(index_count).map_err(|_| too_big())?;
    let mut mesh = Mesh::default();
    mesh.vertices
        .try_reserve_exact(vertex_count)
        .map_err(|_| too_big())?;
    mesh.indices
        .try_reserve_exact(index_count)
        .map_err(|_| too_big())?;
    Ok(mesh)
}

/// A cube of half-extent 1 centred at the origin with flat faces: each face has its own four
/// vertices carrying its normal (24 in all, so the edges stay sharp) and two triangles.
pub fn cube() -> Mesh {
    // Each face as (outward normal n, edge direction u). With v = n × u the frame is
    // right-handed (u × v = n), so corners −u−v, +u−v, +u+v, −u+v run counter-clockwise
    // seen from outside.
    let faces = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z),
        (Vec3::Y, Vec3::Z),
        (Vec3::NEG_Y, Vec3::X),
        (Vec3::Z, Vec3::X),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    let mut mesh = Mesh::default();
    for (normal, u) in faces {
        let v = normal.cross(u);
        let first = mesh.vertices.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.vertices.push(vertex(normal + su * u + sv * v, normal));
        }
        mesh.indices
            .extend([first, first + 1, first + 2, first, first + 2, first + 3]);
    }
    mesh
}

// ---------------------------------------------------------------------------------------------
// Normals and framing
// ---------------------------------------------------------------------------------------------

/// Replaces every vertex normal with the area-weighted average of the faces around it.
///
/// Each triangle adds its un-normalised cross product (b − a) × (c − a), whose length is twice
/// its area, to each of its three vertices; the sums are then normalised. Large faces thus
/// count more than slivers next to them. A vertex whose sum is zero or not finite (unused, or
/// only in degenerate triangles) gets +Z rather than NaN. The sums are taken in f64 so that
/// large coordinates cannot overflow to infinity. Triangles with an index out of range are
/// skipped; [`Mesh::validate`] is the place that rejects them.
pub fn compute_normals(mesh: &mut Mesh) {
    let position = |vertex: &Vertex| Vec3::from_array(vertex.position).as_dvec3();
    let mut sums = vec![DVec3::ZERO; mesh.vertices.len()];
    for triangle in mesh.indices.chunks_exact(3) {
        let corners = [triangle[0], triangle[1], triangle[2]].map(|i| i as usize);
        let [Some(a), Some(b), Some(c)] = corners.map(|i| mesh.vertices.get(i)) else {
            continue;
        };
        let face = (position(b) - position(a)).cross(position(c) - position(a));
        for i in corners {
            sums[i] += face;
        }
    }
    for (vertex, sum) in mesh.vertices.iter_mut().zip(sums) {
        vertex.normal = sum.try_normalize().unwrap_or(DVec3::Z).as_vec3().to_array();
    }
}

/// Centres the mesh's bounding box on the origin and scales it uniformly so that its largest
/// half-extent is 1, so any model fits the default view. A mesh of zero extent (all vertices
/// at one point) is only moved; an empty mesh is left alone. Normals keep their directions,
/// which a uniform positive scale does not change.
pub fn fit_to_unit(mesh: &mut Mesh) {
    let position = |vertex: &Vertex| Vec3::from_array(vertex.position).as_dvec3();
    let Some(first) = mesh.vertices.first().map(position) else {
        return;
    };
    let (min, max) = mesh
        .vertices
        .iter()
        .map(position)
        .fold((first, first), |(min, max), p| (min.min(p), max.max(p)));
    let centre = 0.5 * (min + max);
    let half_extent = (0.5 * (max - min)).max_element();
    let scale = if half_extent > 0.0 && half_extent.is_finite() {
        1.0 / half_extent
    } else {
        1.0
    };
    for vertex in &mut mesh.vertices {
        vertex.position = ((position(vertex) - centre) * scale).as_vec3().to_array();
    }
}

pub mod obj;
pub use obj::load_obj;

#[cfg(test)]
pub(crate) mod tests {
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
        fit_to_unit(&mut mesh);
        let (min, max) = bounds(&mesh);
        assert!(
            min.abs_diff_eq(Vec3::new(-1.0, -0.25, -0.25), 1e-6),
            "{min}"
        );
        assert!(max.abs_diff_eq(Vec3::new(1.0, 0.25, 0.25), 1e-6), "{max}");
        assert!(position(&mesh, 2).abs_diff_eq(Vec3::new(-0.5, 0.0, -0.15), 1e-6));
        assert_eq!(normal_of(&mesh, 0), Vec3::new(7.0, -3.0, 0.5));

        let mut point = mesh_from(&[[3.0, 4.0, 5.0]; 3], &[0, 1, 2]);
        fit_to_unit(&mut point);
        assert!(point.vertices.iter().all(|v| v.position == [0.0; 3]));
        let mut empty = Mesh::default();
        fit_to_unit(&mut empty);
        assert_eq!(empty, Mesh::default());
    }
}
