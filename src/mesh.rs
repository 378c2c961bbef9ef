//! Triangle meshes: the vertex format, built-in shapes, and OBJ loading.
//!
//! Plain data, no Vulkan: a [`Mesh`] is what the renderer copies into its vertex and index
//! buffers and what the CPU oracle rasterises. Every shape here winds its front faces
//! counter-clockwise seen from outside (or from the default camera at (0, 0, 3)), matching
//! the renderer's front-face convention.
//!
//! - Built-in shapes: [`triangle`], [`triangles`], [`uv_sphere`], [`cube`].
//! - Files: [`load_obj`] (Wavefront OBJ through `tobj`, with a line-numbered pre-scan).
//! - Helpers: [`compute_normals`] (area-weighted vertex normals), [`fit_to_unit`].

use std::path::Path;

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, Quat, Vec3};

use crate::error::{Error, Result};

/// One vertex as the vertex shader reads it: `layout(location = 0) in vec3 Vertex;
/// layout(location = 1) in vec3 Normal;`. 24 bytes, tightly packed.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Model-space position.
    pub position: [f32; 3],
    /// Model-space normal (need not be unit length; the shader normalises).
    pub normal: [f32; 3],
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 24);
const _: () = assert!(std::mem::offset_of!(Vertex, normal) == 12);

