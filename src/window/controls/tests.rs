//! The controls' unit tests: keys → actions → scene, without a window.

use super::*;
use crate::mesh;
use crate::scene::{DebugView, ShadingModel};
use crate::scene::{SceneKind, SphereDetail};
use std::sync::Arc;
use winit::keyboard::SmolStr;

/// The window's default scene (what `vkphong window` shows with no options: the 100 × 100
/// sphere, back faces culled, the eye at (0, 0, 4)), changed by `edit`. Built from the
/// renderer's own types: the controls do not depend on the command line.
fn view_with(edit: impl FnOnce(&mut Scene)) -> ViewState {
    let sphere = SphereDetail::default();
    let mut scene = Scene::new(mesh::uv_sphere(sphere.segments, sphere.rings).unwrap());
    scene.cull = CullMode::Back;
    scene.camera.eye = crate::scene::camera::COMMAND_LINE_EYE;
    edit(&mut scene);
    ViewState::new(scene, MeshSource::Builtin(SceneKind::Sphere), sphere)
}

fn view() -> ViewState {
    view_with(|_| {})
}

fn key(text: &str) -> Key {
    Key::Character(SmolStr::new(text))
}

#[test]
fn number_keys_choose_the_terms() {
    let mut state = view();
    for (text, terms) in [
        ("1", Terms::AMBIENT),
        ("2", Terms::DIFFUSE),
        ("3", Terms::SPECULAR),
        ("4", Terms::ALL),
    ] {
        state.apply(action_for_key(&key(text)).unwrap()).unwrap();
        assert_eq!(state.scene.terms, terms, "key {text}");
    }
}

#[test]
fn plus_and_minus_double_and_halve_the_shininess() {
    let mut state = view_with(|s| s.material.shininess = 32.0);
    state.apply(action_for_key(&key("+")).unwrap()).unwrap();
    assert_eq!(state.scene.material.shininess, 64.0);
    state.apply(action_for_key(&key("-")).unwrap()).unwrap();
    state.apply(action_for_key(&key("-")).unwrap()).unwrap();
    assert_eq!(state.scene.material.shininess, 16.0);
    let mut state = view_with(|s| s.material.shininess = 0.0);
    state.apply(Action::ScaleShininess(2.0)).unwrap();
    assert_eq!(state.scene.material.shininess, 1.0);
}

#[test]
fn light_keys_move_along_the_screen_axes() {
    let mut state = view();
    state
        .apply(action_for_key(&Key::Named(NamedKey::ArrowRight)).unwrap())
        .unwrap();
    assert_eq!(state.scene.light.position, Vec3::new(2.25, 2.0, 2.0));
    state.apply(action_for_key(&key("W")).unwrap()).unwrap();
    state.apply(action_for_key(&key("q")).unwrap()).unwrap();
    assert_eq!(state.scene.light.position, Vec3::new(2.25, 2.25, 2.25));
    // Seen from behind, "right" is world −X.
    let mut state = view_with(|s| s.camera.eye = Vec3::new(0.0, 0.0, -4.0));
    state.apply(Action::MoveLight(Vec3::X)).unwrap();
    assert!((state.scene.light.position - Vec3::new(1.75, 2.0, 2.0)).length() < 1e-6);
}

#[test]
fn zoom_moves_the_eye_along_the_view_direction_within_near_and_far() {
    let mut state = view();
    state.apply(Action::Zoom(1.0)).unwrap();
    assert_eq!(state.scene.camera.eye, Vec3::new(0.0, 0.0, 3.6));
    state.apply(Action::Zoom(-100.0)).unwrap();
    assert!((state.scene.camera.eye.z - 9.0).abs() < 1e-5);
    state.apply(Action::Zoom(100.0)).unwrap();
    assert!((state.scene.camera.eye.z - 0.2).abs() < 1e-5);
    // A near/far pair with no room between 2·near and 0.9·far does not panic.
    let mut state = view_with(|s| {
        (s.camera.near, s.camera.far) = (5.0, 6.0);
        s.camera.eye = Vec3::new(0.0, 0.0, 5.5);
    });
    state.apply(Action::Zoom(1.0)).unwrap();
    assert!(state.scene.camera.eye.is_finite());
}

#[test]
fn orbit_keeps_the_distance_and_stops_short_of_the_poles() {
    let mut state = view();
    // A drag to the right by a quarter turn: the eye goes round to −X (the object
    // appears to turn right).
    state
        .apply(Action::Orbit {
            dx: std::f32::consts::FRAC_PI_2 / ORBIT_PER_PIXEL,
            dy: 0.0,
        })
        .unwrap();
    let eye = state.scene.camera.eye;
    assert!((eye - Vec3::new(-4.0, 0.0, 0.0)).length() < 1e-4, "{eye}");
    // Dragging far down would go over the top: stop 5° short.
    state
        .apply(Action::Orbit {
            dx: 0.0,
            dy: 10_000.0,
        })
        .unwrap();
    let eye = state.scene.camera.eye;
    assert!((eye.length() - 4.0).abs() < 1e-4);
    let elevation = eye.normalize().dot(Vec3::Y).acos().to_degrees();
    assert!((elevation - 5.0).abs() < 0.01, "{elevation}");
    assert!(state.scene.validate().is_ok());
}

