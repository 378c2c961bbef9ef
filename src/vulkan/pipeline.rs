//! Shader modules, the pipeline layout, and the graphics pipelines.
//!
//! Owns: `VkDescriptorSetLayout`, `VkPipelineLayout` ([`PhongLayout`]) and `VkPipeline`s
//! ([`Pipeline`]). Shader modules live only while a pipeline is being created. Destroyed
//! through [`Destroy`]: every pipeline before the layout it was made with.
//!
//! One pair of shaders serves every [`ShadingModel`] and [`DebugView`]: each pipeline fixes
//! the shaders' two specialization constants (`SHADING_MODEL`, `DEBUG_VIEW`) at creation, and
//! the driver compiles that combination with the other branches folded away.

use std::mem::{offset_of, size_of};

use ash::vk;

use crate::error::{Result, VkContext};
use crate::mesh::Vertex;
use crate::scene::{CullMode, DebugView, Scene, ShadingModel};
use crate::shaders::{self, FragmentShader, ShaderProgram};
use crate::uniforms::PerDraw;
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};

/// Depth format of every target: 32-bit float, universally supported for depth attachments.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The interface between the shaders and the rest of the program: uniform buffers at set 0,
/// binding 0 (`PhongUniforms`, both stages) and binding 1 (`NormalTransform`, vertex
/// stage), and [`PerDraw`] push constants (vertex stage).
pub struct PhongLayout {
    /// Describes binding 0: the `PhongUniforms` block.
    pub descriptor_set_layout: vk::DescriptorSetLayout,
    /// The descriptor set layout plus the push-constant range.
    pub pipeline_layout: vk::PipelineLayout,
    live: Live,
}

impl PhongLayout {
    /// Creates the descriptor set layout and the pipeline layout.
    pub fn new(gpu: &mut Gpu<'_>) -> Result<Self> {
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                // `PhongUniforms`: the fragment shader reads it, and the vertex shader too
                // (Gouraud shading lights the vertices).
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                // `NormalTransform`: only the vertex shader reads it.
                .stage_flags(vk::ShaderStageFlags::VERTEX),
        ];
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: `gpu.device` is a live VkDevice; `info` points at `bindings`, a local that
        // outlives the call.
        let descriptor_set_layout = unsafe { gpu.device.create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        let layout = Self {
            descriptor_set_layout,
            pipeline_layout: vk::PipelineLayout::null(),
            live: Live::new("PhongLayout"),
        };
        gpu::build(layout, gpu, |layout, gpu| {
            layout.create_pipeline_layout(gpu.device)
        })
    }

    fn create_pipeline_layout(&mut self, device: &ash::Device) -> Result<()> {
        let push_constant_ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::VERTEX)
            .offset(0)
            .size(size_of::<PerDraw>() as u32)];
        let set_layouts = [self.descriptor_set_layout];
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(&push_constant_ranges);
        // SAFETY: the descriptor set layout is alive; `info` points at locals that outlive
        // the call.
        self.pipeline_layout =
            unsafe { device.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
        Ok(())
    }
}

impl Destroy for PhongLayout {
    /// Destroys the pipeline layout and the descriptor set layout (a null one, of a
    /// half-built layout, is skipped).
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract, and every pipeline made with this
        // layout has been destroyed; the vkDestroy* calls ignore VK_NULL_HANDLE.
        unsafe {
            gpu.device
                .destroy_pipeline_layout(self.pipeline_layout, None);
            gpu.device
                .destroy_descriptor_set_layout(self.descriptor_set_layout, None);
        }
        self.live.destroyed();
    }
}

/// What distinguishes one pipeline from another. Everything else is fixed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    /// Which fragment shader: the course program's, or the benchmark's constant colour.
    pub fragment_shader: FragmentShader,
    /// The `SHADING_MODEL` specialization constant.
    pub model: ShadingModel,
    /// The `DEBUG_VIEW` specialization constant.
    pub view: DebugView,
    /// Back-face culling on or off.
    pub cull: CullMode,
    /// The colour attachment's format (R8G8B8A8 offscreen, the swapchain's in a window).
    pub color_format: vk::Format,
}

