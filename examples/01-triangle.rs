//! Stage 1 of the course (the reading order is `docs/learn.md`): the smallest complete
//! vkphong program, one Phong-lit triangle drawn offscreen and written to a PNG.
//! `cargo run --release --example 01-triangle [-- OUT.png]` (default `triangle.png`).
//!
//! Read it top to bottom: every Vulkan object is created here, in order, and destroyed at the
//! end in reverse order. The crate is used only where this file would otherwise repeat
//! boilerplate, and this is all it hides:
//!
//! - `vkphong::vulkan::memory::{Buffer, Image}`: create a `VkBuffer` or `VkImage`, get memory
//!   for it from gpu-allocator, bind it (and, for the image, make a `VkImageView`). The vertex
//!   buffer is made by hand once — memory requirements, a memory type, `vkAllocateMemory`,
//!   `vkBindBufferMemory` — to show what those hide.
//! - `vkphong::uniforms`: the byte layouts (std140, std430) of the shader blocks.
//! - `vkphong::Scene` and `vkphong::mesh::triangle()`: camera, light, material and the three
//!   vertices, and the CTM and normal matrix computed from them.
//! - `vkphong::shaders`: the SPIR-V that `build.rs` compiled from the two course shaders,
//!   `shaders/vertextransform.vert` and `shaders/phong.frag`.
//!
//! The validation layer is switched on when it is installed, with synchronization
//! validation; without a debug messenger it prints what it finds to standard output. Errors go
//! up with `?`, and the clean-up at the end runs only when everything worked: fine for an
//! example (the process ends anyway), not for a library — `src/` cleans up on every path.

use std::error::Error;
use std::ffi::c_char;

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use gpu_allocator::MemoryLocation;
use vkphong::uniforms::{NormalTransform, PerDraw, PhongUniforms};
use vkphong::vulkan::gpu::{Destroy, Gpu};
use vkphong::vulkan::memory::{Buffer, Image};
use vkphong::{mesh, shaders, Scene};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 240;
/// 8 bits per channel, stored as round(255 · x) with no sRGB conversion.
const FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
/// How long to wait for the GPU. A wait that runs out returns `VK_TIMEOUT`, a success code
/// of the API; ash returns it as an `Err`, so a hung driver ends the program instead of
/// hanging it.
const GPU_TIMEOUT_NS: u64 = 60_000_000_000;

