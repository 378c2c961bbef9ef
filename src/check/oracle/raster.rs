//! The oracle's geometry stages: the vertex shader (with the oracle's own matrices), clipping
//! to Vulkan's depth range, the perspective divide, the y-flipped viewport, culling, and the
//! per-triangle setup that visibility and shading read.

use std::ops::Range;

use glam::{DVec2, DVec3, DVec4, Vec3};

use super::lighting::{self, SurfacePoint};
use super::matrices;
use crate::scene::{CullMode, DebugView, Scene, ShadingModel};

#[derive(Clone, Copy)]
pub(super) struct Screen {
    pub(super) width: u32,
    pub(super) height: u32,
}

impl Screen {
    pub(super) fn pixel_count(self) -> usize {
        self.width as usize * self.height as usize
    }

    pub(super) fn index(self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }
}

pub(super) fn pixel_centre(x: u32, y: u32) -> DVec2 {
    DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5)
}

/// A vertex on its way through clipping: clip-space position and the attributes that the
/// fragment shader receives (`GouraudColor` included). All are linear in clip space.
#[derive(Clone, Copy)]
pub(super) struct ClipVertex {
    pub(super) clip: DVec4,
    pub(super) world: DVec3,
    pub(super) normal: DVec3,
    pub(super) gouraud_color: DVec3,
}

impl ClipVertex {
    pub(super) fn lerp(self, other: Self, t: f64) -> Self {
        Self {
            clip: self.clip.lerp(other.clip, t),
            world: self.world.lerp(other.world, t),
            normal: self.normal.lerp(other.normal, t),
            gouraud_color: self.gouraud_color.lerp(other.gouraud_color, t),
        }
    }
}

/// The world-space geometric normal of triangle a, b, c (counter-clockwise side), unit length.
pub(super) fn face_normal(a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// For flat shading, each mesh triangle's face normal (colour jumps between faces that are
/// not coplanar); `None` for every other model and for the depth view, which are continuous
/// across shared vertices.
pub(super) fn flat_facets(scene: &Scene) -> Option<Vec<DVec3>> {
    if scene.shading_model != ShadingModel::Flat || scene.view == DebugView::Depth {
        return None;
    }
    let model = matrices::model(&scene.model);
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
pub(super) fn screen_triangles(scene: &Scene, screen: Screen) -> Vec<ScreenTriangle> {
    let ctm = matrices::ctm(scene, screen.width, screen.height);
    let model = matrices::model(&scene.model);
    let normal_matrix = matrices::normal_matrix(scene);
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
                &scene.light_model,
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
pub(super) fn clip_to_depth_range(polygon: &[ClipVertex]) -> Vec<ClipVertex> {
    let near = clip_polygon(polygon, |v| v.clip.z);
    clip_polygon(&near, |v| v.clip.w - v.clip.z)
}

/// Keeps the part of a convex polygon where `distance` ≥ 0.
pub(super) fn clip_polygon(
    polygon: &[ClipVertex],
    distance: impl Fn(&ClipVertex) -> f64,
) -> Vec<ClipVertex> {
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
pub(super) fn edge_function(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    (b - a).perp_dot(p - a)
}

/// A clipped triangle after the perspective divide and the viewport transform.
pub(super) struct ScreenTriangle {
    /// The mesh triangle it came from.
    pub(super) id: u32,
    /// Pixel coordinates, row 0 at the top.
    pub(super) position: [DVec2; 3],
    /// NDC depth, interpolated linearly in screen space.
    pub(super) depth: [f64; 3],
    /// 1 / w, for perspective-correct interpolation.
    pub(super) inverse_w: [f64; 3],
    pub(super) world: [DVec3; 3],
    pub(super) normal: [DVec3; 3],
    pub(super) gouraud_color: [DVec3; 3],
    /// The mesh triangle's geometric normal, for flat shading.
    pub(super) face_normal: DVec3,
    /// Twice the signed area in pixel coordinates.
    pub(super) area: f64,
    /// Length of the edge opposite each vertex, in pixels.
    pub(super) edge_length: [f64; 3],
}

impl ScreenTriangle {
    /// `None` if the triangle is culled, degenerate, or not in front of the eye.
    pub(super) fn new(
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
        let position = ndc.map(|p| matrices::viewport(p.truncate(), screen.width, screen.height));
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
    pub(super) fn barycentrics(&self, p: DVec2) -> [f64; 3] {
        let [a, b, c] = self.position;
        [
            edge_function(b, c, p) / self.area,
            edge_function(c, a, p) / self.area,
            edge_function(a, b, p) / self.area,
        ]
    }

    /// Distance in pixels from the point with barycentrics `b` to the nearest edge line;
    /// positive inside, negative outside.
    pub(super) fn inside_distance(&self, b: [f64; 3]) -> f64 {
        (0..3)
            .map(|i| b[i] * self.area.abs() / self.edge_length[i])
            .fold(f64::INFINITY, f64::min)
    }

    pub(super) fn depth_at(&self, b: [f64; 3]) -> f64 {
        b[0] * self.depth[0] + b[1] * self.depth[1] + b[2] * self.depth[2]
    }

    /// The fragment shader's inputs at the point with screen barycentrics `b`.
    pub(super) fn fragment_at(&self, b: [f64; 3]) -> Fragment {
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
    pub(super) fn pixels(&self, margin: f64, screen: Screen) -> impl Iterator<Item = (u32, u32)> {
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
pub(super) struct Fragment {
    pub(super) world: DVec3,
    /// Unnormalised.
    pub(super) normal: DVec3,
    pub(super) gouraud_color: DVec3,
    /// Clip-space w, the distance from the eye along the view direction.
    pub(super) w: f64,
}
