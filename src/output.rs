//! Writing image files without ever destroying what was there.
//!
//! [`PendingImage::create`] checks the destination's extension ([`ImageFormat`]) and opens a
//! temporary file next to it *before* anything is rendered, so an unwritable path or an
//! unknown format fails early. [`PendingImage::finish`] encodes into it and
//! renames it over the destination, which is atomic on one file system: a reader sees the old
//! file or the new one, never half of one. If anything fails, the temporary file is removed
//! and the destination is untouched.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use image::codecs::bmp::BmpEncoder;
use image::codecs::jpeg::JpegEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::codecs::tga::TgaEncoder;
use image::{DynamicImage, ImageEncoder, RgbaImage};

use crate::error::{Error, Result};
use crate::names::{self, Named};

/// `--png-compression`: zlib effort. `Fast` encodes a 1080p frame several times faster than
/// `Default` for files somewhat larger.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PngCompression {
    /// Fastest useful compression (the default).
    #[default]
    Fast,
    /// The `image` crate's default balance.
    Default,
    /// Smallest files, slowest.
    Best,
}

impl Named for PngCompression {
    const ALL: &'static [Self] = &[
        PngCompression::Fast,
        PngCompression::Default,
        PngCompression::Best,
    ];

    fn name(self) -> &'static str {
        match self {
            PngCompression::Fast => "fast",
            PngCompression::Default => "default",
            PngCompression::Best => "best",
        }
    }

    fn help(self) -> &'static str {
        match self {
            PngCompression::Fast => "Fastest useful compression (the default)",
            PngCompression::Default => "The `image` crate's default balance",
            PngCompression::Best => "Smallest files, slowest",
        }
    }
}

names::impl_from_str_and_display!(PngCompression);

/// The file formats `--out` can write, chosen by the file's extension (case-insensitive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// `.png`: lossless, RGBA (the default, and what the tests compare).
    Png,
    /// `.jpg` / `.jpeg`: lossy (quality 95), RGB: the alpha channel is dropped.
    Jpeg,
    /// `.bmp`: lossless, RGBA.
    Bmp,
    /// `.tga`: lossless, RGBA.
    Tga,
    /// `.ppm`: lossless, binary RGB (P6): the alpha channel is dropped.
    Ppm,
}

/// The extensions [`ImageFormat::from_path`] knows, for error messages and `--help`.
pub const EXTENSIONS: &str = ".png, .jpg/.jpeg, .bmp, .tga or .ppm";

impl ImageFormat {
    /// The format `path`'s extension names; an error (naming the path) for any other.
    pub fn from_path(path: &Path) -> Result<Self> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let format = match extension.as_deref() {
            Some("png") => ImageFormat::Png,
            Some("jpg" | "jpeg") => ImageFormat::Jpeg,
            Some("bmp") => ImageFormat::Bmp,
            Some("tga") => ImageFormat::Tga,
            Some("ppm") => ImageFormat::Ppm,
            Some(other) => {
                return Err(Error::InvalidInput(format!(
                    "{}: cannot write .{other} files; use {EXTENSIONS}",
                    path.display()
                )))
            }
            None => {
                return Err(Error::InvalidInput(format!(
                    "{}: no file extension to choose the format by; use {EXTENSIONS}",
                    path.display()
                )))
            }
        };
        Ok(format)
    }
}

impl ImageFormat {
    /// The format's usual name ("PNG", "JPEG"): what messages call it.
    pub fn name(self) -> &'static str {
        match self {
            ImageFormat::Png => "PNG",
            ImageFormat::Jpeg => "JPEG",
            ImageFormat::Bmp => "BMP",
            ImageFormat::Tga => "TGA",
            ImageFormat::Ppm => "PPM",
        }
    }
}

impl std::fmt::Display for ImageFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The error for the `image` crate failing to encode `format`.
fn encoding_failed(format: ImageFormat) -> impl Fn(image::ImageError) -> Error {
    move |error| Error::Image {
        format: format.name(),
        message: error.to_string(),
    }
}

/// Who may read a [`temporary_beside`] file, once persisted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Permissions {
    /// tempfile's own: the owner only (0600 on Unix).
    Private,
    /// What `File::create` gives: 0666 less the umask on Unix.
    Users,
}

/// The folder `path` is in: its parent, or `.` for a bare file name.
pub(crate) fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder,
        _ => Path::new("."),
    }
}

/// A temporary file beside `destination` (`.NAME.XXXXXX.tmp` in its folder; tempfile's name,
/// which no other process or thread picks, removed if dropped unpersisted), to be written and
/// then persisted over it: a rename within one folder replaces the file in one step, so a
/// reader sees the old file or the new one, never half of one.
pub(crate) fn temporary_beside(
    destination: &Path,
    permissions: Permissions,
) -> std::io::Result<tempfile::NamedTempFile> {
    let name = destination
        .file_name()
        .unwrap_or_default()
        .to_string_lossy();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    if permissions == Permissions::Users {
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    }
    #[cfg(not(unix))]
    let _ = permissions;
    builder.tempfile_in(folder_of(destination))
}

/// An image file that is being written to a temporary file beside its destination
/// (tempfile's: a name no other process or thread picks, removed if the write is abandoned).
pub struct PendingImage {
    destination: PathBuf,
    format: ImageFormat,
    file: Option<tempfile::NamedTempFile>,
}