fn main() -> Result<(), Box<dyn Error>> {
    // The output path: the first argument, else `triangle.png`.
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "triangle.png".into());
    // The default scene: the triangle facing the camera, the light at (0.5, 1, 2) so that its
    // highlight falls inside the triangle.
    let mut scene = Scene::new(mesh::triangle());
    scene.light.position = glam::Vec3::new(0.5, 1.0, 2.0);

    // ## Instance: the connection to the Vulkan loader ----------------------------------------
    // https://registry.khronos.org/vulkan/specs/latest/man/html/vkCreateInstance.html
    // SAFETY: loading libvulkan.so.1 runs no code of ours.
    let entry = unsafe { ash::Entry::load()? };
    let validation = c"VK_LAYER_KHRONOS_validation";
    let instance = {
        // SAFETY: a query of the loader; no handles are involved.
        let available = unsafe { entry.enumerate_instance_layer_properties()? };
        let has_validation = available
            .iter()
            .any(|layer| layer.layer_name_as_c_str() == Ok(validation));
        let layers: Vec<*const c_char> = if has_validation {
            vec![validation.as_ptr()]
        } else {
            Vec::new()
        };
        let on = "on (standard + synchronization)";
        println!(
            "validation layer: {}",
            if has_validation { on } else { "not installed" }
        );
        // Synchronization validation is off by default (it is slow): it tracks every read and
        // write of every resource and reports the hazards a missing barrier leaves.
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let app = vk::ApplicationInfo::default()
            .application_name(c"01-triangle")
            // Vulkan 1.3: dynamic rendering and synchronization2 are core.
            .api_version(vk::API_VERSION_1_3);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers);
        if has_validation {
            info = info.push_next(&mut features);
        }
        // SAFETY: the create-info and the strings it points at are locals alive during the
        // call; the layer name was just found among the installed ones.
        unsafe { entry.create_instance(&info, None)? }
    };

    // ## Physical device: the first one with a graphics queue and Vulkan 1.3 ------------------
    let (physical_device, queue_family) = {
        // SAFETY: the instance was created above and is not destroyed until the end.
        let devices = unsafe { instance.enumerate_physical_devices()? };
        let mut chosen = None;
        for device in devices {
            // SAFETY: `device` came from this instance.
            let (properties, families) = unsafe {
                (
                    instance.get_physical_device_properties(device),
                    instance.get_physical_device_queue_family_properties(device),
                )
            };
            let graphics = families
                .iter()
                .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS));
            if let (Some(family), true) = (graphics, properties.api_version >= vk::API_VERSION_1_3)
            {
                let name = properties.device_name_as_c_str().unwrap_or(c"?");
                println!("device: {}", name.to_string_lossy());
                chosen = Some((device, family as u32));
                break;
            }
        }
        chosen.ok_or("no Vulkan 1.3 device with a graphics queue")?
    };

    // ## Device and queue -----------------------------------------------------------------
    // https://registry.khronos.org/vulkan/specs/latest/man/html/vkCreateDevice.html
    let (device, queue) = {
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        // Dynamic rendering: draw into image views without VkRenderPass and VkFramebuffer.
        // synchronization2: vkCmdPipelineBarrier2, with stage and access in one struct.
        let mut features13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true);
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queues)
            .push_next(&mut features13);
        // SAFETY: the physical device came from this instance; it reported Vulkan 1.3, whose
        // core features are the ones enabled; the create-info points at locals.
        let device = unsafe { instance.create_device(physical_device, &info, None)? };
        // SAFETY: queue 0 of family `queue_family` was requested in the create-info.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        (device, queue)
    };

    // ## Memory allocator: gpu-allocator sub-allocates a few large VkDeviceMemory blocks ------
    let mut allocator = Allocator::new(&AllocatorCreateDesc {
        instance: instance.clone(),
        device: device.clone(),
        physical_device,
        debug_settings: Default::default(),
        buffer_device_address: false,
        allocation_sizes: Default::default(),
    })?;

    // ## The colour image we draw into, and the buffer we copy it to -------------------------
    let extent = vk::Extent2D {
        width: WIDTH,
        height: HEIGHT,
    };
    let color = Image::new(
        &device,
        &mut allocator,
        "colour",
        extent,
        FORMAT,
        // Drawn into as an attachment, then the source of a copy.
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
        vk::ImageAspectFlags::COLOR,
    )?;
    let readback = Buffer::new(
        &device,
        &mut allocator,
        "readback",
        u64::from(WIDTH * HEIGHT * 4),
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )?;

    // ## Vertex, index and uniform buffers, filled through their mapped pointers ---------------
    // (A real GPU reads vertices faster from device-local memory filled by a staging copy, as
    // src/vulkan/mesh.rs does; host-visible memory keeps this file short.)
    let mut host_buffer = |name, bytes: &[u8], usage| -> Result<Buffer, Box<dyn Error>> {
        let mut buffer = Buffer::new(
            &device,
            &mut allocator,
            name,
            bytes.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        buffer.write(bytes)?;
        Ok(buffer)
    };
    let indices = host_buffer(
        "indices",
        bytemuck::cast_slice(&scene.mesh.indices),
        vk::BufferUsageFlags::INDEX_BUFFER,
    )?;
    let phong_uniforms = host_buffer(
        "PhongUniforms",
        bytemuck::bytes_of(&PhongUniforms::new(&scene)),
        vk::BufferUsageFlags::UNIFORM_BUFFER,
    )?;
    let normal_transform = host_buffer(
        "NormalTransform",
        bytemuck::bytes_of(&NormalTransform::new(&scene)),
        vk::BufferUsageFlags::UNIFORM_BUFFER,
    )?;

    // ## One buffer by hand: what gpu-allocator does for the others -------------------------
    // https://registry.khronos.org/vulkan/specs/latest/man/html/vkAllocateMemory.html
    let (vertex_buffer, vertex_memory) = {
        let bytes: &[u8] = bytemuck::cast_slice(&scene.mesh.vertices);
        // 1. The buffer object: a size and a usage, no memory yet.
        let info = vk::BufferCreateInfo::default()
            .size(bytes.len() as u64)
            .usage(vk::BufferUsageFlags::VERTEX_BUFFER)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: the create-info is a local; the device is alive.
        let buffer = unsafe { device.create_buffer(&info, None)? };
        // 2. What memory it needs: a size (at least the buffer's), an alignment, and
        //    memoryTypeBits, one bit per memory type of the device that may back it.
        // SAFETY: the buffer was just created from this device.
        let requirements = unsafe { device.get_buffer_memory_requirements(buffer) };
        // 3. A memory type the buffer allows that the CPU can map (HOST_VISIBLE) and whose
        //    writes need no flush (HOST_COHERENT, see 6.).
        // SAFETY: the physical device came from this instance.
        let memory = unsafe { instance.get_physical_device_memory_properties(physical_device) };
        let wanted = vk::MemoryPropertyFlags::HOST_VISIBLE;
        let wanted = wanted | vk::MemoryPropertyFlags::HOST_COHERENT;
        let type_index = (0..memory.memory_type_count)
            .find(|&i| {
                let allowed = requirements.memory_type_bits & (1 << i) != 0;
                allowed
                    && memory.memory_types[i as usize]
                        .property_flags
                        .contains(wanted)
            })
            .ok_or("no host-visible, host-coherent memory type for the vertex buffer")?;
        // 4. vkAllocateMemory: one VkDeviceMemory, for this buffer alone.
        let info = vk::MemoryAllocateInfo::default()
            .allocation_size(requirements.size)
            .memory_type_index(type_index);
        // SAFETY: the size and type come from the buffer's requirements.
        let memory = unsafe { device.allocate_memory(&info, None)? };
        // 5. vkBindBufferMemory: the buffer lives at offset 0 of it (offset 0 is aligned).
        // 6. Map, copy, unmap. No vkFlushMappedMemoryRanges: in HOST_COHERENT memory the
        //    CPU's writes become available without one, and vkQueueSubmit (below) makes every
        //    host write made before it visible to the commands it submits (the spec's host
        //    write ordering guarantee). In memory without HOST_COHERENT, the written range
        //    would need a flush before the submission, and reading what the GPU wrote would
        //    need vkInvalidateMappedMemoryRanges after the fence.
        // SAFETY: buffer and memory are this device's and unused by the GPU so far; the
        // mapping covers the whole allocation, at least `bytes.len()` long.
        unsafe {
            device.bind_buffer_memory(buffer, memory, 0)?;
            let flags = vk::MemoryMapFlags::empty();
            let mapped = device.map_memory(memory, 0, vk::WHOLE_SIZE, flags)?;
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), mapped.cast::<u8>(), bytes.len());
            device.unmap_memory(memory);
        }
        (buffer, memory)
    };
    // Why every other buffer comes from gpu-allocator: a device allows only so many
    // allocations (`maxMemoryAllocationCount`, 4096 at least), each one costs, and
    // `bufferImageGranularity` and alignments must be kept. Real programs allocate a few
    // large blocks and place many buffers and images in them; gpu-allocator (VMA in C++) does
    // that, with the choice of step 3 built in (`MemoryLocation::CpuToGpu` and `GpuToCpu`
    // are HOST_VISIBLE | HOST_COHERENT, so they need no flush either).

    // ## Descriptor set layout and pipeline layout: the shaders' interface --------------------
    // What glUniform* and glGetUniformLocation did in OpenGL is declared up front here: which
    // buffers sit at which binding, and the push-constant range.
    let (set_layout, pipeline_layout) = {
        let bindings = [
            // binding 0: PhongUniforms. The fragment shader lights the pixels; the vertex
            // shader reads it too, for Gouraud shading (unused here, but the SPIR-V declares it).
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT),
            // binding 1: NormalTransform, the (M⁻¹)ᵀ the vertex shader applies to normals.
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::VERTEX),
        ];
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: the create-info points at the local `bindings`, alive during the call.
        let set_layout = unsafe { device.create_descriptor_set_layout(&info, None)? };
        // CTM and Model: 128 bytes of push constants, written into the command buffer.
        let push_constants = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .size(std::mem::size_of::<PerDraw>() as u32)];
        let set_layouts = [set_layout];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(&push_constants);
        // SAFETY: `set_layout` was just created from this device; the arrays are locals.
        let pipeline_layout = unsafe { device.create_pipeline_layout(&info, None)? };
        (set_layout, pipeline_layout)
    };

    // ## Shader modules: the SPIR-V that build.rs compiled from the two course shaders -------
    // What glCreateShader + glCompileShader did, except that compiling happened at build
    // time; a VkShaderModule only wraps the words until the pipeline is made from it.
    let (vertex_shader, fragment_shader) = {
        let module = |spirv: &[u8]| -> Result<vk::ShaderModule, Box<dyn Error>> {
            let words = shaders::words(spirv)?;
            let info = vk::ShaderModuleCreateInfo::default().code(&words);
            // SAFETY: `words` is SPIR-V that glslang produced at build time (read_spv checked
            // its magic number and alignment); the create-info points at it during the call.
            Ok(unsafe { device.create_shader_module(&info, None)? })
        };
        (
            module(shaders::VERTEXTRANSFORM_VERT)?,
            module(shaders::PHONG_FRAG)?,
        )
    };

    // ## Vertex input: what glVertexAttribPointer described, now pipeline state --------------
    // One interleaved buffer: `Vertex` (location 0) and `Normal` (location 1), 24 bytes.
    let (vertex_bindings, vertex_attributes) = {
        let bindings = [vk::VertexInputBindingDescription::default()
            .stride(std::mem::size_of::<vkphong::Vertex>() as u32)
            .input_rate(vk::VertexInputRate::VERTEX)];
        let attributes = [
            vk::VertexInputAttributeDescription::default()
                .location(0)
                .format(vk::Format::R32G32B32_SFLOAT)
                .offset(std::mem::offset_of!(vkphong::Vertex, position) as u32),
            vk::VertexInputAttributeDescription::default()
                .location(1)
                .format(vk::Format::R32G32B32_SFLOAT)
                .offset(std::mem::offset_of!(vkphong::Vertex, normal) as u32),
        ];
        (bindings, attributes)
    };

    // ## Fixed-function state: what glViewport, glCullFace and friends set -------------------
    let (viewports, rasterization, multisample, blend) = {
        // The viewport is negative-height: Vulkan's framebuffer y points down, the course
        // text's (OpenGL's) up. Flipping it (allowed since Vulkan 1.1) keeps y up, so the
        // projection needs no y flip, and counter-clockwise stays front. docs/viewport-flip.svg draws it.
        let viewports = [vk::Viewport {
            x: 0.0,
            y: HEIGHT as f32,
            width: WIDTH as f32,
            height: -(HEIGHT as f32),
            min_depth: 0.0,
            max_depth: 1.0,
        }];
        // No culling: one triangle, seen from the front anyway.
        let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(vk::CullModeFlags::NONE)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        // No blending: the fragment's colour replaces the pixel's.
        let blend = [vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        (viewports, rasterization, multisample, blend)
    };

    // ## The graphics pipeline: both shaders and all fixed-function state in one object ------
    // https://registry.khronos.org/vulkan/specs/latest/man/html/vkCreateGraphicsPipelines.html
    // This is what an OpenGL "shader program" plus its glEnable/glCullFace/... state became.
    let pipeline = {
        // No VkSpecializationInfo: the shaders' specialization constants keep their defaults,
        // which are Phong shading and the shaded view. (The renderer sets them per pipeline.)
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex_shader)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment_shader)
                .name(c"main"),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&vertex_bindings)
            .vertex_attribute_descriptions(&vertex_attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let scissors = [vk::Rect2D::default().extent(extent)];
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewports(&viewports)
            .scissors(&scissors);
        let color_blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend);
        // With dynamic rendering the pipeline states the attachment formats instead of naming
        // a VkRenderPass. One triangle needs no depth buffer.
        let formats = [FORMAT];
        let mut rendering =
            vk::PipelineRenderingCreateInfo::default().color_attachment_formats(&formats);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&rasterization)
            .multisample_state(&multisample)
            .color_blend_state(&color_blend)
            .layout(pipeline_layout)
            .push_next(&mut rendering);
        // SAFETY: the modules and the layout were created above from this device; the
        // create-info and every array it points at are locals alive during the call.
        let pipelines =
            unsafe { device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) }
                .map_err(|(_, result)| result)?;
        // SAFETY: a pipeline keeps what it needs of its modules; nothing else uses them.
        unsafe {
            device.destroy_shader_module(vertex_shader, None);
            device.destroy_shader_module(fragment_shader, None);
        }
        pipelines[0]
    };

    // ## Descriptor pool and set: point binding 0 and 1 at the two uniform buffers -----------
    let (descriptor_pool, descriptor_set) = {
        let sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::UNIFORM_BUFFER)
            .descriptor_count(2)];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: the create-info points at the local `sizes`, alive during the call.
        let pool = unsafe { device.create_descriptor_pool(&info, None)? };
        let set_layouts = [set_layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&set_layouts);
        // SAFETY: the pool was created for one set of two uniform buffers: this one.
        let set = unsafe { device.allocate_descriptor_sets(&info)? }[0];
        let whole = |buffer: &Buffer| {
            [vk::DescriptorBufferInfo::default()
                .buffer(buffer.buffer)
                .range(vk::WHOLE_SIZE)]
        };
        let (phong_info, normal_info) = (whole(&phong_uniforms), whole(&normal_transform));
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&phong_info),
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&normal_info),
        ];
        // SAFETY: no command buffer uses the set yet, and the buffers are alive.
        unsafe { device.update_descriptor_sets(&writes, &[]) };
        (pool, set)
    };

    // ## Command pool, command buffer, fence --------------------------------------------------
    let (command_pool, cmd, fence) = {
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(queue_family);
        // SAFETY: the queue family exists on this device (it was chosen above).
        let pool = unsafe { device.create_command_pool(&info, None)? };
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool was just created, and only this thread uses it.
        let cmd = unsafe { device.allocate_command_buffers(&info)? }[0];
        // SAFETY: a default create-info (unsignalled); the device is alive.
        let fence = unsafe { device.create_fence(&vk::FenceCreateInfo::default(), None)? };
        (pool, cmd, fence)
    };

    // ## Barriers: images have layouts, and a barrier moves one between uses ---------------
    // Each barrier also orders work: the *source* (stage, access) is what must be finished
    // and made available, the *destination* what must wait for it and see it.
    let (to_attachment, to_copy, to_host) = {
        let barrier =
            |from: (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
             to: (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout)| {
                vk::ImageMemoryBarrier2::default()
                    .src_stage_mask(from.0)
                    .src_access_mask(from.1)
                    .old_layout(from.2)
                    .dst_stage_mask(to.0)
                    .dst_access_mask(to.1)
                    .new_layout(to.2)
                    .image(color.image)
                    .subresource_range(vkphong::vulkan::memory::subresource_range(
                        vk::ImageAspectFlags::COLOR,
                    ))
            };
        let attachment_write = (
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        );
        // Before the draw: nothing came before (a fresh image), and the old contents are
        // not needed (we clear), so from TOP_OF_PIPE, no access, UNDEFINED.
        let nothing_before = (
            vk::PipelineStageFlags2::TOP_OF_PIPE,
            vk::AccessFlags2::NONE,
            vk::ImageLayout::UNDEFINED,
        );
        let to_attachment = [barrier(nothing_before, attachment_write)];
        // After the draw: the colour writes, finished and visible before the copy reads.
        let copy_read = (
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_READ,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        );
        let to_copy = [barrier(attachment_write, copy_read)];
        // After the copy: its writes, made visible to the CPU (once the fence has signalled).
        let to_host = [vk::BufferMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)
            .buffer(readback.buffer)
            .size(vk::WHOLE_SIZE)];
        (to_attachment, to_copy, to_host)
    };

    // ## Dynamic rendering: which image view is drawn into, and how it starts ---------------
    // `loadOp = CLEAR` is glClear; `storeOp = STORE` keeps the result for the copy.
    let color_attachments = {
        let b = scene.background;
        [vk::RenderingAttachmentInfo::default()
            .image_view(color.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: [b.x, b.y, b.z, 1.0],
                },
            })]
    };

    // ## Record one frame: what glClear + glDrawArrays + glReadPixels became ------------------
    {
        let begin = vk::CommandBufferBeginInfo::default()
            .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D::default().extent(extent))
            .layer_count(1)
            .color_attachments(&color_attachments);
        // CTM and Model, 128 bytes, recorded into the command buffer (push constants).
        let per_draw = PerDraw::new(&scene, WIDTH as f32 / HEIGHT as f32);
        let copy = vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(extent.into());
        // The pipeline is bound here after vkCmdBeginRendering, the order most tutorials
        // show. Any order is valid Vulkan: binding state is not a rendering command. The
        // renderer binds *before* it, because on lavapipe that keeps the clear and the draw
        // in one pass over each tile — a driver's speed, not a rule.
        // SAFETY: cmd is freshly allocated and recorded by this thread only; every handle
        // recorded stays alive until the fence wait below.
        unsafe {
            device.begin_command_buffer(cmd, &begin)?;
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_attachment);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                pipeline_layout,
                0,
                &[descriptor_set],
                &[],
            );
            device.cmd_push_constants(
                cmd,
                pipeline_layout,
                vk::ShaderStageFlags::VERTEX,
                0,
                bytemuck::bytes_of(&per_draw),
            );
            device.cmd_bind_vertex_buffers(cmd, 0, &[vertex_buffer], &[0]);
            device.cmd_bind_index_buffer(cmd, indices.buffer, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, scene.mesh.indices.len() as u32, 1, 0, 0, 0);
            device.cmd_end_rendering(cmd);
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_copy);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            let layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
            device.cmd_copy_image_to_buffer(cmd, color.image, layout, readback.buffer, &[copy]);
            let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            device.end_command_buffer(cmd)?;
        }
    }

    // ## Submit, wait, and write the PNG -----------------------------------------------------
    {
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = vk::SubmitInfo2::default().command_buffer_infos(&buffers);
        // SAFETY: cmd is fully recorded; the fence is unsignalled and unused; only this
        // thread uses the queue (Vulkan rule: a queue is externally synchronised).
        unsafe {
            device.queue_submit2(queue, &[submit], fence)?;
            device.wait_for_fences(&[fence], true, GPU_TIMEOUT_NS)?;
        }
        // HOST_COHERENT memory (gpu-allocator's GpuToCpu): after the HOST barrier and the
        // fence the copy's writes are visible, with no vkInvalidateMappedMemoryRanges.
        let pixels = readback.mapped()?.to_vec();
        let image = image::RgbaImage::from_raw(WIDTH, HEIGHT, pixels).ok_or("short readback")?;
        image.save(&out)?;
        println!("wrote {out} ({WIDTH}×{HEIGHT})");
    }

    // ## Clean up, in reverse order of creation ------------------------------------------------
    // SAFETY: the fence wait above means the GPU is done with everything.
    unsafe {
        device.destroy_fence(fence, None);
        device.destroy_command_pool(command_pool, None); // frees cmd
        device.destroy_descriptor_pool(descriptor_pool, None); // frees the set
        device.destroy_pipeline(pipeline, None);
        device.destroy_pipeline_layout(pipeline_layout, None);
        device.destroy_descriptor_set_layout(set_layout, None);
    }
    let mut gpu = Gpu {
        device: &device,
        allocator: &mut allocator,
    };
    // SAFETY: the GPU is done with them (the fence wait); they came from this allocator.
    unsafe {
        for buffer in [normal_transform, phong_uniforms, indices, readback] {
            buffer.destroy(&mut gpu);
        }
        color.destroy(&mut gpu);
    }
    // SAFETY: the GPU is done with the buffer (the fence wait); its memory goes after it.
    unsafe {
        device.destroy_buffer(vertex_buffer, None);
        device.free_memory(vertex_memory, None);
    }
    // The allocator returns its VkDeviceMemory blocks: before the device goes.
    drop(allocator);
    // SAFETY: every object made from the device and the instance is destroyed above, and
    // the device is idle (the fence wait).
    unsafe {
        device.destroy_device(None);
        instance.destroy_instance(None);
    }
    Ok(())
}
