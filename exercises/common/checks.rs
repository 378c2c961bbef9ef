//! The switches `vkphong exercise check` runs exercise 14's program with
//! (`src/tools/exercise/vulkan.rs`): how many frames to draw, a resize halfway, and a
//! screenshot of the last frame, read back from the swapchain image; with the course's
//! validation messenger (`examples/course/checks.rs`), so that the exit status says whether the
//! layer complained. Included by `windowed.rs` as `checks`.

#![allow(dead_code)] // not every program uses every switch

use std::error::Error;
use std::path::PathBuf;

use ash::vk;
use clap::Parser;
use gpu_allocator::vulkan::Allocator;
use gpu_allocator::MemoryLocation;
use vkphong::vulkan::gpu::{Destroy, Gpu};
use vkphong::vulkan::memory::{subresource_range, Buffer};

#[path = "../../examples/course/checks.rs"]
mod course;
pub use course::{exit_code, finish, messenger_info};

type Result<T> = std::result::Result<T, Box<dyn Error>>;

#[derive(Parser)]
pub struct Switches {
    /// Stop by itself after this many frames (else run until Escape or close).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Write the last frame's swapchain image to this PNG (needs --frames).
    #[arg(long, requires = "frames")]
    pub screenshot: Option<PathBuf>,
    /// Halfway through --frames, ask the window to become WIDTHxHEIGHT.
    #[arg(long, requires = "frames", value_parser = parse_size)]
    pub resize: Option<(u32, u32)>,
}

impl Switches {
    /// The switches, from the command line (clap prints the usage and exits on a bad one).
    pub fn from_command_line() -> Switches {
        Switches::parse()
    }

    /// With `--resize`, asks the window for the new size once `frames` frames of `--frames`
    /// are drawn: only a request; the Resized event (or an out-of-date swapchain) follows.
    pub fn resize_halfway(&self, window: &winit::window::Window, frames: u64) {
        if let (Some(n), Some((width, height))) = (self.frames, self.resize) {
            if frames == n / 2 {
                let _ = window.request_inner_size(winit::dpi::PhysicalSize::new(width, height));
            }
        }
    }

    /// Whether frame `frame` (counted from 0) is the last one to draw.
    pub fn is_last(&self, frame: u64) -> bool {
        self.frames.is_some_and(|n| frame + 1 >= n)
    }
}

fn parse_size(text: &str) -> std::result::Result<(u32, u32), String> {
    let parsed = text
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)));
    match parsed {
        Some((w, h)) if (1..=16384).contains(&w) && (1..=16384).contains(&h) => Ok((w, h)),
        _ => Err(format!("`{text}`: expected WIDTHxHEIGHT, e.g. 640x480")),
    }
}

// ## The screenshot: the swapchain image copied to a host-visible buffer ---------------------

pub struct Screenshot {
    buffer: Buffer,
    extent: vk::Extent2D,
    format: vk::Format,
}

impl Screenshot {
    pub fn new(
        device: &ash::Device,
        allocator: &mut Allocator,
        extent: vk::Extent2D,
        format: vk::Format,
    ) -> Result<Screenshot> {
        let size = u64::from(extent.width) * u64::from(extent.height) * 4;
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        let location = MemoryLocation::GpuToCpu;
        let buffer = Buffer::new(device, allocator, "screenshot", size, usage, location)?;
        Ok(Screenshot {
            buffer,
            extent,
            format,
        })
    }

    /// The screenshot buffer for the last frame, when `--screenshot` asked for one.
    pub fn if_asked(
        switches: &Switches,
        last: bool,
        device: &ash::Device,
        allocator: &mut Allocator,
        extent: vk::Extent2D,
        format: vk::Format,
    ) -> Result<Option<Screenshot>> {
        if !(last && switches.screenshot.is_some()) {
            return Ok(None);
        }
        Ok(Some(Screenshot::new(device, allocator, extent, format)?))
    }

    /// Records, in place of the frame's barrier to PRESENT_SRC_KHR: colour writes → copy →
    /// present.
    pub fn record(&self, device: &ash::Device, cmd: vk::CommandBuffer, image: vk::Image) {
        let barrier = |src: (vk::PipelineStageFlags2, vk::AccessFlags2),
                       dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
                       layouts: (vk::ImageLayout, vk::ImageLayout)| {
            vk::ImageMemoryBarrier2::default()
                .src_stage_mask(src.0)
                .src_access_mask(src.1)
                .dst_stage_mask(dst.0)
                .dst_access_mask(dst.1)
                .old_layout(layouts.0)
                .new_layout(layouts.1)
                .image(image)
                .subresource_range(subresource_range(vk::ImageAspectFlags::COLOR))
        };
        let color_write = (
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
        );
        let copy_read = (
            vk::PipelineStageFlags2::COPY,
            vk::AccessFlags2::TRANSFER_READ,
        );
        let to_copy = [barrier(
            color_write,
            copy_read,
            (
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            ),
        )];
        let to_host = [vk::BufferMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::HOST)
            .dst_access_mask(vk::AccessFlags2::HOST_READ)
            .buffer(self.buffer.buffer)
            .size(vk::WHOLE_SIZE)];
        // The transition to PRESENT_SRC_KHR writes the image the copy read: an execution
        // dependency on COPY, no memory dependency.
        let copy_done = vk::PipelineStageFlags2::COPY;
        let presentation = (vk::PipelineStageFlags2::NONE, vk::AccessFlags2::NONE);
        let to_present = [barrier(
            (copy_done, vk::AccessFlags2::NONE),
            presentation,
            (
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                vk::ImageLayout::PRESENT_SRC_KHR,
            ),
        )];
        let region = vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default()
                    .aspect_mask(vk::ImageAspectFlags::COLOR)
                    .layer_count(1),
            )
            .image_extent(self.extent.into());
        let src = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
        // SAFETY: cmd is recording, outside rendering; the image and the buffer (made for
        // this extent) stay alive until the frame is done.
        unsafe {
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_copy);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            device.cmd_copy_image_to_buffer(cmd, image, src, self.buffer.buffer, &[region]);
            let dependency = vk::DependencyInfo::default().buffer_memory_barriers(&to_host);
            device.cmd_pipeline_barrier2(cmd, &dependency);
            let dependency = vk::DependencyInfo::default().image_memory_barriers(&to_present);
            device.cmd_pipeline_barrier2(cmd, &dependency);
        }
    }

    /// Writes the PNG and frees the buffer. The caller has waited for the frame.
    pub fn save(
        self,
        device: &ash::Device,
        allocator: &mut Allocator,
        path: &PathBuf,
    ) -> Result<()> {
        let mut pixels = self.buffer.mapped()?.to_vec();
        // SAFETY: the caller has waited for the frame that copied into it.
        unsafe { self.buffer.destroy(&mut Gpu { device, allocator }) };
        if self.format == vk::Format::B8G8R8A8_UNORM {
            pixels.chunks_exact_mut(4).for_each(|p| p.swap(0, 2)); // BGRA → RGBA
        }
        let (width, height) = (self.extent.width, self.extent.height);
        let image = image::RgbaImage::from_raw(width, height, pixels).ok_or("short readback")?;
        image.save(path)?;
        println!("wrote {}", path.display());
        Ok(())
    }

    pub fn destroy(self, device: &ash::Device, allocator: &mut Allocator) {
        // SAFETY: the caller has waited for the device.
        unsafe { self.buffer.destroy(&mut Gpu { device, allocator }) };
    }
}