/// An indexed triangle list (32-bit indices, counter-clockwise front faces).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks that the mesh can be drawn: at least one triangle, indices in range, finite data.
    pub fn validate(&self) -> Result<()> {
        if self.indices.is_empty() || self.indices.len() % 3 != 0 {
            return Err(Error::InvalidInput(format!(
                "mesh has no triangles ({} indices)",
                self.indices.len()
            )));
        }
        let count = self.vertices.len();
        if let Some(bad) = self.indices.iter().find(|&&i| i as usize >= count) {
            return Err(Error::InvalidInput(format!(
                "mesh index {bad} is out of range ({count} vertices)"
            )));
        }
        if self
            .vertices
            .iter()
            .any(|v| v.position.iter().chain(&v.normal).any(|x| !x.is_finite()))
        {
            return Err(Error::InvalidInput(
                "mesh has non-finite vertex data".to_string(),
            ));
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Built-in shapes
// ---------------------------------------------------------------------------------------------

fn vertex(position: Vec3, normal: Vec3) -> Vertex {
    Vertex {
        position: position.to_array(),
        normal: normal.to_array(),
    }
}

/// One triangle in the z = 0 plane, facing the default camera: normal +Z, counter-clockwise
/// seen from +Z, and big enough to fill much of the 60° view from (0, 0, 3). This is the
/// course report's "Phong shading in the middle of a triangle".
pub fn triangle() -> Mesh {
    let corners = [
        Vec3::new(-1.2, -1.0, 0.0),
        Vec3::new(1.2, -1.0, 0.0),
        Vec3::new(0.0, 1.2, 0.0),
    ];
    Mesh {
        vertices: corners.map(|p| vertex(p, Vec3::Z)).to_vec(),
        indices: vec![0, 1, 2],
    }
}

/// How [`triangles`] lays out its triangles: centre in the z = 0 plane, the direction (in the
/// xy-plane) the face normal leans towards, how far it leans from +Z in degrees, and a spin
/// about the normal in degrees so that no two look alike.
const TILTED_TRIANGLES: [([f32; 2], [f32; 2], f32, f32); 5] = [
    ([0.0, 0.0], [1.0, 0.0], 25.0, 0.0),
    ([-0.95, 0.8], [-1.0, 1.0], 40.0, 30.0),
    ([0.95, 0.8], [0.0, 1.0], 50.0, 200.0),
    ([-0.95, -0.8], [0.0, -1.0], 30.0, 100.0),
    ([0.95, -0.8], [1.0, -1.0], 45.0, 250.0),
];

/// Circumradius of each triangle of [`triangles`].
const TILTED_TRIANGLE_RADIUS: f32 = 0.4;

/// Five separate equilateral triangles spread over the default view, each leaning 25–50° away
/// from the camera axis in its own direction. Each carries its own flat face normal, computed
/// from its winding, so one light shades each of them differently. All are counter-clockwise
/// seen from the default camera.
pub fn triangles() -> Mesh {
    let mut mesh = Mesh::default();
    for (centre, lean, tilt_degrees, spin_degrees) in TILTED_TRIANGLES {
        let lean = Vec3::new(lean[0], lean[1], 0.0).normalize();
        // A positive rotation about Z × lean turns +Z towards `lean`.
        let rotation = Quat::from_axis_angle(Vec3::Z.cross(lean), tilt_degrees.to_radians())
            * Quat::from_rotation_z(spin_degrees.to_radians());
        let centre = Vec3::new(centre[0], centre[1], 0.0);
        // Corners at 90°, 210°, 330° run counter-clockwise about +Z before the rotation.
        let corners = [90.0f32, 210.0, 330.0].map(|degrees| {
            let (sin, cos) = degrees.to_radians().sin_cos();
            centre + rotation * (TILTED_TRIANGLE_RADIUS * Vec3::new(cos, sin, 0.0))
        });
        let normal = (corners[1] - corners[0])
            .cross(corners[2] - corners[0])
            .normalize();
        let first = mesh.vertices.len() as u32;
        mesh.vertices.extend(corners.map(|p| vertex(p, normal)));
        mesh.indices.extend([first, first + 1, first + 2]);
    }
    mesh
}

/// Radius of [`uv_sphere`].
const SPHERE_RADIUS: f64 = 1.5;

/// A latitude–longitude sphere of radius 1.5 at the origin, with `segments` columns around
/// the Y axis and `rings` rows from the north (+Y) to the south pole.
///
/// Vertex (j, i), for j in 0..=rings and i in 0..=segments, has index `j·(segments+1) + i`
/// and sits at θ = π·j/rings, φ = 2π·i/segments: position 1.5·(sin θ cos φ, cos θ,
/// sin θ sin φ), normal that unit vector. Column `segments` repeats column 0 (the seam) and
/// each pole is a row of coincident vertices, so there are exactly 2·segments·rings
/// triangles, of which the ones touching a pole with two corners have zero area. Angles are
/// evaluated in f64 and rounded once to f32.
///
/// Errors with [`Error::InvalidInput`] unless `segments >= 3` and `rings >= 2`, or when the
/// vertex count does not fit a 32-bit index or the memory cannot be reserved.
pub fn uv_sphere(segments: u32, rings: u32) -> Result<Mesh> {
    use std::f64::consts::{PI, TAU};

    if segments < 3 || rings < 2 {
        return Err(Error::InvalidInput(format!(
            "a UV sphere needs segments >= 3 and rings >= 2, got {segments} segments and \
             {rings} rings"
        )));
    }
    let vertex_count = (u64::from(segments) + 1) * (u64::from(rings) + 1);
    if vertex_count > u64::from(u32::MAX) {
        return Err(Error::InvalidInput(format!(
            "a UV sphere of {segments} segments and {rings} rings has {vertex_count} vertices, \
             more than 32-bit indices can address"
        )));
    }
    let index_count = 6 * u64::from(segments) * u64::from(rings);
    let mut mesh = reserve_mesh(vertex_count, index_count)?;

    for j in 0..=rings {
        let theta = PI * f64::from(j) / f64::from(rings);
        for i in 0..=segments {
            let phi = TAU * f64::from(i) / f64::from(segments);
            let (sin_theta, cos_theta) = theta.sin_cos();
            let (sin_phi, cos_phi) = phi.sin_cos();
            let unit = DVec3::new(sin_theta * cos_phi, cos_theta, sin_theta * sin_phi);
            mesh.vertices
                .push(vertex((SPHERE_RADIUS * unit).as_vec3(), unit.as_vec3()));
        }
    }
    // Both triangles of quad (j, i) use a → b (one step in φ) and a → c (one step in θ).
    // ∂p/∂θ × ∂p/∂φ = −sin θ · p points inward, so (b − a) × (c − a) ∝ ∂p/∂φ × ∂p/∂θ points
    // outward: the order a, b, c is counter-clockwise seen from outside.
    let columns = segments + 1;
    for j in 0..rings {
        for i in 0..segments {
            let a = j * columns + i;
            let b = a + 1;
            let c = a + columns;
            let d = c + 1;
            mesh.indices.extend([a, b, c, b, d, c]);
        }
    }
    Ok(mesh)
}

/// An empty mesh with room for the given counts, or an error instead of an allocation abort
/// when the memory is not there.
fn reserve_mesh(vertex_count: u64, index_count: u64) -> Result<Mesh> {
    let too_big = || {
        Error::InvalidInput(format!(
            "a mesh of {vertex_count} vertices and {index_count} indices does not fit in memory"
        ))
    };
    let vertex_count = usize::try_from(vertex_count).map_err(|_| too_big())?;
    let index_count = usize::try_from(index_count).map_err(|_| too_big())?;
    let mut mesh = Mesh::default();
    mesh.vertices
        .try_reserve_exact(vertex_count)
        .map_err(|_| too_big())?;
    mesh.indices
        .try_reserve_exact(index_count)
        .map_err(|_| too_big())?;
    Ok(mesh)
}

/// A cube of half-extent 1 centred at the origin with flat faces: each face has its own four
/// vertices carrying its normal (24 in all, so the edges stay sharp) and two triangles.
pub fn cube() -> Mesh {
    // Each face as (outward normal n, edge direction u). With v = n × u the frame is
    // right-handed (u × v = n), so corners −u−v, +u−v, +u+v, −u+v run counter-clockwise
    // seen from outside.
    let faces = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z),
        (Vec3::Y, Vec3::Z),
        (Vec3::NEG_Y, Vec3::X),
        (Vec3::Z, Vec3::X),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    let mut mesh = Mesh::default();
    for (normal, u) in faces {
        let v = normal.cross(u);
        let first = mesh.vertices.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            mesh.vertices.push(vertex(normal + su * u + sv * v, normal));
        }
        mesh.indices
            .extend([first, first + 1, first + 2, first, first + 2, first + 3]);
    }
    mesh
}

// ---------------------------------------------------------------------------------------------
// Normals and framing
// ---------------------------------------------------------------------------------------------

/// Replaces every vertex normal with the area-weighted average of the faces around it.
///
/// Each triangle adds its un-normalised cross product (b − a) × (c − a), whose length is twice
/// its area, to each of its three vertices; the sums are then normalised. Large faces thus
/// count more than slivers next to them. A vertex whose sum is zero or not finite (unused, or
/// only in degenerate triangles) gets +Z rather than NaN. The sums are taken in f64 so that
/// large coordinates cannot overflow to infinity. Triangles with an index out of range are
/// skipped; [`Mesh::validate`] is the place that rejects them.
pub fn compute_normals(mesh: &mut Mesh) {
    let position = |vertex: &Vertex| Vec3::from_array(vertex.position).as_dvec3();
    let mut sums = vec![DVec3::ZERO; mesh.vertices.len()];
    for triangle in mesh.indices.chunks_exact(3) {
        let corners = [triangle[0], triangle[1], triangle[2]].map(|i| i as usize);
        let [Some(a), Some(b), Some(c)] = corners.map(|i| mesh.vertices.get(i)) else {
            continue;
        };
        let face = (position(b) - position(a)).cross(position(c) - position(a));
        for i in corners {
            sums[i] += face;
        }
    }
    for (vertex, sum) in mesh.vertices.iter_mut().zip(sums) {
        vertex.normal = sum.try_normalize().unwrap_or(DVec3::Z).as_vec3().to_array();
    }
}

