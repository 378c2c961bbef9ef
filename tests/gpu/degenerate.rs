//! Degenerate geometry on the GPU (lavapipe, validation on): what the loader repairs renders
//! as the rule says, what is kept draws nothing, and no pixel is computed from a NaN.
//!
//! The rules (src/mesh): a file normal of zero length is recomputed from the faces around
//! its vertex, zero-area triangles are dropped on load (both with a counted warning), a mesh
//! of zero extent cannot be fitted, and `Mesh::validate` refuses a normal the shaders cannot
//! normalise. Each image is compared, pixel by pixel, with the CPU oracle's rendering of a
//! mesh this file writes out by hand with the normals the rule prescribes, so a loader that
//! applies another rule fails the comparison.

use crate::common;

use std::path::PathBuf;

use common::{assert_image_matches_oracle, with_renderer};
use glam::Vec3;
use image::RgbaImage;
use vkphong::mesh::{self, Mesh, Vertex};
use vkphong::{DebugView, Scene, ShadingModel};

const W: u32 = 96;
const H: u32 = 72;

/// A file under the temporary folder, removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn new(name: &str, contents: &str) -> Self {
        let name = format!("vkphong-degenerate-{}-{name}", std::process::id());
        let path = std::env::temp_dir().join(name);
        std::fs::write(&path, contents).unwrap();
        TempFile(path)
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// On lavapipe a NaN normal shades as ambient only in the shaded view (every `NdotL > 0`
/// test is false), which looks plausible; in the normal view 0.5·N + 0.5 is NaN and a UNORM
/// attachment stores it as 0 (measured: a triangle with zero normals gives (0, 0, 0) there,
/// the oracle (128, 128, 128)). No real pixel is black in either view of these scenes: the
/// shaded one has an ambient term of 0.1 · 1 and a background of (13, 13, 20)/255, and a
/// unit normal cannot be (−1, −1, −1). So a black pixel means a NaN reached the colour.
fn assert_no_nan_pixels(name: &str, image: &RgbaImage) {
    let black = image.pixels().filter(|p| p.0[..3] == [0, 0, 0]).count();
    assert_eq!(
        black, 0,
        "{name}: {black} black pixels (computed from a NaN)"
    );
}

/// Renders `base` in every shading model, shaded and as normals, and compares each image
/// with the oracle's rendering of `expected` (the same scene with the mesh the rule says
/// the renderer should have drawn).
fn render_every_model(name: &str, base: &Scene, expected: &Scene) {
    with_renderer(|renderer| {
        for model in ShadingModel::ALL {
            for view in [DebugView::Shaded, DebugView::Normal] {
                let mut scene = base.clone();
                (scene.shading_model, scene.view) = (model, view);
                let mut reference = expected.clone();
                (reference.shading_model, reference.view) = (model, view);
                let label = format!("{name}-{}-{}", model.name(), view.name());
                let image = renderer.render(&scene, W, H).expect("render");
                assert_no_nan_pixels(&label, &image);
                assert_image_matches_oracle(&label, &image, &reference);
            }
        }
    });
}

#[test]
fn the_nan_check_rejects_a_black_pixel() {
    let mut image = RgbaImage::from_pixel(8, 8, image::Rgba([13, 13, 20, 255]));
    assert_no_nan_pixels("background", &image);
    image.put_pixel(3, 4, image::Rgba([0, 0, 0, 255]));
    let caught = std::panic::catch_unwind(|| assert_no_nan_pixels("one NaN", &image));
    assert!(caught.is_err(), "a black pixel went unnoticed");
}

/// The corners of a quad in the plane through the origin with normal (0.3, 0.4, 1), seen
/// counter-clockwise from the default camera.
fn tilted_quad() -> [Vec3; 4] {
    let lift = |x: f32, y: f32| Vec3::new(x, y, -(0.3 * x + 0.4 * y));
    [
        lift(-1.0, -0.8),
        lift(1.0, -0.8),
        lift(1.0, 0.8),
        lift(-1.0, 0.8),
    ]
}

fn obj_vertex(p: Vec3) -> String {
    format!("v {} {} {}\n", p.x, p.y, p.z)
}

#[test]
fn zero_length_file_normals_render_with_their_face_normal() {
    // Vertices 1 and 3 carry the file normal m, which deliberately disagrees with the face;
    // 2 and 4 carry (0, 0, 0) and must get the face normal n. Recomputing the whole model
    // (n everywhere), +Z for the zero ones, or passing them through all give another image.
    let corners = tilted_quad();
    let m = Vec3::new(-0.5, 0.2, 1.0).normalize();
    let n = Vec3::new(0.3, 0.4, 1.0).normalize();
    let mut text: String = corners.iter().copied().map(obj_vertex).collect();
    text.push_str(&format!("vn {} {} {}\nvn 0 0 0\n", m.x, m.y, m.z));
    text.push_str("f 1//1 2//2 3//1\nf 1//1 3//1 4//2\n");
    let file = TempFile::new("zero-normals.obj", &text);
    let (loaded, report) = mesh::load_obj_report(&file.0).expect("load");
    assert_eq!(report.zero_normals, 2, "{report:?}");

    let normals = [m, n, m, n];
    let expected = Mesh {
        vertices: (0..4)
            .map(|i| Vertex {
                position: corners[i].to_array(),
                normal: normals[i].to_array(),
            })
            .collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
    };
    let mut scene = Scene::new(loaded);
    scene.light.position = Vec3::new(1.0, 1.5, 2.5);
    scene.material.shininess = 8.0;
    let mut reference = scene.clone();
    reference.mesh = expected.into();
    render_every_model("zero-normals", &scene, &reference);
}

