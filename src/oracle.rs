//! The oracle for the image tests: the same equations as the shaders, evaluated independently
//! on the CPU.
//!
//! [`lighting::lighting`] is `shaders/lighting.glsl` written out in Rust, for every
//! [`ShadingModel`] and [`DebugView`]; [`phong`] is its course-program case.
//! [`render_reference`] is a small rasterizer that follows the pipeline the renderer
//! configures, programmable stages included: the CTM,
//! clipping to Vulkan's depth range 0..1, the perspective divide, a y-flipped viewport,
//! back-face culling, a LESS depth test against a depth cleared to 1.0, and perspective-correct
//! interpolation. It shares no code with the GPU path except the scene's matrix functions, and
//! it computes in f64, so in every comparison it is the accurate side.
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
//! vertex snapping) or where two depths almost tie. Those pixels are [`PixelClass::Edge`];
//! [`crate::compare`] judges them leniently and every other pixel strictly.

use std::collections::HashSet;
use std::ops::Range;

use glam::{DVec2, DVec3, DVec4, Vec3};
use image::{Rgba, RgbaImage};

use crate::scene::{CullMode, DebugView, Light, Material, Scene, ShadingModel, Terms};

pub mod lighting;

use lighting::SurfacePoint;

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

/// How strictly a pixel of the reference image can be compared.
///
/// A pixel is [`Edge`](PixelClass::Edge) when a rasterization difference of less than a pixel
/// (coverage rules, the top-left rule, precision) could change its colour discontinuously:
///
/// - one of its 8 neighbours (those inside the image) differs in coverage: one is background,
///   the other geometry;
/// - or a neighbour is covered by a different triangle that is not *connected* to this
///   pixel's triangle;
/// - or a triangle not connected to the winner covers the centre, or misses it by less than
///   [`COVERAGE_TIE_PX`], at a depth less than [`DEPTH_TIE`] behind the winner's (a near-tie;
///   for a background pixel, the winner's depth is the clear depth 1.0).
///
/// Two triangles are connected when a vertex index of one equals, or is joined by a mesh edge
/// to, a vertex index of the other (and, for flat shading, they are coplanar). Attributes are continuous across vertex indices that
/// triangles share, so where connected triangles meet it does not matter which one wins.
/// (Sharing a vertex alone is too narrow: where a mesh is about a pixel fine, the triangles
/// seen at two diagonal neighbours of a smooth surface are often one triangle apart.)
/// Triangles that only share positions, through duplicated vertices as at a flat-shaded
/// crease, are not connected: their normals jump there.
///
/// Everything else is [`Interior`](PixelClass::Interior), background far from geometry
/// included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelClass {
    /// Compared strictly.
    Interior,
    /// Near an edge or a depth tie; compared leniently.
    Edge,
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

    /// How many pixels are [`PixelClass::Edge`].
    pub fn edge_count(&self) -> usize {
        self.classes
            .iter()
            .filter(|&&c| c == PixelClass::Edge)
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
    Reference {
        image,
        classes,
        triangle_ids,
    }
}

#[derive(Clone, Copy)]
struct Screen {
    width: u32,
    height: u32,
}

impl Screen {
    fn pixel_count(self) -> usize {
        self.width as usize * self.height as usize
    }

    fn index(self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }
}

fn pixel_centre(x: u32, y: u32) -> DVec2 {
    DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5)
}

/// A vertex on its way through clipping: clip-space position and the attributes that the
/// fragment shader receives (`GouraudColor` included). All are linear in clip space.
#[derive(Clone, Copy)]
struct ClipVertex {
    clip: DVec4,
    world: DVec3,
    normal: DVec3,
    gouraud_color: DVec3,
}

impl ClipVertex {
    fn lerp(self, other: Self, t: f64) -> Self {
        Self {
            clip: self.clip.lerp(other.clip, t),
            world: self.world.lerp(other.world, t),
            normal: self.normal.lerp(other.normal, t),
            gouraud_color: self.gouraud_color.lerp(other.gouraud_color, t),
        }
    }
}

