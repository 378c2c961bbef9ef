//! vkphong: triangles lit by the Phong reflection model, in explicit Vulkan.
//!
//! ```text
//! I = Ia·ka + Ip·kd·(N·L) + Ip·ks·(R·V)^n        R = 2N(N·L) − L
//! ```
//!
//! A negative dot product contributes nothing, and normals reach world space through the
//! inverse transpose of the model matrix, (M⁻¹)ᵀ. The shaders keep the course program's
//! names: `shaders/vertextransform.vert` (`gl_Position = CTM * vec4(Vertex, 1.0)`) and
//! `shaders/phong.frag` (`AmbientLightColor`, `LightPosition`, `LightColor`, `EyePosition`,
//! `AmbientColor`, `DiffuseColor`, `SpecularColor`, `Shininess`).
//!
//! # A tour
//!
//! ## The object graph
//!
//! Who creates what, top to bottom; destruction runs bottom to top
//! ([`Renderer::shutdown`], or `Drop`).
//!
//! ```text
//! ash::Entry (libvulkan.so.1, loaded at run time)
//! └─ VkInstance ─ VkDebugUtilsMessengerEXT (validation on)     vulkan::instance
//!    └─ VkPhysicalDevice (chosen, never destroyed)              vulkan::device
//!       └─ VkDevice + VkQueue (one graphics queue)              vulkan::device
//!          ├─ gpu_allocator::Allocator → every VkDeviceMemory   vulkan::context
//!          │  ├─ VkBuffer: vertices, indices (device-local,     vulkan::mesh
//!          │  │            filled through a staging buffer)
//!          │  ├─ VkBuffer: PhongUniforms, NormalTransform       vulkan::shading
//!          │  │            (host-visible, written each frame)
//!          │  ├─ VkImage + VkImageView: colour R8G8B8A8_UNORM,  vulkan::target
//!          │  │            depth D32_SFLOAT
//!          │  └─ VkBuffer: readback (host-visible)              vulkan::target
//!          ├─ VkDescriptorSetLayout, VkPipelineLayout           vulkan::pipeline
//!          ├─ VkPipeline per (shader, culling, colour format)   vulkan::pipeline
//!          │  └─ VkShaderModule ×2 (only while creating it)
//!          ├─ VkDescriptorPool → VkDescriptorSet                vulkan::shading
//!          └─ VkCommandPool → VkCommandBuffer, VkFence          vulkan::commands
//! ```
//!
//! ## The path of one frame ([`Renderer::render`])
//!
//! 1. [`Scene::validate`] rejects bad numbers; the size is checked against
//!    `maxImageDimension2D` before anything is allocated.
//! 2. The target and the mesh buffers are (re)created only if the size or the mesh changed;
//!    the pipeline for this scene's culling is created on first use.
//! 3. The uniform buffers get [`uniforms::PhongUniforms`] and [`uniforms::NormalTransform`]
//!    with one memcpy each (they are persistently mapped).
//! 4. [`vulkan::commands::record_draw`] records: barriers that move the colour and depth
//!    images into attachment layouts, `vkCmdBeginRendering` (dynamic rendering: no render
//!    pass object) with clears, bind pipeline, viewport (flipped: y up), descriptor set, push
//!    constants (`CTM`, `Model`), vertex and index buffers, `vkCmdDrawIndexed`.
//! 5. A barrier makes the colour writes available to a copy; `vkCmdCopyImageToBuffer`
//!    writes the pixels into the readback buffer; a last barrier makes them visible to the
//!    host.
//! 6. `vkQueueSubmit2`, then `vkWaitForFences`; the mapped readback bytes become an
//!    [`image::RgbaImage`].
//!
//! ## Where each uniform lives
//!
//! | GLSL | block | where | layout |
//! |---|---|---|---|
//! | `CTM`, `Model` | `PerDraw` | push constants, 128 bytes (all that Vulkan guarantees) | std430 |
//! | `NormalMatrix` | `NormalTransform` | uniform buffer, set 0 binding 1, vertex stage | std140 |
//! | `AmbientLightColor` … `Shininess`, `TermMask` | `PhongUniforms` | uniform buffer, set 0 binding 0, fragment stage | std140 |
//!
//! The byte layout of each is drawn out in [`uniforms`], checked by `const` asserts and by a
//! test that reads the offsets glslang wrote into the SPIR-V.
//!
//! ## Testing
//!
//! [`oracle`] renders the same [`Scene`] on the CPU — an independent evaluation of the same
//! equations — and [`compare`] judges a GPU image against it.
//!
//! ```no_run
//! use vkphong::compare::{self, Tolerance};
//! use vkphong::{mesh, oracle, ContextOptions, Renderer, Scene};
//!
//! let mut renderer = Renderer::new(&ContextOptions { validation: true, ..Default::default() })?;
//! let scene = Scene::new(mesh::triangle());
//! let image = renderer.render(&scene, 160, 120)?;
//! let reference = oracle::render_reference(&scene, 160, 120);
//! let comparison = compare::check("my-triangle", &image, &reference, Tolerance::STRICT)?;
//! println!("{comparison}");
//! assert_eq!(renderer.shutdown().validation_errors, 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod cli;
pub mod compare;
pub mod error;
pub mod figures;
pub mod mesh;
pub mod oracle;
pub mod output;
pub mod renderer;
pub mod scene;
pub mod shader_compiler;
pub mod shaders;
pub mod uniforms;
pub mod vulkan;

pub use error::{Error, Result};
pub use mesh::{Mesh, Vertex};
pub use renderer::Renderer;
pub use scene::{
    Camera, CullMode, DebugView, Light, Material, NormalMatrixMode, Scene, ShadingModel, Terms,
    Transform,
};
pub use vulkan::context::{ContextOptions, TeardownReport};
