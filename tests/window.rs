//! The interactive window, tested in a real window (Xvfb under `make test`) on lavapipe.
//!
//! Every window here runs with synchronization validation on and must end with zero
//! validation errors and zero leaked allocations (the binary's summary line says so). The
//! screenshots come from the swapchain image (`--screenshot`, or the `P` key) and are compared
//! with the offscreen renderer's image of the same scene and size, within 2/255 per channel.
//!
//! Without any reachable X server these tests print SKIPPED and return; set
//! `VKPHONG_REQUIRE_DISPLAY=1` to make that a failure instead. The no-display test needs none.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::RwLock;
use std::time::{Duration, Instant};

use clap::Parser;
use image::RgbaImage;
use vkphong::cli::SceneArgs;
use vkphong::{ContextOptions, Renderer, Scene};

/// Same tolerance as the offscreen tests: lavapipe against lavapipe should be exact, but the
/// window and the offscreen target may differ in rounding of the UNORM conversion.
const TOLERANCE: u8 = 2;

/// Real keyboard and mouse input goes to the focused window: the test that sends it holds
/// this for writing, every other window test for reading, so no window opens meanwhile.
static INPUT_FOCUS: RwLock<()> = RwLock::new(());

#[derive(Parser)]
struct SceneCli {
    #[command(flatten)]
    scene: SceneArgs,
}

fn scene(args: &[&str]) -> Scene {
    let cli = SceneCli::try_parse_from(std::iter::once("scene").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("scene options {args:?}: {e}"));
    cli.scene.build().expect("valid scene")
}

/// The offscreen renderer's image of the scene, with validation on.
fn offscreen(args: &[&str], width: u32, height: u32) -> RgbaImage {
    let options = ContextOptions {
        validation: true,
        ..Default::default()
    };
    let mut renderer = Renderer::new(&options).expect("offscreen renderer");
    let image = renderer
        .render(&scene(args), width, height)
        .expect("offscreen render");
    let report = renderer.shutdown();
    assert_eq!(report.validation_errors, 0, "offscreen validation errors");
    image
}

/// The offscreen renderer's images of several scenes, from one renderer.
fn offscreen_each(scenes: &[&[&str]], width: u32, height: u32) -> Vec<RgbaImage> {
    let options = ContextOptions {
        validation: true,
        ..Default::default()
    };
    let mut renderer = Renderer::new(&options).expect("offscreen renderer");
    let images = scenes
        .iter()
        .map(|args| {
            renderer
                .render(&scene(args), width, height)
                .expect("offscreen render")
        })
        .collect();
    let report = renderer.shutdown();
    assert_eq!(report.validation_errors, 0, "offscreen validation errors");
    images
}

/// Whether an X server answers at `DISPLAY`; prints why not.
fn x_server_reachable() -> bool {
    let display = std::env::var("DISPLAY").unwrap_or_default();
    let reachable = display_socket_answers(&display);
    if !reachable {
        let message = format!(
            "SKIPPED: no X server reachable at DISPLAY={display:?}; run the tests under Xvfb (`make test` does: xvfb-run)"
        );
        if std::env::var("VKPHONG_REQUIRE_DISPLAY").is_ok_and(|v| v == "1") {
            panic!("{message}");
        }
        // Straight to the terminal: the test harness would hide an eprintln! of a passing test.
        let _ = writeln!(std::io::stderr(), "{message}");
    }
    reachable
}

/// Connects to the X server's socket for `:N`, `:N.S`, `unix:N` or `host:N`.
fn display_socket_answers(display: &str) -> bool {
    let Some((host, rest)) = display.rsplit_once(':') else {
        return false;
    };
    let Ok(number) = rest.split('.').next().unwrap_or_default().parse::<u16>() else {
        return false;
    };
    if host.is_empty() || host == "unix" {
        std::os::unix::net::UnixStream::connect(format!("/tmp/.X11-unix/X{number}")).is_ok()
    } else {
        let address = format!("{host}:{}", 6000 + u32::from(number));
        std::net::TcpStream::connect(address).is_ok()
    }
}

/// A scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("window-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

