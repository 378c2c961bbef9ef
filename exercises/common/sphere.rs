//! Stage 1's draw of the course's sphere, set up and torn down: what exercises 12 (the
//! barrier) and 13 (the depth test) draw and are not about. Their task is in the frame's commands
//! (and, for 13, in the pipeline's depth state, given here as a `PipelineShape`), which each
//! records itself.

use ash::vk;
use vkphong::uniforms::{PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::Destroy;
use vkphong::vulkan::memory::Buffer;

use super::{stage1, Gpu, Result};

/// The objects behind one `stage1::Draw` of a scene's mesh.
pub struct SphereDraw {
    set_layout: vk::DescriptorSetLayout,
    pipeline_layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
    /// Vertices, indices and the normal matrix (`stage1::mesh_buffers`), then `PhongUniforms`.
    buffers: Vec<Buffer>,
    descriptor_pool: vk::DescriptorPool,
    set: vk::DescriptorSet,
    per_draw: PerDraw,
    index_count: u32,
}

impl SphereDraw {
    /// As in stage 1: the layouts, the pipeline `shape` describes, the mesh's buffers, the
    /// uniform buffer and the descriptor set that points the shaders at them.
    pub fn new(
        gpu: &mut Gpu,
        scene: &vkphong::Scene,
        shape: &stage1::PipelineShape,
    ) -> Result<SphereDraw> {
        let device = gpu.device.clone();
        let (set_layout, pipeline_layout) = stage1::create_layouts(&device)?;
        let pipeline = stage1::create_pipeline(&device, pipeline_layout, shape)?;
        let mut buffers = Vec::from(stage1::mesh_buffers(&device, &mut gpu.allocator, scene)?);
        let uniforms = PhongUniforms::new(scene);
        let (bytes, usage) = (
            bytemuck::bytes_of(&uniforms),
            vk::BufferUsageFlags::UNIFORM_BUFFER,
        );
        let phong =
            stage1::host_buffer(&device, &mut gpu.allocator, "PhongUniforms", bytes, usage)?;
        let (descriptor_pool, sets) =
            stage1::create_descriptor_sets(&device, set_layout, &[&phong], &buffers[2])?;
        buffers.push(phong);
        let aspect = super::WIDTH as f32 / super::HEIGHT as f32;
        Ok(SphereDraw {
            set_layout,
            pipeline_layout,
            pipeline,
            buffers,
            descriptor_pool,
            set: sets[0],
            per_draw: PerDraw::new(scene, aspect),
            index_count: scene.mesh.indices.len() as u32,
        })
    }

    /// The draw's commands, for `stage1::Draw::record` inside the rendering pass.
    pub fn draw(&self) -> stage1::Draw<'_> {
        stage1::Draw {
            pipeline: self.pipeline,
            layout: self.pipeline_layout,
            set: self.set,
            per_draw: self.per_draw,
            vertices: &self.buffers[0],
            indices: &self.buffers[1],
            index_count: self.index_count,
        }
    }

    /// Destroys everything, in reverse order of creation. The GPU must be done with it.
    pub fn destroy(self, gpu: &mut Gpu) {
        let device = gpu.device.clone();
        // SAFETY: the caller waited for the GPU; these objects came from this device.
        unsafe {
            device.destroy_descriptor_pool(self.descriptor_pool, None);
            device.destroy_pipeline(self.pipeline, None);
            device.destroy_pipeline_layout(self.pipeline_layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        for buffer in self.buffers {
            // SAFETY: as above; each buffer came from this gpu's allocator.
            unsafe { buffer.destroy(&mut gpu.objects()) };
        }
    }
}
