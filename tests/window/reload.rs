//! Live reload of the shaders in a running window, and a missing GLSL compiler.

use std::path::Path;
use std::process::Output;
use std::time::Duration;

use image::RgbaImage;

use crate::harness::*;

/// Writes `text` to `path` the way many editors save: a new file renamed over the old one,
/// so the window never reads half a file.
fn save(path: &Path, text: &str) {
    let temporary = path.with_extension("saving");
    std::fs::write(&temporary, text).expect("write the new version");
    std::fs::rename(&temporary, path).expect("rename it over the old one");
}

/// Red and blue swapped wherever `image` is not `background`.
fn swapped(image: &RgbaImage, background: image::Rgba<u8>) -> RgbaImage {
    let mut out = image.clone();
    for pixel in out.pixels_mut() {
        if *pixel != background {
            pixel.0.swap(0, 2);
        }
    }
    out
}

/// The live reload story of the issue, in a real window: the test edits the shaders while
/// the window runs, and `wait:` steps tell the window's script when an edit is complete.
///
/// Steps (one per frame): `p` the original; `wait:` for the broken phong.frag, `p` (the last
/// good pipeline draws on); `wait:` for the fixed one, `p` (red and blue swapped); `r`
/// (a forced reload, no file changed), `g`, `p` (the Gouraud pipeline, built from the new
/// program too).
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn editing_the_shaders_while_the_window_runs_reloads_them_and_an_error_keeps_the_last_good_pipeline(
) {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("live-reload");
    let shaders = dir.join("shaders");
    std::fs::create_dir_all(&shaders).unwrap();
    for name in vkphong::shader_compiler::PROGRAM_SOURCES {
        let from = vkphong::shader_compiler::source_dir().join(name);
        std::fs::copy(from, shaders.join(name)).unwrap();
    }
    let fragment = shaders.join("phong.frag");
    let original = std::fs::read_to_string(&fragment).unwrap();
    let statement = "FragColor = vec4(color, 1.0);";
    assert_eq!(original.matches(statement).count(), 1, "{statement}");
    let line = original[..original.find(statement).unwrap()]
        .matches('\n')
        .count()
        + 1;
    let (broken_saved, fixed_saved) = (dir.join("broken-saved"), dir.join("fixed-saved"));
    let keys = format!(
        "p,wait:{},p,wait:{},p,r,g,p",
        broken_saved.display(),
        fixed_saved.display()
    );
    let stderr_path = dir.join("stderr.txt");
    let stderr = || std::fs::read_to_string(&stderr_path).unwrap_or_default();
    // A window the X server refused is tried again (`drive_retrying_refused`): the whole
    // run, with the shaders restored first.
    let output = drive_retrying_refused(|| {
        std::fs::write(&fragment, &original).unwrap();
        let _ = std::fs::remove_file(&broken_saved);
        let _ = std::fs::remove_file(&fixed_saved);
        for n in 1..=4 {
            let _ = std::fs::remove_file(dir.join(format!("vkphong-{n:03}.png")));
        }
        let mut child = vkphong()
            .args([
                "window",
                "--sync-validate",
                "--width",
                "320",
                "--height",
                "240",
            ])
            .args(["--frames", "1", "--keys", &keys, "--shader-dir"])
            .arg(&shaders)
            .arg("--screenshot-dir")
            .arg(&dir)
            .stderr(std::fs::File::create(&stderr_path).unwrap())
            .spawn()
            .expect("vkphong starts");
        let edits = std::panic::catch_unwind(|| {
            wait_for_file(&dir.join("vkphong-001.png"), Duration::from_secs(30));
            save(
                &fragment,
                &original.replace(statement, "FragColor = vec4(colour, 1.0);"),
            );
            std::fs::write(&broken_saved, "").unwrap();
            wait_for_file(&dir.join("vkphong-002.png"), Duration::from_secs(30));
            let expected = format!("phong.frag:{line}: error: 'colour' : undeclared identifier");
            assert!(stderr().contains(&expected), "{expected:?} not printed");
            // While the window waits for the fix, its title names the error.
            let title = format!("shader error: phong\\.frag:{line}: error: 'colour'");
            assert!(window_titled(&title), "no window title matches {title:?}");
            save(
                &fragment,
                &original.replace(statement, "FragColor = vec4(color.bgr, 1.0);"),
            );
            std::fs::write(&fixed_saved, "").unwrap();
        });
        let status = wait_for_exit_status(&mut child, Duration::from_secs(60));
        let output = Output {
            status,
            stdout: Vec::new(),
            stderr: stderr().into_bytes(),
        };
        eprintln!("{}", stderr());
        (edits, output)
    });
    let summary = assert_clean(&output);
    // At start (--shader-dir), after the fix, and at `r`; the broken save failed once.
    assert_eq!(summary["shader_reloads"], 3.0, "{summary:?}");
    assert_eq!(summary["shader_errors"], 1.0, "{summary:?}");
    assert!(stderr().contains("vkphong: shaders reloaded"));

    let [phong, gouraud]: [RgbaImage; 2] =
        offscreen_each(&[&[], &["--shading", "gouraud"]], 320, 240)
            .try_into()
            .unwrap();
    let shot = |n: u32| dir.join(format!("vkphong-{n:03}.png"));
    assert_matches(&shot(1), &phong);
    let first = load(&shot(1));
    assert_eq!(
        load(&shot(2)).as_raw(),
        first.as_raw(),
        "the last good pipeline draws on after the error"
    );
    let background = *first.get_pixel(0, 0);
    assert!(
        max_difference(&phong, &swapped(&phong, background)) > TOLERANCE,
        "swapping red and blue is visible in this scene"
    );
    assert_matches(&shot(3), &swapped(&phong, background));
    assert_matches(&shot(4), &swapped(&gouraud, background));
}

#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn without_a_glsl_compiler_reload_reports_it_and_the_window_draws_on() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("no-compiler");
    let shot = dir.join("window.png");
    let output = vkphong()
        .env("VKPHONG_GLSLC", "/nonexistent/glslc")
        .args([
            "window",
            "--sync-validate",
            "--width",
            "160",
            "--height",
            "120",
        ])
        .args(["--frames", "2", "--keys", "r", "--shader-dir"])
        .arg(vkphong::shader_compiler::source_dir())
        .arg("--screenshot")
        .arg(&shot)
        .output()
        .expect("vkphong runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    eprintln!("{stderr}");
    let summary = assert_clean(&output);
    // At start (--shader-dir) and at `r`: reported, not fatal.
    assert_eq!(summary["shader_errors"], 2.0, "{summary:?}");
    assert!(stderr.contains("cannot run the GLSL compiler"), "{stderr}");
    assert_matches(&shot, &offscreen(&[], 160, 120));
}
