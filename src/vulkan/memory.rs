//! Buffers and images whose memory comes from gpu-allocator.
//!
//! Owns: one `VkBuffer` or `VkImage` (+ `VkImageView`) and its `Allocation` each. Destroyed
//! through [`Destroy`]: the view first, then the image or buffer, then its memory goes back to
//! the allocator. The allocator itself is destroyed after every allocation was freed.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator};
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result, VkContext};
use crate::vulkan::gpu::{self, Destroy, Gpu, Live};

thread_local! {
    /// The fault-injection hook's countdown (see [`fail_allocation_after`]).
    static FAIL_AFTER: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
    /// The named hook's buffer or image name and countdown (see [`fail_allocation_named`]).
    static FAIL_NAMED: std::cell::RefCell<Option<(String, usize)>> =
        const { std::cell::RefCell::new(None) };
}

/// Test hook: makes the allocation `n` allocations from now (0: the next one) made on this
/// thread by [`Buffer::new`] or [`Image::new`] fail as if the device were out of memory, then
/// turns itself off; `None` turns it off at once. Thread-local, so tests running in parallel
/// do not disturb each other. tests/gpu/faults.rs uses it to fail every allocation site in turn.
#[doc(hidden)]
pub fn fail_allocation_after(n: Option<usize>) {
    FAIL_AFTER.set(n);
}

/// Test hook: makes the allocation of the `n`-th next buffer or image named `name` (0: the
/// next one; names as in the errors, e.g. `window depth`) on this thread fail as if the
/// device were out of memory, then turns itself off; `None` turns it off at once. For sites
/// whose position among all allocations varies (`vkphong window --inject-allocation-failure`).
#[doc(hidden)]
pub fn fail_allocation_named(at: Option<(String, usize)>) {
    FAIL_NAMED.set(at);
}

/// Counts this allocation for both hooks and says whether one of them fails it.
fn injected_failure(name: &str) -> bool {
    let counted = FAIL_AFTER.with(|left| match left.get() {
        Some(0) => {
            left.set(None);
            true
        }
        Some(n) => {
            left.set(Some(n - 1));
            false
        }
        None => false,
    });
    let named = FAIL_NAMED.with_borrow_mut(|hook| match hook {
        Some((wanted, 0)) if wanted == name => {
            *hook = None;
            true
        }
        Some((wanted, n)) if wanted == name => {
            *n -= 1;
            false
        }
        _ => false,
    });
    counted || named
}

/// Allocates through gpu-allocator, unless a fault-injection hook says this one fails.
/// Errors name the buffer or image and its size.
fn allocate(allocator: &mut Allocator, desc: &AllocationCreateDesc) -> Result<Allocation> {
    let result = if injected_failure(desc.name) {
        Err(gpu_allocator::AllocationError::OutOfMemory)
    } else {
        allocator.allocate(desc)
    };
    result.map_err(|cause| Error::Allocation {
        what: desc.name.to_string(),
        bytes: Some(desc.requirements.size),
        cause,
    })
}

/// [`Buffer::mapped`] or [`Buffer::write`] on a buffer allocated in GPU-only memory: every
/// buffer the CPU touches is created with a host-visible [`MemoryLocation`], so this is a
/// bug in the code that created it.
const NOT_HOST_VISIBLE: Error =
    Error::Internal("a buffer the CPU reads or writes is not host-visible");

/// A buffer and its memory.
pub struct Buffer {
    /// The `VkBuffer`.
    pub buffer: vk::Buffer,
    /// Its memory; host-visible ones are persistently mapped by gpu-allocator.
    pub allocation: Allocation,
    /// Size in bytes.
    pub size: vk::DeviceSize,
    live: Live,
}

