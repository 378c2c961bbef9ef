//! The image comparator: a rendered image against the oracle's [`Reference`], with a
//! documented [`Tolerance`].
//!
//! Interior pixels must match to within a couple of 8-bit steps: the GPU evaluates the same
//! equation in f32 and rounds to UNORM, so it may differ by rounding, never by a term. Edge
//! pixels (see [`PixelClass`]) are not compared at all, because a sub-pixel difference in
//! rasterization may legitimately change them completely; instead their number is bounded, so
//! a reference cannot pass a wrong image by calling everything an edge.
//!
//! [`check`] is what an image test calls: on failure it writes the actual, expected and diff
//! images under `target/image-tests/` and returns a message naming them.

use std::fmt;
use std::path::{Path, PathBuf};

use image::{Rgba, RgbaImage};

use crate::check::oracle::{PixelClass, Reference};

/// How far an image may be from its reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Largest allowed difference, in 8-bit steps, in any channel of any Interior pixel.
    pub max_channel_error: u8,
    /// Largest allowed fraction of *all* pixels that the reference classes Edge (and so
    /// exempts). Bounds how much of the image goes unjudged.
    pub max_edge_fraction: f64,
}

impl Tolerance {
    /// 2/255 per channel on every Interior pixel; at most 20% of the image may be Edge.
    ///
    /// Two steps allow for f32 versus f64 arithmetic and for the rounding of a value that lies
    /// near a half step; a missing or wrong Phong term is many steps off over many pixels.
    pub const STRICT: Tolerance = Tolerance {
        max_channel_error: 2,
        max_edge_fraction: 0.2,
    };
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance::STRICT
    }
}

/// The outcome of comparing one image with its reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Width of the actual image.
    pub width: u32,
    /// Height of the actual image.
    pub height: u32,
    /// Size of the reference image; a mismatch fails the comparison.
    pub expected_size: (u32, u32),
    /// Pixels compared strictly.
    pub interior_pixels: usize,
    /// Pixels exempted as Edge.
    pub edge_pixels: usize,
    /// Largest channel difference over the interior pixels.
    pub max_error: u8,
    /// 99.9th percentile, over interior pixels, of each pixel's largest channel difference.
    pub p999_error: u8,
    /// Interior pixels over the tolerance.
    pub failing_pixels: usize,
    /// The first failing pixel in row order: x, y, actual, expected.
    pub first_failure: Option<(u32, u32, [u8; 4], [u8; 4])>,
}

impl Comparison {
    /// Whether the sizes match, no interior pixel is over the tolerance, and the Edge
    /// fraction is within its bound.
    pub fn passed(&self, tolerance: Tolerance) -> bool {
        self.sizes_match()
            && self.failing_pixels == 0
            && self.edge_fraction() <= tolerance.max_edge_fraction
    }

    /// Edge pixels as a fraction of all pixels (0 for an empty image).
    pub fn edge_fraction(&self) -> f64 {
        let total = self.width as usize * self.height as usize;
        if total == 0 {
            0.0
        } else {
            self.edge_pixels as f64 / total as f64
        }
    }

    fn sizes_match(&self) -> bool {
        (self.width, self.height) == self.expected_size
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (expected_width, expected_height) = self.expected_size;
        if !self.sizes_match() {
            return write!(
                f,
                "size mismatch: actual {}×{}, expected {expected_width}×{expected_height}",
                self.width, self.height
            );
        }
        write!(
            f,
            "{}×{}: {} interior pixels, max error {}, p99.9 {}, {} over tolerance; {} edge pixels ({:.1}%)",
            self.width,
            self.height,
            self.interior_pixels,
            self.max_error,
            self.p999_error,
            self.failing_pixels,
            self.edge_pixels,
            100.0 * self.edge_fraction(),
        )?;
        if let Some((x, y, actual, expected)) = self.first_failure {
            write!(
                f,
                "; first failure at ({x}, {y}): actual {actual:?}, expected {expected:?}"
            )?;
        }
        Ok(())
    }
}

