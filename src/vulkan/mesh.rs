//! A mesh on the GPU: vertex and index buffers, filled through a staging buffer, in the
//! drawing order of `GpuOrder`, with its clusters kept on the CPU for culling.
//!
//! Owns: two `GpuOnly` buffers. Destroyed through [`Destroy`]. The staging buffer lives
//! only during [`GpuMesh::upload`].

use ash::vk;
use gpu_allocator::vulkan::Allocator;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::mesh::clusters::{visible_ranges, Cluster, GpuOrder, IndexRange};
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};
use crate::vulkan::memory::Buffer;
use crate::vulkan::one_time::OneTimeCommands;

/// Vertex and index buffers of one mesh.
pub struct GpuMesh {
    /// Interleaved [`crate::Vertex`] data.
    pub vertices: Buffer,
    /// 32-bit indices.
    pub indices: Buffer,
    /// Number of indices to draw.
    pub index_count: u32,
    /// The clusters of the index buffer, for [`GpuMesh::cull_clusters`].
    pub clusters: Vec<Cluster>,
    live: Live,
}

impl GpuMesh {
    /// Uploads `mesh` in drawing order (`GpuOrder`): copy into a host-visible staging
    /// buffer, then a GPU copy into device-local buffers. On a discrete GPU device-local
    /// memory is not host-visible, so this is the path real hardware needs (on lavapipe both
    /// are the same memory).
    pub fn upload(
        device: &ash::Device,
        allocator: &mut Allocator,
        commands: &OneTimeCommands,
        queue: vk::Queue,
        mesh: &Mesh,
    ) -> Result<Self> {
        let GpuOrder { mesh, clusters } = GpuOrder::new(mesh);
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&mesh.vertices);
        let index_bytes: &[u8] = bytemuck::cast_slice(&mesh.indices);
        let total = (vertex_bytes.len() + index_bytes.len()) as vk::DeviceSize;

        let mut staging = Buffer::new(
            device,
            allocator,
            "mesh staging",
            total,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        let result = staging
            .write(&[vertex_bytes, index_bytes].concat())
            .and_then(|()| {
                Self::copy_from_staging(
                    device,
                    allocator,
                    commands,
                    queue,
                    &staging,
                    vertex_bytes.len(),
                    index_bytes.len(),
                )
            });
        if matches!(result, Err(Error::GpuTimeout { .. })) {
            // The copy is still pending on a GPU that did not finish it: destroying the
            // staging buffer now could free memory it still reads. Leak it on purpose (the
            // teardown report counts it) rather than risk that.
            std::mem::forget(staging);
        } else {
            // SAFETY: the copy was waited for, or never submitted.
            unsafe { staging.destroy(&mut Gpu { device, allocator }) };
        }
        let (vertices, indices) = result?;
        Ok(Self {
            vertices,
            indices,
            index_count: mesh.indices.len() as u32,
            clusters,
            live: Live::new("GpuMesh"),
        })
    }

    /// The index ranges to draw `scene` with: `None` for the whole mesh, or, when the
    /// scene's [`crate::ClusterCull`] applies, the clusters that can face the camera, written
    /// into `ranges` (reused from frame to frame, so the steady state allocates nothing).
    ///
    /// The cone test runs in model space, with the eye carried there by M⁻¹: whether a
    /// triangle faces a point is unchanged by an affine map of positive determinant. A
    /// mirroring model matrix (negative determinant) turns front faces into back faces on
    /// screen; such a scene, rare, is drawn whole.
    pub fn cull_clusters<'r>(
        &self,
        scene: &Scene,
        ranges: &'r mut Vec<IndexRange>,
    ) -> Option<&'r [IndexRange]> {
        let triangles = self.index_count as usize / 3;
        let model = scene.model.matrix();
        if !scene.cluster_cull.applies(scene.cull, triangles) || model.determinant() <= 0.0 {
            return None;
        }
        let eye = model.inverse().transform_point3(scene.camera.eye);
        visible_ranges(&self.clusters, eye, ranges);
        Some(ranges)
    }

    fn copy_from_staging(
        device: &ash::Device,
        allocator: &mut Allocator,
        commands: &OneTimeCommands,
        queue: vk::Queue,
        staging: &Buffer,
        vertex_len: usize,
        index_len: usize,
    ) -> Result<(Buffer, Buffer)> {
        let vertices = Buffer::new(
            device,
            allocator,
            "vertices",
            vertex_len as vk::DeviceSize,
            vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let gpu = &mut Gpu { device, allocator };
        let (vertices, indices) = gpu::then(vertices, gpu, |gpu| {
            Buffer::new(
                gpu.device,
                gpu.allocator,
                "indices",
                index_len as vk::DeviceSize,
                vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuOnly,
            )
        })?;
        let copied = commands.begin(device).and_then(|cmd| {
            let vertex_region = vk::BufferCopy::default().size(vertex_len as u64);
            let index_region = vk::BufferCopy::default()
                .src_offset(vertex_len as u64)
                .size(index_len as u64);
            // A barrier's second scope reaches commands in later submissions too: every
            // future draw's vertex and index fetch sees the copied bytes.
            let barriers = [vk::MemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COPY)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::VERTEX_INPUT)
                .dst_access_mask(
                    vk::AccessFlags2::VERTEX_ATTRIBUTE_READ | vk::AccessFlags2::INDEX_READ,
                )];
            let dependency = vk::DependencyInfo::default().memory_barriers(&barriers);
            // SAFETY: cmd is recording; the buffers are alive and large enough.
            unsafe {
                device.cmd_copy_buffer(cmd, staging.buffer, vertices.buffer, &[vertex_region]);
                device.cmd_copy_buffer(cmd, staging.buffer, indices.buffer, &[index_region]);
                device.cmd_pipeline_barrier2(cmd, &dependency);
            }
            commands.submit_and_wait(device, queue)
        });
        match copied {
            Ok(()) => Ok((vertices, indices)),
            // Still pending: the GPU may yet write these; leaked on purpose, as the staging.
            Err(error @ Error::GpuTimeout { .. }) => {
                std::mem::forget((vertices, indices));
                Err(error)
            }
            Err(error) => {
                // SAFETY: the copy failed before it was submitted, or its wait failed in a way
                // (not a timeout) after which the GPU no longer runs it.
                unsafe { (vertices, indices).destroy(gpu) };
                Err(error)
            }
        }
    }
}

impl Destroy for GpuMesh {
    /// Destroys both buffers.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract for the mesh, so for its buffers.
        unsafe {
            self.vertices.destroy(gpu);
            self.indices.destroy(gpu);
        }
        self.live.destroyed();
    }
}
