//! Rendering many frames to PNG files: the strictly serial loop, and the overlapped one.
//!
//! Serial: render (draw + copy + wait), encode, write; then the next frame. Overlapped: the
//! renderer's two frame slots let the GPU draw frame i + 1 while frame i is read back, and a
//! second thread encodes and writes it ([`Renderer::render_sequence`]).

use std::path::{Path, PathBuf};
use std::sync::mpsc;

use image::RgbaImage;

use crate::error::{Error, Result};
use crate::output::{PendingImage, PngCompression};
use crate::renderer::Renderer;
use crate::scene::Scene;

/// `OUT.png` → `OUT-0007.png`.
pub fn numbered(path: &Path, index: usize) -> PathBuf {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let extension = path
        .extension()
        .map_or("png".into(), |e| e.to_string_lossy());
    path.with_file_name(format!("{stem}-{index:04}.{extension}"))
}

/// `frames` copies of `scene`, the model turned about Y by 360°·i/frames in frame i.
pub fn turntable(scene: &Scene, frames: usize) -> impl Iterator<Item = Scene> + '_ {
    (0..frames).map(move |i| {
        let mut frame = scene.clone();
        frame.model.rotate_degrees.y += 360.0 * i as f32 / frames as f32;
        frame
    })
}

/// Called once per file written, in the order of the paths: a progress bar's step.
pub type Written<'a> = &'a (dyn Fn() + Sync);

/// Renders each scene to the matching path, one after the other.
pub fn render_serial(
    renderer: &mut Renderer,
    scenes: impl Iterator<Item = Scene>,
    size: (u32, u32),
    paths: &[PathBuf],
    compression: PngCompression,
    written: Written<'_>,
) -> Result<()> {
    for (scene, path) in scenes.zip(paths) {
        let image = renderer.render(&scene, size.0, size.1)?;
        PendingImage::create(path)?.finish(&image, compression)?;
        written();
    }
    Ok(())
}

/// Renders each scene to the matching path, drawing the next frame while a second thread
/// encodes and writes the previous one.
pub fn render_overlapped(
    renderer: &mut Renderer,
    scenes: impl Iterator<Item = Scene>,
    size: (u32, u32),
    paths: &[PathBuf],
    compression: PngCompression,
    written: Written<'_>,
) -> Result<()> {
    std::thread::scope(|scope| {
        // Capacity 1: at most one finished frame waits for the encoder, so memory stays
        // bounded and a slow disk slows rendering down instead of piling up images.
        let (sender, receiver) = mpsc::sync_channel::<(usize, RgbaImage)>(1);
        let encoder = scope.spawn(move || -> Result<()> {
            for (index, image) in receiver {
                let path = paths
                    .get(index)
                    .ok_or_else(|| Error::InvalidInput(format!("no path for frame {index}")))?;
                PendingImage::create(path)?.finish(&image, compression)?;
                written();
            }
            Ok(())
        });
        let rendered = renderer.render_sequence(scenes, size.0, size.1, |index, image| {
            sender
                .send((index, image))
                // The encoder only stops receiving after an error of its own, which
                // `encoded?` below reports instead.
                .map_err(|_| Error::Internal("the image encoder thread stopped"))
        });
        drop(sender);
        let encoded = encoder
            .join()
            .unwrap_or(Err(Error::Internal("the image encoder thread panicked")));
        // The encoder's own error explains a failed send better than the send does.
        encoded?;
        rendered
    })
}
