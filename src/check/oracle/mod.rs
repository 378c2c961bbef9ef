//! The oracle for the image tests: the same equations as the shaders, evaluated independently
//! on the CPU.
//!
//! `lighting::lighting` is `shaders/lighting.glsl` written out in Rust, for every
//! [`ShadingModel`] and [`DebugView`]; [`phong`] is its course-program case.
//! [`render_reference`] is a small rasterizer that follows the pipeline the renderer
//! configures, programmable stages included: the CTM,
//! clipping to Vulkan's depth range 0..1, the perspective divide, a y-flipped viewport,
//! back-face culling, a LESS depth test against a depth cleared to 1.0, and perspective-correct
//! interpolation. It shares no code with the GPU path: [`matrices`] builds the model, view,
//! projection and normal matrices itself from the scene's raw parameters, and everything is
//! computed in f64, so in every comparison it is the accurate side.
//!
//! Files: this one (the API and the fragment stage), [`matrices`], `raster.rs` (vertex stage,
//! clipping, viewport, triangle setup), `visibility.rs` (depth test, pixel classes),
//! `lighting`, `tests.rs`.
//!
//! Per shading model, as the GPU does it:
//!
//! - Phong, Blinn-Phong: the normal is interpolated perspective-correctly, renormalised, and
//!   the equation evaluated per pixel.
//! - Gouraud: the equation is evaluated per vertex (with the vertex's unit normal); its
//!   *unclamped* colour is interpolated perspective-correctly, as a `smooth` varying is, and
//!   clamped only when stored. Vertices made by clipping get the interpolated colour.
//! - Flat: per pixel, with the triangle's world-space geometric normal
//!   normalize((b − a) × (c − a)) of its corners in index order — the counter-clockwise
//!   side. The vertex normals are not used. Neighbouring faces differ in colour, so for flat
//!   shading two triangles count as connected (see [`PixelClass`]) only when coplanar.
//! - The depth view is (w − near)/(far − near) with w interpolated as 1/w is, linearly in
//!   screen space, whatever the model.
//!
//! A GPU and this rasterizer may legitimately disagree about a pixel whose centre lies within
//! a fraction of a pixel of a triangle edge (coverage rules, the top-left rule, fixed-point
//! vertex snapping) or where two depths almost tie. Those pixels are [`PixelClass::Tie`], and
//! the reference lists, for each, the colours of the surfaces that could show there
//! ([`Reference::tie_candidates`]); [`crate::check::compare`] accepts any one of them there,
//! and judges every other pixel, silhouettes included, against the image.

use std::collections::HashMap;

use glam::{DVec3, Vec3};
use image::{Rgba, RgbaImage};

use crate::scene::{DebugView, Light, LightModel, Material, Scene, ShadingModel, Terms};

pub(crate) mod lighting;
pub mod matrices;
mod raster;
mod visibility;

use lighting::SurfacePoint;
use raster::{flat_facets, pixel_centre, screen_triangles, Fragment, Screen, ScreenTriangle};
use visibility::{classify, find_near_ties, resolve_visibility, Connectivity, Ties, Visibility};

/// `triangle_ids` entry of a pixel that no triangle covers.
pub const BACKGROUND: u32 = u32::MAX;

/// Two depths closer than this are a tie that a GPU may break either way.
pub const DEPTH_TIE: f64 = 1e-5;

/// An edge passing closer than this (in pixels) outside a pixel centre may still cover it on a
/// GPU, whose vertex positions are snapped to a sub-pixel grid.
pub const COVERAGE_TIE_PX: f64 = 1.0 / 256.0;