/// Largest difference of one channel of one pixel.
fn pixel_error(a: &Rgba<u8>, b: &Rgba<u8>) -> u8 {
    (0..4).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0)
}

/// Compares `actual` with the reference image, pixel by pixel, judging only Interior pixels.
pub fn compare(actual: &RgbaImage, reference: &Reference, tolerance: Tolerance) -> Comparison {
    let expected = &reference.image;
    let mut comparison = Comparison {
        width: actual.width(),
        height: actual.height(),
        expected_size: expected.dimensions(),
        interior_pixels: 0,
        edge_pixels: 0,
        max_error: 0,
        p999_error: 0,
        failing_pixels: 0,
        first_failure: None,
    };
    if !comparison.sizes_match() {
        return comparison;
    }
    let mut histogram = [0usize; 256];
    for ((x, y, a), (i, e)) in actual.enumerate_pixels().zip(expected.pixels().enumerate()) {
        if reference.classes.get(i) == Some(&PixelClass::Edge) {
            comparison.edge_pixels += 1;
            continue;
        }
        let error = pixel_error(a, e);
        comparison.interior_pixels += 1;
        comparison.max_error = comparison.max_error.max(error);
        histogram[usize::from(error)] += 1;
        if error > tolerance.max_channel_error {
            comparison.failing_pixels += 1;
            comparison.first_failure.get_or_insert((x, y, a.0, e.0));
        }
    }
    comparison.p999_error = percentile(&histogram, 0.999);
    comparison
}

/// The smallest error `e` such that at least `fraction` of the samples are ≤ `e`.
fn percentile(histogram: &[usize; 256], fraction: f64) -> u8 {
    let total: usize = histogram.iter().sum();
    let wanted = (fraction * total as f64).ceil() as usize;
    let mut seen = 0;
    for (error, &count) in histogram.iter().enumerate() {
        seen += count;
        if seen >= wanted.max(1) {
            return error as u8;
        }
    }
    0
}

/// Compares, and on failure writes `{name}-actual.png`, `{name}-expected.png` and
/// `{name}-diff.png` under `target/image-tests/`, returning a message with the summary and the
/// paths.
///
/// The target directory is `$CARGO_TARGET_DIR` if set (relative to the crate root if
/// relative), else the crate's `target/`. In the diff, each channel is the absolute difference
/// ×16; Edge pixels are tinted blue and failing pixels are solid red.
pub fn check(
    name: &str,
    actual: &RgbaImage,
    reference: &Reference,
    tolerance: Tolerance,
) -> Result<Comparison, String> {
    let comparison = compare(actual, reference, tolerance);
    if comparison.passed(tolerance) {
        return Ok(comparison);
    }
    let mut message = format!("image test {name} failed: {comparison}");
    if comparison.edge_fraction() > tolerance.max_edge_fraction {
        message += &format!(
            " (more than the {:.1}% allowed)",
            100.0 * tolerance.max_edge_fraction
        );
    }
    match write_failure_images(name, actual, reference, tolerance) {
        Ok(paths) => {
            message += "; wrote";
            for path in paths {
                message += &format!(" {}", path.display());
            }
        }
        Err(error) => message += &format!("; could not write the images: {error}"),
    }
    Err(message)
}

/// `target/image-tests/`, see [`check`].
fn image_test_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(target)
        .join("image-tests")
}

