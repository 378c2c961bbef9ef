//! `vkphong window --exercise N`: the student's file drawn live, `T` toggling the area
//! between the student's image, the CPU oracle's and their difference, and a save of the
//! file compiled again while the window runs.

use std::path::Path;
use std::process::Stdio;
use std::time::Duration;

use image::RgbaImage;
use vkphong::check::compare::{self, Tolerance};

use crate::harness::*;

/// The window of the other window tests' size (the panel folds: the scene has it all).
const SIZE: (u32, u32) = (320, 240);

/// Catches: `T` that does not reach the expected image or the difference, an expected image
/// that is not the oracle's of the view shown, a difference that is not |yours − expected|,
/// and an exercise file that is not compiled again when saved.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn t_shows_yours_the_expected_and_the_difference_and_a_save_recompiles() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let root = scratch("exercise-window");
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The student's folder: exercise 1's starting file, where --exercise looks for it.
    let folder = root.join("exercises/1-diffuse");
    std::fs::create_dir_all(&folder).unwrap();
    let student = folder.join("lighting.glsl");
    std::fs::copy(repo.join("exercises/1-diffuse/lighting.glsl"), &student).unwrap();
    let go = root.join("go");
    let keys = format!("p,t,p,t,p,t,wait:{},x,x,p", go.display());
    let (width, height) = (SIZE.0.to_string(), SIZE.1.to_string());
    let output = drive_retrying_refused(|| {
        let _ = std::fs::remove_file(&go);
        let mut command = vkphong();
        if let Some(display) = Display::find() {
            display.apply(&mut command);
        }
        let mut child = command
            .current_dir(&root)
            .args(["window", "--sync-validate", "--exercise", "1"])
            .args(["--width", &width, "--height", &height, "--no-light-marker"])
            .args(["--frames", "1", "--keys", &keys, "--screenshot-dir", "."])
            .stderr(Stdio::piped())
            .spawn()
            .expect("vkphong starts");
        let driven = std::panic::catch_unwind(|| {
            wait_for_file(&root.join("vkphong-003.png"), Duration::from_secs(60));
            // Saved as an editor saves it: the reference solution in the student's place.
            let solution = repo.join("exercises/solutions/1-diffuse/lighting.glsl");
            std::fs::copy(solution, &student).unwrap();
            std::fs::write(&go, "").unwrap();
        });
        let output = wait_for_exit(&mut child, Duration::from_secs(60));
        eprintln!("{}", String::from_utf8_lossy(&output.stderr));
        (driven, output)
    });
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 4.0);
    let shot = |n: u32| load(&root.join(format!("vkphong-{n:03}.png")));
    let (yours, expected, difference, solved) = (shot(1), shot(2), shot(3), shot(4));
    // The expected image is the oracle's of the exercise's first scene, as `exercise check`
    // draws it, at the window's size.
    let exercise = vkphong::tools::exercise::Exercise::find(1).unwrap();
    let (_, scene) = exercise.scenes().unwrap().remove(0);
    let oracle = vkphong::check::oracle::render_reference(&scene, SIZE.0, SIZE.1);
    assert_eq!(
        max_difference(&expected, &oracle.image),
        0,
        "T shows the oracle's image"
    );
    assert!(
        max_difference(&yours, &expected) > 50,
        "the starting file (no diffuse term) differs from the expected image"
    );
    let wanted = RgbaImage::from_fn(SIZE.0, SIZE.1, |x, y| {
        let (p, q) = (yours.get_pixel(x, y).0, expected.get_pixel(x, y).0);
        image::Rgba([
            p[0].abs_diff(q[0]),
            p[1].abs_diff(q[1]),
            p[2].abs_diff(q[2]),
            255,
        ])
    });
    assert!(
        max_difference(&difference, &wanted) <= TOLERANCE,
        "the third view is |yours − expected|"
    );
    // After the save, the solution draws: the oracle's image, as `exercise check` judges it.
    let checked = compare::check("exercise-window", &solved, &oracle, Tolerance::STRICT);
    if let Err(message) = checked {
        panic!("the saved solution was not drawn: {message}");
    }
}
