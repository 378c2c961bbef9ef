//! Allocation failure at every site, one at a time (lavapipe, validation on), through the
//! test hook `vkphong::vulkan::memory::fail_allocation_after`: each failure is a clear error
//! naming the buffer or image, leaves nothing behind (0 validation errors — the layer reports
//! leaked Vulkan objects at device destruction — and 0 live allocations at teardown), and the
//! same renderer then renders correctly when asked again. A failure inside `Renderer::new`
//! is checked the same way, through the teardown report `Renderer::new_reporting` returns.
//!
//! Then the GPU faults, through `vkphong::vulkan::faults`: a submission that really waits on
//! a timeline semaphore nobody signals (the fence wait times out: an error, not a hang, and
//! once the test signals it from the host the renderer draws on), and a fence wait that
//! reports `VK_ERROR_DEVICE_LOST` (an error, then every later call says the device is lost,
//! and teardown is clean).

use crate::common;

use std::time::{Duration, Instant};

use ash::vk;
use common::{assert_matches_oracle, options, with_renderer};
use vkphong::renderer::FrameWork;
use vkphong::shaders::{FragmentShader, ShaderProgram};
use vkphong::vulkan::faults;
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
                Err(error @ Error::Allocation { .. }) => {
                    let message = error.to_string();
                    assert!(
                        message.starts_with("GPU memory allocation failed for the ")
                            && message.contains("bytes): Out of memory"),
                        "{message}"
                    );
                    let Error::Allocation { what, .. } = error else {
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
        let result = Renderer::new_reporting(&options());
        fail_allocation_after(None);
        match result {
            Ok(renderer) => {
                let report = renderer.shutdown();
                assert_eq!(report.undestroyed_objects, 0);
                assert_eq!(report.validation_errors, 0);
                assert_eq!(report.leaked_allocations, 0);
                break;
            }
            Err(failed_creation) => {
                // Everything built before the failure was destroyed: the layer reports a
                // leaked Vulkan object at vkDestroyDevice as a validation error.
                let teardown = failed_creation
                    .teardown
                    .expect("the device existed: its teardown was reported");
                assert_eq!(teardown.undestroyed_objects, 0, "allocation {k}");
                assert_eq!(teardown.validation_errors, 0, "allocation {k}");
                assert_eq!(teardown.leaked_allocations, 0, "allocation {k}");
                match failed_creation.error {
                    Error::Allocation { what, .. } => failed.push(what),
                    other => panic!("allocation {k}: not an allocation error: {other}"),
                }
            }
        }
    }
    eprintln!("failed in turn: {failed:?}");
    for site in ["PhongUniforms", "NormalTransform"] {
        assert!(
            failed.iter().any(|f| f == site),
            "{site} never failed: {failed:?}"
        );
    }
    with_renderer(|renderer| {
        let (scene, width, height) = scene(0);
        assert_matches_oracle("after-creation-failures", renderer, &scene, width, height);
    });
}

/// A timeline semaphore at 0, for holding a submission back.
fn timeline_semaphore(device: &ash::Device) -> vk::Semaphore {
    let mut timeline = vk::SemaphoreTypeCreateInfo::default()
        .semaphore_type(vk::SemaphoreType::TIMELINE)
        .initial_value(0);
    let info = vk::SemaphoreCreateInfo::default().push_next(&mut timeline);
    // SAFETY: the renderer's device is alive and has the timelineSemaphore feature.
    unsafe { device.create_semaphore(&info, None) }.expect("vkCreateSemaphore")
}