/// Centres the mesh's bounding box on the origin and scales it uniformly so that its largest
/// half-extent is 1, so any model fits the default view. A mesh of zero extent (all vertices
/// at one point) is only moved; an empty mesh is left alone. Normals keep their directions,
/// which a uniform positive scale does not change.
pub fn fit_to_unit(mesh: &mut Mesh) {
    let position = |vertex: &Vertex| Vec3::from_array(vertex.position).as_dvec3();
    let Some(first) = mesh.vertices.first().map(position) else {
        return;
    };
    let (min, max) = mesh
        .vertices
        .iter()
        .map(position)
        .fold((first, first), |(min, max), p| (min.min(p), max.max(p)));
    let centre = 0.5 * (min + max);
    let half_extent = (0.5 * (max - min)).max_element();
    let scale = if half_extent > 0.0 && half_extent.is_finite() {
        1.0 / half_extent
    } else {
        1.0
    };
    for vertex in &mut mesh.vertices {
        vertex.position = ((position(vertex) - centre) * scale).as_vec3().to_array();
    }
}

// ---------------------------------------------------------------------------------------------
// OBJ files
// ---------------------------------------------------------------------------------------------

/// Reads a Wavefront OBJ file into one mesh.
///
/// All objects and groups are merged into one mesh, and polygons become triangle fans (both
/// done by `tobj`, with `triangulate` and `single_index`). Normals come from the file's `vn`
/// data when every vertex has a usable one, and are otherwise computed with
/// [`compute_normals`]; either way they are returned unit length. Texture coordinates,
/// materials, lines and points are not used.
///
/// `tobj` is handed a cleaned copy of the file made by a line-by-line pre-scan
/// (`scan_obj`), which reports the first bad line as `path:LINE: message`. It exists
/// because `tobj`'s errors carry no line number, `tobj` accepts `nan` and `inf` coordinates,
/// and some out-of-range face indices make it overflow (a panic in debug builds).
///
/// Errors with [`Error::Mesh`] when the file cannot be read (the OS error is included), is not
/// UTF-8, has a malformed `v`, `vn` or `f` line, a face index out of range or a non-finite
/// coordinate, or contains no triangles.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let fail = |line: Option<usize>, message: String| Error::Mesh {
        path: match line {
            Some(line) => format!("{}:{line}", path.display()),
            None => path.display().to_string(),
        },
        message,
    };
    let bytes =
        std::fs::read(path).map_err(|e| fail(None, format!("cannot read the file: {e}")))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        fail(
            Some(line),
            "not UTF-8 text; is this an OBJ file?".to_string(),
        )
    })?;
    let scan = scan_obj(text).map_err(|e| fail(Some(e.line), e.message))?;
    if scan.faces == 0 {
        return Err(fail(
            None,
            format!(
                "contains no triangles ({} vertices, no `f` lines)",
                scan.positions
            ),
        ));
    }

    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = scan.clean.as_bytes();
    // The cleaned text has no `mtllib` lines, so this material loader is never called.
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &options, |_| Ok(Default::default()))
            .map_err(|e| fail(None, format!("malformed OBJ: {e}")))?;
    let mesh = merge_models(&models).map_err(|message| fail(None, message))?;
    mesh.validate().map_err(|e| fail(None, e.to_string()))?;
    Ok(mesh)
}

/// Appends every `tobj` model to one mesh. A model keeps its own normals only if it has one
/// per vertex and each can be normalised; otherwise its normals are computed.
fn merge_models(models: &[tobj::Model]) -> std::result::Result<Mesh, String> {
    let too_many = || "too many vertices for 32-bit indices".to_string();
    let mut mesh = Mesh::default();
    for model in models {
        let source = &model.mesh;
        let normals: Option<Vec<Vec3>> = (source.normals.len() == source.positions.len())
            .then(|| {
                source
                    .normals
                    .chunks_exact(3)
                    .map(|n| Vec3::from_slice(n).try_normalize())
                    .collect()
            })
            .flatten();
        let mut part = Mesh {
            vertices: source
                .positions
                .chunks_exact(3)
                .map(|p| vertex(Vec3::from_slice(p), Vec3::ZERO))
                .collect(),
            indices: source.indices.clone(),
        };
        match normals {
            Some(normals) => {
                for (vertex, normal) in part.vertices.iter_mut().zip(normals) {
                    vertex.normal = normal.to_array();
                }
            }
            None => compute_normals(&mut part),
        }
        let first = u32::try_from(mesh.vertices.len()).map_err(|_| too_many())?;
        for index in part.indices {
            mesh.indices
                .push(index.checked_add(first).ok_or_else(too_many)?);
        }
        mesh.vertices.append(&mut part.vertices);
    }
    Ok(mesh)
}

/// What [`scan_obj`] found: the text to hand to `tobj` and how many vertices and faces it has.
struct ObjScan {
    clean: String,
    positions: usize,
    faces: usize,
}

/// The first problem [`scan_obj`] found, on 1-based line `line`.
struct LineError {
    line: usize,
    message: String,
}