impl PendingImage {
    /// Creates the temporary file; fails if the extension names no format [`ImageFormat`]
    /// knows, if the destination's directory is not writable, or if the destination is a
    /// directory.
    pub fn create(destination: &Path) -> Result<Self> {
        let io = |source| Error::Io {
            path: destination.display().to_string(),
            cause: source,
        };
        if destination.is_dir() {
            return Err(io(std::io::Error::other("is a directory")));
        }
        destination
            .file_name()
            .ok_or_else(|| io(std::io::Error::other("not a file path")))?;
        let format = ImageFormat::from_path(destination)?;
        // The permissions File::create gives (0666 less the umask), not tempfile's private
        // 0600: the image is the user's file like any other they write.
        let file = temporary_beside(destination, Permissions::Users).map_err(io)?;
        Ok(Self {
            destination: destination.to_path_buf(),
            format,
            file: Some(file),
        })
    }

    /// The final path.
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// The format the destination's extension chose.
    pub fn format(&self) -> ImageFormat {
        self.format
    }

    /// Encodes `image` into the temporary file and renames it over the destination.
    /// `compression` applies to PNG only.
    pub fn finish(mut self, image: &RgbaImage, compression: PngCompression) -> Result<()> {
        let file = self
            .file
            .take()
            .ok_or(Error::Internal("the image file was written twice"))?;
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |source| Error::Io {
                path,
                cause: source,
            }
        };
        let temporary = file.path().to_path_buf();
        let mut writer = BufWriter::new(file);
        write_image(&mut writer, image, self.format, compression)?;
        let file = writer
            .into_inner()
            .map_err(|e| io(&temporary)(e.into_error()))?;
        file.as_file().sync_all().map_err(io(&temporary))?;
        file.persist(&self.destination)
            .map_err(|e| io(&self.destination)(e.error))?;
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
    PngEncoder::new_with_quality(writer, compression, filter)
        .write_image(
            image.as_raw(),
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(encoding_failed(ImageFormat::Png))
}

/// Encodes `image` in `format` into `writer` (`compression` applies to PNG only).
pub fn write_image<W: std::io::Write>(
    mut writer: W,
    image: &RgbaImage,
    format: ImageFormat,
    compression: PngCompression,
) -> Result<()> {
    let (width, height) = image.dimensions();
    let rgba = image::ExtendedColorType::Rgba8;
    let encoded = match format {
        ImageFormat::Png => return write_png(writer, image, compression),
        ImageFormat::Bmp => BmpEncoder::new(&mut writer).write_image(image, width, height, rgba),
        ImageFormat::Tga => TgaEncoder::new(writer).write_image(image, width, height, rgba),
        ImageFormat::Jpeg | ImageFormat::Ppm => {
            // Neither format has an alpha channel (ours is always opaque anyway).
            let rgb = DynamicImage::ImageRgba8(image.clone()).into_rgb8();
            let rgb8 = image::ExtendedColorType::Rgb8;
            if format == ImageFormat::Jpeg {
                JpegEncoder::new_with_quality(writer, 95).write_image(&rgb, width, height, rgb8)
            } else {
                PnmEncoder::new(writer)
                    .with_subtype(PnmSubtype::Pixmap(SampleEncoding::Binary))
                    .write_image(&rgb, width, height, rgb8)
            }
        }
    };
    encoded.map_err(encoding_failed(format))
}

/// Encodes `image` as PNG in memory.
pub fn encode_png(image: &RgbaImage, compression: PngCompression) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    write_png(&mut bytes, image, compression)?;
    Ok(bytes)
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
        PendingImage::create(&path)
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
        drop(PendingImage::create(&path).unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn every_extension_writes_its_own_format() {
        let dir = scratch("formats");
        let image = RgbaImage::from_fn(4, 3, |x, y| {
            image::Rgba([x as u8 * 60, y as u8 * 80, 7, 255])
        });
        for (name, format) in [
            ("a.png", image::ImageFormat::Png),
            ("b.JPG", image::ImageFormat::Jpeg),
            ("c.jpeg", image::ImageFormat::Jpeg),
            ("d.bmp", image::ImageFormat::Bmp),
            ("e.tga", image::ImageFormat::Tga),
            ("f.ppm", image::ImageFormat::Pnm),
        ] {
            let path = dir.join(name);
            PendingImage::create(&path)
                .unwrap()
                .finish(&image, PngCompression::Fast)
                .unwrap();
            let bytes = std::fs::read(&path).unwrap();
            // TGA has no magic number to guess by: decode each file as the format it must be.
            if format != image::ImageFormat::Tga {
                assert_eq!(image::guess_format(&bytes).unwrap(), format, "{name}");
            }
            let read = image::load_from_memory_with_format(&bytes, format)
                .unwrap()
                .to_rgba8();
            assert_eq!(read.dimensions(), (4, 3), "{name}");
            if format != image::ImageFormat::Jpeg {
                assert_eq!(read, image, "{name} is lossless");
            }
        }
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn unknown_extensions_fail_at_create_and_leave_nothing_behind() {
        let dir = scratch("unknown");
        for name in ["out.gif", "out", "out.png.txt"] {
            let error = PendingImage::create(&dir.join(name))
                .err()
                .unwrap()
                .to_string();
            assert!(error.contains(EXTENSIONS), "{error}");
        }
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn unwritable_destinations_fail_at_create() {
        assert!(PendingImage::create(Path::new("/nonexistent-dir/out.png")).is_err());
        assert!(PendingImage::create(&std::env::temp_dir()).is_err());
    }
}