/// The world-space geometric normal of triangle a, b, c (counter-clockwise side), unit length.
fn face_normal(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// For flat shading, each mesh triangle's face normal (colour jumps between faces that are
/// not coplanar); `None` for every other model and for the depth view, which are continuous
/// across shared vertices.
fn flat_facets(scene: &Scene) -> Option<Vec<DVec3>> {
    if scene.shading_model != ShadingModel::Flat || scene.view == DebugView::Depth {
        return None;
    }
    let model = scene.model.matrix().as_dmat4();
    let world = |index: u32| {
        scene
            .mesh
            .vertices
            .get(index as usize)
            .map_or(DVec3::ZERO, |v| {
                model.transform_point3(Vec3::from(v.position).as_dvec3())
            })
    };
    let facets = scene.mesh.indices.chunks_exact(3);
    Some(
        facets
            .map(|t| face_normal(world(t[0]), world(t[1]), world(t[2])))
            .collect(),
    )
}

/// Transforms the vertices once, then clips, culls and sets up every triangle.
fn screen_triangles(scene: &Scene, screen: Screen) -> Vec<ScreenTriangle> {
    let aspect = screen.width as f32 / screen.height as f32;
    let ctm = scene.ctm(aspect).as_dmat4();
    let model = scene.model.matrix().as_dmat4();
    let normal_matrix = scene.normal_matrix().as_dmat3();
    let vertex_shader = |v: &crate::mesh::Vertex| {
        let position = Vec3::from(v.position).as_dvec3().extend(1.0);
        let world = (model * position).truncate();
        let normal = normal_matrix * Vec3::from(v.normal).as_dvec3();
        // Gouraud shading: the equation, once per vertex.
        let gouraud_color = if scene.shading_model == ShadingModel::Gouraud {
            let point = SurfacePoint {
                normal: normal.normalize_or_zero(),
                position: world,
                eye: scene.camera.eye.as_dvec3(),
            };
            lighting::lighting(
                ShadingModel::Gouraud,
                scene.view,
                point,
                &scene.light,
                &scene.material,
                scene.terms,
            )
        } else {
            DVec3::ZERO
        };
        ClipVertex {
            clip: ctm * position,
            world,
            normal,
            gouraud_color,
        }
    };
    let vertices: Vec<ClipVertex> = scene.mesh.vertices.iter().map(vertex_shader).collect();

    let mut triangles = Vec::with_capacity(scene.mesh.triangle_count());
    for (id, corners) in scene.mesh.indices.chunks_exact(3).enumerate() {
        let corner = |k: usize| vertices.get(corners[k] as usize).copied();
        let (Some(a), Some(b), Some(c)) = (corner(0), corner(1), corner(2)) else {
            continue;
        };
        let face = face_normal(a.world, b.world, c.world);
        let polygon = clip_to_depth_range(&[a, b, c]);
        for k in 2..polygon.len() {
            let fan = [polygon[0], polygon[k - 1], polygon[k]];
            triangles.extend(ScreenTriangle::new(
                id as u32, fan, face, scene.cull, screen,
            ));
        }
    }
    triangles
}

/// Sutherland–Hodgman against the near plane z ≥ 0, then the far plane z ≤ w. No x/y clipping
/// is needed: the rasterizer only visits pixels inside the image.
fn clip_to_depth_range(polygon: &[ClipVertex]) -> Vec<ClipVertex> {
    let near = clip_polygon(polygon, |v| v.clip.z);
    clip_polygon(&near, |v| v.clip.w - v.clip.z)
}

/// Keeps the part of a convex polygon where `distance` ≥ 0.
fn clip_polygon(polygon: &[ClipVertex], distance: impl Fn(&ClipVertex) -> f64) -> Vec<ClipVertex> {
    let mut clipped = Vec::with_capacity(polygon.len() + 1);
    for (i, &current) in polygon.iter().enumerate() {
        let next = polygon[(i + 1) % polygon.len()];
        let (d_current, d_next) = (distance(&current), distance(&next));
        if d_current >= 0.0 {
            clipped.push(current);
        }
        if (d_current >= 0.0) != (d_next >= 0.0) {
            clipped.push(current.lerp(next, d_current / (d_current - d_next)));
        }
    }
    clipped
}

/// `(b − a) × (p − a)`: twice the signed area of triangle a, b, p.
fn edge_function(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    (b - a).perp_dot(p - a)
}

/// A clipped triangle after the perspective divide and the viewport transform.
struct ScreenTriangle {
    /// The mesh triangle it came from.
    id: u32,
    /// Pixel coordinates, row 0 at the top.
    position: [DVec2; 3],
    /// NDC depth, interpolated linearly in screen space.
    depth: [f64; 3],
    /// 1 / w, for perspective-correct interpolation.
    inverse_w: [f64; 3],
    world: [DVec3; 3],
    normal: [DVec3; 3],
    gouraud_color: [DVec3; 3],
    /// The mesh triangle's geometric normal, for flat shading.
    face_normal: DVec3,
    /// Twice the signed area in pixel coordinates.
    area: f64,
    /// Length of the edge opposite each vertex, in pixels.
    edge_length: [f64; 3],
}

impl ScreenTriangle {
    /// `None` if the triangle is culled, degenerate, or not in front of the eye.
    fn new(
        id: u32,
        corners: [ClipVertex; 3],
        face_normal: DVec3,
        cull: CullMode,
        screen: Screen,
    ) -> Option<Self> {
        if corners.iter().any(|v| v.clip.w <= 0.0) {
            return None;
        }
        let ndc = corners.map(|v| v.clip.truncate() / v.clip.w);
        if ndc.iter().any(|p| !p.is_finite()) {
            return None;
        }
        // Counter-clockwise in NDC (y up) is a front face.
        let ndc_area = edge_function(ndc[0].truncate(), ndc[1].truncate(), ndc[2].truncate());
        if ndc_area == 0.0 || (cull == CullMode::Back && ndc_area <= 0.0) {
            return None;
        }
        let (width, height) = (f64::from(screen.width), f64::from(screen.height));
        let position =
            ndc.map(|p| DVec2::new((p.x + 1.0) / 2.0 * width, (1.0 - p.y) / 2.0 * height));
        let area = edge_function(position[0], position[1], position[2]);
        if area == 0.0 {
            return None;
        }
        Some(Self {
            id,
            position,
            depth: ndc.map(|p| p.z),
            inverse_w: corners.map(|v| 1.0 / v.clip.w),
            world: corners.map(|v| v.world),
            normal: corners.map(|v| v.normal),
            gouraud_color: corners.map(|v| v.gouraud_color),
            face_normal,
            area,
            edge_length: [
                position[1].distance(position[2]),
                position[2].distance(position[0]),
                position[0].distance(position[1]),
            ],
        })
    }

    /// Screen-space barycentric coordinates of `p`; all ≥ 0 inside.
    fn barycentrics(&self, p: DVec2) -> [f64; 3] {
        let [a, b, c] = self.position;
        [
            edge_function(b, c, p) / self.area,
            edge_function(c, a, p) / self.area,
            edge_function(a, b, p) / self.area,
        ]
    }

    /// Distance in pixels from the point with barycentrics `b` to the nearest edge line;
    /// positive inside, negative outside.
    fn inside_distance(&self, b: [f64; 3]) -> f64 {
        (0..3)
            .map(|i| b[i] * self.area.abs() / self.edge_length[i])
            .fold(f64::INFINITY, f64::min)
    }

    fn depth_at(&self, b: [f64; 3]) -> f64 {
        b[0] * self.depth[0] + b[1] * self.depth[1] + b[2] * self.depth[2]
    }

    /// The fragment shader's inputs at the point with screen barycentrics `b`.
    fn fragment_at(&self, b: [f64; 3]) -> Fragment {
        // Perspective-correct interpolation: weight each vertex by b_i / w_i, normalised.
        let weights: [f64; 3] = std::array::from_fn(|i| b[i] * self.inverse_w[i]);
        let total: f64 = weights.iter().sum();
        let mix = |values: &[DVec3; 3]| {
            (0..3)
                .map(|i| values[i] * (weights[i] / total))
                .sum::<DVec3>()
        };
        Fragment {
            world: mix(&self.world),
            normal: mix(&self.normal),
            gouraud_color: mix(&self.gouraud_color),
            // 1/w is linear in screen space: `gl_FragCoord.w`.
            w: 1.0 / total,
        }
    }

    /// The pixels whose centres lie within `margin` pixels of the bounding box.
    fn pixels(&self, margin: f64, screen: Screen) -> impl Iterator<Item = (u32, u32)> {
        let min = self.position.iter().fold(DVec2::INFINITY, |m, &p| m.min(p));
        let max = self
            .position
            .iter()
            .fold(DVec2::NEG_INFINITY, |m, &p| m.max(p));
        let span = |low: f64, high: f64, size: u32| -> Range<u32> {
            let first = (low - margin - 0.5).ceil().max(0.0);
            let last = (high + margin - 0.5).floor().min(f64::from(size) - 1.0);
            if first > last {
                0..0
            } else {
                first as u32..last as u32 + 1
            }
        };
        let columns = span(min.x, max.x, screen.width);
        span(min.y, max.y, screen.height).flat_map(move |y| columns.clone().map(move |x| (x, y)))
    }
}

/// What the fragment shader receives at one pixel.
struct Fragment {
    world: DVec3,
    /// Unnormalised.
    normal: DVec3,
    gouraud_color: DVec3,
    /// Clip-space w, the distance from the eye along the view direction.
    w: f64,
}

/// `NO_WINNER` in `Visibility::winner`: the clear value.
const NO_WINNER: u32 = u32::MAX;

/// The depth buffer and, per pixel, the index into the screen triangles that won.
struct Visibility {
    depth: Vec<f64>,
    winner: Vec<u32>,
}

fn resolve_visibility(triangles: &[ScreenTriangle], screen: Screen) -> Visibility {
    let mut visibility = Visibility {
        depth: vec![1.0; screen.pixel_count()],
        winner: vec![NO_WINNER; screen.pixel_count()],
    };
    for (s, triangle) in triangles.iter().enumerate() {
        for (x, y) in triangle.pixels(0.0, screen) {
            let b = triangle.barycentrics(pixel_centre(x, y));
            if b.iter().any(|&bi| bi < 0.0) {
                continue;
            }
            let depth = triangle.depth_at(b);
            let i = screen.index(x, y);
            if (0.0..=1.0).contains(&depth) && depth < visibility.depth[i] {
                visibility.depth[i] = depth;
                visibility.winner[i] = s as u32;
            }
        }
    }
    visibility
}

/// Which mesh triangles are connected (see [`PixelClass`]): their attributes join up.
struct Connectivity<'a> {
    indices: &'a [u32],
    edges: HashSet<(u32, u32)>,
    /// Per triangle, its face normal when colour only joins up between coplanar triangles.
    facets: Option<Vec<DVec3>>,
}