/// Checks each line of an OBJ file and builds the cleaned copy `tobj` reads.
///
/// The copy keeps only `v`, `vn` and `f` lines, in their original order: `#` comments are cut
/// (`tobj` rejects `v 1 2 3 # note`), a `v` line keeps its x y z and weight w but not a
/// colour, and each face vertex becomes `v` or `v//vn` with absolute indices checked against
/// the lines above it. Texture-coordinate references are dropped, so `single_index` does not
/// split vertices (and their normals) along UV seams. Every other statement (`vt`, `o`, `g`,
/// `s`, `l`, `p`, `mtllib`, `usemtl`, unknown ones) is skipped, as `tobj` skips unknown ones.
fn scan_obj(text: &str) -> std::result::Result<ObjScan, LineError> {
    // A UTF-8 byte-order mark would otherwise glue itself to the first keyword.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut scan = ObjScan {
        clean: String::with_capacity(text.len()),
        positions: 0,
        faces: 0,
    };
    let mut normals = 0;
    for (number, line) in text.lines().enumerate() {
        let code = line.split('#').next().unwrap_or_default();
        let mut words = code.split_whitespace();
        let keyword = words.next();
        let words: Vec<&str> = words.collect();
        let at = |message: String| LineError {
            line: number + 1,
            message,
        };
        let clean = match keyword {
            Some("v") => {
                scan.positions += 1;
                scan_position(&words).map_err(at)?
            }
            Some("vn") => {
                normals += 1;
                scan_normal(&words).map_err(at)?
            }
            Some("f") => {
                scan.faces += 1;
                scan_face(&words, scan.positions, normals).map_err(at)?
            }
            _ => continue,
        };
        scan.clean.push_str(&clean);
        scan.clean.push('\n');
    }
    Ok(scan)
}

/// Checks a `v` line's values (x y z, x y z w, or x y z r g b) and returns the line to keep.
fn scan_position(words: &[&str]) -> std::result::Result<String, String> {
    let numbers = parse_numbers(words)?;
    match numbers[..] {
        [_, _, _] | [_, _, _, _, _, _] => Ok(format!("v {} {} {}", words[0], words[1], words[2])),
        [x, y, z, w] => {
            if w == 0.0 {
                return Err("vertex weight w is 0".to_string());
            }
            if !Vec3::new(x / w, y / w, z / w).is_finite() {
                return Err(format!("vertex ({x} {y} {z}) / w = {w} is not finite"));
            }
            Ok(format!("v {}", words.join(" ")))
        }
        _ => Err(format!(
            "`v` needs x y z (optionally w, or r g b), got {} values",
            numbers.len()
        )),
    }
}

/// Checks a `vn` line (x y z) and returns the line to keep.
fn scan_normal(words: &[&str]) -> std::result::Result<String, String> {
    match parse_numbers(words)?[..] {
        [_, _, _] => Ok(format!("vn {}", words.join(" "))),
        ref numbers => Err(format!("`vn` needs x y z, got {} values", numbers.len())),
    }
}

/// Parses every word as a finite `f32`.
fn parse_numbers(words: &[&str]) -> std::result::Result<Vec<f32>, String> {
    words
        .iter()
        .map(|word| match word.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(format!("non-finite coordinate `{word}`")),
            Err(_) => Err(format!("`{word}` is not a number")),
        })
        .collect()
}

/// Checks an `f` line against the `positions` and `normals` defined above it and returns it
/// rewritten with absolute indices and without texture coordinates.
fn scan_face(
    words: &[&str],
    positions: usize,
    normals: usize,
) -> std::result::Result<String, String> {
    if words.len() < 3 {
        return Err(format!(
            "a face needs at least 3 vertices, got {}",
            words.len()
        ));
    }
    let mut vertices = Vec::with_capacity(words.len());
    for word in words {
        let not_a_vertex =
            || format!("`{word}` is not a face vertex (expected v, v/vt, v//vn or v/vt/vn)");
        let mut parts = word.split('/');
        let (v, vt, vn) = (
            parts.next().unwrap_or_default(),
            parts.next().unwrap_or_default(),
            parts.next().unwrap_or_default(),
        );
        if parts.next().is_some() || v.is_empty() || !(vt.is_empty() || vt.parse::<i64>().is_ok()) {
            return Err(not_a_vertex());
        }
        let v = resolve_index(v, positions, "vertex", "v")?;
        vertices.push(if vn.is_empty() {
            v.to_string()
        } else {
            format!("{v}//{}", resolve_index(vn, normals, "normal", "vn")?)
        });
    }
    Ok(format!("f {}", vertices.join(" ")))
}

