//! Renderers on several threads (lavapipe, validation on): two renderers drawing at the same
//! time each match the oracle, and a renderer moved to another thread works there (it is
//! `Send`); and a short version of `examples/stress.rs`.

use crate::common;

use std::sync::Barrier;

use common::{assert_matches_oracle, with_renderer};
use glam::Vec3;
use vkphong::{mesh, CullMode, DebugView, Renderer, Scene, ShadingModel};

/// The two threads' scenes differ in mesh, shading, view and size, so an image that went to
/// the wrong thread, or a uniform written by the other renderer, fails the comparison.
fn scenes(thread: usize) -> Vec<(Scene, u32, u32)> {
    let mut sphere = Scene::new(mesh::uv_sphere(24, 12).unwrap());
    sphere.cull = CullMode::Back;
    let mut triangles = Scene::new(mesh::triangles());
    triangles.light.position = Vec3::new(0.5, 1.0, 2.0);
    triangles.material.shininess = 4.0;
    let mut scenes = Vec::new();
    for (i, model) in ShadingModel::ALL.into_iter().enumerate() {
        // Flat shading of a coarse sphere is all facet edges, where many pixels are ties
        // between two facets: a rotated cube instead, whose facets are large.
        let mut scene = if model == ShadingModel::Flat && thread == 1 {
            let mut cube = Scene::new(mesh::cube());
            cube.cull = CullMode::Back;
            cube
        } else if (i + thread).is_multiple_of(2) {
            sphere.clone()
        } else {
            triangles.clone()
        };
        scene.shading_model = model;
        if thread == 1 {
            scene.view = DebugView::Normal;
            scene.model.rotate_degrees = Vec3::new(10.0 * i as f32, 25.0, 0.0);
        }
        let (width, height) = if thread == 0 { (96, 72) } else { (64, 80) };
        scenes.push((scene, width, height));
    }
    scenes
}

#[test]
fn two_renderers_on_two_threads_each_match_the_oracle() {
    let start = Barrier::new(2);
    std::thread::scope(|scope| {
        for thread in 0..2 {
            let start = &start;
            scope.spawn(move || {
                with_renderer(|renderer| {
                    // Both renderers exist before either draws, so the draws overlap.
                    start.wait();
                    for round in 0..3 {
                        for (i, (scene, width, height)) in scenes(thread).iter().enumerate() {
                            let name = format!("thread{thread}-round{round}-scene{i}");
                            assert_matches_oracle(&name, renderer, scene, *width, *height);
                        }
                    }
                })
            });
        }
    });
}

#[test]
fn a_renderer_moved_to_another_thread_renders_and_shuts_down_there() {
    let renderer = Renderer::new(&common::options()).expect("create renderer");
    let log = renderer.validation_log();
    let report = std::thread::spawn(move || {
        let mut renderer = renderer;
        let (scene, width, height) = &scenes(0)[0];
        assert_matches_oracle("moved", &mut renderer, scene, *width, *height);
        renderer.shutdown()
    })
    .join()
    .expect("the render thread panicked");
    assert_eq!(report.undestroyed_objects, 0);
    assert_eq!(report.validation_errors, 0, "{:#?}", log.messages());
    assert_eq!(report.leaked_allocations, 0);
}

/// The short version of `cargo run --release --example stress`: renders that change mesh,
/// size, shading and view leave the live allocations where they were once every kind of
/// frame has been seen (the long run reports resident memory too).
#[test]
fn changing_mesh_size_shading_and_view_leaks_no_allocation() {
    let meshes = [
        mesh::triangle(),
        mesh::cube(),
        mesh::uv_sphere(16, 8).unwrap(),
    ];
    let sizes = [(32, 24), (48, 48), (20, 60)];
    with_renderer(|renderer| {
        let frame = |renderer: &mut Renderer, i: usize| {
            let mut scene = Scene::new(meshes[i % meshes.len()].clone());
            scene.shading_model = ShadingModel::ALL[(i / 3) % 4];
            scene.view = [DebugView::Shaded, DebugView::Normal][(i / 12) % 2];
            let (width, height) = sizes[(i / 2) % sizes.len()];
            renderer.render(&scene, width, height).expect("render");
        };
        for i in 0..24 {
            frame(renderer, i);
        }
        let warm = renderer.live_allocations();
        for i in 24..72 {
            frame(renderer, i);
        }
        assert_eq!(renderer.live_allocations(), warm, "allocations grew");
    });
}