impl<'a> Connectivity<'a> {
    fn new(indices: &'a [u32], facets: Option<Vec<DVec3>>) -> Self {
        let edges = (indices.chunks_exact(3))
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        Self {
            indices,
            edges,
            facets,
        }
    }

    fn coplanar(&self, a: u32, b: u32) -> bool {
        self.facets.as_ref().map_or(true, |facets| {
            let (na, nb) = (facets[a as usize], facets[b as usize]);
            na.dot(nb) > 1.0 - 1e-9
        })
    }

    fn corners(&self, triangle: u32) -> &[u32] {
        &self.indices[3 * triangle as usize..3 * triangle as usize + 3]
    }

    fn connected(&self, a: u32, b: u32) -> bool {
        self.coplanar(a, b)
            && (self.corners(a).iter()).any(|&u| {
                (self.corners(b).iter())
                    .any(|&v| u == v || self.edges.contains(&(u.min(v), u.max(v))))
            })
    }

    /// Whether the colour may jump between pixels showing `a` and `b` (ids or
    /// [`BACKGROUND`]).
    fn discontinuous(&self, a: u32, b: u32) -> bool {
        a != b && (a == BACKGROUND || b == BACKGROUND || !self.connected(a, b))
    }
}

/// Second rasterization pass: marks pixels where a triangle unrelated to the winner covers, or
/// almost covers, the centre at almost the winning depth or nearer.
fn find_near_ties(
    triangles: &[ScreenTriangle],
    visibility: &Visibility,
    triangle_ids: &[u32],
    connectivity: &Connectivity,
    screen: Screen,
) -> Vec<bool> {
    let mut tie = vec![false; screen.pixel_count()];
    for triangle in triangles {
        for (x, y) in triangle.pixels(COVERAGE_TIE_PX, screen) {
            let i = screen.index(x, y);
            if tie[i] || !connectivity.discontinuous(triangle.id, triangle_ids[i]) {
                continue;
            }
            let b = triangle.barycentrics(pixel_centre(x, y));
            if triangle.inside_distance(b) >= -COVERAGE_TIE_PX
                && triangle.depth_at(b) < visibility.depth[i] + DEPTH_TIE
            {
                tie[i] = true;
            }
        }
    }
    tie
}