/// The Phong colour at one surface point, exactly as `shaders/phong.frag` computes it.
///
/// `normal` need not be unit length. One-sided: a surface lit from behind (N·L ≤ 0) gets only
/// the ambient term. A zero vector (a degenerate normal, the light or eye on the surface)
/// normalises to zero here, where GLSL leaves it undefined.
pub fn phong(
    normal: Vec3,
    world_position: Vec3,
    eye: Vec3,
    light: &Light,
    material: &Material,
    terms: Terms,
) -> Vec3 {
    let point = SurfacePoint {
        normal: normal.as_dvec3().normalize_or_zero(),
        position: world_position.as_dvec3(),
        eye: eye.as_dvec3(),
    };
    lighting::lighting(
        ShadingModel::Phong,
        DebugView::Shaded,
        point,
        light,
        &LightModel::Point,
        material,
        terms,
    )
    .as_vec3()
}

/// A linear colour as an `R8G8B8A8_UNORM` attachment stores it: clamped to 0..1, then
/// `round(x · 255)`. NaN becomes 0.
pub fn to_unorm8(c: Vec3) -> [u8; 3] {
    c.to_array()
        .map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// How a pixel of the reference image is compared.
///
/// A pixel is at an [`Edge`](PixelClass::Edge) when its colour may jump between it and a
/// neighbour:
///
/// - one of its 8 neighbours (those inside the image) differs in coverage: one is background,
///   the other geometry;
/// - or a neighbour is covered by a different triangle that is not *connected* to this
///   pixel's triangle.
///
/// Which surface an Edge pixel shows is still decided by its centre, on the GPU as here, so
/// it is compared as strictly as an Interior pixel: a silhouette one pixel off fails. Only a
/// [`Tie`](PixelClass::Tie) pixel, where a rasterization difference of a tiny fraction of a
/// pixel (the top-left rule, fixed-point vertex snapping, f32 depth) could change the surface
/// seen, is judged against each surface that could show there
/// ([`Reference::tie_candidates`]). A pixel is a Tie when:
///
/// - a triangle not connected to the winner covers the centre, or misses it by less than
///   [`COVERAGE_TIE_PX`], at a depth less than [`DEPTH_TIE`] behind the winner's (for a
///   background pixel, the winner's depth is the clear depth 1.0);
/// - or the pixel is at an Edge and the winner covers its centre by less than
///   [`COVERAGE_TIE_PX`], so what lies beyond that edge could show instead;
/// - or the winner covers its centre by less than [`COVERAGE_TIE_PX`] and no triangle that
///   shares that edge with it (two vertex indices) covers the centre from the other side:
///   the side of a gap between two triangles that share only a vertex, too thin to hold a
///   neighbour's centre, or an edge that another triangle's edge only meets on screen (the
///   rasterizer snaps each to its sub-pixel grid on its own); all eight neighbours may be
///   covered, and yet the centre may be left to the background.
///
/// Two triangles are connected when a vertex index of one equals, or is joined by a mesh
/// edge to, a vertex index of the other (and, for flat shading, they are coplanar).
/// Attributes are continuous across vertex indices that triangles share, so where connected
/// triangles meet it does not matter which one wins. (Sharing a vertex alone is too narrow:
/// where a mesh is about a pixel fine, the triangles seen at two diagonal neighbours of a
/// smooth surface are often one triangle apart.) Triangles that only share positions,
/// through duplicated vertices as at a flat-shaded crease, are not connected: their normals
/// jump there.
///
/// Everything else is [`Interior`](PixelClass::Interior), background far from geometry
/// included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelClass {
    /// Compared strictly; no discontinuity nearby.
    Interior,
    /// Next to a discontinuity, but the surface seen is decided; compared strictly.
    Edge,
    /// A sub-pixel tie decides the surface seen; compared with each candidate surface (see
    /// [`crate::check::compare`]).
    Tie,
}

