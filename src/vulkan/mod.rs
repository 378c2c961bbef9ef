//! The explicit Vulkan layer, one concept per module.
//!
//! | module | owns |
//! |---|---|
//! | [`instance`] | `VkInstance`, `VkDebugUtilsMessengerEXT` |
//! | [`device`] | physical-device choice, `VkDevice`, `VkQueue` |
//! | [`context`] | instance + device + gpu-allocator `Allocator` |
//! | [`gpu`] | nothing: the [`gpu::Destroy`] trait, its [`gpu::Gpu`] argument, the [`gpu::Live`] guard |
//! | [`memory`] | `VkBuffer`, `VkImage`, `VkImageView` and their allocations |
//! | [`mesh`] | vertex and index buffers, staged upload |
//! | [`pipeline`] | shader modules, `VkDescriptorSetLayout`, `VkPipelineLayout`, `VkPipeline` |
//! | [`shading`] | pipelines by key, uniform buffers, `VkDescriptorPool`, `VkDescriptorSet` |
//! | [`target`] | offscreen colour + depth images, readback buffer |
//! | [`barriers`] | nothing: image barriers and `vkCmdPipelineBarrier2` |
//! | [`draw`] | nothing: recording the Phong draw (layouts, clears, bindings, draws) |
//! | [`readback`] | nothing: recording the copy of a colour image into a readback buffer |
//! | [`one_time`] | `VkCommandPool`, `VkCommandBuffer`, `VkFence`: record, submit, wait |
//! | [`timestamps`] | `VkQueryPool` of GPU timestamps |
//! | [`pipeline_cache`] | `VkPipelineCache` and its file |
//! | [`surface`] | `VkSurfaceKHR` (the window's) |
//! | [`swapchain`] | `VkSwapchainKHR`, its image views and render-finished semaphores, depth image |
//! | [`faults`] | nothing: test-only hooks (a GPU that never finishes, lost device, lost surface) |
//! | [`frames`] | per frame in flight: `VkCommandPool` + buffer, `VkFence`, image-available `VkSemaphore` |
//!
//! Every module here is public, on purpose: this layer is what a student reads the crate for,
//! module by module, and the course's stages (`examples/`) build on its [`memory`] buffers and
//! images and on [`gpu::Destroy`]. It is the crate's lowest level and follows the renderer's
//! needs: before 1.0 a minor version may change it (CHANGELOG.md says how), while
//! [`crate::Renderer`], [`crate::Scene`] and the window's `run` are the API to build on.
//!
//! # How objects are destroyed: one pattern
//!
//! - **One trait.** Every device object (buffer, image, mesh, target, pipeline, swapchain,
//!   frame slot, …) implements [`gpu::Destroy`]: `unsafe fn destroy(self, gpu: &mut Gpu)`.
//!   It consumes the object, so it cannot be used afterwards, and [`gpu::Gpu`] carries the
//!   device and the allocator, so every object is destroyed with the same argument.
//! - **One safety contract**, on the trait: the caller guarantees that the GPU has finished
//!   with the object and that it came from this device and allocator. Each call is an
//!   `unsafe { x.destroy(&mut gpu) }` block whose `// SAFETY:` line says why the GPU is done
//!   with it (a fence waited for, the device idle, never submitted).
//! - **One guard.** Each such object carries a [`gpu::Live`] token. Dropped without `destroy`,
//!   it logs an error naming the type and counts in [`gpu::undestroyed`], which every
//!   [`context::TeardownReport`] reports as `undestroyed_objects` and the tests assert to be 0.
//! - **One way to clean up a half-built object** ([`gpu::build`], [`gpu::then`]): what is
//!   built so far is destroyed through the same `Destroy`, and the error comes back. The owners
//!   (the renderer's and the presenter's `Parts`) follow the same rule: their struct exists
//!   with its later parts empty, and a failure calls their own `destroy`. The roots (instance,
//!   device, surface) exist before any `Gpu` can: [`context::Context`]'s constructors destroy
//!   the roots built so far themselves, in reverse.
//! - **One wait.** Waiting for the whole device is one helper, `device::wait_idle`: an owner's
//!   teardown calls it once, first ([`context::Context::destroy`] does not wait again), and so
//!   does each change that replaces what frames in flight may still use; a frame that goes
//!   well waits only for its own fence.
//!
//! The family of signatures, then: device objects `Destroy::destroy(self, &mut Gpu)`; roots
//! `destroy(self)`; owners `destroy(self) -> TeardownReport`.

pub mod barriers;
pub mod context;
pub mod device;
pub mod draw;
pub mod faults;
pub mod frames;
pub mod gpu;
pub mod instance;
pub mod memory;
pub mod mesh;
pub mod one_time;
pub mod pipeline;
pub mod pipeline_cache;
pub mod readback;
pub mod shading;
#[cfg(feature = "window")]
pub mod surface;
#[cfg(feature = "window")]
pub mod swapchain;
pub mod target;
pub mod timestamps;

/// How long to wait for the GPU before giving up with `VK_TIMEOUT`: a hung driver becomes an
/// error message instead of a hang. Generous, because a slow frame is not a hung one: on a CPU
/// driver a large target takes seconds, and many times that on a machine busy with other work
/// (docs/performance.md#numbers-behind-code-comments).
pub const FENCE_TIMEOUT_NS: u64 = 120_000_000_000;
