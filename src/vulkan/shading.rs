//! Everything the Phong draw binds: pipeline layout, pipelines, uniform buffers, descriptors.
//!
//! Owns: a [`PhongLayout`], the current [`ShaderProgram`], the [`Pipeline`]s made from it so
//! far (one per [`PipelineKey`], created on first use), a `VkDescriptorPool` and, per frame in flight, two uniform [`Buffer`]s and the
//! `VkDescriptorSet` that points at them. Destroyed through [`Destroy`]: pipelines, then the
//! layout, then the pool (which frees its sets), then the buffers.

use std::collections::HashMap;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::error::{Result, VkContext};
use std::mem::size_of;

use crate::scene::Scene;
use crate::shaders::ShaderProgram;
use crate::uniforms::{NormalTransform, PhongUniforms};
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};
use crate::vulkan::memory::Buffer;
use crate::vulkan::pipeline::{PhongLayout, Pipeline, PipelineKey};

/// The uniform buffers of one frame in flight and the descriptor set that points at them.
/// Both buffers are host-visible (`CpuToGpu`), persistently mapped: written with a memcpy.
pub struct FrameUniforms {
    /// [`PhongUniforms`], binding 0.
    pub phong: Buffer,
    /// [`NormalTransform`], binding 1.
    pub normal_transform: Buffer,
    /// Set 0.
    pub descriptor_set: vk::DescriptorSet,
    live: Live,
}

impl Destroy for FrameUniforms {
    /// Destroys both buffers (the set goes with the pool it came from).
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract for the buffers.
        unsafe {
            self.phong.destroy(gpu);
            self.normal_transform.destroy(gpu);
        }
        self.live.destroyed();
    }
}

/// Layout, pipelines and uniform buffers for the Phong draw.
pub struct ShadingResources {
    /// The pipeline layout shared by every pipeline.
    pub layout: PhongLayout,
    program: ShaderProgram,
    pipelines: HashMap<PipelineKey, Pipeline>,
    pipeline_cache: vk::PipelineCache,
    /// Pipelines created so far (the first of each key, and again after a reload).
    pipelines_created: u64,
    descriptor_pool: vk::DescriptorPool,
    /// One per frame in flight (one offscreen).
    pub frames: Vec<FrameUniforms>,
    live: Live,
}

impl ShadingResources {
    /// Creates the layout, a descriptor pool, and `frame_count` uniform buffers with sets.
    pub fn new(gpu: &mut Gpu<'_>, frame_count: usize) -> Result<Self> {
        let layout = PhongLayout::new(gpu)?;
        let shading = Self {
            layout,
            program: ShaderProgram::embedded(),
            pipelines: HashMap::new(),
            pipeline_cache: vk::PipelineCache::null(),
            pipelines_created: 0,
            descriptor_pool: vk::DescriptorPool::null(),
            frames: Vec::with_capacity(frame_count),
            live: Live::new("ShadingResources"),
        };
        gpu::build(shading, gpu, |shading, gpu| {
            shading.create_rest(gpu, frame_count)
        })
    }

