// Pending: the window against the CPU oracle. Append this test to tests/window.rs (it uses that
// file's helpers) once `vkphong::oracle` and `vkphong::compare` have landed; they are being
// written on another branch, against the API announced there:
//   oracle::render_reference(&Scene, width, height) -> Reference
//   compare::check(name, &RgbaImage, &Reference, compare::Tolerance::STRICT)
//       -> Result<Comparison, String>
// Cargo does not build files under tests/pending/, so this file cannot break the build.

#[test]
fn the_window_matches_the_cpu_oracle() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("oracle");
    for name in ["sphere", "triangle", "triangles", "cube"] {
        let shot = dir.join(format!("{name}.png"));
        let output = window(&[
            "--scene",
            name,
            "--width",
            "320",
            "--height",
            "240",
            "--frames",
            "3",
            "--screenshot",
            shot.to_str().unwrap(),
        ]);
        assert_clean(&output);
        let reference = vkphong::oracle::render_reference(&scene(&["--scene", name]), 320, 240);
        let checked = vkphong::compare::check(
            &format!("window-{name}"),
            &load(&shot),
            &reference,
            vkphong::compare::Tolerance::STRICT,
        );
        if let Err(message) = checked {
            panic!("{name}: the window differs from the CPU oracle: {message}");
        }
    }
}