/// The oracle's picture of a scene, with what the comparator needs to judge each pixel.
#[derive(Clone, Debug)]
pub struct Reference {
    /// The expected image; alpha is always 255.
    pub image: RgbaImage,
    /// One class per pixel, row-major, row 0 at the top.
    pub classes: Vec<PixelClass>,
    /// Per pixel, the index (in the mesh) of the triangle seen there, or [`BACKGROUND`].
    pub triangle_ids: Vec<u32>,
    /// The clear colour as the attachment stores it.
    pub background: Rgba<u8>,
    /// Per [`PixelClass::Tie`] pixel (by row-major index), the colours of the other surfaces
    /// a sub-pixel difference could show there: each triangle that covers or nearly covers
    /// the centre at almost the winning depth, evaluated at the centre, and, where the winner
    /// barely covers the centre at an edge, what lies beyond it (the nearest triangle behind,
    /// or the background). The image's own colour is always a candidate besides these.
    pub tie_candidates: HashMap<usize, Vec<Rgba<u8>>>,
}

impl Reference {
    /// The class of pixel (x, y). Panics outside the image.
    pub fn class(&self, x: u32, y: u32) -> PixelClass {
        self.classes[self.index(x, y)]
    }

    /// The triangle seen at pixel (x, y), or `None` for background. Panics outside the image.
    pub fn triangle_id(&self, x: u32, y: u32) -> Option<u32> {
        Some(self.triangle_ids[self.index(x, y)]).filter(|&id| id != BACKGROUND)
    }

    /// How many pixels are of class `class`.
    pub fn count(&self, class: PixelClass) -> usize {
        self.classes.iter().filter(|&&c| c == class).count()
    }

    /// How many pixels are [`PixelClass::Edge`] or [`PixelClass::Tie`]: next to a
    /// discontinuity.
    pub fn edge_count(&self) -> usize {
        self.classes
            .iter()
            .filter(|&&c| c != PixelClass::Interior)
            .count()
    }

    /// How many pixels some triangle covers.
    pub fn covered_count(&self) -> usize {
        self.triangle_ids
            .iter()
            .filter(|&&id| id != BACKGROUND)
            .count()
    }

    fn index(&self, x: u32, y: u32) -> usize {
        assert!(x < self.image.width() && y < self.image.height());
        y as usize * self.image.width() as usize + x as usize
    }
}

/// Renders `scene` at `width` × `height` on the CPU and classifies every pixel.
///
/// Triangles are rasterized one at a time over their bounding box against a depth buffer;
/// each pixel is shaded once, after visibility is resolved. Triangles with out-of-range indices
/// are skipped (a validated mesh has none).
pub fn render_reference(scene: &Scene, width: u32, height: u32) -> Reference {
    let screen = Screen { width, height };
    let triangles = if screen.pixel_count() == 0 {
        Vec::new()
    } else {
        screen_triangles(scene, screen)
    };
    let visibility = resolve_visibility(&triangles, screen);
    let triangle_ids: Vec<u32> = visibility
        .winner
        .iter()
        .map(|&s| triangles.get(s as usize).map_or(BACKGROUND, |t| t.id))
        .collect();
    let connectivity = Connectivity::new(&scene.mesh.indices, flat_facets(scene));
    let ties = find_near_ties(
        &triangles,
        &visibility,
        &triangle_ids,
        &connectivity,
        screen,
    );
    let classes = classify(&triangle_ids, &ties, &connectivity, screen);
    let image = shade(scene, &triangles, &visibility, screen);
    let [r, g, b] = to_unorm8(scene.background);
    let background = Rgba([r, g, b, 255]);
    let tie_candidates = tie_candidates(&triangles, &visibility, &ties, &classes, screen)
        .into_iter()
        .map(|(i, surfaces)| {
            let colours = surfaces.into_iter().map(|surface| match surface {
                None => background,
                Some((s, b)) => {
                    let triangle = &triangles[s];
                    let fragment = triangle.fragment_at(b);
                    let [r, g, b] = to_unorm8(fragment_color(scene, triangle, &fragment).as_vec3());
                    Rgba([r, g, b, 255])
                }
            });
            let own = *image.get_pixel(i as u32 % width, i as u32 / width);
            let mut colours: Vec<Rgba<u8>> = colours.filter(|&c| c != own).collect();
            colours.sort_by_key(|c| c.0);
            colours.dedup();
            (i, colours)
        })
        .collect();
    Reference {
        image,
        classes,
        triangle_ids,
        background,
        tie_candidates,
    }
}