fn vkphong() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_vkphong"));
    command.env_remove("VKPHONG_DEVICE");
    command
}

/// Runs `vkphong window ARGS` with synchronization validation to completion.
///
/// Under a heavily loaded CI machine, Xvfb has been seen to refuse a connection while a dozen
/// test windows open at once ("Failed to open connection to X server", with the server up and
/// answering). Such a run is retried, at most twice, and says so; any other failure is final.
fn window(args: &[&str]) -> Output {
    let mut attempt = 1;
    loop {
        let output = vkphong()
            .arg("window")
            .arg("--sync-validate")
            .args(args)
            .output()
            .expect("vkphong runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        eprintln!("--- vkphong window {}\n{stderr}", args.join(" "));
        let refused = stderr.contains("Failed to open connection to X server");
        if !(refused && attempt < 3 && x_server_reachable()) {
            return output;
        }
        eprintln!("--- the X server refused the connection; retrying (attempt {attempt} of 2)");
        attempt += 1;
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// The `key=value` pairs of the binary's summary line.
fn summary(output: &Output) -> HashMap<String, f64> {
    let stderr = String::from_utf8_lossy(&output.stderr);
    let line = stderr
        .lines()
        .find_map(|l| l.strip_prefix("vkphong: summary "))
        .unwrap_or_else(|| panic!("no summary line in:\n{stderr}"));
    line.split_whitespace()
        .filter_map(|pair| pair.split_once('='))
        .map(|(k, v)| (k.to_string(), v.parse().unwrap_or(f64::NAN)))
        .collect()
}

/// Asserts a clean exit: code 0, no validation errors, nothing leaked.
fn assert_clean(output: &Output) -> HashMap<String, f64> {
    assert!(
        output.status.success(),
        "vkphong failed: {:?}",
        output.status
    );
    let summary = summary(output);
    assert_eq!(summary["validation_errors"], 0.0);
    assert_eq!(summary["leaked_allocations"], 0.0);
    summary
}

/// The largest per-channel difference of two images of the same size.
/// (`vkphong::check::compare::max_difference` will replace this once the comparison module lands.)
fn max_difference(a: &RgbaImage, b: &RgbaImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

/// Fraction of pixels that differ by more than [`TOLERANCE`] in some channel.
fn differing_fraction(a: &RgbaImage, b: &RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let differing = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > TOLERANCE))
        .count();
    differing as f64 / f64::from(a.width() * a.height())
}

fn load(path: &Path) -> RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

/// Asserts `actual` equals `expected` within [`TOLERANCE`]; on failure writes both and a
/// difference image next to `actual`.
fn assert_matches(actual_path: &Path, expected: &RgbaImage) {
    let actual = load(actual_path);
    let difference = max_difference(&actual, expected);
    if difference > TOLERANCE {
        let stem = actual_path.with_extension("");
        let diff = RgbaImage::from_fn(actual.width(), actual.height(), |x, y| {
            let (p, q) = (actual.get_pixel(x, y).0, expected.get_pixel(x, y).0);
            image::Rgba([
                p[0].abs_diff(q[0]),
                p[1].abs_diff(q[1]),
                p[2].abs_diff(q[2]),
                255,
            ])
        });
        let _ = actual.save(format!("{}-actual.png", stem.display()));
        let _ = expected.save(format!("{}-expected.png", stem.display()));
        let _ = diff.save(format!("{}-diff.png", stem.display()));
        panic!(
            "{}: max channel difference {difference} > {TOLERANCE}; see {}-{{actual,expected,diff}}.png",
            actual_path.display(),
            stem.display()
        );
    }
}

#[test]
fn the_window_shows_exactly_the_offscreen_render() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("offscreen");
    let shot = dir.join("window.png");
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "3",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(
        summary["rebuilds"], 1.0,
        "one swapchain for a window that never resized"
    );
    assert_eq!(
        load(&shot).dimensions(),
        (320, 240),
        "--width/--height set the drawable area"
    );
    assert_matches(&shot, &offscreen(&[], 320, 240));
}

#[test]
fn a_resize_storm_with_minimising_leaves_a_correct_window() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("storm");
    let shot = dir.join("after-storm.png");
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "3",
        "--screenshot",
        shot.to_str().unwrap(),
        "--resize-storm",
        "200",
        "--seed",
        "7",
    ]);
    let summary = assert_clean(&output);
    // 200 random sizes plus the way back; X11 reports each as a Resized event.
    assert!(summary["resize_events"] >= 200.0, "{summary:?}");
    // Three sizes arrive per frame: coalesced into at most one rebuild per frame.
    assert!(summary["rebuilds"] <= summary["redraws"], "{summary:?}");
    assert!(
        summary["rebuilds"] < summary["resize_events"] / 2.0,
        "{summary:?}"
    );
    assert!(
        summary["rebuilds"] > 20.0,
        "the storm did resize the swapchain: {summary:?}"
    );
    // The minimised frames drew nothing.
    assert!(summary["skipped"] >= 3.0, "{summary:?}");
    assert_matches(&shot, &offscreen(&[], 320, 240));
}