#[test]
fn n_cycles_the_scenes_and_their_culling() {
    let mut state = view();
    assert_eq!(state.scene_name, "sphere");
    let names: Vec<String> = (0..4)
        .map(|_| {
            assert_eq!(state.apply(Action::NextScene).unwrap(), Effect::Mesh);
            state.scene_name.clone()
        })
        .collect();
    assert_eq!(names, ["cube", "triangle", "triangles", "sphere"]);
    state.apply(Action::NextScene).unwrap();
    assert_eq!(state.scene.cull, CullMode::Back);
    state.apply(Action::NextScene).unwrap();
    assert_eq!(state.scene.cull, CullMode::None);
    state.apply(action_for_key(&key("c")).unwrap()).unwrap();
    assert_eq!(state.scene.cull, CullMode::Back);
}

#[test]
fn the_title_shows_the_state() {
    let mut state = view();
    state.apply(Action::SetTerms(Terms::SPECULAR)).unwrap();
    let title = state.title(4.0, Errors::default());
    assert!(title.contains("sphere") && title.contains("specular") && title.contains("n = 32"));
    assert!(title.contains("4.00 ms (250 fps)"), "{title}");
}

#[test]
fn g_and_v_cycle_the_shading_models_and_views_and_the_title_says_which() {
    let mut state = view();
    let title = state.title(4.0, Errors::default());
    assert!(title.contains("· phong · shaded view ·"), "{title}");
    let models: Vec<ShadingModel> = (0..4)
        .map(|_| {
            let action = action_for_key(&key("G")).unwrap();
            assert_eq!(state.apply(action).unwrap(), Effect::Scene);
            state.scene.shading_model
        })
        .collect();
    assert_eq!(
        models,
        [
            ShadingModel::Gouraud,
            ShadingModel::BlinnPhong,
            ShadingModel::Flat,
            ShadingModel::Phong
        ]
    );
    let views: Vec<DebugView> = (0..5)
        .map(|_| {
            state.apply(action_for_key(&key("v")).unwrap()).unwrap();
            state.scene.view
        })
        .collect();
    assert_eq!(
        views,
        [
            DebugView::Normal,
            DebugView::NDotL,
            DebugView::RDotV,
            DebugView::Depth,
            DebugView::Shaded
        ]
    );
    state.apply(Action::NextShadingModel).unwrap();
    state.apply(Action::NextView).unwrap();
    let title = state.title(4.0, Errors::default());
    assert!(title.contains("· gouraud · normal view ·"), "{title}");
    let title = state.title(
        4.0,
        Errors {
            shader: Some("phong.frag:41: error: 'colour'"),
            mesh: None,
        },
    );
    assert!(
        title.starts_with("vkphong — shader error: phong.frag:41: error: 'colour' · sphere"),
        "{title}"
    );
}

#[test]
fn r_asks_for_a_reload_and_leaves_the_scene_alone() {
    let mut state = view();
    let action = action_for_key(&key("R")).unwrap();
    assert_eq!(action, Action::ReloadShaders);
    assert_eq!(state.apply(action).unwrap(), Effect::None);
}

#[test]
fn unknown_keys_do_nothing() {
    assert_eq!(action_for_key(&key("x")), None);
    assert_eq!(
        action_for_key(&Key::Named(NamedKey::Escape)),
        Some(Action::Quit)
    );
}

/// An OBJ file named `name` with `text` in a scratch folder of this test run.
fn obj_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("vkphong-controls-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A quad 10 units wide, far from the origin: fitting moves and scales it into [-1, 1].
const QUAD: &str = "v 10 10 5\nv 30 10 5\nv 30 30 5\nv 10 30 5\nf 1 2 3\nf 1 3 4\n";

#[test]
fn a_loaded_mesh_is_fitted_shown_and_joins_the_n_cycle() {
    let mut state = view();
    let path = obj_file("quad.obj", QUAD);
    state.load_mesh(&path).unwrap();
    assert_eq!(state.scene_name, path.display().to_string());
    assert_eq!(state.scene.mesh.indices.len(), 6);
    assert_eq!(state.scene.cull, CullMode::Back);
    let bound = (state.scene.mesh.vertices.iter())
        .flat_map(|v| v.position)
        .fold(0f32, |m, c| m.max(c.abs()));
    assert!((bound - 1.0).abs() < 1e-5, "fitted into [-1, 1]: {bound}");
    let names: Vec<String> = (0..5)
        .map(|_| {
            state.apply(Action::NextScene).unwrap();
            state.scene_name.clone()
        })
        .collect();
    let file = path.display().to_string();
    assert_eq!(names, ["triangle", "triangles", "sphere", "cube", &file]);
    assert_eq!(state.scene.mesh.indices.len(), 6, "the file's mesh again");
}

#[test]
fn a_mesh_that_fails_to_load_leaves_the_scene_and_the_cycle_alone() {
    let mut state = view();
    let before = Arc::clone(&state.scene.mesh);
    let broken = obj_file("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
    let error = state.load_mesh(&broken).unwrap_err().to_string();
    assert!(error.contains("broken.obj:3"), "the file and line: {error}");
    assert!(Arc::ptr_eq(&state.scene.mesh, &before));
    assert_eq!(state.scene_name, "sphere");
    let names: Vec<String> = (0..4)
        .map(|_| {
            state.apply(Action::NextScene).unwrap();
            state.scene_name.clone()
        })
        .collect();
    assert_eq!(names, ["cube", "triangle", "triangles", "sphere"]);
}
