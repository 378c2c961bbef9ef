//! Where the scene is drawn in the window: right of the parameter panel, or everywhere.
//!
//! Owns nothing: host arithmetic, unit-tested without a GPU. The panel takes the first
//! `scene_left` pixel columns ([`crate::window::ui::PanelFrame::scene_left`]; 0 when it is
//! hidden or folded); the scene gets the rest, with a projection of that area's aspect, so
//! what `vkphong render` draws at the area's size is what the area shows.

use ash::vk;
use image::RgbaImage;

/// The scene's rectangle in an image of `extent` whose first `scene_left` columns the panel
/// takes. At least one column is left to the scene (a viewport may not be empty), so a
/// panel wider than the image only shifts the scene to its last column.
pub fn scene_area(extent: vk::Extent2D, scene_left: u32) -> vk::Rect2D {
    let left = scene_left.min(extent.width.saturating_sub(1));
    vk::Rect2D {
        offset: vk::Offset2D {
            // At most the image's width, which Vulkan bounds far below i32::MAX.
            x: i32::try_from(left).unwrap_or(0),
            y: 0,
        },
        extent: vk::Extent2D {
            width: extent.width - left,
            height: extent.height,
        },
    }
}

/// `image` (the whole window) cut to `area`, or whole when `area` is `None`.
pub fn crop(image: RgbaImage, area: Option<vk::Rect2D>) -> RgbaImage {
    let Some(area) = area else {
        return image;
    };
    let (x, y) = (area.offset.x.max(0) as u32, area.offset.y.max(0) as u32);
    if (x, y) == (0, 0) && (area.extent.width, area.extent.height) == image.dimensions() {
        return image;
    }
    image::imageops::crop_imm(&image, x, y, area.extent.width, area.extent.height).to_image()
}

#[cfg(test)]
mod tests {
    use super::*;

    const WINDOW: vk::Extent2D = vk::Extent2D {
        width: 800,
        height: 600,
    };

    #[test]
    fn the_scene_takes_the_columns_right_of_the_panel() {
        let area = scene_area(WINDOW, 300);
        assert_eq!((area.offset.x, area.offset.y), (300, 0));
        assert_eq!((area.extent.width, area.extent.height), (500, 600));
        let whole = scene_area(WINDOW, 0);
        assert_eq!(whole.extent, WINDOW);
        assert_eq!(whole.offset.x, 0);
    }

    #[test]
    fn a_panel_as_wide_as_the_window_leaves_the_scene_one_column() {
        for left in [800, 801, u32::MAX] {
            let area = scene_area(WINDOW, left);
            assert_eq!((area.offset.x, area.extent.width), (799, 1), "{left}");
        }
    }

    #[test]
    fn a_crop_keeps_the_area_pixels_in_place() {
        let image = RgbaImage::from_fn(8, 4, |x, y| image::Rgba([x as u8, y as u8, 0, 255]));
        let area = scene_area(
            vk::Extent2D {
                width: 8,
                height: 4,
            },
            3,
        );
        let cropped = crop(image.clone(), Some(area));
        assert_eq!(cropped.dimensions(), (5, 4));
        assert_eq!(cropped.get_pixel(0, 2).0, [3, 2, 0, 255]);
        assert_eq!(cropped.get_pixel(4, 3).0, [7, 3, 0, 255]);
        assert_eq!(crop(image.clone(), None), image);
    }
}