#[test]
fn scripted_keys_change_the_image_as_the_offscreen_renderer_predicts() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("keys");
    let keys = "1,p,2,p,3,p,4,+,p,-,-,p,right,p,wheel:1,p,n,p";
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--keys",
        keys,
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 8.0);
    // What each `p` should have captured, stated independently of the key handling code.
    let expected: [&[&str]; 8] = [
        &["--terms", "ambient"],
        &["--terms", "diffuse"],
        &["--terms", "specular"],
        &["--shininess", "64"],
        &["--shininess", "16"],
        &["--shininess", "16", "--light", "2.25,2,2"],
        &[
            "--shininess",
            "16",
            "--light",
            "2.25,2,2",
            "--eye",
            "0,0,3.6",
        ],
        &[
            "--shininess",
            "16",
            "--light",
            "2.25,2,2",
            "--eye",
            "0,0,3.6",
            "--scene",
            "cube",
        ],
    ];
    let mut previous: Option<RgbaImage> = None;
    for (number, args) in expected.iter().enumerate() {
        let path = dir.join(format!("vkphong-{:03}.png", number + 1));
        assert_matches(&path, &offscreen(args, 320, 240));
        let image = load(&path);
        if let Some(previous) = &previous {
            assert!(
                max_difference(previous, &image) > TOLERANCE,
                "{} did not change the image",
                path.display()
            );
        }
        previous = Some(image);
    }
}

#[test]
fn the_culling_key_hides_back_faces() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("cull");
    // The triangle seen from behind: drawn without culling, gone with it. (From there the
    // light is in view: no marker, to compare with the offscreen render.)
    let output = window(&[
        "--scene",
        "triangle",
        "--eye",
        "0,0,-3",
        "--width",
        "320",
        "--height",
        "240",
        "--no-light-marker",
        "--frames",
        "1",
        "--keys",
        "p,c,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    assert_clean(&output);
    let args = ["--scene", "triangle", "--eye", "0,0,-3"];
    let not_culled = offscreen(&[&args[..], &["--cull", "none"]].concat(), 320, 240);
    let culled = offscreen(&[&args[..], &["--cull", "back"]].concat(), 320, 240);
    assert!(
        max_difference(&not_culled, &culled) > TOLERANCE,
        "the back face must be visible without culling"
    );
    assert_matches(&dir.join("vkphong-001.png"), &not_culled);
    assert_matches(&dir.join("vkphong-002.png"), &culled);
}

#[test]
fn a_scripted_drag_orbits_the_camera() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("drag");
    // 157.08 px at 0.01 rad/px: a quarter turn, so the eye goes from +Z round to −X.
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--no-light-marker",
        "--keys",
        "drag:157.07964:0,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    assert_clean(&output);
    let actual = load(&dir.join("vkphong-001.png"));
    let expected = offscreen(&["--eye", "-4,0,0"], 320, 240);
    // The orbit's eye is (−4, 0, ~1e-7), not exactly −4,0,0: allow a few silhouette pixels.
    let fraction = differing_fraction(&actual, &expected);
    assert!(
        fraction < 0.002,
        "{:.3}% of the pixels differ",
        fraction * 100.0
    );
    assert!(
        max_difference(&actual, &offscreen(&[], 320, 240)) > TOLERANCE,
        "the drag changed nothing"
    );
}

