//! The window's engine drawing offscreen: the student's program drawn into an image for
//! `--exercise`'s difference, on the device that draws the window.
//!
//! Owns nothing beyond one call: an [`OffscreenTarget`] made for the call and retired to the
//! engine after it (destroyed at once: every submission was waited for).

use ash::vk;
use image::RgbaImage;

use crate::engine::Engine;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::shaders::FragmentShader;
use crate::vulkan::readback::{record_copy_to_readback, ImageUse};
use crate::vulkan::target::{OffscreenTarget, OFFSCREEN_FORMAT};

/// Draws `scene` into a new `extent`-sized target with the engine's scene draw, through the
/// upload commands and slot 0's uniforms (the caller waited for every slot), and reads it
/// back.
pub(super) fn render(
    engine: &mut Engine,
    scene: &Scene,
    extent: vk::Extent2D,
) -> Result<RgbaImage> {
    let target = {
        let gpu = engine.context.gpu();
        OffscreenTarget::new(gpu.device, gpu.allocator, extent)?
    };
    let drawn = draw(engine, scene, &target);
    let image = drawn.and_then(|()| read(&target));
    engine.retire(target);
    image
}

fn draw(engine: &mut Engine, scene: &Scene, target: &OffscreenTarget) -> Result<()> {
    let extent = target.extent();
    let aspect = extent.width as f32 / extent.height as f32;
    let scene_draw =
        engine.prepare_scene(0, scene, FragmentShader::Phong, (OFFSCREEN_FORMAT, aspect))?;
    let device = engine.context.device.device.clone();
    let queue = engine.context.device.queue;
    let upload = engine.upload.take().ok_or(Error::Internal(
        "the engine's upload commands are missing after it was built",
    ))?;
    let recorded = upload.begin(&device).and_then(|cmd| {
        let area = vk::Rect2D::default().extent(extent);
        let draw_target = target.draw_target();
        let drawn = (&scene_draw, scene);
        engine.record_scene(cmd, drawn, (&draw_target, area), None, &mut |_| {})?;
        let (color, buffer) = (target.color.image, target.readback.buffer);
        let last_use = ImageUse::ColorAttachment;
        record_copy_to_readback(&device, cmd, color, extent, buffer, last_use);
        upload.submit_and_wait(&device, queue)
    });
    engine.upload = Some(upload);
    recorded
}

/// The target's readback buffer as an image. Its submission has finished.
fn read(target: &OffscreenTarget) -> Result<RgbaImage> {
    let extent = target.extent();
    let len = extent.width as usize * extent.height as usize * 4;
    let bytes = target.readback.mapped()?[..len].to_vec();
    // `bytes` has exactly width × height pixels, so `from_raw` accepts it.
    RgbaImage::from_raw(extent.width, extent.height, bytes)
        .ok_or(Error::Internal("the readback image has the wrong size"))
}
