//! Exercise 14: a frame loop that stops for good when the window is resized (the task is in
//! `README.md` beside this file). Stage 4's frame loop, two frames in flight, drawing the
//! course's sphere in a resizable window; the Vulkan objects, the commands of a frame and the
//! clean-up are stage 5's (without depth), in `exercises/common/windowed.rs`.
//!
//! `vkphong exercise check 14` builds it and runs it in a window with the validation layer
//! and synchronization validation on and a timeout, asks the window for a new size halfway,
//! and compares its last frame with the CPU oracle's.

#[path = "../common/windowed.rs"]
mod windowed;

use ash::vk;
use vkphong::Scene;
use windowed::{checks, window, Result, Vulkan, GPU_TIMEOUT_NS, MAX_FRAMES_IN_FLIGHT};
use winit::dpi::PhysicalSize;

fn main() -> std::process::ExitCode {
    checks::exit_code(run())
}

fn run() -> Result<()> {
    let switches = checks::Switches::from_command_line();
    let scene = windowed::sphere_scene()?;
    let title = "exercises/14-frames-in-flight";
    let frames = window::run(title, true, switches.frames, |window| {
        let vulkan = Vulkan::new(window, &scene)?;
        Ok(Course {
            scene,
            switches,
            vulkan,
        })
    })?;
    checks::finish(frames)
}

struct Course {
    scene: Scene,
    /// The checker's switches (`exercises/common/checks.rs`).
    switches: checks::Switches,
    vulkan: Vulkan,
}

impl window::Stage for Course {
    fn draw(&mut self, frame: window::Frame) -> Result<bool> {
        let size = frame.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(false); // minimised: a swapchain cannot have a zero extent (Vulkan rule)
        }
        let (switches, last) = (&self.switches, frame.last);
        let drawn = draw_frame(&mut self.vulkan, &self.scene, switches, last, size)?;
        if drawn {
            self.vulkan.after_frame(switches, &frame)?;
        }
        Ok(drawn)
    }

    fn close(self) {
        self.vulkan.destroy();
    }
}

/// Draws one frame: wait, acquire, record, submit, present. Returns false when nothing was
/// drawn (the swapchain was rebuilt; the next call draws this frame).
fn draw_frame(
    vulkan: &mut Vulkan,
    scene: &Scene,
    switches: &checks::Switches,
    last: bool,
    size: PhysicalSize<u32>,
) -> Result<bool> {
    let slot = vulkan.current;
    let (device, fence) = (vulkan.device.clone(), vulkan.frames[slot].in_flight);
    // 1. Wait until this slot's previous submission (two frames ago) has finished: then its
    //    command buffer, its uniform buffer and its acquire semaphore are free.
    // SAFETY: the fence belongs to this device; only this thread uses it.
    unsafe { device.wait_for_fences(&[fence], true, GPU_TIMEOUT_NS)? };
    // The fence goes back to unsignalled, for this frame's submission to signal.
    // SAFETY: the wait above means no pending submission uses the fence.
    unsafe { device.reset_fences(&[fence])? };

    // 2. The window's size is not the swapchain's any more (inner_size() against the
    //    extent, every frame): rebuild, and draw this frame on the next call.
    let extent = vulkan.swapchain.extent;
    if (extent.width, extent.height) != (size.width, size.height) {
        vulkan.recreate_swapchain(size, "the window was resized")?;
        return Ok(false);
    }

    // 3. Acquire: which swapchain image to draw into; `image_available` is signalled when it
    //    may be written.
    let image_available = vulkan.frames[slot].image_available;
    // SAFETY: the semaphore has no pending signal (its last wait was in the submission the
    //    fence covered); the swapchain is alive.
    let acquired = unsafe {
        vulkan.swapchain_loader.acquire_next_image(
            vulkan.swapchain.handle,
            GPU_TIMEOUT_NS,
            image_available,
            vk::Fence::null(),
        )
    };
    let (image_index, suboptimal) = match acquired {
        Ok(result) => result,
        Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
            vulkan.recreate_swapchain(size, "acquire: out of date")?;
            return Ok(false);
        }
        Err(error) => return Err(error.into()),
    };
    let image = image_index as usize;
    vulkan.prepare(scene, switches, (slot, image, last))?;
    let presented = submit_and_present(vulkan, slot, image_index)?;
    vulkan.current = (slot + 1) % MAX_FRAMES_IN_FLIGHT;
    if suboptimal || !presented {
        vulkan.recreate_swapchain(size, "the swapchain is suboptimal or out of date")?;
    }
    Ok(true)
}

/// Steps 4 and 5: submit, waiting for `image_available` before writing colour, signalling
/// the image's `render_finished` for the present and the slot's fence for the CPU; present.
/// Returns false when the present found the swapchain suboptimal or out of date (an
/// outcome, not an error).
fn submit_and_present(vulkan: &mut Vulkan, slot: usize, image_index: u32) -> Result<bool> {
    let frame = &vulkan.frames[slot];
    let render_finished = vulkan.swapchain.render_finished[image_index as usize];
    let waits = [vk::SemaphoreSubmitInfo::default()
        .semaphore(frame.image_available)
        .stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)];
    let signals = [vk::SemaphoreSubmitInfo::default()
        .semaphore(render_finished)
        .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
    let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(frame.cmd)];
    let submit = vk::SubmitInfo2::default()
        .wait_semaphore_infos(&waits)
        .command_buffer_infos(&buffers)
        .signal_semaphore_infos(&signals);
    // SAFETY: cmd is fully recorded; `image_available` has the acquire's signal pending;
    //    `render_finished` is free because its image was acquired again. One thread uses
    //    the queue.
    unsafe { (vulkan.device).queue_submit2(vulkan.queue, &[submit], frame.in_flight)? };
    let (waits, swapchains, indices) =
        ([render_finished], [vulkan.swapchain.handle], [image_index]);
    let info = vk::PresentInfoKHR::default()
        .wait_semaphores(&waits)
        .swapchains(&swapchains)
        .image_indices(&indices);
    // SAFETY: the image was acquired and the submission above signals the semaphore.
    match unsafe { vulkan.swapchain_loader.queue_present(vulkan.queue, &info) } {
        Ok(suboptimal) => Ok(!suboptimal),
        Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false),
        Err(error) => Err(error.into()),
    }
}