#[test]
fn the_light_marker_is_drawn_at_the_light() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("marker");
    // A light between the camera and the sphere, slightly up and right: in view.
    let light = ["--light", "0.5,0.5,2.5"];
    let with = dir.join("with.png");
    let without = dir.join("without.png");
    let common = [
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "2",
        "--screenshot",
    ];
    assert_clean(&window(
        &[&light[..], &common[..], &[with.to_str().unwrap()]].concat(),
    ));
    assert_clean(&window(
        &[
            &light[..],
            &common[..],
            &[without.to_str().unwrap(), "--no-light-marker"],
        ]
        .concat(),
    ));
    let expected = offscreen(&light, 320, 240);
    assert_matches(&without, &expected);
    // Where the light projects: eye (0,0,4), 60° vertical fov, light 1.5 in front of it.
    let (width, height) = (320.0f32, 240.0f32);
    let focal = (height / 2.0) / 30f32.to_radians().tan();
    let (x, y) = (
        width / 2.0 + focal * 0.5 / 1.5,
        height / 2.0 - focal * 0.5 / 1.5,
    );
    let pixel = load(&with).get_pixel(x as u32, y as u32).0;
    assert_eq!(
        pixel,
        [255, 255, 255, 255],
        "the marker, in the white light's colour, at ({x}, {y})"
    );
    assert_ne!(expected.get_pixel(x as u32, y as u32).0, pixel);
    assert!(
        differing_fraction(&load(&with), &expected) < 0.05,
        "the marker is small"
    );
}

#[test]
fn real_x11_keys_and_mouse_drive_the_window() {
    if !x_server_reachable() {
        return;
    }
    let _exclusive = INPUT_FOCUS.write();
    let dir = scratch("xdotool");
    let mut child = vkphong()
        .args([
            "window",
            "--sync-validate",
            "--width",
            "320",
            "--height",
            "240",
            "--screenshot-dir",
        ])
        .arg(&dir)
        .stderr(Stdio::piped())
        .spawn()
        .expect("vkphong starts");
    let result = std::panic::catch_unwind(|| drive_with_xdotool(&dir));
    let output = wait_for_exit(&mut child, Duration::from_secs(30));
    eprintln!("{}", String::from_utf8_lossy(&output.stderr));
    if let Err(panic) = result {
        std::panic::resume_unwind(panic);
    }
    assert_clean(&output);
    assert_matches(
        &dir.join("vkphong-001.png"),
        &offscreen(&["--terms", "ambient"], 320, 240),
    );
    let dragged = load(&dir.join("vkphong-002.png"));
    // 100 px right: 1 rad about the up axis.
    let eye = format!("{},0,{}", -4.0 * 1f32.sin(), 4.0 * 1f32.cos());
    let expected = offscreen(&["--terms", "ambient", "--eye", &eye], 320, 240);
    assert!(differing_fraction(&dragged, &expected) < 0.002);
    assert!(max_difference(&dragged, &load(&dir.join("vkphong-001.png"))) > 0);
}

