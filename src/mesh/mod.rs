//! Triangle meshes: the vertex format, built-in shapes, and OBJ loading.
//!
//! Plain data, no Vulkan: a [`Mesh`] is what the renderer copies into its vertex and index
//! buffers and what the CPU oracle rasterises. Every shape here winds its front faces
//! counter-clockwise seen from outside (or from the default camera at (0, 0, 3)), matching
//! the renderer's front-face convention.
//!
//! - Built-in shapes: [`triangle`], [`triangles`], [`uv_sphere`], [`cube`].
//! - Files: [`load_obj`] (Wavefront OBJ through `tobj`, with a line-numbered pre-scan).
//! - Drawing order: `clusters` (meshoptimizer's vertex-cache and vertex-fetch order, and
//!   the clusters the renderer culls on the CPU).
//! - Helpers: [`compute_normals`] (area-weighted vertex normals), [`drop_zero_area_triangles`],
//!   [`fit_to_unit`].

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
        if self.indices.is_empty() || !self.indices.len().is_multiple_of(3) {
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
        // The shaders scale normals by inversesqrt(dot(N, N)) after the normal matrix: a
        // normal of zero length gives a NaN, and one of 1e-20 underflows to one. Lengths
        // within 1e-6 … 1e6 stay normalisable under any scale Scene::validate accepts.
        if let Some(bad) = self.vertices.iter().position(|v| {
            let length = Vec3::from_array(v.normal).length();
            !(1e-6..=1e6).contains(&length)
        }) {
            return Err(Error::InvalidInput(format!(
                "mesh vertex {bad} has a normal of length {} (it must be within 1e-6 … 1e6): \
                 {:?}; compute_normals gives every vertex a unit one",
                Vec3::from_array(self.vertices[bad].normal).length(),
                self.vertices[bad].normal
            )));
        }
        Ok(())
    }

    /// The smallest and largest coordinates of the vertices, per axis (infinite and inverted
    /// for an empty mesh).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.vertices
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(min, max), v| {
                let p = Vec3::from_array(v.position);
                (min.min(p), max.max(p))
            })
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

/// Removes every triangle of zero area, where (b − a) × (c − a) of its corners is exactly
/// zero in f64 (coincident or collinear corners, or a repeated index), and returns how many
/// were removed. Such a triangle covers no pixel and has no face normal, so it only adds
/// work, and in flat shading it would have no direction to shade with. Vertices are kept,
/// even those no triangle uses any more. Triangles with an index out of range are kept for
/// [`Mesh::validate`] to reject.
pub fn drop_zero_area_triangles(mesh: &mut Mesh) -> usize {
    let position = |i: u32| {
        mesh.vertices
            .get(i as usize)
            .map(|v| Vec3::from_array(v.position).as_dvec3())
    };
    let before = mesh.triangle_count();
    let kept: Vec<u32> = mesh
        .indices
        .chunks_exact(3)
        .filter(|t| match [t[0], t[1], t[2]].map(position) {
            [Some(a), Some(b), Some(c)] => (b - a).cross(c - a) != DVec3::ZERO,
            _ => true,
        })
        .flatten()
        .copied()
        .collect();
    mesh.indices = kept;
    before - mesh.triangle_count()
}

/// Centres the mesh's bounding box on the origin and scales it uniformly so that its largest
/// half-extent is 1, so any model fits the default view. Normals keep their directions,
/// which a uniform positive scale does not change.
///
/// Errors with [`Error::InvalidInput`] (and leaves the mesh as it was) when the mesh is
/// empty or has zero extent (all vertices at one point): no scale makes a point fill the
/// view.
pub fn fit_to_unit(mesh: &mut Mesh) -> Result<()> {
    let position = |vertex: &Vertex| Vec3::from_array(vertex.position).as_dvec3();
    let Some(first) = mesh.vertices.first().map(position) else {
        return Err(Error::InvalidInput(
            "cannot fit an empty mesh to the view".to_string(),
        ));
    };
    let (min, max) = mesh
        .vertices
        .iter()
        .map(position)
        .fold((first, first), |(min, max), p| (min.min(p), max.max(p)));
    let centre = 0.5 * (min + max);
    let half_extent = (0.5 * (max - min)).max_element();
    // f32 inputs cannot make an f64 extent infinite; the check keeps NaN out all the same.
    if !(half_extent > 0.0 && half_extent.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "cannot fit the mesh to the view: all {} vertices are at one point {}, so it \
             has zero extent",
            mesh.vertices.len(),
            first.as_vec3()
        )));
    }
    let scale = 1.0 / half_extent;
    for vertex in &mut mesh.vertices {
        vertex.position = ((position(vertex) - centre) * scale).as_vec3().to_array();
    }
    Ok(())
}

pub(crate) mod clusters;
pub(crate) mod obj;
pub use obj::{load_obj, load_obj_report, LoadReport};

#[cfg(test)]
pub(crate) mod tests;