impl PipelineKey {
    /// The pipeline that draws `scene` with `fragment_shader` into `color_format`:
    /// shading model, debug view and culling come from the scene. The window and the
    /// offscreen renderer both ask for pipelines this way.
    pub fn new(scene: &Scene, fragment_shader: FragmentShader, color_format: vk::Format) -> Self {
        Self {
            fragment_shader,
            model: scene.shading_model,
            view: scene.view,
            cull: scene.cull,
            color_format,
        }
    }
}

/// A graphics pipeline.
pub struct Pipeline {
    /// The `VkPipeline`.
    pub pipeline: vk::Pipeline,
    live: Live,
}

impl Pipeline {
    /// Builds the graphics pipeline for `key` with `layout`, from `program` (the vertex
    /// stage, and the fragment stage unless `key` asks for the constant-colour shader),
    /// letting the driver reuse work from `cache` (may be null).
    pub fn new(
        device: &ash::Device,
        layout: &PhongLayout,
        key: PipelineKey,
        program: &ShaderProgram,
        cache: vk::PipelineCache,
    ) -> Result<Self> {
        let fragment_words = match key.fragment_shader {
            FragmentShader::Phong => program.fragment(),
            FragmentShader::Flat => shaders::flat_fragment(),
        };
        // Shader modules are only needed while the pipeline is being created: made here,
        // destroyed here, whether creation worked or not.
        let vertex = shader_module(device, program.vertex())?;
        let pipeline = shader_module(device, fragment_words).and_then(|fragment| {
            let pipeline = create_pipeline(device, layout, key, cache, vertex, fragment);
            // SAFETY: the pipeline creation that used the module has returned.
            unsafe { device.destroy_shader_module(fragment, None) };
            pipeline
        });
        // SAFETY: the pipeline creation that used the module (if any) has returned.
        unsafe { device.destroy_shader_module(vertex, None) };
        Ok(Self {
            pipeline: pipeline?,
            live: Live::new("Pipeline"),
        })
    }
}

impl Destroy for Pipeline {
    /// Destroys the pipeline.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract: no pending command buffer uses it.
        unsafe { gpu.device.destroy_pipeline(self.pipeline, None) };
        self.live.destroyed();
    }
}

/// `constant_id` 0 (`SHADING_MODEL`) and 1 (`DEBUG_VIEW`): two `u32`s, one after the other.
const SPECIALIZATION_ENTRIES: [vk::SpecializationMapEntry; 2] = [
    vk::SpecializationMapEntry {
        constant_id: 0,
        offset: 0,
        size: size_of::<u32>(),
    },
    vk::SpecializationMapEntry {
        constant_id: 1,
        offset: size_of::<u32>() as u32,
        size: size_of::<u32>(),
    },
];

/// One interleaved vertex buffer: position then normal, 24 bytes per vertex.
const VERTEX_BINDINGS: [vk::VertexInputBindingDescription; 1] =
    [vk::VertexInputBindingDescription {
        binding: 0,
        stride: size_of::<Vertex>() as u32,
        input_rate: vk::VertexInputRate::VERTEX,
    }];

/// `Vertex` (location 0) and `Normal` (location 1) in `vertextransform.vert`.
const VERTEX_ATTRIBUTES: [vk::VertexInputAttributeDescription; 2] = [
    vk::VertexInputAttributeDescription {
        location: 0,
        binding: 0,
        format: vk::Format::R32G32B32_SFLOAT,
        offset: offset_of!(Vertex, position) as u32,
    },
    vk::VertexInputAttributeDescription {
        location: 1,
        binding: 0,
        format: vk::Format::R32G32B32_SFLOAT,
        offset: offset_of!(Vertex, normal) as u32,
    },
];