/// Finds the window, focuses it, presses 1 and P, drags, presses P, then Esc.
fn drive_with_xdotool(dir: &Path) {
    let xdotool = |args: &[&str]| {
        let output = Command::new("xdotool")
            .args(args)
            .output()
            .expect("xdotool is installed (.ci/install-deps)");
        assert!(
            output.status.success(),
            "xdotool {args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        String::from_utf8_lossy(&output.stdout).trim().to_string()
    };
    let deadline = Instant::now() + Duration::from_secs(20);
    let window = loop {
        let found = Command::new("xdotool")
            .args(["search", "--name", "^vkphong"])
            .output()
            .expect("xdotool runs");
        if let Some(id) = String::from_utf8_lossy(&found.stdout).lines().next() {
            break id.to_string();
        }
        assert!(Instant::now() < deadline, "the window never appeared");
        std::thread::sleep(Duration::from_millis(100));
    };
    let wait_for = |name: &str| {
        let path = dir.join(name);
        let deadline = Instant::now() + Duration::from_secs(20);
        while !path.exists() {
            assert!(
                Instant::now() < deadline,
                "{} never appeared",
                path.display()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    xdotool(&["windowfocus", "--sync", &window]);
    xdotool(&["key", "--delay", "100", "1", "p"]);
    wait_for("vkphong-001.png");
    xdotool(&["mousemove", "--window", &window, "100", "120"]);
    xdotool(&["mousedown", "1"]);
    for x in [125, 150, 175, 200] {
        xdotool(&["mousemove", "--window", &window, &x.to_string(), "120"]);
        std::thread::sleep(Duration::from_millis(50));
    }
    xdotool(&["mouseup", "1"]);
    std::thread::sleep(Duration::from_millis(200));
    xdotool(&["key", "p"]);
    wait_for("vkphong-002.png");
    xdotool(&["key", "Escape"]);
}

fn wait_for_exit(child: &mut Child, timeout: Duration) -> Output {
    let stderr = child.stderr.take();
    let status = wait_for_exit_status(child, timeout);
    let mut bytes = Vec::new();
    if let Some(mut stderr) = stderr {
        let _ = std::io::Read::read_to_end(&mut stderr, &mut bytes);
    }
    Output {
        status,
        stdout: Vec::new(),
        stderr: bytes,
    }
}

#[test]
fn synchronization_validation_is_really_on() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("hazard");
    let shot = dir.join("hazard.png");
    let args = [
        "--width",
        "64",
        "--height",
        "64",
        "--frames",
        "2",
        "--screenshot",
        shot.to_str().unwrap(),
        "--inject-sync-hazard",
    ];
    // With synchronization validation (as every window test runs): the missing barrier is
    // reported, and a validation error fails the run.
    let output = window(&args);
    assert!(
        !output.status.success(),
        "a validation error must fail the run"
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("SYNC-HAZARD-WRITE-AFTER-READ"),
        "the layer did not report the hazard"
    );
    assert!(summary(&output)["validation_errors"] >= 1.0);
    // With plain validation the same frame passes: it is synchronization validation that
    // caught it.
    let output = vkphong()
        .arg("window")
        .arg("--validate")
        .args(args)
        .output()
        .expect("vkphong runs");
    assert_clean(&output);
}

#[test]
fn every_present_mode_runs_and_says_which_it_uses() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    for mode in ["fifo", "mailbox", "immediate"] {
        let output = window(&[
            "--width",
            "64",
            "--height",
            "64",
            "--frames",
            "3",
            "--present-mode",
            mode,
        ]);
        assert_clean(&output);
        let stderr = String::from_utf8_lossy(&output.stderr);
        let used = format!("present mode {}", mode.to_uppercase());
        assert!(
            stderr.contains(&used) || stderr.contains("using FIFO"),
            "neither {used:?} nor a fallback message"
        );
    }
}

#[test]
fn without_a_display_the_window_exits_with_code_2_and_suggests_render() {
    for (display, command) in [
        (None, Some("window")),
        (Some(":4321"), Some("window")),
        (None, None),
    ] {
        let mut run = vkphong();
        run.env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .env_remove("DISPLAY");
        if let Some(display) = display {
            run.env("DISPLAY", display);
        }
        run.args(command);
        let output = run.output().expect("vkphong runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(2),
            "DISPLAY={display:?} command {command:?}: {stderr}"
        );
        assert!(stderr.contains("vkphong render"), "{stderr}");
    }
}

#[test]
fn help_lists_the_controls() {
    for args in [&["window", "--help"][..], &["--help"][..]] {
        let output = vkphong().args(args).output().expect("vkphong runs");
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(output.status.success());
        for control in [
            "Controls:",
            "orbit",
            "zoom",
            "shininess",
            "shading model",
            "debug view",
            "reload the shaders",
            "culling",
            "screenshot",
            "Esc",
        ] {
            assert!(
                stdout.contains(control),
                "{args:?} --help lacks {control:?}"
            );
        }
    }
}

/// The window, read back through the swapchain, against the CPU oracle (not only against the
/// offscreen renderer, which shares its shaders).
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
        let reference =
            vkphong::check::oracle::render_reference(&scene(&["--scene", name]), 320, 240);
        let checked = vkphong::check::compare::check(
            &format!("window-{name}"),
            &load(&shot),
            &reference,
            vkphong::check::compare::Tolerance::STRICT,
        );
        if let Err(message) = checked {
            panic!("{name}: the window differs from the CPU oracle: {message}");
        }
    }
}

