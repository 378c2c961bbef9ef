//! Wavefront OBJ loading, with a line-numbered pre-scan in front of `tobj`.

use std::path::Path;

use glam::Vec3;

use super::{compute_normals, drop_zero_area_triangles, vertex, Mesh};
use crate::error::{Error, Result};

/// Reads a Wavefront OBJ file into one mesh, and logs (`log::warn!`, naming the file) what
/// it had to repair; [`load_obj_report`] returns that instead. The `vkphong` binary prints
/// these warnings on stderr.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let (mesh, report) = load_obj_report(path)?;
    for warning in report.warnings() {
        log::warn!("{}: {warning}", path.display());
    }
    Ok(mesh)
}

/// What [`load_obj_report`] repaired in a file that still loaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadReport {
    /// Vertices whose file normal (`vn`) has zero length: their normals were computed from
    /// the faces around them instead, as for a file without normals.
    pub zero_normals: usize,
    /// Triangles of zero area (coincident or collinear corners), dropped.
    pub zero_area_triangles: usize,
}

impl LoadReport {
    /// One sentence per kind of repair, with its count; empty when nothing was repaired.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.zero_normals > 0 {
            warnings.push(format!(
                "{} vertex normal(s) of zero length in the file, recomputed from the faces \
                 around them",
                self.zero_normals
            ));
        }
        if self.zero_area_triangles > 0 {
            warnings.push(format!(
                "{} triangle(s) of zero area (coincident or collinear corners) dropped",
                self.zero_area_triangles
            ));
        }
        warnings
    }
}

/// Reads a Wavefront OBJ file into one mesh, and says what it repaired.
///
/// All objects and groups are merged into one mesh, and polygons become triangle fans (both
/// done by `tobj`, with `triangulate` and `single_index`). Normals come from the file's `vn`
/// data when every vertex has one, and are otherwise computed with [`compute_normals`]; a
/// file normal of zero length is replaced by the computed one (counted in
/// [`LoadReport::zero_normals`]). Either way they are returned unit length. Triangles of zero
/// area are dropped ([`drop_zero_area_triangles`], counted in
/// [`LoadReport::zero_area_triangles`]). Texture coordinates, materials, lines and points are
/// not used.
///
/// `tobj` is handed a cleaned copy of the file made by a line-by-line pre-scan
/// (`scan_obj`), which reports the first bad line as `path:LINE: message`. It exists
/// because `tobj`'s errors carry no line number, `tobj` accepts `nan` and `inf` coordinates,
/// and some out-of-range face indices make it overflow (a panic in debug builds).
///
/// Errors with [`Error::Mesh`] when the file cannot be read (the OS error is included), is not
/// UTF-8, has a malformed `v`, `vn` or `f` line, a face index out of range or a non-finite
/// coordinate, or contains no triangles, or only triangles of zero area.
pub fn load_obj_report(path: &Path) -> Result<(Mesh, LoadReport)> {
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
    let (mut mesh, zero_normals) = merge_models(&models).map_err(|message| fail(None, message))?;
    let triangles = mesh.triangle_count();
    let zero_area_triangles = drop_zero_area_triangles(&mut mesh);
    if triangles > 0 && zero_area_triangles == triangles {
        return Err(fail(
            None,
            format!(
                "all {triangles} triangle(s) have zero area (coincident or collinear corners): \
                 nothing to draw"
            ),
        ));
    }
    mesh.validate().map_err(|e| fail(None, e.to_string()))?;
    let report = LoadReport {
        zero_normals,
        zero_area_triangles,
    };
    Ok((mesh, report))
}

/// Appends every `tobj` model to one mesh, and returns it with the number of file normals
/// that had zero length. A model keeps its own normals if it has one per vertex; those that
/// cannot be normalised (zero length, in f64) are replaced by the computed ones. A model
/// without (enough) normals gets computed ones throughout.
fn merge_models(models: &[tobj::Model]) -> std::result::Result<(Mesh, usize), String> {
    let too_many = || "too many vertices for 32-bit indices".to_string();
    let mut mesh = Mesh::default();
    let mut zero_normals = 0;
    for model in models {
        let source = &model.mesh;
        let mut part = Mesh {
            vertices: source
                .positions
                .chunks_exact(3)
                .map(|p| vertex(Vec3::from_slice(p), Vec3::ZERO))
                .collect(),
            indices: source.indices.clone(),
        };
        compute_normals(&mut part);
        if source.normals.len() == source.positions.len() {
            for (vertex, normal) in part.vertices.iter_mut().zip(source.normals.chunks_exact(3)) {
                match Vec3::from_slice(normal).as_dvec3().try_normalize() {
                    Some(unit) => vertex.normal = unit.as_vec3().to_array(),
                    None => zero_normals += 1,
                }
            }
        }
        let first = u32::try_from(mesh.vertices.len()).map_err(|_| too_many())?;
        for index in part.indices {
            mesh.indices
                .push(index.checked_add(first).ok_or_else(too_many)?);
        }
        mesh.vertices.append(&mut part.vertices);
    }
    Ok((mesh, zero_normals))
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
mod tests;
