//! Cluster culling changes the work, never the image (issue #15).
//!
//! For every built-in scene and both real meshes, from cameras outside, grazing, far away and
//! inside the bounding sphere, and with a rotated, non-uniformly scaled model: the image with
//! `--cluster-cull on` is byte-identical to the one with `off`, and both match the oracle.
//! With `--cull none` nothing may be culled (the back faces are visible), so `on` must draw
//! every index. The test also checks that `on` does cull where it can (fewer indices drawn),
//! so it cannot pass by culling nothing.
//!
//! Mistakes this catches: a cone test with the wrong sign or without margin (a missing or
//! flickering sliver: not byte-identical), the eye not carried into model space (wrong
//! clusters culled under the rotated model), culling under `--cull none` (the inside of the
//! open triangles or the sphere's far side vanish), ranges drawn out of order (depth ties
//! resolve differently).

use crate::common;

use common::{assert_image_matches_oracle, with_renderer};
use glam::Vec3;
use vkphong::{mesh, ClusterCull, CullMode, Renderer, Scene};

const W: u32 = 200;
const H: u32 = 150;

/// The cameras: outside, near a grazing angle, far, and inside the unit bounding sphere.
const EYES: [Vec3; 5] = [
    Vec3::new(0.0, 0.0, 3.0),
    Vec3::new(2.2, 1.4, 0.6),
    Vec3::new(0.0, 0.5, 6.5),
    Vec3::new(-1.8, -0.9, -1.5),
    Vec3::new(0.15, 0.1, 0.35),
];

fn scenes() -> Vec<(&'static str, Scene)> {
    let obj = |name: &str| {
        let path = format!("{}/assets/models/{name}.obj", env!("CARGO_MANIFEST_DIR"));
        let mut mesh = mesh::load_obj(path.as_ref()).expect("load model");
        mesh::fit_to_unit(&mut mesh).expect("fit");
        Scene::new(mesh)
    };
    let mut list = vec![
        ("triangle", Scene::new(mesh::triangle())),
        ("triangles", Scene::new(mesh::triangles())),
        ("sphere", Scene::new(mesh::uv_sphere(120, 80).unwrap())),
        ("cube", Scene::new(mesh::cube())),
        ("teapot", obj("teapot")),
        ("spot", obj("spot")),
    ];
    for (name, scene) in &mut list {
        if !name.starts_with("triangle") {
            scene.cull = CullMode::Back;
        }
    }
    // A rotated, squashed sphere: the cone test must see the eye in model space.
    let mut squashed = Scene::new(mesh::uv_sphere(120, 80).unwrap());
    squashed.cull = CullMode::Back;
    squashed.model.scale = Vec3::new(1.0, 0.4, 0.7);
    squashed.model.rotate_degrees = Vec3::new(20.0, 50.0, -30.0);
    list.push(("squashed-sphere", squashed));
    list
}

fn render(renderer: &mut Renderer, scene: &Scene, mode: ClusterCull) -> (image::RgbaImage, u32) {
    let mut scene = scene.clone();
    scene.cluster_cull = mode;
    let image = renderer.render(&scene, W, H).expect("render");
    (image, 3 * renderer.triangles().submitted as u32)
}

#[test]
fn culled_and_unculled_images_are_identical() {
    with_renderer(|renderer| {
        let mut culled_somewhere = 0;
        for (name, base) in scenes() {
            let total = base.mesh.indices.len() as u32;
            for (e, eye) in EYES.into_iter().enumerate() {
                let mut scene = base.clone();
                scene.camera.eye = eye;
                scene.camera.far = 40.0;
                scene.light.position = eye + Vec3::new(1.0, 2.0, 0.5);
                let label = format!("cluster-cull-{name}-eye{e}");
                let (off, drawn_off) = render(renderer, &scene, ClusterCull::Off);
                let (on, drawn_on) = render(renderer, &scene, ClusterCull::On);
                assert_eq!(drawn_off, total, "{label}: off draws everything");
                assert!(
                    off.as_raw() == on.as_raw(),
                    "{label}: the culled image differs from the unculled one in {} pixels",
                    off.pixels()
                        .zip(on.pixels())
                        .filter(|(a, b)| a != b)
                        .count()
                );
                if scene.cull == CullMode::None {
                    assert_eq!(drawn_on, total, "{label}: --cull none culls nothing");
                } else if drawn_on < total {
                    culled_somewhere += 1;
                } else if name != "cube" && e == 0 {
                    panic!("{label}: nothing culled from the default camera");
                }
                eprintln!("{label}: {drawn_on} of {total} indices drawn");
                // Against the oracle too, from far away included (a small object: the
                // comparator's absolute tie allowance), except from inside the closed meshes,
                // where every face is a back face and the image is the background.
                if e != 4 || scene.cull == CullMode::None {
                    assert_image_matches_oracle(&label, &on, &scene);
                }
            }
        }
        // Every closed mesh but the cube (12 triangles: one cluster, whose normals point every
        // way, so no cone holds them) culls something from the default camera, and most do
        // from the other outside eyes (the spheres from all four).
        assert!(culled_somewhere >= 14, "culled in {culled_somewhere} cases");
    });
}

#[test]
fn the_sphere_from_the_default_camera_draws_under_half_its_indices() {
    with_renderer(|renderer| {
        let mut scene = Scene::new(mesh::uv_sphere(316, 316).unwrap());
        scene.cull = CullMode::Back;
        let (_, drawn) = render(renderer, &scene, ClusterCull::Auto);
        let total = scene.mesh.indices.len() as u32;
        assert!(
            (drawn as f64) < 0.5 * total as f64,
            "auto drew {drawn} of {total} indices of a 200k-triangle sphere"
        );
        let mut small = Scene::new(mesh::uv_sphere(40, 30).unwrap());
        small.cull = CullMode::Back;
        let (_, drawn) = render(renderer, &small, ClusterCull::Auto);
        assert_eq!(
            drawn,
            small.mesh.indices.len() as u32,
            "auto leaves small meshes whole"
        );
    });
}
