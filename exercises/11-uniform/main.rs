//! Exercise 11: LightColor is not a uniform yet (the task is in `README.md` beside this
//! file). Stage 1's program drawing the course's sphere with this folder's two shaders,
//! compiled when it starts; the fragment shader's uniform block `Lighting` is mirrored by the
//! Rust struct [`Lighting`]. The rest is stage 1's, called from `exercises/common/offscreen.rs`.
//!
//! `vkphong exercise check 11` builds and runs it with the validation layer and
//! synchronization validation on, and compares its image with the CPU oracle's.

#[path = "../common/offscreen.rs"]
mod offscreen;

use ash::vk;
use bytemuck::{Pod, Zeroable};
use offscreen::{stage1, Gpu, Result, Target};
use vkphong::uniforms::PerDraw;
use vkphong::vulkan::gpu::Destroy;
use vkphong::Scene;

/// The fragment shader's `Lighting` block (std140), byte for byte: each vec3 is three floats
/// at a multiple of 16 bytes, and the 4 bytes after it are padding unless a float fills them.
/// `Pod` refuses to compile a struct with padding the compiler inserted, so each is spelled.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Lighting {
    light_position: [f32; 3],
    _pad0: f32,
    ambient_light_color: [f32; 3],
    _pad1: f32,
    eye_position: [f32; 3],
    _pad2: f32,
    ambient_color: [f32; 3],
    _pad3: f32,
    diffuse_color: [f32; 3],
    _pad4: f32,
    specular_color: [f32; 3],
    shininess: f32,
}

impl Lighting {
    fn new(scene: &Scene) -> Lighting {
        Lighting {
            light_position: scene.light.position.to_array(),
            ambient_light_color: scene.light.ambient.to_array(),
            eye_position: scene.camera.eye.to_array(),
            ambient_color: scene.material.ambient.to_array(),
            diffuse_color: scene.material.diffuse.to_array(),
            specular_color: scene.material.specular.to_array(),
            shininess: scene.material.shininess,
            ..Zeroable::zeroed()
        }
    }
}

fn main() -> std::process::ExitCode {
    offscreen::exit_code(run())
}

fn run() -> Result<()> {
    let args = offscreen::args()?;
    let mut scene = offscreen::sphere_scene()?;
    // An orange light: a white one would hide a missing LightColor.
    scene.light.color = glam::Vec3::new(1.0, 0.7, 0.4);
    let mut gpu = Gpu::new(c"11-uniform")?;
    let device = gpu.device.clone();
    let target = Target::new(&mut gpu)?;

    // ## Layouts, pipeline, buffers and descriptor set, as in stage 1 -----------------------
    let (set_layout, pipeline_layout) = stage1::create_layouts(&device)?;
    let vertex = offscreen::compile_glsl(&offscreen::beside(file!(), "transform.vert"))?;
    let fragment = offscreen::compile_glsl(&offscreen::beside(file!(), "phong.frag"))?;
    let shaders = (vertex.as_slice(), fragment.as_slice());
    let pipeline =
        offscreen::create_pipeline(&device, pipeline_layout, shaders, vk::CullModeFlags::BACK)?;
    let buffers = stage1::mesh_buffers(&device, &mut gpu.allocator, &scene)?;
    let uniforms = Lighting::new(&scene);
    let (bytes, usage) = (
        bytemuck::bytes_of(&uniforms),
        vk::BufferUsageFlags::UNIFORM_BUFFER,
    );
    let phong = stage1::host_buffer(&device, &mut gpu.allocator, "Lighting", bytes, usage)?;
    // The checker's switch: the bytes uploaded, to compare with the shader's offsets.
    if let Some(path) = &args.uniforms {
        std::fs::write(path, bytes)?;
    }
    let (descriptor_pool, sets) =
        stage1::create_descriptor_sets(&device, set_layout, &[&phong], &buffers[2])?;
    let aspect = offscreen::WIDTH as f32 / offscreen::HEIGHT as f32;
    let draw = stage1::Draw {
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
