//! Exercise 10: CTM and Model half moved to push constants (the task is in `README.md` beside
//! this file). Stage 1's program drawing the course's sphere with this folder's vertex shader,
//! compiled when it starts, and the course's `shaders/phong.frag`. The uniform buffer that
//! held CTM and Model is gone, and binding 2 of the descriptor set layout with it; the push
//! constants that replace them are not there yet. The rest is stage 1's, called from
//! `exercises/common/offscreen.rs`.
//!
//! `vkphong exercise check 10` builds and runs it with the validation layer and
//! synchronization validation on, and compares its image with the CPU oracle's.

#[path = "../common/offscreen.rs"]
mod offscreen;

use ash::vk;
use offscreen::{stage1, Gpu, Result, Target};
use vkphong::uniforms::{PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::Destroy;
use vkphong::vulkan::memory::Buffer;

/// The descriptor set layout (binding 0 PhongUniforms for both stages, binding 1
/// NormalTransform for the vertex stage) and the pipeline layout made of it.
fn create_layouts(device: &ash::Device) -> Result<(vk::DescriptorSetLayout, vk::PipelineLayout)> {
    let binding = |binding, stages| {
        vk::DescriptorSetLayoutBinding::default()
            .binding(binding)
            .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
            .descriptor_count(1)
            .stage_flags(stages)
    };
    let bindings = [
        binding(
            0,
            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
        ),
        binding(1, vk::ShaderStageFlags::VERTEX),
    ];
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
    // SAFETY: the create-info points at the local `bindings`, alive during the call.
    let set_layout = unsafe { device.create_descriptor_set_layout(&info, None)? };
    let set_layouts = [set_layout];
    // TODO (exercise 10): the push-constant range CTM and Model are pushed into.
    let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
    // SAFETY: `set_layout` was created just above from this device.
    let pipeline_layout = unsafe { device.create_pipeline_layout(&info, None)? };
    Ok((set_layout, pipeline_layout))
}

/// What the draw's commands need.
struct Draw<'a> {
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    set: vk::DescriptorSet,
    /// CTM and Model, 128 bytes.
    per_draw: PerDraw,
    vertices: &'a Buffer,
    indices: &'a Buffer,
    index_count: u32,
}

impl Draw<'_> {
    /// # Safety
    /// `cmd` is recording inside vkCmdBeginRendering, and every handle stays alive until
    /// the submission is done.
    unsafe fn record(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        let graphics = vk::PipelineBindPoint::GRAPHICS;
        // TODO (exercise 10): push these bytes before the draw.
        let _per_draw = bytemuck::bytes_of(&self.per_draw);
        // SAFETY: as the caller promises.
        unsafe {
            device.cmd_bind_pipeline(cmd, graphics, self.pipeline);
            device.cmd_bind_descriptor_sets(cmd, graphics, self.layout, 0, &[self.set], &[]);
            device.cmd_bind_vertex_buffers(cmd, 0, &[self.vertices.buffer], &[0]);
            device.cmd_bind_index_buffer(cmd, self.indices.buffer, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
        }
    }
}

fn main() -> std::process::ExitCode {
    offscreen::exit_code(run())
}

fn run() -> Result<()> {
    let args = offscreen::args()?;
    let scene = offscreen::sphere_scene()?;
    let mut gpu = Gpu::new(c"10-push-constant")?;
    let device = gpu.device.clone();
    let target = Target::new(&mut gpu)?;

    // ## Layouts, pipeline, buffers and descriptor set, as in stage 1 -----------------------
    let (set_layout, pipeline_layout) = create_layouts(&device)?;
    let vertex = offscreen::compile_glsl(&offscreen::beside(file!(), "transform.vert"))?;
    let fragment = ash::util::read_spv(&mut std::io::Cursor::new(vkphong::shaders::PHONG_FRAG))?;
    let shaders = (vertex.as_slice(), fragment.as_slice());
    let pipeline =
        offscreen::create_pipeline(&device, pipeline_layout, shaders, vk::CullModeFlags::BACK)?;
    let buffers = stage1::mesh_buffers(&device, &mut gpu.allocator, &scene)?;
    let uniforms = PhongUniforms::new(&scene);
    let (bytes, usage) = (
        bytemuck::bytes_of(&uniforms),
        vk::BufferUsageFlags::UNIFORM_BUFFER,
    );
    let phong = stage1::host_buffer(&device, &mut gpu.allocator, "PhongUniforms", bytes, usage)?;
    let (descriptor_pool, sets) =
        stage1::create_descriptor_sets(&device, set_layout, &[&phong], &buffers[2])?;
    let aspect = offscreen::WIDTH as f32 / offscreen::HEIGHT as f32;
    let draw = Draw {
        pipeline,
        layout: pipeline_layout,
        set: sets[0],
        per_draw: PerDraw::new(&scene, aspect),
        vertices: &buffers[0],
        indices: &buffers[1],
        index_count: scene.mesh.indices.len() as u32,
    };

    // ## Record, submit, wait, write the PNG -------------------------------------------------
    gpu.submit_and_wait(|device, cmd| {
        // SAFETY: called inside the pass `frame::record` begins; the handles outlive the wait.
        let draw_commands = |device: &ash::Device, cmd| unsafe { draw.record(device, cmd) };
        // SAFETY: cmd is recording, by this thread only; every handle outlives the wait.
        unsafe { offscreen::frame::record(device, cmd, &target, scene.background, draw_commands) };
        Ok(())
    })?;
    target.save_png(&args.out)?;

    // ## Clean up, in reverse order of creation ------------------------------------------------
    // SAFETY: `submit_and_wait` waited: the GPU is done with everything.
    unsafe {
        device.destroy_descriptor_pool(descriptor_pool, None);
        device.destroy_pipeline(pipeline, None);
        device.destroy_pipeline_layout(pipeline_layout, None);
        device.destroy_descriptor_set_layout(set_layout, None);
    }
    for buffer in buffers.into_iter().chain([phong]) {
        // SAFETY: the device is idle and buffer came from this gpu.
        unsafe { buffer.destroy(&mut gpu.objects()) };
    }
    target.destroy(&mut gpu);
    gpu.destroy();
    Ok(())
}