/// Turns an OBJ index (1-based, or negative to count back from the latest element) into an
/// absolute 1-based one, checked against the `defined` elements (`keyword` lines) so far.
fn resolve_index(
    word: &str,
    defined: usize,
    what: &str,
    keyword: &str,
) -> std::result::Result<usize, String> {
    let index: i64 = word
        .parse()
        .map_err(|_| format!("`{word}` is not a {what} index"))?;
    let limit = i64::try_from(defined).unwrap_or(i64::MAX);
    let absolute = if index < 0 { limit + index + 1 } else { index };
    if index == 0 {
        Err(format!("{what} index 0 is invalid (OBJ counts from 1)"))
    } else if absolute < 1 || absolute > limit {
        Err(format!(
            "face refers to {what} {index}, but only {defined} `{keyword}` lines come before it"
        ))
    } else {
        // 1 <= absolute <= defined, so it fits a usize.
        Ok(absolute as usize)
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use glam::Vec2;

    use super::*;
    use crate::scene::Camera;

    /// The shared test models (`VKPHONG_MODELS` overrides the folder).
    fn model(name: &str) -> PathBuf {
        std::env::var_os("VKPHONG_MODELS")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from("/work/shared/models"))
            .join(name)
    }

    fn position(mesh: &Mesh, index: u32) -> Vec3 {
        Vec3::from_array(mesh.vertices[index as usize].position)
    }

    fn triangles_of(mesh: &Mesh) -> Vec<[Vec3; 3]> {
        mesh.indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]].map(|i| position(mesh, i)))
            .collect()
    }

    /// The geometric normal (b − a) × (c − a), twice the area long.
    fn winding_normal([a, b, c]: [Vec3; 3]) -> Vec3 {
        (b - a).cross(c - a)
    }

    /// Asserts that each triangle of a shape around the origin with non-negligible area winds
    /// counter-clockwise seen from outside; returns how many triangles were checked.
    fn assert_outward(mesh: &Mesh) -> usize {
        let mut checked = 0;
        for (t, corners) in triangles_of(mesh).into_iter().enumerate() {
            let normal = winding_normal(corners);
            if normal.length() < 1e-6 {
                continue;
            }
            let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
            assert!(
                normal.dot(centroid) > 0.0,
                "triangle {t} {corners:?} winds inward"
            );
            checked += 1;
        }
        checked
    }

    fn assert_unit_normals(mesh: &Mesh) {
        for (i, vertex) in mesh.vertices.iter().enumerate() {
            let normal = Vec3::from_array(vertex.normal);
            assert!(
                normal.is_finite() && (normal.length() - 1.0).abs() < 1e-5,
                "normal {i} is {normal}"
            );
        }
    }

    /// Where the default camera puts a point, in normalised device coordinates (y up), on a
    /// square image.
    fn to_ndc(point: Vec3) -> Vec2 {
        let camera = Camera::default();
        let clip = camera.projection(1.0) * camera.view() * point.extend(1.0);
        Vec2::new(clip.x, clip.y) / clip.w
    }

    /// Twice the signed area of a triangle on screen: positive when counter-clockwise.
    fn screen_area(corners: [Vec3; 3]) -> f32 {
        let [a, b, c] = corners.map(to_ndc);
        (b - a).perp_dot(c - a)
    }

    #[test]
    fn triangle_faces_the_camera_counter_clockwise() {
        let mesh = triangle();
        mesh.validate().unwrap();
        assert_eq!(mesh.triangle_count(), 1);
        let corners = triangles_of(&mesh)[0];
        assert!(corners.iter().all(|p| p.z == 0.0));
        assert!(winding_normal(corners)
            .normalize()
            .abs_diff_eq(Vec3::Z, 1e-6));
        assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
        assert!(screen_area(corners) > 0.0, "clockwise on screen");
        // It fills a good part of the view, without leaving it.
        let on_screen = corners.map(to_ndc);
        assert!(on_screen.iter().all(|p| p.abs().max_element() < 1.0));
        assert!(
            screen_area(corners) > 0.5 * 4.0 * 0.5,
            "covers less than a quarter"
        );
    }

    #[test]
    fn triangles_lean_different_ways_and_face_the_camera() {
        let mesh = triangles();
        mesh.validate().unwrap();
        let all = triangles_of(&mesh);
        assert!((4..=6).contains(&all.len()));
        assert_eq!(
            mesh.vertices.len(),
            3 * all.len(),
            "triangles share vertices"
        );
        let eye = Camera::default().eye;
        let mut normals = Vec::new();
        for (t, corners) in all.iter().enumerate() {
            let normal = winding_normal(*corners).normalize();
            for &i in &mesh.indices[3 * t..3 * t + 3] {
                let stored = Vec3::from_array(mesh.vertices[i as usize].normal);
                assert!(
                    stored.abs_diff_eq(normal, 1e-5),
                    "triangle {t}: {stored} != {normal}"
                );
            }
            let tilt = normal.angle_between(Vec3::Z).to_degrees();
            assert!((20.0..=50.0).contains(&tilt), "triangle {t} tilts {tilt}°");
            let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
            assert!(normal.dot(eye - centroid) > 0.0, "triangle {t} faces away");
            assert!(
                screen_area(*corners) > 0.0,
                "triangle {t} is clockwise on screen"
            );
            let on_screen = corners.map(to_ndc);
            assert!(
                on_screen.iter().all(|p| p.abs().max_element() < 1.0),
                "{t} is cut off"
            );
            normals.push(normal);
        }
        for (i, a) in normals.iter().enumerate() {
            for b in &normals[i + 1..] {
                assert!(
                    a.angle_between(*b).to_degrees() > 10.0,
                    "{a} and {b} look alike"
                );
            }
        }
        // Their screen bounding boxes are disjoint, so they do not overlap at all.
        let boxes: Vec<(Vec2, Vec2)> = all
            .iter()
            .map(|c| {
                let p = c.map(to_ndc);
                (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]))
            })
            .collect();
        for (i, a) in boxes.iter().enumerate() {
            for (j, b) in boxes.iter().enumerate().skip(i + 1) {
                let apart = a.1.x < b.0.x || b.1.x < a.0.x || a.1.y < b.0.y || b.1.y < a.0.y;
                assert!(apart, "triangles {i} and {j} overlap on screen");
            }
        }
    }

    #[test]
    fn sphere_counts() {
        for (segments, rings) in [(3, 2), (4, 2), (7, 5), (32, 16)] {
            let mesh = uv_sphere(segments, rings).unwrap();
            let (s, r) = (segments as usize, rings as usize);
            assert_eq!(mesh.vertices.len(), (s + 1) * (r + 1));
            assert_eq!(mesh.triangle_count(), 2 * s * r);
            mesh.validate().unwrap();
        }
    }

    #[test]
    fn sphere_vertices_follow_the_formula() {
        // S = 4, R = 2: index j·5 + i. Row 0 is the north pole, row 1 the equator (φ = 0,
        // 90°, 180°, 270°, 360°), row 2 the south pole.
        let mesh = uv_sphere(4, 2).unwrap();
        let expected = [
            (0, [0.0, 1.5, 0.0]),
            (3, [0.0, 1.5, 0.0]),
            (5, [1.5, 0.0, 0.0]),
            (6, [0.0, 0.0, 1.5]),
            (7, [-1.5, 0.0, 0.0]),
            (8, [0.0, 0.0, -1.5]),
            (9, [1.5, 0.0, 0.0]),
            (10, [0.0, -1.5, 0.0]),
            (14, [0.0, -1.5, 0.0]),
        ];
        for (index, want) in expected {
            let got = position(&mesh, index);
            assert!(
                got.abs_diff_eq(Vec3::from_array(want), 1e-6),
                "vertex {index}: {got}"
            );
        }
        assert_eq!(&mesh.indices[..6], &[0, 1, 5, 1, 6, 5]);
        // Every vertex of a less regular sphere, and its normal = position / radius.
        let (segments, rings) = (5, 3);
        let mesh = uv_sphere(segments, rings).unwrap();
        for j in 0..=rings {
            for i in 0..=segments {
                let theta = std::f32::consts::PI * j as f32 / rings as f32;
                let phi = std::f32::consts::TAU * i as f32 / segments as f32;
                let unit = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    theta.sin() * phi.sin(),
                );
                let vertex = mesh.vertices[(j * (segments + 1) + i) as usize];
                let at = format!("vertex ({j}, {i})");
                assert!(
                    Vec3::from_array(vertex.position).abs_diff_eq(1.5 * unit, 1e-5),
                    "{at}"
                );
                assert!(
                    Vec3::from_array(vertex.normal).abs_diff_eq(unit, 1e-6),
                    "{at}"
                );
            }
        }
        assert_unit_normals(&mesh);
    }

    #[test]
    fn sphere_winds_outward() {
        for (segments, rings) in [(3, 2), (4, 2), (24, 12)] {
            let mesh = uv_sphere(segments, rings).unwrap();
            // All but the zero-area triangle per quad in the two polar rings are checked.
            let (s, r) = (segments as usize, rings as usize);
            assert_eq!(assert_outward(&mesh), 2 * s * r - 2 * s);
        }
    }

    #[test]
    fn sphere_rejects_bad_sizes() {
        for (segments, rings) in [(2, 8), (8, 1), (0, 0), (u32::MAX, 2), (65_535, 65_535)] {
            let result = uv_sphere(segments, rings);
            assert!(
                matches!(result, Err(Error::InvalidInput(_))),
                "{segments}×{rings} was accepted"
            );
        }
    }

    #[test]
    fn cube_is_flat_and_winds_outward() {
        let mesh = cube();
        mesh.validate().unwrap();
        assert_eq!(mesh.vertices.len(), 24);
        assert_eq!(mesh.triangle_count(), 12);
        assert_eq!(assert_outward(&mesh), 12);
        assert_unit_normals(&mesh);
        assert!(mesh
            .vertices
            .iter()
            .all(|v| v.position.iter().all(|x| x.abs() == 1.0)));
        // Each triangle's vertices carry exactly its face normal.
        for (t, corners) in triangles_of(&mesh).into_iter().enumerate() {
            let normal = winding_normal(corners).normalize();
            for &i in &mesh.indices[3 * t..3 * t + 3] {
                assert_eq!(Vec3::from_array(mesh.vertices[i as usize].normal), normal);
            }
        }
    }

    fn mesh_from(positions: &[[f32; 3]], indices: &[u32]) -> Mesh {
        Mesh {
            vertices: positions
                .iter()
                .map(|&position| Vertex {
                    position,
                    normal: [7.0, -3.0, 0.5],
                })
                .collect(),
            indices: indices.to_vec(),
        }
    }

    fn normal_of(mesh: &Mesh, index: usize) -> Vec3 {
        Vec3::from_array(mesh.vertices[index].normal)
    }

    #[test]
    fn flat_quad_gets_plus_z() {
        let quad = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut mesh = mesh_from(&quad, &[0, 1, 2, 0, 2, 3]);
        compute_normals(&mut mesh);
        assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
        // The other winding is the other side.
        let mut mesh = mesh_from(&quad, &[0, 2, 1, 0, 3, 2]);
        compute_normals(&mut mesh);
        assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, -1.0]));
    }

    #[test]
    fn shared_vertex_normal_is_weighted_by_area() {
        // The apex (vertex 0) joins a triangle of area 2 facing +Z and one of area 1/2
        // facing +X: the sum is (1, 0, 4), where an unweighted mean would give (1, 0, 1).
        let positions = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mut mesh = mesh_from(&positions, &[0, 1, 2, 0, 3, 4]);
        compute_normals(&mut mesh);
        let apex = normal_of(&mesh, 0);
        assert!(
            apex.abs_diff_eq(Vec3::new(1.0, 0.0, 4.0).normalize(), 1e-6),
            "{apex}"
        );
        assert_eq!(normal_of(&mesh, 1), Vec3::Z);
        assert_eq!(normal_of(&mesh, 3), Vec3::X);
    }

    #[test]
    fn compute_normals_never_gives_nan() {
        // Vertex 3 is unused, triangle 0 1 2 has zero area, 9 is out of range, and the last
        // triangle's cross product (1e60) overflows f32 but not the f64 sums.
        let positions = [
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [2.0, 2.0, 2.0],
            [5.0, 5.0, 5.0],
            [0.0, 1e30, 0.0],
            [0.0, 0.0, 1e30],
        ];
        let mut mesh = mesh_from(&positions, &[0, 1, 2, 0, 1, 9, 0, 4, 5]);
        compute_normals(&mut mesh);
        assert_unit_normals(&mesh);
        assert_eq!(normal_of(&mesh, 1), Vec3::Z);
        assert_eq!(normal_of(&mesh, 3), Vec3::Z);
        assert_eq!(normal_of(&mesh, 4), Vec3::X);
    }

    fn bounds(mesh: &Mesh) -> (Vec3, Vec3) {
        mesh.vertices
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(min, max), v| {
                let p = Vec3::from_array(v.position);
                (min.min(p), max.max(p))
            })
    }

    #[test]
    fn fit_to_unit_centres_and_scales() {
        // Box x 1..5, y −1..0, z 10..11: centre (3, −0.5, 10.5), largest half-extent 2.
        let positions = [[1.0, -1.0, 10.0], [5.0, 0.0, 11.0], [2.0, -0.5, 10.2]];
        let mut mesh = mesh_from(&positions, &[0, 1, 2]);
        fit_to_unit(&mut mesh);
        let (min, max) = bounds(&mesh);
        assert!(
            min.abs_diff_eq(Vec3::new(-1.0, -0.25, -0.25), 1e-6),
            "{min}"
        );
        assert!(max.abs_diff_eq(Vec3::new(1.0, 0.25, 0.25), 1e-6), "{max}");
        assert!(position(&mesh, 2).abs_diff_eq(Vec3::new(-0.5, 0.0, -0.15), 1e-6));
        assert_eq!(normal_of(&mesh, 0), Vec3::new(7.0, -3.0, 0.5));

        let mut point = mesh_from(&[[3.0, 4.0, 5.0]; 3], &[0, 1, 2]);
        fit_to_unit(&mut point);
        assert!(point.vertices.iter().all(|v| v.position == [0.0; 3]));
        let mut empty = Mesh::default();
        fit_to_unit(&mut empty);
        assert_eq!(empty, Mesh::default());
    }

    #[test]
    fn teapot_loads_with_computed_normals() {
        let mut mesh = load_obj(&model("teapot.obj")).unwrap();
        assert_eq!(mesh.triangle_count(), 6_320);
        assert!(mesh.vertices.len() <= 3_644);
        mesh.validate().unwrap();
        assert_unit_normals(&mesh);
        fit_to_unit(&mut mesh);
        let (min, max) = bounds(&mesh);
        let half = 0.5 * (max - min);
        assert!((half.max_element() - 1.0).abs() < 1e-6, "{half}");
        assert!((0.5 * (min + max)).abs_diff_eq(Vec3::ZERO, 1e-6));
    }

    #[test]
    fn spot_loads_without_splitting_uv_seams() {
        let mesh = load_obj(&model("spot.obj")).unwrap();
        assert_eq!(mesh.triangle_count(), 5_856);
        // `f v/vt` would give one vertex per (v, vt) pair; without texture coordinates each
        // of the 2,930 positions is one vertex, so normals are smooth across UV seams.
        assert_eq!(mesh.vertices.len(), 2_930);
        mesh.validate().unwrap();
        assert_unit_normals(&mesh);
    }

    /// A file under the temporary folder, removed when dropped.
    struct TempObj(PathBuf);

    impl TempObj {
        fn new(name: &str, contents: impl AsRef<[u8]>) -> Self {
            let file_name = format!("vkphong-mesh-{}-{name}.obj", std::process::id());
            let path = std::env::temp_dir().join(file_name);
            std::fs::write(&path, contents).unwrap();
            TempObj(path)
        }
    }

    impl Drop for TempObj {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    /// Loads `contents` and returns the error message, failing unless it is an
    /// [`Error::Mesh`] that names the file.
    fn load_error(name: &str, contents: &str) -> String {
        let file = TempObj::new(name, contents);
        let message = match load_obj(&file.0) {
            Err(error @ Error::Mesh { .. }) => error.to_string(),
            other => panic!("{name}: expected Error::Mesh, got {other:?}"),
        };
        assert!(message.contains(&file.0.display().to_string()), "{message}");
        message
    }

    const TRIANGLE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

    #[test]
    fn missing_file_reports_the_os_error() {
        let path = std::env::temp_dir().join(format!("vkphong-missing-{}.obj", std::process::id()));
        let message = load_obj(&path).unwrap_err().to_string();
        assert!(
            message.starts_with(&path.display().to_string()),
            "{message}"
        );
        assert!(
            message.contains("cannot read") && message.contains("os error"),
            "{message}"
        );
        let message = load_obj(&std::env::temp_dir()).unwrap_err().to_string();
        assert!(message.contains("cannot read"), "{message}");
    }

    #[test]
    fn garbage_is_rejected_with_its_line() {
        let message = load_error("prose", "this is not an OBJ file\njust some words\n");
        assert!(message.contains("contains no triangles"), "{message}");
        let message = load_error("word", "v 1 2 3\nv one 2 3\nv 0 1 0\nf 1 2 3\n");
        assert!(
            message.contains(".obj:2: `one` is not a number"),
            "{message}"
        );
        let message = load_error("short", "v 1 2 3\nv 1 2\n");
        assert!(message.contains(":2: `v` needs x y z"), "{message}");
        let message = load_error("bad-vertex", &format!("{TRIANGLE_OBJ}f 1 2 3/4/5/6\n"));
        assert!(
            message.contains(":4: `3/4/5/6` is not a face vertex"),
            "{message}"
        );
        let message = load_error("two-corners", &format!("{TRIANGLE_OBJ}f 1 2\n"));
        assert!(
            message.contains(":4: a face needs at least 3 vertices"),
            "{message}"
        );
        let file = TempObj::new("binary", [0x76u8, 0x20, 0xff, 0xfe, 0x00]);
        let message = load_obj(&file.0).unwrap_err().to_string();
        assert!(message.contains(".obj:1: not UTF-8"), "{message}");
    }

    #[test]
    fn face_index_out_of_range_is_rejected() {
        let message = load_error("range", &format!("{TRIANGLE_OBJ}f 1 2 4\n"));
        assert!(
            message.contains(":4: face refers to vertex 4, but only 3"),
            "{message}"
        );
        let message = load_error("zero", &format!("{TRIANGLE_OBJ}f 0 1 2\n"));
        assert!(
            message.contains(":4: vertex index 0 is invalid"),
            "{message}"
        );
        let message = load_error("relative", &format!("{TRIANGLE_OBJ}f -1 -2 -4\n"));
        assert!(
            message.contains(":4: face refers to vertex -4"),
            "{message}"
        );
        let message = load_error(
            "normal",
            &format!("{TRIANGLE_OBJ}vn 0 0 1\nf 1//1 2//1 3//2\n"),
        );
        assert!(
            message.contains(":5: face refers to normal 2, but only 1"),
            "{message}"
        );
        let message = load_error("forward", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
        assert!(
            message.contains(":1: face refers to vertex 1, but only 0"),
            "{message}"
        );
    }

    #[test]
    fn vertices_only_is_rejected() {
        let message = load_error("points", TRIANGLE_OBJ);
        assert!(
            message.contains("contains no triangles (3 vertices"),
            "{message}"
        );
        let message = load_error("empty", "");
        assert!(
            message.contains("contains no triangles (0 vertices"),
            "{message}"
        );
    }

    #[test]
    fn non_finite_coordinates_are_rejected() {
        let message = load_error("nan", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(
            message.contains(":2: non-finite coordinate `nan`"),
            "{message}"
        );
        let message = load_error("overflow", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(
            message.contains(":2: non-finite coordinate `1e39`"),
            "{message}"
        );
        let message = load_error("w-zero", "v 0 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(message.contains(":1: vertex weight w is 0"), "{message}");
        let message = load_error("w-tiny", "v 1e30 0 0 1e-30\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(
            message.contains(":1: vertex (") && message.contains("not finite"),
            "{message}"
        );
        let message = load_error(
            "vn-inf",
            &format!("{TRIANGLE_OBJ}vn 0 inf 1\nf 1//1 2//1 3//1\n"),
        );
        assert!(
            message.contains(":4: non-finite coordinate `inf`"),
            "{message}"
        );
    }

    #[test]
    fn tolerant_of_common_obj_variations() {
        // A byte-order mark, CRLF, comments after data, a quad, relative indices, texture
        // coordinates, groups, materials, a weight w, a vertex colour, and file normals that
        // deliberately disagree with the winding (so we can see they were used).
        let text = "\u{feff}# a quad\r\nmtllib nowhere.mtl\r\no quad\r\n\
                    v 0 0 0 # origin\r\nv 2 0 0 1\r\nv 2 2 0 0.5 0.5 0.5\r\nv 0 2 0\r\n\
                    vt 0 0\r\nvn 2 0 0\r\nusemtl\r\ng side\r\ns 1\r\n\
                    f -4/1/-1 -3/1/-1 -2/1/-1 -1/1/-1\r\nl 1 2 3\r\np 1\r\n";
        let file = TempObj::new("variations", text);
        let mesh = load_obj(&file.0).unwrap();
        assert_eq!(mesh.triangle_count(), 2);
        assert_eq!(mesh.vertices.len(), 4);
        assert_eq!(position(&mesh, mesh.indices[2]), Vec3::new(2.0, 2.0, 0.0));
        assert!(mesh.vertices.iter().all(|v| v.normal == [1.0, 0.0, 0.0]));
    }

    #[test]
    fn inputs_that_trouble_tobj_do_not_panic() {
        // Each line is appended to a valid triangle; the load may succeed or fail, but must
        // return. `f 1/-5 …` with one `vt` overflows inside tobj 4.0.5 (a debug-build panic).
        let lines = [
            "vt 0 0\nf 1/-5 2/-5 3/-5",
            "vn 0 0 1\nf 1//-5 2//-5 3//-5",
            "f 1/9223372036854775807 2 3",
            "f 9223372036854775807 1 2",
            "f -9223372036854775808 1 2",
            "f 1//99999999999999999999 2 3",
            "f 1/x 2 3",
            "f",
            "f //1 2 3",
            "v",
            "vn",
            "v 1 2 3 4 5",
            "usemtl",
            "mtllib",
            "o",
            "g",
            "\\",
            "v 1 2 3 \\\n4 5 6",
        ];
        for (i, line) in lines.iter().enumerate() {
            let file = TempObj::new(
                &format!("nasty-{i}"),
                format!("{TRIANGLE_OBJ}f 1 2 3\n{line}\n"),
            );
            if let Ok(mesh) = load_obj(&file.0) {
                mesh.validate().unwrap();
                assert_unit_normals(&mesh);
            }
        }
    }
}
