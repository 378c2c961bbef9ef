//! Tests of the OBJ loader on the test models and on small hand-written files.

use std::path::PathBuf;

use super::*;
use crate::mesh::fit_to_unit;
use crate::mesh::tests::{assert_unit_normals, bounds, position};

/// The test models in `assets/models` (`VKPHONG_MODELS` overrides the folder).
fn model(name: &str) -> PathBuf {
    std::env::var_os("VKPHONG_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models"))
        .join(name)
}

#[test]
fn teapot_loads_with_computed_normals() {
    let mut mesh = load_obj(&model("teapot.obj")).unwrap();
    assert_eq!(mesh.triangle_count(), 6_320);
    assert!(mesh.vertices.len() <= 3_644);
    mesh.validate().unwrap();
    assert_unit_normals(&mesh);
    fit_to_unit(&mut mesh).unwrap();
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

#[test]
fn zero_length_file_normals_are_recomputed_and_counted() {
    // A quad in z = 0, counter-clockwise from +Z, with file normals +X except two of zero
    // length: those two get +Z from their faces, the others keep the file's +X.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 1 0 0\nvn 0 0 0\n\
                f 1//1 2//2 3//1\nf 1//1 3//1 4//2\n";
    let file = TempObj::new("zero-normals", text);
    let (mesh, report) = load_obj_report(&file.0).unwrap();
    assert_eq!(report.zero_normals, 2, "{report:?}");
    assert_eq!(report.zero_area_triangles, 0);
    assert_unit_normals(&mesh);
    let normal_at = |p: Vec3| {
        let i = mesh
            .vertices
            .iter()
            .position(|v| v.position == p.to_array());
        mesh.vertices[i.unwrap()].normal
    };
    assert_eq!(normal_at(Vec3::X), [0.0, 0.0, 1.0]);
    assert_eq!(normal_at(Vec3::Y), [0.0, 0.0, 1.0]);
    assert_eq!(normal_at(Vec3::ZERO), [1.0, 0.0, 0.0]);
    let warnings = report.warnings();
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].starts_with("2 vertex normal(s) of zero length"),
        "{warnings:?}"
    );
}

#[test]
fn zero_area_triangles_are_dropped_with_a_count() {
    let text = format!("{TRIANGLE_OBJ}v 5 5 5\nf 1 2 3\nf 4 4 4\nf 1 2 2\nf 1 2 -1\n");
    let file = TempObj::new("zero-area", text);
    let (mesh, report) = load_obj_report(&file.0).unwrap();
    assert_eq!(mesh.triangle_count(), 2, "{:?}", mesh.indices);
    assert_eq!(report.zero_area_triangles, 2);
    assert_eq!(report.zero_normals, 0);
    assert!(report.warnings()[0].starts_with("2 triangle(s) of zero area"));
    // Nothing repaired, nothing said.
    let file = TempObj::new("clean", format!("{TRIANGLE_OBJ}f 1 2 3\n"));
    assert!(load_obj_report(&file.0).unwrap().1.warnings().is_empty());
}

#[test]
fn a_file_of_only_zero_area_triangles_is_refused() {
    let message = load_error("all-zero", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 3 2 1\n");
    assert!(
        message.contains("all 2 triangle(s) have zero area"),
        "{message}"
    );
    let message = load_error("collinear", "v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n");
    assert!(message.contains("zero area"), "{message}");
}
