//! The order a mesh is drawn in, and the clusters the renderer culls on the CPU.
//!
//! Plain data, no Vulkan. [`GpuOrder::new`] is what the renderer uploads instead of the mesh
//! as loaded: the same triangles (each with its corners in the same cyclic order, so its
//! winding and thus its front face do not change) and the same vertices, reordered with
//! [meshoptimizer](https://github.com/zeux/meshoptimizer) in three steps:
//!
//! 1. **Vertex cache** (`optimize_vertex_cache`): triangles reordered so that a vertex, once
//!    shaded, is reused by the next triangles while it is still in the post-transform cache.
//!    A UV sphere built row by row reuses each vertex one whole row later, long after any
//!    cache forgot it, so every vertex is shaded about twice; [`acmr`] measures it.
//! 2. **Clusters** (`build_meshlets_scan`): runs of consecutive triangles of that order, cut
//!    wherever a run would exceed [`CLUSTER_TRIANGLES`] triangles or [`CLUSTER_VERTICES`]
//!    vertices, so each cluster is a contiguous range of the index buffer; and for each a
//!    *normal cone* (`compute_cluster_bounds`): an apex and an axis such that, seen from any
//!    point inside the cone's mirror image, every triangle of the cluster faces away. The scan
//!    builder keeps step 1's order, which already keeps neighbours together; meshoptimizer's
//!    spatial builder (`build_meshlets`) culls about as well but reorders the triangles, which
//!    cuts what is visible into many more ranges, gives back much of step 1's vertex reuse,
//!    and takes many times longer on large meshes
//!    (docs/performance.md#numbers-behind-code-comments).
//! 3. **Vertex fetch** (`optimize_vertex_fetch`): vertices renumbered in the order the index
//!    buffer first uses them, so vertex reads walk memory forwards.
//!
//! Each frame, [`visible_ranges`] tests every cluster's cone against the eye and returns the
//! index ranges of the clusters that can face it: the renderer draws only those. The
//! pipeline's back-face culling would discard the other triangles anyway, but only after
//! their vertices were shaded and the triangles set up, and on lavapipe that happens on one
//! thread: geometry that is never submitted is the cheapest.

use glam::Vec3;
use meshopt::VertexDataAdapter;

use crate::mesh::{Mesh, Vertex};

/// Most vertices in one cluster (meshoptimizer's limit is 256).
pub const CLUSTER_VERTICES: usize = 64;

/// Most triangles in one cluster (a multiple of 4, at most 512).
pub const CLUSTER_TRIANGLES: usize = 124;

/// How far inside its cone the eye must be before a cluster is culled, as a cosine.
/// meshoptimizer's cone bounds the cluster's normals only approximately, and float rounding
/// adds to that, in this test and in the rasteriser's winding test: the margin keeps them
/// from culling a triangle that is almost edge-on and that the pipeline would still draw
/// (`the_eye_a_property_run_reported_culls_no_front_face` is such a triangle, at a cosine
/// of 0.004).
const CONE_MARGIN: f32 = 1e-2;

/// A run of triangles, contiguous in the index buffer, and the cone that holds the
/// directions from which all of them are back faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cluster {
    /// First index (a multiple of 3).
    pub first_index: u32,
    /// Number of indices (a multiple of 3).
    pub index_count: u32,
    /// Apex of the normal cone (model space).
    pub cone_apex: Vec3,
    /// Axis of the normal cone (unit length, model space).
    pub cone_axis: Vec3,
    /// meshoptimizer's cutoff: the cluster faces away from an eye when
    /// `dot(normalize(apex − eye), axis) ≥ cutoff`. 1 (or more) when the normals spread too
    /// wide for any cone: such a cluster is never culled.
    pub cone_cutoff: f32,
}

/// A range of indices to draw: `first .. first + count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IndexRange {
    /// First index.
    pub first: u32,
    /// Number of indices.
    pub count: u32,
}