#[test]
fn g_and_v_cycle_the_shading_models_and_views_as_the_offscreen_renderer_predicts() {
    if !x_server_reachable() {
        return;
    }
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("models-and-views");
    let output = window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--keys",
        "g,p,g,p,g,p,g,p,v,p,v,p,v,p,v,p,v,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 9.0);
    // What each `p` should show, as command-line options of the offscreen renderer: G walks
    // phong → gouraud → blinn-phong → flat → phong, then V shaded → normal → … → shaded.
    let expected: [&[&str]; 9] = [
        &["--shading", "gouraud"],
        &["--shading", "blinn-phong"],
        &["--shading", "flat"],
        &["--shading", "phong"],
        &["--view", "normal"],
        &["--view", "n-dot-l"],
        &["--view", "r-dot-v"],
        &["--view", "depth"],
        &["--view", "shaded"],
    ];
    let images = offscreen_each(&expected, 320, 240);
    let mut previous = offscreen(&[], 320, 240);
    for (number, (args, image)) in expected.iter().zip(&images).enumerate() {
        let path = dir.join(format!("vkphong-{:03}.png", number + 1));
        assert_matches(&path, image);
        // Each key changed the image: no model or view silently fell back to another.
        assert!(
            max_difference(&previous, image) > TOLERANCE,
            "{args:?} looks like the image before it"
        );
        previous = image.clone();
    }
}

/// Writes `text` to `path` the way many editors save: a new file renamed over the old one,
/// so the window never reads half a file.
fn save(path: &Path, text: &str) {
    let temporary = path.with_extension("saving");
    std::fs::write(&temporary, text).expect("write the new version");
    std::fs::rename(&temporary, path).expect("rename it over the old one");
}

/// Waits (at most 30 s) for `path` to exist.
fn wait_for_file(path: &Path) {
    let deadline = Instant::now() + Duration::from_secs(30);
    while !path.exists() {
        assert!(
            Instant::now() < deadline,
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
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
fn editing_the_shaders_while_the_window_runs_reloads_them_and_an_error_keeps_the_last_good_pipeline(
) {
    if !x_server_reachable() {
        return;
    }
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
    let stderr = || std::fs::read_to_string(&stderr_path).unwrap_or_default();
    let edits = std::panic::catch_unwind(|| {
        wait_for_file(&dir.join("vkphong-001.png"));
        save(
            &fragment,
            &original.replace(statement, "FragColor = vec4(colour, 1.0);"),
        );
        std::fs::write(&broken_saved, "").unwrap();
        wait_for_file(&dir.join("vkphong-002.png"));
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
    if let Err(panic) = edits {
        std::panic::resume_unwind(panic);
    }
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

/// Whether, within 10 s, some window's title matches the regular expression `pattern`.
fn window_titled(pattern: &str) -> bool {
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        let found = Command::new("xdotool")
            .args(["search", "--name", pattern])
            .output()
            .expect("xdotool is installed (.ci/install-deps)");
        if found.status.success() && !found.stdout.is_empty() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    false
}

/// Waits for `child` to exit, killing it after `timeout`.
fn wait_for_exit_status(child: &mut Child, timeout: Duration) -> std::process::ExitStatus {
    let deadline = Instant::now() + timeout;
    while child.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    if child.try_wait().ok().flatten().is_none() {
        let _ = child.kill();
    }
    child.wait().expect("child status")
}

#[test]
fn without_a_glsl_compiler_reload_reports_it_and_the_window_draws_on() {
    if !x_server_reachable() {
        return;
    }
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
