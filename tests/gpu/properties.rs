//! Property tests (proptest) of the OBJ loader (tests/gpu/value_properties.rs has the command-line
//! values and the scene validation). Bounded to a few seconds in all.
//!
//! Properties of the loader, for arbitrary bytes, OBJ token streams and valid files with
//! random edits: it returns within `corpus::LOAD_DEADLINE` and never panics; it gives either a mesh
//! that passes `Mesh::validate`, has unit normals and no zero-area triangle, or an
//! `Error::Mesh` whose message starts with the file and, for a line's fault, `:LINE:` with
//! a line that exists; a non-finite coordinate is refused with its line. A sample of loaded
//! meshes is drawn on the GPU with validation on.
//! Every input that ever failed one of these lives in `tests/corpus/obj/` (see
//! `corpus/mod.rs`).

use crate::common;
use crate::{corpus, obj_inputs};

use crate::proptest_config::config;
use common::with_renderer;
use corpus::{check_load, LoadOutcome};
use obj_inputs::{edit, obj_text, valid_obj, TRIANGLE};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use vkphong::check::oracle::{self, PixelClass};
use vkphong::{mesh, DebugView, Scene};

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn obj_loader_survives_arbitrary_bytes(bytes in prop_oneof![
        prop::collection::vec(any::<u8>(), 0..600),
        prop::collection::vec(prop::sample::select(b"vnft /-0123456789.e#\n\r\t".to_vec()), 0..600),
    ]) {
        check_load("bytes", &bytes);
    }

    #[test]
    fn obj_loader_survives_token_streams(text in obj_text(true)) {
        check_load("tokens", text.as_bytes());
    }

    /// Well-formed statements only: these files must load (or, at worst, consist of
    /// zero-area triangles alone), which exercises the path past the pre-scan into tobj.
    #[test]
    fn well_formed_token_streams_load(text in obj_text(false)) {
        if let LoadOutcome::Failed(message) = check_load("well-formed", text.as_bytes()) {
            prop_assert!(
                message.contains("have zero area") || message.contains("contains no triangles"),
                "{}\n{:?}", message, text
            );
        }
    }

    #[test]
    fn obj_loader_survives_edits_of_valid_files(
        (file, expected) in valid_obj(),
        edits in prop::collection::vec(edit(), 1..4),
    ) {
        // Unedited, it must load with the triangles it was written with.
        match check_load("valid", file.as_bytes()) {
            LoadOutcome::Loaded(mesh, report) => prop_assert_eq!(
                mesh.triangle_count() + report.zero_area_triangles, expected, "{}", file
            ),
            LoadOutcome::Failed(message) => {
                // Only a file whose every triangle has zero area may fail.
                prop_assert!(message.contains("have zero area"), "{}\n{}", message, file)
            }
        }
        let mut bytes = file.into_bytes();
        for edit in edits {
            edit.apply(&mut bytes);
        }
        check_load("edited", &bytes);
    }

    /// A valid file with one coordinate spelled non-finite (or beyond f32) fails, naming
    /// that line: no NaN or infinity reaches a mesh.
    #[test]
    fn a_non_finite_coordinate_is_refused_with_its_line(
        (file, _) in valid_obj(),
        which in any::<prop::sample::Index>(),
        axis in 1..4usize,
        spelling in prop::sample::select(vec!["nan", "NaN", "inf", "-inf", "infinity", "1e39", "-3.5e38"]),
    ) {
        let mut lines: Vec<String> = file.lines().map(str::to_string).collect();
        let vertex_lines: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].starts_with("v ")).collect();
        let line = vertex_lines[which.index(vertex_lines.len())];
        let mut words: Vec<&str> = lines[line].split(' ').collect();
        words[axis] = spelling;
        lines[line] = words.join(" ");
        let text = lines.join("\n");
        match check_load("non-finite", text.as_bytes()) {
            LoadOutcome::Failed(message) => prop_assert!(
                message.contains(&format!(":{}: non-finite coordinate `{spelling}`", line + 1)),
                "{}", message
            ),
            LoadOutcome::Loaded(..) => prop_assert!(false, "loaded {:?}", text),
        }
    }
}