    fn create_rest(&mut self, gpu: &mut Gpu<'_>, frame_count: usize) -> Result<()> {
        let device = gpu.device;
        let pool_sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::UNIFORM_BUFFER)
            .descriptor_count(2 * frame_count as u32)];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(frame_count as u32)
            .pool_sizes(&pool_sizes);
        // SAFETY: `device` is a live VkDevice; `info` points at `pool_sizes`, a local that
        // outlives the call.
        self.descriptor_pool =
            unsafe { device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        for _ in 0..frame_count {
            self.add_frame(gpu)?;
        }
        Ok(())
    }

    fn add_frame(&mut self, gpu: &mut Gpu<'_>) -> Result<()> {
        let device = gpu.device;
        // The set first: it needs no clean-up of its own (destroying the pool frees it).
        let set_layouts = [self.layout.descriptor_set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.descriptor_pool)
            .set_layouts(&set_layouts);
        // SAFETY: the pool was sized for one set per frame and is used by no other thread.
        let sets =
            unsafe { device.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?;
        let descriptor_set = sets.first().copied().ok_or_else(|| {
            crate::Error::from_vk("vkAllocateDescriptorSets", vk::Result::ERROR_UNKNOWN)
        })?;
        let uniform_buffer = |gpu: &mut Gpu<'_>, name, size: usize| {
            Buffer::new(
                gpu.device,
                gpu.allocator,
                name,
                size as vk::DeviceSize,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                MemoryLocation::CpuToGpu,
            )
        };
        let phong = uniform_buffer(gpu, "PhongUniforms", size_of::<PhongUniforms>())?;
        let (phong, normal_transform) = gpu::then(phong, gpu, |gpu| {
            uniform_buffer(gpu, "NormalTransform", size_of::<NormalTransform>())
        })?;
        let phong_info = [vk::DescriptorBufferInfo::default()
            .buffer(phong.buffer)
            .range(vk::WHOLE_SIZE)];
        let normal_info = [vk::DescriptorBufferInfo::default()
            .buffer(normal_transform.buffer)
            .range(vk::WHOLE_SIZE)];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(descriptor_set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&phong_info),
            vk::WriteDescriptorSet::default()
                .dst_set(descriptor_set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&normal_info),
        ];
        // SAFETY: the set is not in use by any pending command buffer (it is brand new).
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        self.frames.push(FrameUniforms {
            phong,
            normal_transform,
            descriptor_set,
            live: Live::new("FrameUniforms"),
        });
        Ok(())
    }

    /// Creates later pipelines through `cache` (owned by the caller, who keeps it alive
    /// while this object creates pipelines).
    pub fn set_pipeline_cache(&mut self, cache: vk::PipelineCache) {
        self.pipeline_cache = cache;
    }

    /// The pipeline for `key`, created the first time it is asked for.
    pub fn pipeline(&mut self, device: &ash::Device, key: PipelineKey) -> Result<vk::Pipeline> {
        if let Some(pipeline) = self.pipelines.get(&key) {
            return Ok(pipeline.pipeline);
        }
        let pipeline = Pipeline::new(
            device,
            &self.layout,
            key,
            &self.program,
            self.pipeline_cache,
        )?;
        let handle = pipeline.pipeline;
        self.pipelines.insert(key, pipeline);
        self.pipelines_created += 1;
        Ok(handle)
    }

    /// How many pipelines were created so far: the driver's compiler ran that often.
    pub fn pipelines_created(&self) -> u64 {
        self.pipelines_created
    }

    /// The program every pipeline is built from.
    pub fn program(&self) -> &ShaderProgram {
        &self.program
    }

    /// Replaces the shader program (live reload): builds the pipeline for `key` from it,
    /// and returns every old pipeline, for the caller to destroy once no pending command
    /// buffer uses it ([`crate::engine::Engine::retire`]).
    ///
    /// The new pipeline is built first. If that fails, the error is returned and nothing
    /// changes: the old program and its pipelines stay, so drawing goes on with the last good
    /// ones. On success the others are rebuilt from the new program on first use.
    pub fn set_program(
        &mut self,
        device: &ash::Device,
        program: ShaderProgram,
        key: PipelineKey,
    ) -> Result<Vec<Pipeline>> {
        let layout = &self.layout;
        let pipeline = Pipeline::new(device, layout, key, &program, self.pipeline_cache)?;
        let old = self.pipelines.drain().map(|(_, old)| old).collect();
        self.pipelines.insert(key, pipeline);
        self.program = program;
        Ok(old)
    }

    /// Writes the uniforms of frame `frame` for `scene`. Its previous use must have finished.
    pub fn write_uniforms(&mut self, frame: usize, scene: &Scene) -> Result<()> {
        let frame = &mut self.frames[frame];
        frame
            .phong
            .write(bytemuck::bytes_of(&PhongUniforms::new(scene)))?;
        frame
            .normal_transform
            .write(bytemuck::bytes_of(&NormalTransform::new(scene)))
    }
}

impl Destroy for ShadingResources {
    /// Destroys pipelines, layout, descriptor pool and uniform buffers (a half-built one's
    /// null pool and missing frames are skipped).
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        for (_, pipeline) in self.pipelines {
            // SAFETY: the caller keeps `Destroy`'s contract: no pending command buffer uses it.
            unsafe { pipeline.destroy(gpu) };
        }
        // SAFETY: as for the pipelines, which are all destroyed now.
        unsafe { self.layout.destroy(gpu) };
        // SAFETY: no pending command buffer uses the sets; destroying the pool frees them (a
        // null pool is ignored).
        unsafe {
            gpu.device
                .destroy_descriptor_pool(self.descriptor_pool, None)
        };
        for frame in self.frames {
            // SAFETY: as for the pipelines.
            unsafe { frame.destroy(gpu) };
        }
        self.live.destroyed();
    }
}