fn write_failure_images(
    name: &str,
    actual: &RgbaImage,
    reference: &Reference,
    tolerance: Tolerance,
) -> Result<[PathBuf; 3], String> {
    let dir = image_test_dir();
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let paths = ["actual", "expected", "diff"].map(|kind| dir.join(format!("{name}-{kind}.png")));
    let diff = diff_image(actual, reference, tolerance);
    for (image, path) in [actual, &reference.image, &diff].into_iter().zip(&paths) {
        image
            .save(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(paths)
}

/// The picture of where two images differ, over the area they have in common.
fn diff_image(actual: &RgbaImage, reference: &Reference, tolerance: Tolerance) -> RgbaImage {
    let expected = &reference.image;
    let width = actual.width().min(expected.width());
    let height = actual.height().min(expected.height());
    RgbaImage::from_fn(width, height, |x, y| {
        let (a, e) = (actual.get_pixel(x, y), expected.get_pixel(x, y));
        let amplified = |c: usize| a[c].abs_diff(e[c]).saturating_mul(16);
        let index = y as usize * expected.width() as usize + x as usize;
        match reference.classes.get(index) {
            Some(PixelClass::Edge) => Rgba([amplified(0) / 2, amplified(1) / 2, 160, 255]),
            _ if pixel_error(a, e) > tolerance.max_channel_error => Rgba([255, 0, 0, 255]),
            _ => Rgba([amplified(0), amplified(1), amplified(2), 255]),
        }
    })
}

/// The largest channel difference between two images, or `None` if their sizes differ. For
/// comparing two GPU images (one device against another, or a render against itself).
pub fn max_difference(a: &RgbaImage, b: &RgbaImage) -> Option<u8> {
    if a.dimensions() != b.dimensions() {
        return None;
    }
    Some(
        (a.pixels().zip(b.pixels()))
            .map(|(p, q)| pixel_error(p, q))
            .max()
            .unwrap_or(0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::oracle::render_reference;
    use crate::check::oracle::tests::{triangles_scene, uv_sphere, BIG_TRIANGLE};
    use crate::scene::{Scene, Terms};

    fn triangle_reference() -> Reference {
        render_reference(&triangles_scene(&[BIG_TRIANGLE]), 64, 64)
    }

    /// Moves one channel of one pixel by `amount` steps, away from the nearer end of the range.
    fn nudge(image: &mut RgbaImage, x: u32, y: u32, amount: u8) {
        let channel = &mut image.get_pixel_mut(x, y)[0];
        *channel = if *channel > 127 {
            *channel - amount
        } else {
            *channel + amount
        };
    }

    #[test]
    fn identical_image_passes_with_no_error() {
        let reference = triangle_reference();
        let comparison = compare(&reference.image, &reference, Tolerance::STRICT);
        assert!(comparison.passed(Tolerance::STRICT), "{comparison}");
        assert_eq!(comparison.max_error, 0);
        assert_eq!(comparison.p999_error, 0);
        assert_eq!(comparison.first_failure, None);
        assert_eq!(comparison.edge_pixels, reference.edge_count());
        assert_eq!(comparison.interior_pixels + comparison.edge_pixels, 64 * 64);
    }

    #[test]
    fn interior_pixel_three_steps_off_fails_and_is_reported() {
        let reference = triangle_reference();
        assert_eq!(reference.class(32, 32), PixelClass::Interior);
        let mut actual = reference.image.clone();
        nudge(&mut actual, 32, 32, 3);
        let comparison = compare(&actual, &reference, Tolerance::STRICT);
        assert!(!comparison.passed(Tolerance::STRICT));
        assert_eq!(comparison.failing_pixels, 1);
        assert_eq!(comparison.max_error, 3);
        let expected = reference.image.get_pixel(32, 32).0;
        let wrong = actual.get_pixel(32, 32).0;
        assert_eq!(comparison.first_failure, Some((32, 32, wrong, expected)));
        assert!(comparison.to_string().contains("(32, 32)"), "{comparison}");
    }

    #[test]
    fn interior_pixel_two_steps_off_passes() {
        let reference = triangle_reference();
        let mut actual = reference.image.clone();
        nudge(&mut actual, 32, 32, 2);
        let comparison = compare(&actual, &reference, Tolerance::STRICT);
        assert!(comparison.passed(Tolerance::STRICT), "{comparison}");
        assert_eq!(comparison.max_error, 2);
        // One pixel in ~4000 is below the 99.9th percentile.
        assert_eq!(comparison.p999_error, 0);
    }

    #[test]
    fn edge_pixels_are_not_judged() {
        let reference = triangle_reference();
        let mut actual = reference.image.clone();
        let edges: Vec<(u32, u32)> = (0..64)
            .flat_map(|y| (0..64).map(move |x| (x, y)))
            .filter(|&(x, y)| reference.class(x, y) == PixelClass::Edge)
            .collect();
        assert!(!edges.is_empty());
        for &(x, y) in &edges {
            nudge(&mut actual, x, y, 100);
        }
        let comparison = compare(&actual, &reference, Tolerance::STRICT);
        assert!(comparison.passed(Tolerance::STRICT), "{comparison}");
        assert_eq!(comparison.max_error, 0);
    }

    #[test]
    fn calling_everything_an_edge_fails() {
        let mut reference = triangle_reference();
        reference.classes.fill(PixelClass::Edge);
        let comparison = compare(&reference.image, &reference, Tolerance::STRICT);
        assert_eq!(comparison.edge_fraction(), 1.0);
        assert!(!comparison.passed(Tolerance::STRICT), "{comparison}");
    }

    #[test]
    fn size_mismatch_fails_without_panicking() {
        let reference = triangle_reference();
        let actual = RgbaImage::new(64, 32);
        let comparison = compare(&actual, &reference, Tolerance::STRICT);
        assert!(!comparison.passed(Tolerance::STRICT));
        assert!(
            comparison.to_string().contains("size mismatch"),
            "{comparison}"
        );
        assert_eq!(max_difference(&actual, &reference.image), None);
    }

    #[test]
    fn max_difference_of_same_size_images() {
        let reference = triangle_reference();
        let mut other = reference.image.clone();
        assert_eq!(max_difference(&reference.image, &other), Some(0));
        nudge(&mut other, 3, 5, 9);
        assert_eq!(max_difference(&reference.image, &other), Some(9));
    }

    #[test]
    fn check_writes_actual_expected_and_diff_on_failure() {
        let reference = triangle_reference();
        let name = "compare-selftest-check-writes-images";
        assert!(check(name, &reference.image, &reference, Tolerance::STRICT).is_ok());

        let mut actual = reference.image.clone();
        nudge(&mut actual, 32, 32, 50);
        let message = check(name, &actual, &reference, Tolerance::STRICT).unwrap_err();
        let paths = ["actual", "expected", "diff"]
            .map(|kind| image_test_dir().join(format!("{name}-{kind}.png")));
        for path in &paths {
            assert!(path.is_file(), "{} missing", path.display());
            assert!(message.contains(&path.display().to_string()), "{message}");
        }
        let diff = image::open(&paths[2]).unwrap().to_rgba8();
        assert_eq!(
            diff.get_pixel(32, 32).0,
            [255, 0, 0, 255],
            "failing pixel is red"
        );
        assert_eq!(
            diff.get_pixel(0, 0).0,
            [0, 0, 0, 255],
            "matching pixel is black"
        );
        for path in &paths {
            std::fs::remove_file(path).unwrap();
        }
    }

    /// A sphere with a highlight in view, large enough to have plenty of interior pixels.
    fn sphere_scene() -> Scene {
        Scene::new(uv_sphere(24, 48))
    }

    #[test]
    fn rejects_the_wrong_shininess() {
        let mut scene = sphere_scene();
        scene.material.shininess = 32.0;
        let reference = render_reference(&scene, 96, 96);
        scene.material.shininess = 64.0;
        let wrong = render_reference(&scene, 96, 96).image;
        let comparison = compare(&wrong, &reference, Tolerance::STRICT);
        assert!(!comparison.passed(Tolerance::STRICT), "{comparison}");
        assert!(comparison.failing_pixels > 20, "{comparison}");
    }

    #[test]
    fn rejects_a_missing_specular_term() {
        let scene = sphere_scene();
        let reference = render_reference(&scene, 96, 96);
        let diffuse_only = Scene {
            terms: Terms {
                specular: false,
                ..Terms::ALL
            },
            ..scene
        };
        let wrong = render_reference(&diffuse_only, 96, 96).image;
        let comparison = compare(&wrong, &reference, Tolerance::STRICT);
        assert!(!comparison.passed(Tolerance::STRICT), "{comparison}");
        assert!(comparison.max_error > 50, "{comparison}");
    }
}