/// The colour attachment is written as the shader outputs it: no blending, every channel.
const NO_BLENDING: [vk::PipelineColorBlendAttachmentState; 1] =
    [vk::PipelineColorBlendAttachmentState {
        blend_enable: vk::FALSE,
        src_color_blend_factor: vk::BlendFactor::ZERO,
        dst_color_blend_factor: vk::BlendFactor::ZERO,
        color_blend_op: vk::BlendOp::ADD,
        src_alpha_blend_factor: vk::BlendFactor::ZERO,
        dst_alpha_blend_factor: vk::BlendFactor::ZERO,
        alpha_blend_op: vk::BlendOp::ADD,
        color_write_mask: vk::ColorComponentFlags::RGBA,
    }];

/// Viewport and scissor are set per draw, so one pipeline serves every target size (and
/// survives window resizes).
const DYNAMIC_STATES: [vk::DynamicState; 2] =
    [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];

/// Filled triangles, culled as `cull` says, counter-clockwise front faces.
fn rasterization_state(cull: CullMode) -> vk::PipelineRasterizationStateCreateInfo<'static> {
    vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(match cull {
            CullMode::None => vk::CullModeFlags::NONE,
            CullMode::Back => vk::CullModeFlags::BACK,
        })
        // With the negative-height viewport (see `vulkan::draw::flipped_viewport`),
        // counter-clockwise means what it means in OpenGL and in the course text.
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0)
}

fn create_pipeline(
    device: &ash::Device,
    layout: &PhongLayout,
    key: PipelineKey,
    cache: vk::PipelineCache,
    vertex: vk::ShaderModule,
    fragment: vk::ShaderModule,
) -> Result<vk::Pipeline> {
    // Specialization constants: constant_id 0 = SHADING_MODEL, 1 = DEBUG_VIEW, two u32s.
    // Both stages get the same values; a stage that does not declare a constant ignores it.
    let constants = [key.model.constant(), key.view.constant()];
    let specialization = vk::SpecializationInfo::default()
        .map_entries(&SPECIALIZATION_ENTRIES)
        .data(bytemuck::cast_slice(&constants));
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vertex)
            .name(c"main")
            .specialization_info(&specialization),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(fragment)
            .name(c"main")
            .specialization_info(&specialization),
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&VERTEX_BINDINGS)
        .vertex_attribute_descriptions(&VERTEX_ATTRIBUTES);
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    // One viewport and scissor, both dynamic state (`DYNAMIC_STATES`).
    let viewport = vk::PipelineViewportStateCreateInfo::default()
        .viewport_count(1)
        .scissor_count(1);
    let rasterization = rasterization_state(key.cull);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default()
        .rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth_stencil = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        // Depth is cleared to 1.0 (far); a fragment is kept when it is strictly nearer.
        .depth_compare_op(vk::CompareOp::LESS);
    let color_blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&NO_BLENDING);
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&DYNAMIC_STATES);
    // Dynamic rendering: instead of a VkRenderPass, the pipeline states the formats of the
    // attachments it will draw into.
    let color_formats = [key.color_format];
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(DEPTH_FORMAT);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&rasterization)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth_stencil)
        .color_blend_state(&color_blend)
        .dynamic_state(&dynamic)
        .layout(layout.pipeline_layout)
        .push_next(&mut rendering);
    // SAFETY: all referenced objects are alive; the create-info points at locals.
    let pipelines = unsafe { device.create_graphics_pipelines(cache, &[info], None) };
    // On failure ash hands back the (null) pipelines with the result: only the result matters.
    let pipelines = pipelines
        .map_err(|(_, result)| result)
        .vk("vkCreateGraphicsPipelines")?;
    Ok(pipelines[0])
}

/// A `VkShaderModule`: SPIR-V handed to the driver.
fn shader_module(device: &ash::Device, words: &[u32]) -> Result<vk::ShaderModule> {
    let info = vk::ShaderModuleCreateInfo::default().code(words);
    // SAFETY: `words` is SPIR-V produced by glslang (at build time, or at run time by
    // `shader_compiler`); `ShaderProgram` checked its magic number.
    unsafe { device.create_shader_module(&info, None) }.vk("vkCreateShaderModule")
}
