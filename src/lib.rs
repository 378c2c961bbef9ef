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
//! `AmbientColor`, `DiffuseColor`, `SpecularColor`, `Shininess`); the equation itself is in
//! `shaders/lighting.glsl`, which both include.
//!
//! **Where to start reading.** The reading order is `docs/learn.md`; this page is its last
//! step, after the course and the example stages: the tour below is the renderer's object
//! graph, the path of one frame and the std140 layout of every uniform.
//!
//! # The map of the code
//!
//! Three kinds of code, and arrows point down only: the renderer imports no tool and no
//! check, with one exception: `window::exercise` (`vkphong window --exercise N`) is a tool
//! shown in the window, and imports the exercise's catalogue and the oracle it compares with.
//!
//! | | modules |
//! |---|---|
//! | the renderer | [`scene`] and [`mesh`] (what is drawn), [`uniforms`] (the shader blocks' bytes), [`shaders`] and [`shader_compiler`] (SPIR-V, built in or compiled at run time), [`vulkan`] (one Vulkan concept per module), [`engine`] (the one owner of the device: context, shading, pipeline cache, mesh, timestamps, frame slots, deferred destruction, the scene's draw), [`renderer`] (the engine drawing offscreen: a `Scene` in, an image out), [`window`] (the same engine drawing into a swapchain), [`frame_time`] (where a frame's time goes, for both), [`output`], [`error`], [`names`] (how the enums' values are written as text) |
//! | the tools built on it | [`tools`]: the command line's scene options, `vkphong bench`, animations to files, the documentation's figures, process set-up, the shader exercises the oracle checks; the `vkphong` binary (`src/bin/vkphong/`) |
//! | the checks | [`check`]: [`check::oracle`] (the CPU reference renderer, with its own matrices) and [`check::compare`] (the image comparator) |
//!
//! # A tour
//!
//! ## The object graph
//!
//! Who creates what, top to bottom; destruction runs bottom to top
//! ([`Renderer::shutdown`], or `Drop`). One owner, [`engine::Engine`], holds all of it for
//! the offscreen renderer and for the window alike; the window adds its surface, swapchain
//! and panel.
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
//!          ├─ VkPipeline per PipelineKey: fragment shader,      vulkan::pipeline
//!          │  shading model, debug view (the two                (cached by
//!          │  specialization constants), culling, colour format  vulkan::shading)
//!          │  └─ VkShaderModule ×2 (only while creating it), from the current
//!          │     ShaderProgram: build-time SPIR-V, or glslc's at run time (live reload)
//!          ├─ VkDescriptorPool → VkDescriptorSet                vulkan::shading
//!          └─ VkCommandPool → VkCommandBuffer, VkFence,         vulkan::one_time,
//!             VkSemaphore per frame slot                        vulkan::frames
//! ```
//!
//! ## The path of one frame ([`Renderer::render`])
//!
//! 1. [`Scene::validate_parameters`] rejects bad numbers; the size is checked against
//!    `maxImageDimension2D` before anything is allocated.
//! 2. The target is (re)created only if the size changed, the mesh buffers only if the
//!    scene holds another mesh (compared by `Arc` identity; a new mesh is validated when it
//!    is uploaded); the pipeline for this scene's [`vulkan::pipeline::PipelineKey`] — its
//!    [`ShadingModel`], [`DebugView`] and culling — is created on first use, with the
//!    specialization constants `SHADING_MODEL` and `DEBUG_VIEW` fixed in it.
//! 3. The uniform buffers get [`uniforms::PhongUniforms`] and [`uniforms::NormalTransform`]
//!    with one memcpy each (they are persistently mapped).
//! 4. [`engine::Engine::record_scene`] (the one function the window's frame calls too)
//!    culls the clusters that face away and records, through [`vulkan::draw::record_draws_in`], in this order: viewport (flipped: y up) and
//!    scissor; the draw's state — pipeline, descriptor set, push constants (`CTM`, `Model`),
//!    vertex and index buffers (bound before the rendering begins: on lavapipe that keeps
//!    the clear and the draw in one binned scene); the barriers that move the colour and
//!    depth images into attachment layouts; the start timestamp; `vkCmdBeginRendering`
//!    (dynamic rendering: no render pass object) with clears; `vkCmdDrawIndexed`;
//!    `vkCmdEndRendering`.
//! 5. [`vulkan::readback::record_copy_to_readback`]: a barrier makes the colour writes
//!    available to a copy, `vkCmdCopyImageToBuffer` writes the pixels into the readback
//!    buffer, a last barrier makes them visible to the host.
//! 6. `vkQueueSubmit2`, then `vkWaitForFences`; the mapped readback bytes become an
//!    [`image::RgbaImage`].
//!
//! ## Where each uniform lives
//!
//! | GLSL | block | where | layout |
//! |---|---|---|---|
//! | `CTM`, `Model` | `PerDraw` | push constants, 128 bytes (all that Vulkan guarantees) | std430 |
//! | `NormalMatrix` | `NormalTransform` | uniform buffer, set 0 binding 1, vertex stage | std140 |
//! | `AmbientLightColor` … `Shininess`, `TermMask`, `NearPlane`, `FarPlane`, and the exercises' `Attenuation` … `LightColors` | `PhongUniforms` | uniform buffer, set 0 binding 0, vertex and fragment stages (Gouraud lights vertices) | std140 |
//! | `SHADING_MODEL`, `DEBUG_VIEW` | specialization constants 0 and 1 | fixed per pipeline (`VkSpecializationInfo`) | two `u32` |
//!
//! ```text
//! push constants (std430, vertex)        NormalTransform (std140, binding 1)
//!   mat4 CTM      0 .. 64                  mat3 NormalMatrix: three columns,
//!   mat4 Model   64 .. 128                   each a vec3 padded to 16 bytes
//!   = 128 bytes, all Vulkan guarantees       col 0: 0..12 (+4)  col 1: 16..28 (+4)
//!                                            col 2: 32..44 (+4) = 48 bytes
//!
//! PhongUniforms (std140, binding 0)       offset
//!   vec3  AmbientLightColor  Ia             0   ████████████····
//!   vec3  LightPosition                    16   ████████████····
//!   vec3  LightColor         Ip            32   ████████████····
//!   vec3  EyePosition                      48   ████████████····
//!   vec3  AmbientColor       ka            64   ████████████····
//!   vec3  DiffuseColor       kd            80   ████████████····
//!   vec3  SpecularColor      ks            96   ████████████
//!   float Shininess          n            108               ████   (a scalar may fill
//!   uint  TermMask                        112   ████                 a vec3's last 4 bytes)
//!   float NearPlane                       116       ████
//!   float FarPlane                        120           ████····
//!   vec3  Attenuation   (the exercises'   128   ████████████····
//!   vec3  LightDirection  light models;   144   ████████████····
//!   vec3  LightPositions[2]  the course   160   ████████████···· ×2 (array stride 16)
//!   vec3  LightColors[2]  program ignores 192   ████████████···· ×2
//!                            these four)  224 bytes  (█ = 1 byte used, · = padding)
//! ```
//!
//! The byte layout of each is mirrored in [`uniforms`], checked by `const` asserts and by a
//! test that reads the offsets glslang wrote into the SPIR-V.
//!
//! ## Shading models, debug views, live reload
//!
//! [`Scene::shading_model`] picks Phong, Gouraud (per vertex), Blinn-Phong (half vector) or
//! flat (one normal per face); [`Scene::view`] shows the shaded colour or the normal, N·L,
//! R·V or depth. Both are specialization constants, so each combination is its own pipeline,
//! not a branch per pixel. [`check::oracle`] evaluates every combination where the GPU does.
//! [`shader_compiler::compile_program`] compiles the shaders at run time and
//! [`Renderer::set_program`] swaps them in, keeping the last good pipeline on error: what the
//! window's live reload uses. The window uses the same pieces directly: `G` and `V` cycle
//! [`ShadingModel::next`] / [`DebugView::next`] on its scene, each frame asks
//! [`vulkan::shading::ShadingResources::pipeline`] for [`vulkan::pipeline::PipelineKey::new`], and
//! `window::reload::LiveReload` polls the shader sources once per frame (or `R` asks) and
//! hands the new program to `window::presenter::Presenter::set_program`, which calls
//! [`engine::Engine::set_program`]: the old pipelines are retired, destroyed once the frame
//! slots that may still use them have signalled ([`engine::Retired`]).
//!
//! The window's parameter panel (`window::ui`) edits the same [`Scene`] the keys do; egui's
//! triangles are drawn into a kept image and its column copied over the scene after the
//! pass, or, when they reach over the scene, recorded last in the scene's pass
//! ([`engine::Engine::record_scene`]'s `in_pass`), with memory from their own gpu-allocator
//! (`window::ui::renderer`).
//!
//! ## Testing
//!
//! [`check::oracle`] renders the same [`Scene`] on the CPU — its own f64 matrices, lighting,
//! clipping and rasterisation, sharing only the scene's parameters and the mesh with the
//! renderer — and [`check::compare`] judges a GPU image against it.
//!
//! ```no_run
//! use vkphong::check::compare::{self, Tolerance};
//! use vkphong::check::oracle;
//! use vkphong::{mesh, ContextOptions, Renderer, Scene};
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