/// A surface a Tie pixel may show: `Some((screen triangle, barycentrics at the centre))`, or
/// `None` for the background.
type Surface = Option<(usize, [f64; 3])>;

/// The surfaces other than the winner that a Tie pixel may show (see
/// [`Reference::tie_candidates`]).
fn tie_candidates(
    triangles: &[ScreenTriangle],
    visibility: &Visibility,
    ties: &Ties,
    classes: &[PixelClass],
    screen: Screen,
) -> HashMap<usize, Vec<Surface>> {
    let mut near: HashMap<usize, Vec<Surface>> = HashMap::new();
    // Per Tie pixel, the nearest triangle behind the winner that covers the centre.
    let mut behind: HashMap<usize, (f64, usize, [f64; 3])> = HashMap::new();
    let depth_range = -DEPTH_TIE..=1.0 + DEPTH_TIE;
    for (s, triangle) in triangles.iter().enumerate() {
        for (x, y) in triangle.pixels(COVERAGE_TIE_PX, screen) {
            let i = screen.index(x, y);
            if classes[i] != PixelClass::Tie || visibility.winner[i] == s as u32 {
                continue;
            }
            let b = triangle.barycentrics(pixel_centre(x, y));
            let depth = triangle.depth_at(b);
            if triangle.inside_distance(b) < -COVERAGE_TIE_PX || !depth_range.contains(&depth) {
                continue;
            }
            if depth < visibility.depth[i] + DEPTH_TIE {
                near.entry(i).or_default().push(Some((s, b)));
            } else if behind
                .get(&i)
                .is_none_or(|&(nearest, _, _)| depth < nearest)
            {
                behind.insert(i, (depth, s, b));
            }
        }
    }
    for (i, class) in classes.iter().enumerate() {
        if *class != PixelClass::Tie {
            continue;
        }
        let candidates = near.entry(i).or_default();
        // What lies beyond an edge the winner barely covers (`find_near_ties` found those).
        if ties.barely_covered[i] {
            candidates.push(behind.get(&i).map(|&(_, s, b)| (s, b)));
        }
    }
    near
}

/// Runs the fragment shader once per covered pixel.
fn shade(
    scene: &Scene,
    triangles: &[ScreenTriangle],
    visibility: &Visibility,
    screen: Screen,
) -> RgbaImage {
    let background = to_unorm8(scene.background);
    RgbaImage::from_fn(screen.width, screen.height, |x, y| {
        let winner = visibility.winner[screen.index(x, y)];
        let [r, g, b] = match triangles.get(winner as usize) {
            None => background,
            Some(triangle) => {
                let fragment = triangle.fragment_at(triangle.barycentrics(pixel_centre(x, y)));
                to_unorm8(fragment_color(scene, triangle, &fragment).as_vec3())
            }
        };
        Rgba([r, g, b, 255])
    })
}

/// `main()` of `shaders/phong.frag`.
fn fragment_color(scene: &Scene, triangle: &ScreenTriangle, fragment: &Fragment) -> DVec3 {
    let (near, far) = (f64::from(scene.camera.near), f64::from(scene.camera.far));
    let normal = match scene.shading_model {
        _ if scene.view == DebugView::Depth => {
            return DVec3::splat((fragment.w - near) / (far - near));
        }
        ShadingModel::Gouraud => return fragment.gouraud_color,
        ShadingModel::Flat => triangle.face_normal,
        ShadingModel::Phong | ShadingModel::BlinnPhong => fragment.normal.normalize_or_zero(),
    };
    let point = SurfacePoint {
        normal,
        position: fragment.world,
        eye: scene.camera.eye.as_dvec3(),
    };
    lighting::lighting(
        scene.shading_model,
        scene.view,
        point,
        &scene.light,
        &scene.light_model,
        &scene.material,
        scene.terms,
    )
}

#[cfg(test)]
pub(crate) mod test_scenes;
#[cfg(test)]
mod tests;
