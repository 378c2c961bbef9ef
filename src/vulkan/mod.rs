//! The explicit Vulkan layer, one concept per module.
//!
//! | module | owns |
//! |---|---|
//! | [`instance`] | `VkInstance`, `VkDebugUtilsMessengerEXT` |
//! | [`device`] | physical-device choice, `VkDevice`, `VkQueue` |
//! | [`context`] | instance + device + gpu-allocator `Allocator` |
//! | [`memory`] | `VkBuffer`, `VkImage`, `VkImageView` and their allocations |
//! | [`mesh`] | vertex and index buffers, staged upload |
//! | [`pipeline`] | shader modules, `VkDescriptorSetLayout`, `VkPipelineLayout`, `VkPipeline` |
//! | [`shading`] | pipelines by key, uniform buffers, `VkDescriptorPool`, `VkDescriptorSet` |
//! | [`target`] | offscreen colour + depth images, readback buffer |
//! | [`commands`] | `VkCommandPool`, `VkCommandBuffer`, `VkFence`; recording the draw |
//! | [`timestamps`] | `VkQueryPool` of GPU timestamps |
//! | [`pipeline_cache`] | `VkPipelineCache` and its file |
//! | [`surface`] | `VkSurfaceKHR` (the window's) |
//! | [`swapchain`] | `VkSwapchainKHR`, its image views and render-finished semaphores, depth image |
//! | [`frames`] | per frame in flight: `VkCommandPool` + buffer, `VkFence`, image-available `VkSemaphore` |

pub mod commands;
pub mod context;
pub mod device;
pub mod frames;
pub mod instance;
pub mod memory;
pub mod mesh;
pub mod pipeline;
pub mod pipeline_cache;
pub mod shading;
pub mod surface;
pub mod swapchain;
pub mod target;
pub mod timestamps;