/// A mesh in drawing order, with its clusters.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuOrder {
    /// The reordered mesh: the same vertices and triangles as the input.
    pub mesh: Mesh,
    /// Clusters covering every triangle of `mesh` in index order, without gaps.
    pub clusters: Vec<Cluster>,
}

impl GpuOrder {
    /// Reorders `mesh` for the vertex cache and vertex fetch and splits it into clusters.
    /// `mesh` must be valid ([`Mesh::validate`]).
    pub fn new(mesh: &Mesh) -> Self {
        let vertex_count = mesh.vertices.len();
        let cached = meshopt::optimize_vertex_cache(&mesh.indices, vertex_count);
        let meshlets = meshopt::build_meshlets_scan(
            &cached,
            vertex_count,
            CLUSTER_VERTICES,
            CLUSTER_TRIANGLES,
        );
        let mut indices = Vec::with_capacity(mesh.indices.len());
        let mut ranges = Vec::with_capacity(meshlets.len());
        for meshlet in meshlets.iter() {
            let first = indices.len() as u32;
            indices.extend(
                meshlet
                    .triangles
                    .iter()
                    .map(|&local| meshlet.vertices[usize::from(local)]),
            );
            ranges.push((first, indices.len() as u32 - first));
        }
        let vertices = meshopt::optimize_vertex_fetch(&mut indices, &mesh.vertices);
        let positions = position_adapter(&vertices);
        let clusters = ranges
            .into_iter()
            .map(|(first, count)| {
                let range = first as usize..(first + count) as usize;
                let bounds = meshopt::compute_cluster_bounds(&indices[range], &positions);
                Cluster {
                    first_index: first,
                    index_count: count,
                    cone_apex: Vec3::from_array(bounds.cone_apex),
                    cone_axis: Vec3::from_array(bounds.cone_axis),
                    cone_cutoff: bounds.cone_cutoff,
                }
            })
            .collect();
        Self {
            mesh: Mesh { vertices, indices },
            clusters,
        }
    }
}

/// meshoptimizer's view of the positions inside [`Vertex`].
fn position_adapter(vertices: &[Vertex]) -> VertexDataAdapter<'_> {
    VertexDataAdapter::new(
        bytemuck::cast_slice(vertices),
        std::mem::size_of::<Vertex>(),
        std::mem::offset_of!(Vertex, position),
    )
    .expect("a Vertex slice is a whole number of vertices with the position inside each")
}

/// Whether some triangle of `cluster` can face a camera at `eye` (model space): false only
/// when the eye lies inside the cone from which every triangle is a back face.
pub fn can_face(cluster: &Cluster, eye: Vec3) -> bool {
    let to_apex = (cluster.cone_apex - eye).normalize_or_zero();
    // A zero vector (the eye at the apex) gives 0, never ≥ a positive cutoff: drawn.
    to_apex.dot(cluster.cone_axis) < cluster.cone_cutoff + CONE_MARGIN
}

/// Writes into `ranges` the index ranges of the clusters that can face a camera at `eye`
/// (model space), merging neighbours, in index order (so the triangles are drawn in the
/// same order as without culling, and depth ties resolve the same way).
pub fn visible_ranges(clusters: &[Cluster], eye: Vec3, ranges: &mut Vec<IndexRange>) {
    ranges.clear();
    for cluster in clusters.iter().filter(|c| can_face(c, eye)) {
        match ranges.last_mut() {
            Some(last) if last.first + last.count == cluster.first_index => {
                last.count += cluster.index_count;
            }
            _ => ranges.push(IndexRange {
                first: cluster.first_index,
                count: cluster.index_count,
            }),
        }
    }
}

/// Average cache miss ratio: vertices shaded per triangle with a 16-entry FIFO
/// post-transform cache (0.5 is the ideal for a large closed mesh, 3 is no reuse at all).
pub fn acmr(mesh: &Mesh) -> f32 {
    meshopt::analyze_vertex_cache(&mesh.indices, mesh.vertices.len(), 16, 0, 0).acmr
}

#[cfg(test)]
mod tests;