#[test]
fn a_gpu_that_never_finishes_is_a_timeout_error_and_the_renderer_draws_on_after_it() {
    with_renderer(|renderer| {
        let (scene, width, height) = scene(0);
        renderer.render(&scene, width, height).expect("render");
        let device = renderer.raw_device().clone();
        let semaphore = timeline_semaphore(&device);
        faults::wait_before_next_submit(semaphore, 1);
        faults::set_fence_timeout(Some(Duration::from_millis(300)));
        let started = Instant::now();
        let hung = renderer.render(&scene, width, height);
        let waited = started.elapsed();
        // Still held: the next call waits for the same submission and times out again,
        // instead of re-recording a command buffer the GPU has not finished with.
        let again = renderer.frame(&scene, FrameWork::Draw(FragmentShader::Phong));
        faults::set_fence_timeout(None);
        match hung {
            Err(error @ Error::GpuTimeout { .. }) => assert_eq!(
                error.to_string(),
                "vkWaitForFences timed out: the GPU did not finish its work within 300 ms (a hung GPU or driver)"
            ),
            other => panic!("expected a timeout, got {:?}", other.map(|i| i.dimensions())),
        }
        assert!(matches!(again, Err(Error::GpuTimeout { .. })), "{again:?}");
        assert!(
            waited >= Duration::from_millis(300) && waited < Duration::from_secs(20),
            "{waited:?}"
        );
        // The GPU really was held back: nobody has signalled the semaphore yet.
        // SAFETY: the semaphore is alive.
        let value = unsafe { device.get_semaphore_counter_value(semaphore) };
        assert_eq!(value, Ok(0));
        // Let it go from the host; the renderer waits for the old frame, then draws this one.
        let signal = vk::SemaphoreSignalInfo::default()
            .semaphore(semaphore)
            .value(1);
        // SAFETY: a timeline semaphore of this device, signalled to a higher value.
        unsafe { device.signal_semaphore(&signal) }.expect("vkSignalSemaphore");
        assert_matches_oracle("after-gpu-hang", renderer, &scene, width, height);
        // SAFETY: the submission that waited on it has finished (the render above waited
        // for it before recording).
        unsafe { device.destroy_semaphore(semaphore, None) };
    });
}

#[test]
fn a_lost_device_is_an_error_and_every_later_call_says_so_without_a_panic() {
    with_renderer(|renderer| {
        let (scene, width, height) = scene(0);
        renderer.render(&scene, width, height).expect("render");
        faults::report_device_lost_at_next_wait();
        let lost = renderer.render(&scene, width, height);
        let Err(error @ Error::DeviceLost { .. }) = lost else {
            panic!(
                "expected a lost device, got {:?}",
                lost.map(|i| i.dimensions())
            );
        };
        assert_eq!(
            error.to_string(),
            "vkWaitForFences failed: the Vulkan device was lost (driver crash or GPU reset); vkphong cannot continue"
        );
        assert!(renderer.device_lost());
        // Every call that would use the device now refuses, naming the loss.
        let draw = FrameWork::Draw(FragmentShader::Phong);
        let results = [
            renderer.render(&scene, width, height).map(drop),
            renderer.prepare(&scene, width, height, draw),
            renderer.frame(&scene, draw).map(drop),
            renderer.read_back().map(drop),
            renderer.set_program(ShaderProgram::embedded()),
            renderer.render_sequence([scene.clone()], width, height, |_, _| Ok(())),
        ];
        for result in results {
            assert!(
                matches!(
                    result,
                    Err(Error::DeviceLost {
                        call: "vkWaitForFences"
                    })
                ),
                "{result:?}"
            );
        }
        // `with_renderer` then shuts it down and asserts 0 validation errors and 0 leaks.
    });
}

/// A mesh upload the GPU does not finish in time: the render is a `GpuTimeout` error, the
/// renderer draws on once the GPU catches up, and the upload's three buffers (staging,
/// vertices, indices), which the GPU might still have been using, are leaked on purpose
/// rather than freed: the teardown report counts exactly those three. Mistake it catches:
/// destroying the staging buffer while the copy out of it is still pending (the report then
/// shows fewer leaks, and on a real GPU the copy reads freed memory).
#[test]
fn a_mesh_upload_the_gpu_does_not_finish_leaks_its_buffers_instead_of_freeing_them() {
    let mut renderer = Renderer::new(&options()).expect("create renderer");
    let (first, width, height) = scene(0);
    renderer.render(&first, width, height).expect("render");
    let device = renderer.raw_device().clone();
    let semaphore = timeline_semaphore(&device);
    let (second, _, _) = scene(1);
    faults::wait_before_next_submit(semaphore, 1);
    faults::set_fence_timeout(Some(Duration::from_millis(300)));
    let hung = renderer.render(&second, width, height);
    faults::set_fence_timeout(None);
    assert!(
        matches!(hung, Err(Error::GpuTimeout { .. })),
        "{:?}",
        hung.map(|_| ())
    );
    let signal = vk::SemaphoreSignalInfo::default()
        .semaphore(semaphore)
        .value(1);
    // SAFETY: a timeline semaphore of this device, signalled to a higher value.
    unsafe { device.signal_semaphore(&signal) }.expect("vkSignalSemaphore");
    assert_matches_oracle("after-upload-hang", &mut renderer, &second, width, height);
    // SAFETY: the submission that waited on it has finished (the render above waited for it).
    unsafe { device.destroy_semaphore(semaphore, None) };
    let report = renderer.shutdown();
    assert_eq!(report.leaked_allocations, 3, "{report:?}");
}
