//! Allocation failure at every site, one at a time (lavapipe, validation on), through the
//! test hook `vkphong::vulkan::memory::fail_allocation_after`: each failure is a clear error
//! naming the buffer or image, leaves nothing behind (0 validation errors — the layer reports
//! leaked Vulkan objects at device destruction — and 0 live allocations at teardown), and the
//! same renderer then renders correctly when asked again.

mod common;

use common::{assert_matches_oracle, options, with_renderer};
use vkphong::vulkan::memory::fail_allocation_after;
use vkphong::{mesh, CullMode, Error, Renderer, Scene};

/// Scene `k`: a sphere whose vertex count and image size differ from scene k − 1, so that
/// rendering it allocates anew at every render-time site (mesh staging, vertex and index
/// buffers, each slot's colour and depth targets and readback buffer).
fn scene(k: u32) -> (Scene, u32, u32) {
    let mut scene = Scene::new(mesh::uv_sphere(16 + k, 8).unwrap());
    scene.cull = CullMode::Back;
    (scene, 40 + 2 * k, 30 + k)
}

#[test]
fn every_render_allocation_fails_cleanly_and_the_renderer_recovers() {
    let mut failed = Vec::new();
    with_renderer(|renderer| {
        // Something to replace: the first failing render then frees the old mesh and targets.
        let (first, width, height) = scene(0);
        renderer.render(&first, width, height).expect("render");
        for k in 0.. {
            let (scene, width, height) = scene(k + 1);
            fail_allocation_after(Some(k as usize));
            let result = renderer.render(&scene, width, height);
            fail_allocation_after(None);
            match result {
                // Past the last allocation this render makes: every site has failed once.
                Ok(_) => break,
                Err(error @ Error::AllocationFor { .. }) => {
                    let message = error.to_string();
                    assert!(
                        message.starts_with("GPU memory allocation failed for the ")
                            && message.contains("bytes): Out of memory"),
                        "{message}"
                    );
                    let Error::AllocationFor { what, .. } = error else {
                        unreachable!()
                    };
                    failed.push(what);
                }
                Err(other) => panic!("allocation {k}: not an allocation error: {other}"),
            }
            // The caller can try again: the same renderer draws the same scene correctly.
            let name = format!("after-failure-{k}");
            assert_matches_oracle(&name, renderer, &scene, width, height);
        }
    });
    eprintln!("failed in turn: {failed:?}");
    for site in [
        "mesh staging",
        "vertices",
        "indices",
        "offscreen colour",
        "offscreen depth",
        "readback",
    ] {
        assert!(
            failed.iter().any(|f| f == site),
            "{site} never failed: {failed:?}"
        );
    }
}

#[test]
fn every_creation_allocation_fails_cleanly_and_a_retry_works() {
    let mut failed = Vec::new();
    for k in 0.. {
        fail_allocation_after(Some(k));
        let result = Renderer::new(&options());
        fail_allocation_after(None);
        match result {
            Ok(renderer) => {
                let report = renderer.shutdown();
                assert_eq!(report.validation_errors, 0);
                assert_eq!(report.leaked_allocations, 0);
                break;
            }
            Err(Error::AllocationFor { what, .. }) => failed.push(what),
            Err(other) => panic!("allocation {k}: not an allocation error: {other}"),
        }
    }
    eprintln!("failed in turn: {failed:?}");
    assert!(failed.iter().any(|f| f == "PhongUniforms"), "{failed:?}");
    with_renderer(|renderer| {
        let (scene, width, height) = scene(0);
        assert_matches_oracle("after-creation-failures", renderer, &scene, width, height);
    });
}