/// A mesh that loads renders without a validation error (checked at teardown by
/// `with_renderer`), and none of its pixels in the normal view is black, i.e. from a NaN.
#[test]
fn a_sample_of_loaded_meshes_renders_cleanly_on_the_gpu() {
    let strategy = (obj_text(true), valid_obj()).prop_map(|(text, (valid, _))| {
        // Half of the files are valid ones, so that most of the sample loads.
        if text.len().is_multiple_of(2) {
            valid
        } else {
            format!("{TRIANGLE}f 1 2 3\n{text}")
        }
    });
    let mut runner = TestRunner::new(config(64));
    let drawn = std::cell::Cell::new(0);
    with_renderer(|renderer| {
        let renderer = std::cell::RefCell::new(renderer);
        let result = runner.run(&strategy, |text| {
            let LoadOutcome::Loaded(mut mesh, _) = check_load("gpu", text.as_bytes()) else {
                return Ok(());
            };
            mesh::fit_to_unit(&mut mesh).expect("a mesh with a triangle has an extent");
            let mut scene = Scene::new(mesh);
            scene.view = DebugView::Normal;
            let image = renderer
                .borrow_mut()
                .render(&scene, 32, 32)
                .expect("render");
            // No NaN normal (black in the normal view) where none can be: where the vertex
            // normals of every triangle point within 90° of each other, their interpolation
            // is never the zero vector (opposite normals, which a file may give, cancel
            // somewhere inside the triangle, and the shader's normalize() is undefined there).
            if !normals_can_cancel(&scene.mesh) {
                let black = image.pixels().filter(|p| p.0[..3] == [0, 0, 0]).count();
                prop_assert_eq!(black, 0, "black pixels from {:?}", text);
            }
            // Something was drawn: every pixel the oracle sees the mesh at, away from its
            // edges, is not the background on the GPU either.
            let reference = oracle::render_reference(&scene, 32, 32);
            let inside: Vec<usize> = (0..reference.classes.len())
                .filter(|&i| {
                    reference.classes[i] == PixelClass::Interior
                        && reference.triangle_ids[i] != oracle::BACKGROUND
                })
                .collect();
            let background = reference.background.0;
            let missing = (inside.iter())
                .filter(|&&i| image.as_raw()[4 * i..4 * i + 4] == background)
                .count();
            prop_assert_eq!(
                missing,
                0,
                "{} of {} mesh pixels left as background from {:?}",
                missing,
                inside.len(),
                text
            );
            if !inside.is_empty() {
                drawn.set(drawn.get() + 1);
            }
            Ok(())
        });
        result.unwrap();
    });
    // A third to a half of the random files load as a mesh that covers a pixel at 32 × 32.
    let drawn = drawn.get();
    eprintln!("{drawn} of 64 sample files loaded and covered a pixel");
    assert!(
        drawn >= 12,
        "only {drawn} of 64 sample files loaded and covered a pixel"
    );
}

/// Whether some triangle has two vertex normals 90° or more apart, so that the interpolated
/// normal may be zero inside it.
fn normals_can_cancel(mesh: &mesh::Mesh) -> bool {
    mesh.indices.chunks_exact(3).any(|t| {
        let n = |i: usize| glam::Vec3::from(mesh.vertices[t[i] as usize].normal);
        n(0).dot(n(1)) <= 0.0 || n(1).dot(n(2)) <= 0.0 || n(2).dot(n(0)) <= 0.0
    })
}

/// The loaded-mesh property's counterexamples: two triangles that share only one vertex. In
/// the first a gap between them is too thin to hold a pixel centre, and at 32×32 one centre
/// lies within 1/256 px of the second triangle's edge on the gap's side; in the second an
/// edge of each lies on the same line on screen, and a centre lies on it. All eight
/// neighbours are covered, yet lavapipe's rasterizer, which snaps each triangle's vertices to
/// its sub-pixel grid on its own, leaves that centre uncovered: the oracle calls such a pixel
/// a Tie with the background, not an Interior pixel of the triangle.
#[test]
fn a_pixel_centre_on_an_edge_shared_with_nothing_may_show_the_background() {
    let counterexamples = [
        "v -1 0.5 0.5\nv -1.5 0.5 1\nv 0 1.5 0\nv 1.5 -1.5 0\nv 1.5 -0.5 -0.5\n\
         vn 0 0 0\nvt 0 0\nvt 1 1\nf 5 4 2\nf 1 4 3\n",
        "v 0.5 0.5 0\nv 0 -1 0\nv 1 -2 1.5\nv 1 -2 0\nv -0.5 0.5 0\n\
         vn 0 0 0\nvt 0 0\nvt 1 1\nf 3 5 1\nf 2 5 4\n",
    ];
    for text in counterexamples {
        assert_no_interior_pixel_left_as_background(text);
    }
}

/// The property's coverage check on one OBJ text, at 32×32 in the normal view.
fn assert_no_interior_pixel_left_as_background(text: &str) {
    let LoadOutcome::Loaded(mut mesh, _) = check_load("gpu", text.as_bytes()) else {
        panic!("the counterexample loads");
    };
    mesh::fit_to_unit(&mut mesh).expect("a mesh with a triangle has an extent");
    let mut scene = Scene::new(mesh);
    scene.view = DebugView::Normal;
    with_renderer(|renderer| {
        let image = renderer.render(&scene, 32, 32).expect("render");
        let reference = oracle::render_reference(&scene, 32, 32);
        let background = reference.background.0;
        let missing: Vec<usize> = (0..reference.classes.len())
            .filter(|&i| {
                reference.classes[i] == PixelClass::Interior
                    && reference.triangle_ids[i] != oracle::BACKGROUND
                    && image.as_raw()[4 * i..4 * i + 4] == background
            })
            .collect();
        assert_eq!(
            missing,
            Vec::<usize>::new(),
            "interior pixels left as background"
        );
        // Not compared colour by colour: the two triangles, joined by a vertex alone, overlap
        // on screen at different depths, which the oracle's notion of connected triangles
        // (attributes that join up) does not describe; the property is coverage.
        assert!(image.pixels().any(|p| p.0 != background), "nothing drawn");
    });
}