fn classify(
    triangle_ids: &[u32],
    ties: &[bool],
    connectivity: &Connectivity,
    screen: Screen,
) -> Vec<PixelClass> {
    let mut classes = Vec::with_capacity(screen.pixel_count());
    for y in 0..screen.height {
        for x in 0..screen.width {
            let id = triangle_ids[screen.index(x, y)];
            let mut neighbours = (y.saturating_sub(1)..(y + 2).min(screen.height)).flat_map(|ny| {
                (x.saturating_sub(1)..(x + 2).min(screen.width)).map(move |nx| (nx, ny))
            });
            let edge = ties[screen.index(x, y)]
                || neighbours.any(|(nx, ny)| {
                    connectivity.discontinuous(id, triangle_ids[screen.index(nx, ny)])
                });
            classes.push(if edge {
                PixelClass::Edge
            } else {
                PixelClass::Interior
            });
        }
    }
    classes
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
        &scene.material,
        scene.terms,
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mesh::{Mesh, Vertex};

    /// A UV sphere of radius 1 around the origin, counter-clockwise seen from outside. The
    /// seam and the poles share vertices, so every interior edge joins triangles that share
    /// vertex indices.
    pub(crate) fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
        let point = |stack: u32, slice: u32| {
            let phi = std::f32::consts::PI * stack as f32 / stacks as f32;
            let theta = std::f32::consts::TAU * slice as f32 / slices as f32;
            [phi.sin() * theta.sin(), phi.cos(), phi.sin() * theta.cos()]
        };
        let mut mesh = Mesh::default();
        let mut add = |p: [f32; 3]| {
            mesh.vertices.push(Vertex {
                position: p,
                normal: p,
            });
        };
        add(point(0, 0));
        for stack in 1..stacks {
            for slice in 0..slices {
                add(point(stack, slice));
            }
        }
        add(point(stacks, 0));
        let south = mesh.vertices.len() as u32 - 1;
        let ring = |stack: u32, slice: u32| match stack {
            0 => 0,
            s if s == stacks => south,
            s => 1 + (s - 1) * slices + slice % slices,
        };
        let mut triangles = Vec::new();
        for stack in 0..stacks {
            for slice in 0..slices {
                let quad = [
                    ring(stack, slice),
                    ring(stack + 1, slice),
                    ring(stack + 1, slice + 1),
                    ring(stack, slice + 1),
                ];
                triangles.push([quad[0], quad[1], quad[2]]);
                triangles.push([quad[0], quad[2], quad[3]]);
            }
        }
        for [a, b, c] in triangles {
            if a == b || b == c || c == a {
                continue; // the degenerate half of a pole quad
            }
            let p = |i: u32| Vec3::from(mesh.vertices[i as usize].position);
            let outward = (p(b) - p(a)).cross(p(c) - p(a)).dot(p(a) + p(b) + p(c)) > 0.0;
            mesh.indices
                .extend(if outward { [a, b, c] } else { [a, c, b] });
        }
        mesh
    }

    /// A triangle at z = 0 facing the default camera, counter-clockwise, about 37 pixels
    /// across at 64 × 64.
    pub(crate) const BIG_TRIANGLE: [[f32; 3]; 3] =
        [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];

    /// One mesh of separate triangles (no shared vertices), all with normal +z.
    pub(crate) fn triangles_scene(triangles: &[[[f32; 3]; 3]]) -> Scene {
        let vertices = (triangles.iter().flatten())
            .map(|&position| Vertex {
                position,
                normal: [0.0, 0.0, 1.0],
            })
            .collect();
        let indices = (0..3 * triangles.len() as u32).collect();
        Scene::new(Mesh { vertices, indices })
    }

    fn near(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    /// Lights and material with distinct components, so a swapped factor shows.
    fn lighting() -> (Light, Material) {
        let light = Light {
            position: Vec3::new(0.0, 0.0, 3.0),
            color: Vec3::new(0.9, 0.8, 0.7),
            ambient: Vec3::new(0.2, 0.3, 0.4),
        };
        let material = Material {
            ambient: Vec3::new(0.1, 0.2, 0.3),
            diffuse: Vec3::new(0.5, 0.4, 0.3),
            specular: Vec3::new(0.25, 0.5, 0.75),
            shininess: 7.0,
        };
        (light, material)
    }

    #[test]
    fn phong_head_on_is_the_sum_of_the_coefficients() {
        let (light, material) = lighting();
        let eye = Vec3::new(0.0, 0.0, 5.0);
        // An unnormalised normal: the equation normalises it.
        let color = phong(
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::ZERO,
            eye,
            &light,
            &material,
            Terms::ALL,
        );
        let expected = light.ambient * material.ambient
            + light.color * material.diffuse
            + light.color * material.specular;
        assert!(near(color, expected), "{color} != {expected}");
    }

    #[test]
    fn phong_terms_alone() {
        let (light, material) = lighting();
        let eye = Vec3::new(0.0, 0.0, 5.0);
        let at = |terms| phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, terms);
        assert!(near(at(Terms::AMBIENT), light.ambient * material.ambient));
        assert!(near(at(Terms::DIFFUSE), light.color * material.diffuse));
        assert!(near(at(Terms::SPECULAR), light.color * material.specular));
        let none = Terms {
            ambient: false,
            diffuse: false,
            specular: false,
        };
        assert_eq!(at(none), Vec3::ZERO);
    }

    #[test]
    fn phong_diffuse_follows_the_cosine() {
        let (mut light, material) = lighting();
        // 60° from the normal: N·L = 1/2.
        light.position = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos()) * 4.0;
        let color = phong(
            Vec3::Z,
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 5.0),
            &light,
            &material,
            Terms::DIFFUSE,
        );
        assert!(near(color, light.color * material.diffuse * 0.5), "{color}");
    }

    #[test]
    fn phong_light_behind_the_surface_is_ambient_only() {
        let (mut light, material) = lighting();
        light.position = Vec3::new(0.5, 0.0, -3.0);
        let color = phong(
            Vec3::Z,
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 5.0),
            &light,
            &material,
            Terms::ALL,
        );
        assert!(near(color, light.ambient * material.ambient), "{color}");
    }

    #[test]
    fn phong_no_specular_when_the_reflection_points_away_from_the_eye() {
        let (mut light, material) = lighting();
        // L at 45° towards +x reflects to 45° towards −x; the eye is on the +x side.
        light.position = Vec3::new(2.0, 0.0, 2.0);
        let eye = Vec3::new(3.0, 0.0, 0.5);
        let specular = phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, Terms::SPECULAR);
        assert_eq!(specular, Vec3::ZERO);
        let all = phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, Terms::ALL);
        let cos45 = std::f32::consts::FRAC_1_SQRT_2;
        let expected = light.ambient * material.ambient + light.color * material.diffuse * cos45;
        assert!(near(all, expected), "{all} != {expected}");
    }

    #[test]
    fn phong_shininess_raises_the_cosine_to_the_power_n() {
        let (light, mut material) = lighting();
        // Light along the normal, so R = N; the eye 45° off: R·V = cos 45°.
        let eye = Vec3::new(4.0, 0.0, 4.0);
        for n in [0.0, 1.0, 8.0, 64.0] {
            material.shininess = n;
            let color = phong(Vec3::Z, Vec3::ZERO, eye, &light, &material, Terms::SPECULAR);
            let expected =
                light.color * material.specular * std::f32::consts::FRAC_1_SQRT_2.powf(n);
            assert!(near(color, expected), "n = {n}: {color} != {expected}");
        }
    }

    #[test]
    fn unorm8_clamps_and_rounds() {
        assert_eq!(to_unorm8(Vec3::new(-1.0, 0.5, 2.0)), [0, 128, 255]);
        assert_eq!(
            to_unorm8(Vec3::new(1.0 / 255.0, 0.4 / 255.0, 254.6 / 255.0)),
            [1, 0, 255]
        );
        assert_eq!(to_unorm8(Vec3::new(f32::NAN, 0.0, 1.0)), [0, 0, 255]);
    }

    fn covered_count(reference: &Reference) -> usize {
        reference
            .triangle_ids
            .iter()
            .filter(|&&id| id != BACKGROUND)
            .count()
    }

    #[test]
    fn big_triangle_covers_its_area_and_its_outline_is_edge() {
        let scene = triangles_scene(&[BIG_TRIANGLE]);
        let reference = render_reference(&scene, 64, 64);
        assert_eq!(reference.triangle_id(32, 32), Some(0));
        assert_eq!(reference.class(32, 32), PixelClass::Interior);
        assert_eq!(reference.triangle_id(0, 0), None);
        assert_eq!(reference.class(0, 0), PixelClass::Interior);
        assert_eq!(reference.image.get_pixel(0, 0).0, [13, 13, 20, 255]);

        // Base and height are 2 / tan 30° · 32 ≈ 36.95 pixels.
        let area = 0.5 * (64.0 / 3f64.sqrt()).powi(2);
        let covered = covered_count(&reference) as f64;
        assert!(
            (covered - area).abs() < 40.0,
            "covered {covered}, area {area}"
        );

        // The first covered pixel of a row lies on the left edge; so does its left neighbour.
        let first = (0..64)
            .find(|&x| reference.triangle_id(x, 40).is_some())
            .unwrap();
        assert_eq!(reference.class(first, 40), PixelClass::Edge);
        assert_eq!(reference.class(first - 1, 40), PixelClass::Edge);
        assert_eq!(reference.class(first + 3, 40), PixelClass::Interior);
        assert!(reference.edge_count() < 300, "{}", reference.edge_count());
    }

    #[test]
    fn covered_pixels_match_phong_at_the_ray_hit() {
        let scene = triangles_scene(&[BIG_TRIANGLE]);
        let reference = render_reference(&scene, 64, 64);
        let (x, y) = (32, 32);
        let world = ray_hit(&scene, 64, 64, x, y, DVec3::ZERO, DVec3::Z);
        let expected = to_unorm8(phong(
            Vec3::Z,
            world.as_vec3(),
            scene.camera.eye,
            &scene.light,
            &scene.material,
            Terms::ALL,
        ));
        assert_eq!(reference.image.get_pixel(x, y).0[..3], expected);
    }

    /// Where the ray through the centre of pixel (x, y) meets a plane (model = identity).
    fn ray_hit(
        scene: &Scene,
        width: u32,
        height: u32,
        x: u32,
        y: u32,
        point: DVec3,
        normal: DVec3,
    ) -> DVec3 {
        let aspect = width as f32 / height as f32;
        let unproject = (scene.camera.projection(aspect) * scene.camera.view())
            .as_dmat4()
            .inverse();
        let ndc_x = (f64::from(x) + 0.5) / f64::from(width) * 2.0 - 1.0;
        let ndc_y = 1.0 - (f64::from(y) + 0.5) / f64::from(height) * 2.0;
        let at_depth = |z: f64| unproject.project_point3(DVec3::new(ndc_x, ndc_y, z));
        let (origin, direction) = (at_depth(0.0), at_depth(1.0) - at_depth(0.0));
        origin + direction * (point - origin).dot(normal) / direction.dot(normal)
    }

    /// Every covered Interior pixel is within 1 of Phong evaluated at the ray's hit point.
    fn assert_matches_ray_cast(scene: &Scene, reference: &Reference, normal: Vec3, point: DVec3) {
        let (width, height) = reference.image.dimensions();
        let mut checked = 0;
        for (x, y, pixel) in reference.image.enumerate_pixels() {
            if reference.triangle_id(x, y).is_none() || reference.class(x, y) == PixelClass::Edge {
                continue;
            }
            let world = ray_hit(scene, width, height, x, y, point, normal.as_dvec3());
            let color = phong(
                normal,
                world.as_vec3(),
                scene.camera.eye,
                &scene.light,
                &scene.material,
                scene.terms,
            );
            let expected = to_unorm8(color);
            let error = (0..3)
                .map(|c| pixel[c].abs_diff(expected[c]))
                .max()
                .unwrap();
            assert!(
                error <= 1,
                "pixel ({x}, {y}) is {pixel:?}, ray cast gives {expected:?}"
            );
            checked += 1;
        }
        assert!(checked > 100, "only {checked} pixels checked");
    }

    #[test]
    fn tilted_quad_interpolates_perspective_correctly() {
        // A 3 × 3 quad through the origin, tilted 60° back: depth spans 1.7 to 4.3.
        let (s, c) = 60f32.to_radians().sin_cos();
        let normal = Vec3::new(0.0, s, c);
        let corner = |u: f32, v: f32| Vertex {
            position: [u, v * c, -v * s],
            normal: normal.to_array(),
        };
        let mesh = Mesh {
            vertices: vec![
                corner(-1.5, -1.5),
                corner(1.5, -1.5),
                corner(1.5, 1.5),
                corner(-1.5, 1.5),
            ],
            indices: vec![0, 1, 2, 0, 2, 3],
        };
        let mut scene = Scene::new(mesh);
        scene.light.position = Vec3::new(0.5, 1.5, 1.0);
        let reference = render_reference(&scene, 64, 64);
        assert_matches_ray_cast(&scene, &reference, normal, DVec3::ZERO);
        // The shared diagonal runs through the centre: adjacent triangles, no edge there.
        assert_eq!(reference.class(32, 32), PixelClass::Interior);
        assert_eq!(reference.class(31, 31), PixelClass::Interior);
    }

    #[test]
    fn triangle_through_the_near_plane_renders_its_visible_part() {
        // A floor whose far corners are 9 units ahead and whose near corner is behind the eye.
        let floor = [[-3.0, -0.5, -6.0], [3.0, -0.5, -6.0], [0.0, -0.5, 6.0]];
        let mut scene = triangles_scene(&[floor]);
        for v in &mut std::sync::Arc::make_mut(&mut scene.mesh).vertices {
            v.normal = [0.0, 1.0, 0.0];
        }
        let reference = render_reference(&scene, 64, 64);
        assert_eq!(
            reference.triangle_id(32, 63),
            Some(0),
            "the floor just below the eye"
        );
        assert!(covered_count(&reference) > 300);
        assert_matches_ray_cast(&scene, &reference, Vec3::Y, DVec3::new(0.0, -0.5, 0.0));

        // Pulling the far plane in clips the distant floor away.
        let hit_distance = |y| {
            scene.camera.eye.z as f64
                - ray_hit(&scene, 64, 64, 32, y, DVec3::new(0.0, -0.5, 0.0), DVec3::Y).z
        };
        let row = (33..64).find(|&y| hit_distance(y) < 7.0).unwrap();
        assert!(hit_distance(row) > 5.5);
        assert_eq!(reference.triangle_id(32, row), Some(0));
        scene.camera.far = 5.0;
        assert_eq!(render_reference(&scene, 64, 64).triangle_id(32, row), None);
    }

    #[test]
    fn back_face_culling_discards_clockwise_triangles() {
        let [a, b, c] = BIG_TRIANGLE;
        let mut clockwise = triangles_scene(&[[a, c, b]]);
        clockwise.cull = CullMode::Back;
        let culled = render_reference(&clockwise, 32, 32);
        assert_eq!(covered_count(&culled), 0);
        assert_eq!(culled.edge_count(), 0);
        clockwise.cull = CullMode::None;
        assert!(covered_count(&render_reference(&clockwise, 32, 32)) > 100);

        let mut counter_clockwise = triangles_scene(&[BIG_TRIANGLE]);
        counter_clockwise.cull = CullMode::Back;
        assert!(covered_count(&render_reference(&counter_clockwise, 32, 32)) > 100);
    }

    #[test]
    fn nearer_triangle_wins_in_either_order() {
        let shift = |z: f32| BIG_TRIANGLE.map(|[x, y, _]| [x, y, z]);
        for (triangles, nearer) in [
            ([shift(-0.5), shift(0.5)], 1),
            ([shift(0.5), shift(-0.5)], 0),
        ] {
            let reference = render_reference(&triangles_scene(&triangles), 64, 64);
            assert_eq!(reference.triangle_id(32, 32), Some(nearer));
            assert_eq!(reference.class(32, 32), PixelClass::Interior);
        }
    }

    #[test]
    fn almost_coplanar_overlap_is_a_near_tie() {
        // Behind by 1e-4 world units the second triangle is ~1e-6 deeper in NDC, within
        // DEPTH_TIE; behind by 0.01 it is ~1e-4 deeper and clearly hidden.
        for (behind, class) in [(1e-4, PixelClass::Edge), (0.01, PixelClass::Interior)] {
            let moved = BIG_TRIANGLE.map(|[x, y, z]| [x + 0.3, y, z - behind]);
            let reference = render_reference(&triangles_scene(&[BIG_TRIANGLE, moved]), 64, 64);
            assert_eq!(reference.triangle_id(34, 32), Some(0), "behind by {behind}");
            assert_eq!(reference.class(34, 32), class, "behind by {behind}");
            // Lower left, only the first triangle covers the pixel.
            assert_eq!(reference.triangle_id(17, 48), Some(0));
            assert_eq!(reference.class(17, 48), PixelClass::Interior);
        }
    }

    #[test]
    fn sphere_silhouette_is_edge_and_its_face_interior() {
        let scene = Scene::new(uv_sphere(16, 32));
        let size = 128;
        let reference = render_reference(&scene, size, size);
        let centre = size / 2;
        assert!(reference.triangle_id(centre, centre).is_some());
        // Radius: tan(asin(1/3)) / tan 30° · 64 ≈ 39 pixels.
        let radius = 39.2;
        for (x, y) in (0..size).flat_map(|y| (0..size).map(move |x| (x, y))) {
            let r = (pixel_centre(x, y) - DVec2::splat(f64::from(centre))).length();
            if r < radius - 2.0 {
                assert_eq!(
                    reference.class(x, y),
                    PixelClass::Interior,
                    "({x}, {y}) inside the disc"
                );
                assert!(reference.triangle_id(x, y).is_some());
            } else if r > radius + 2.0 {
                assert_eq!(
                    reference.class(x, y),
                    PixelClass::Interior,
                    "({x}, {y}) outside the disc"
                );
                assert!(reference.triangle_id(x, y).is_none());
            }
        }
        let first = (0..size)
            .find(|&x| reference.triangle_id(x, centre).is_some())
            .unwrap();
        assert_eq!(reference.class(first, centre), PixelClass::Edge);
        let fraction = reference.edge_count() as f64 / f64::from(size * size);
        assert!(
            fraction > 0.01 && fraction < 0.06,
            "edge fraction {fraction}"
        );
    }
}
