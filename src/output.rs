//! Writing PNGs without ever destroying what was there.
//!
//! [`PendingPng::create`] opens a temporary file next to the destination *before* anything is
//! rendered, so an unwritable path fails early. [`PendingPng::finish`] encodes into it and
//! renames it over the destination, which is atomic on one file system: a reader sees the old
//! file or the new one, never half of one. If anything fails, the temporary file is removed
//! and the destination is untouched.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use clap::ValueEnum;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ImageEncoder, RgbaImage};

use crate::error::{Error, Result};

/// `--png-compression`: zlib effort. `Fast` encodes a 1080p frame several times faster than
/// `Default` for files somewhat larger.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PngCompression {
    /// Fastest useful compression (the default).
    #[default]
    Fast,
    /// The `image` crate's default balance.
    Default,
    /// Smallest files, slowest.
    Best,
}

/// A PNG that is being written to a temporary file beside its destination.
pub struct PendingPng {
    destination: PathBuf,
    temporary: PathBuf,
    file: Option<File>,
}

impl PendingPng {
    /// Creates the temporary file; fails if the destination's directory is not writable or the
    /// destination is a directory.
    pub fn create(destination: &Path) -> Result<Self> {
        let io = |source| Error::Io {
            path: destination.display().to_string(),
            source,
        };
        if destination.is_dir() {
            return Err(io(std::io::Error::other("is a directory")));
        }
        let name = destination
            .file_name()
            .ok_or_else(|| io(std::io::Error::other("not a file path")))?;
        let temporary = destination.with_file_name(format!(
            ".{}.{}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::create(&temporary).map_err(io)?;
        Ok(Self {
            destination: destination.to_path_buf(),
            temporary,
            file: Some(file),
        })
    }

    /// The final path.
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// Encodes `image` into the temporary file and renames it over the destination.
    pub fn finish(mut self, image: &RgbaImage, compression: PngCompression) -> Result<()> {
        let file = self.file.take().ok_or_else(|| Error::Io {
            path: self.temporary.display().to_string(),
            source: std::io::Error::other("already written"),
        })?;
        let mut writer = BufWriter::new(file);
        write_png(&mut writer, image, compression)?;
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |source| Error::Io { path, source }
        };
        let file = writer
            .into_inner()
            .map_err(|e| io(&self.temporary)(e.into_error()))?;
        file.sync_all().map_err(io(&self.temporary))?;
        drop(file);
        std::fs::rename(&self.temporary, &self.destination).map_err(io(&self.destination))?;
        Ok(())
    }
}

/// Encodes `image` as PNG into `writer`.
///
/// `Fast` pairs the fastest deflate with the `Up` filter (one subtraction per byte);
/// `Default` and `Best` use adaptive filtering, which tries every filter on every row for
/// smaller files at several times the cost.
pub fn write_png<W: std::io::Write>(
    writer: W,
    image: &RgbaImage,
    compression: PngCompression,
) -> Result<()> {
    let (compression, filter) = match compression {
        PngCompression::Fast => (CompressionType::Fast, FilterType::Up),
        PngCompression::Default => (CompressionType::Default, FilterType::Adaptive),
        PngCompression::Best => (CompressionType::Best, FilterType::Adaptive),
    };
    PngEncoder::new_with_quality(writer, compression, filter).write_image(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )?;
    Ok(())
}

/// Encodes `image` as PNG in memory.
pub fn encode_png(image: &RgbaImage, compression: PngCompression) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    write_png(&mut bytes, image, compression)?;
    Ok(bytes)
}

impl Drop for PendingPng {
    fn drop(&mut self) {
        // Still there only if `finish` did not rename it: an error path. Best effort.
        let _ = std::fs::remove_file(&self.temporary);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("vkphong-output-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn replaces_the_destination_and_leaves_no_temporary() {
        let dir = scratch("replace");
        let path = dir.join("out.png");
        std::fs::write(&path, b"old").unwrap();
        let image = RgbaImage::from_pixel(3, 2, image::Rgba([1, 2, 3, 255]));
        PendingPng::create(&path)
            .unwrap()
            .finish(&image, PngCompression::Fast)
            .unwrap();
        assert_eq!(image::open(&path).unwrap().to_rgba8(), image);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn an_abandoned_write_leaves_the_old_file_alone() {
        let dir = scratch("abandon");
        let path = dir.join("out.png");
        std::fs::write(&path, b"old").unwrap();
        drop(PendingPng::create(&path).unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn unwritable_destinations_fail_at_create() {
        assert!(PendingPng::create(Path::new("/nonexistent-dir/out.png")).is_err());
        assert!(PendingPng::create(&std::env::temp_dir()).is_err());
    }
}