impl Buffer {
    /// Creates a buffer of `size` bytes and binds memory from `location`:
    /// `GpuOnly` for vertex/index data, `CpuToGpu` for staging and uniforms, `GpuToCpu` for
    /// readback.
    pub fn new(
        device: &ash::Device,
        allocator: &mut Allocator,
        name: &str,
        size: vk::DeviceSize,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Self> {
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            // Only the graphics queue family touches it, so no ownership transfers are needed.
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: `device` is a live VkDevice; `info` is a local with no pointers (exclusive
        // sharing: no queue family list).
        let buffer = unsafe { device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let buffer = Self {
            buffer,
            allocation: Allocation::default(),
            size,
            live: Live::new("Buffer"),
        };
        gpu::build(buffer, &mut Gpu { device, allocator }, |buffer, gpu| {
            // SAFETY: the buffer was just created from this device.
            let requirements = unsafe { device.get_buffer_memory_requirements(buffer.buffer) };
            buffer.allocation = allocate(
                gpu.allocator,
                &AllocationCreateDesc {
                    name,
                    requirements,
                    location,
                    linear: true,
                    allocation_scheme: AllocationScheme::GpuAllocatorManaged,
                },
            )?;
            let allocation = &buffer.allocation;
            // SAFETY: memory and offset come from an allocation made for these requirements.
            unsafe {
                device.bind_buffer_memory(buffer.buffer, allocation.memory(), allocation.offset())
            }
            .vk("vkBindBufferMemory")
        })
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> Result<&[u8]> {
        self.allocation.mapped_slice().ok_or(NOT_HOST_VISIBLE)
    }

    /// Copies `bytes` to the start of a host-visible buffer.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let mapped = self.allocation.mapped_slice_mut().ok_or(NOT_HOST_VISIBLE)?;
        mapped[..bytes.len()].copy_from_slice(bytes);
        Ok(())
    }
}

impl Destroy for Buffer {
    /// Destroys the buffer and returns its memory to the allocator (a half-built buffer's
    /// empty allocation is skipped).
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract: the GPU is done with the buffer.
        unsafe { gpu.device.destroy_buffer(self.buffer, None) };
        free(gpu.allocator, self.allocation, "buffer");
        self.live.destroyed();
    }
}

/// Returns `allocation` to `allocator`; an empty one (a half-built object's) is skipped by
/// gpu-allocator. Freeing only fails for an allocation from another allocator, a bug worth
/// seeing in the log.
fn free(allocator: &mut Allocator, allocation: Allocation, what: &str) {
    if let Err(error) = allocator.free(allocation) {
        log::error!("freeing {what} memory failed: {error}");
    }
}

/// A 2D image, its memory and one view of it.
pub struct Image {
    /// The `VkImage`.
    pub image: vk::Image,
    /// A view of the whole image (what attachments bind).
    pub view: vk::ImageView,
    /// Its memory.
    pub allocation: Allocation,
    /// The pixel format.
    pub format: vk::Format,
    /// Width and height.
    pub extent: vk::Extent2D,
    live: Live,
}

impl Image {
    /// Creates a `GpuOnly` 2D image with one mip level and a view of it.
    pub fn new(
        device: &ash::Device,
        allocator: &mut Allocator,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Self> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(extent.into())
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            // OPTIMAL: the driver picks the memory layout; we only reach the pixels through
            // copies, never through a mapped pointer.
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: `device` is a live VkDevice; `info` is a local with no pointers (exclusive
        // sharing: no queue family list).
        let image = unsafe { device.create_image(&info, None) }.vk("vkCreateImage")?;
        let image = Self {
            image,
            view: vk::ImageView::null(),
            allocation: Allocation::default(),
            format,
            extent,
            live: Live::new("Image"),
        };
        gpu::build(image, &mut Gpu { device, allocator }, |image, gpu| {
            // SAFETY: the image was just created from this device.
            let requirements = unsafe { device.get_image_memory_requirements(image.image) };
            let desc = AllocationCreateDesc {
                name,
                requirements,
                location: MemoryLocation::GpuOnly,
                linear: false,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            };
            image.allocation = allocate(gpu.allocator, &desc)?;
            let allocation = &image.allocation;
            // SAFETY: memory and offset come from an allocation made for these requirements.
            unsafe {
                device.bind_image_memory(image.image, allocation.memory(), allocation.offset())
            }
            .vk("vkBindImageMemory")?;
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image.image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(format)
                .subresource_range(subresource_range(aspect));
            // SAFETY: the image is bound to memory and outlives the view.
            image.view =
                unsafe { device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
            Ok(())
        })
    }
}

impl Destroy for Image {
    /// Destroys the view, then the image, then returns its memory (a half-built image's null
    /// view and empty allocation are skipped).
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract: the GPU is done with the image and
        // its view; vkDestroyImageView ignores VK_NULL_HANDLE.
        unsafe {
            gpu.device.destroy_image_view(self.view, None);
            gpu.device.destroy_image(self.image, None);
        }
        free(gpu.allocator, self.allocation, "image");
        self.live.destroyed();
    }
}

/// The whole of a single-mip, single-layer image.
pub fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(1)
        .layer_count(1)
}