// The renderer.
pub mod engine;
pub mod error;
pub mod frame_time;
pub mod mesh;
pub mod names;
pub mod output;
pub mod renderer;
pub mod scene;
pub mod shader_compiler;
pub mod shaders;
pub mod uniforms;
pub mod vulkan;
pub mod watch;
#[cfg(feature = "window")]
pub mod window;

// The tools built on it.
pub mod tools;

// The checks.
pub mod check;

pub use error::{Error, Result};
pub use mesh::{Mesh, Vertex};
pub use names::Named;
pub use renderer::{CreationFailed, Renderer};
pub use scene::{
    Camera, ClusterCull, CullMode, DebugView, Light, Material, NormalMatrixMode, Scene,
    ShadingModel, Terms, Transform,
};
pub use vulkan::context::{ContextOptions, TeardownReport};

// The crates whose types vkphong's API uses (`glam::Vec3` in a scene, `ash::vk::Result` and
// `&ash::Device` in the Vulkan layer, `image::RgbaImage` from a render, gpu-allocator's
// errors): a user names them through vkphong and gets the versions vkphong was built with.
pub use ash;
pub use glam;
pub use gpu_allocator;
pub use image;

/// The Rust snippets of `README.md`, `docs/install.md` and `docs/tour.md`, compiled as doctests
/// so they keep building.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
#[doc = include_str!("../docs/install.md")]
#[doc = include_str!("../docs/tour.md")]
pub struct MarkdownDoctests;