/// Five lit triangles plus zero-area ones that cross the middle of the view: coincident
/// corners, collinear corners, a repeated index.
fn with_zero_area_triangles(mut mesh: Mesh) -> (Mesh, usize) {
    let first = mesh.vertices.len() as u32;
    let extra = [
        [-1.5, 0.0, 0.5],
        [0.0, 0.0, 0.5],
        [1.5, 0.0, 0.5],
        [0.2, 0.3, 0.6],
        [0.2, 0.3, 0.6],
    ];
    mesh.vertices.extend(extra.map(|p| Vertex {
        position: p,
        normal: [0.0, 0.0, 1.0],
    }));
    let [a, b, c, d, e] = [0, 1, 2, 3, 4].map(|i| first + i);
    mesh.indices
        .extend([a, b, c, c, b, a, d, e, d, a, a, c, 0, 1, 1]);
    (mesh, 5)
}

#[test]
fn zero_area_triangles_kept_in_a_mesh_draw_nothing() {
    // Given straight to the renderer (Mesh::validate keeps them), the zero-area triangles must
    // draw no pixel in any model, flat included (it has no face normal to shade with): the
    // image equals the oracle's for the mesh without them.
    let clean = mesh::triangles();
    let (degenerate, added) = with_zero_area_triangles(clean.clone());
    assert_eq!(degenerate.triangle_count(), clean.triangle_count() + added);
    let scene = Scene::new(degenerate);
    let reference = Scene::new(clean);
    render_every_model("zero-area-kept", &scene, &reference);
}

#[test]
fn zero_area_triangles_are_dropped_on_load_and_the_rest_renders() {
    let (degenerate, added) = with_zero_area_triangles(mesh::triangles());
    let mut text: String = degenerate
        .vertices
        .iter()
        .map(|v| obj_vertex(Vec3::from_array(v.position)))
        .collect();
    for t in degenerate.indices.chunks_exact(3) {
        text.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let file = TempFile::new("zero-area.obj", &text);
    let (loaded, report) = mesh::load_obj_report(&file.0).expect("load");
    assert_eq!(report.zero_area_triangles, added, "{report:?}");
    assert_eq!(loaded.triangle_count(), mesh::triangles().triangle_count());
    // The file has no normals: the loader computes them, and for these separate flat
    // triangles that is each one's face normal, which triangles() also carries.
    let scene = Scene::new(loaded);
    render_every_model("zero-area-dropped", &scene, &Scene::new(mesh::triangles()));
}

#[test]
fn normals_the_shader_cannot_normalise_never_reach_the_gpu() {
    let mut mesh = mesh::triangle();
    mesh.vertices[2].normal = [0.0, 1e-30, 0.0];
    let scene = Scene::new(mesh);
    let message = with_renderer(|renderer| renderer.render(&scene, W, H).unwrap_err());
    assert!(
        message.to_string().contains("vertex 2 has a normal"),
        "{message}"
    );
}

fn vkphong(args: &[&str]) -> std::process::Output {
    common::vkphong_command()
        .args(args)
        .env("VKPHONG_VALIDATION", "1")
        .output()
        .expect("run vkphong")
}

#[test]
fn the_cli_prints_the_repair_counts_and_refuses_a_point() {
    let out = TempFile::new("out.png", "");
    let _ = std::fs::remove_file(&out.0);
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nvn 0 0 0\nvn 0 0 1\n\
                f 1//1 2//2 3//2\nf 4//2 4//2 4//2\nf 1//2 2//2 2//2\n";
    let file = TempFile::new("repairs.obj", text);
    let path = file.0.to_str().unwrap();
    let size = ["--width", "32", "--height", "32"];
    let render = |mesh: &str| {
        let mut args = vec!["render", "--mesh", mesh, "--out", out.0.to_str().unwrap()];
        args.extend(size);
        vkphong(&args)
    };
    let output = render(path);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "vkphong: warning: {path}: 1 vertex normal(s) of zero length"
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains("2 triangle(s) of zero area (coincident or collinear corners) dropped"),
        "{stderr}"
    );
    assert!(!stderr.contains("error: validation layer"), "{stderr}");

    // A mesh whose points coincide: a clear error, exit 2 (the file the command line names is
    // wrong), and the PNG already there is kept.
    let point = TempFile::new("point.obj", "v 2 2 2\nv 2 2 2\nv 2 2 2\nf 1 2 3\n");
    let before = std::fs::read(&out.0).unwrap();
    for extra in [&[][..], &["--no-fit"][..]] {
        let mut args = vec!["render", "--mesh", point.0.to_str().unwrap()];
        args.extend(["--out", out.0.to_str().unwrap()]);
        args.extend(extra);
        let output = vkphong(&args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("have zero area"), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    assert_eq!(
        std::fs::read(&out.0).unwrap(),
        before,
        "the old PNG changed"
    );
}
