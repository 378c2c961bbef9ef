//! The window on Wayland: each test starts its own headless compositor (Debian's `weston
//! --backend=headless-backend.so`), removes `DISPLAY` so that winit cannot fall back to X11,
//! and points `WAYLAND_DISPLAY` at the compositor's socket. lavapipe presents through
//! `wl_shm` there, a different WSI path from X11's `XPutImage`.
//!
//! The same checks as the X11 window tests that need no X11-only tool (xdotool): the
//! screenshot equals the offscreen render and the CPU oracle, scripted keys change the image
//! as the offscreen renderer predicts, and the exit codes. Every window runs with
//! synchronization validation and must end with zero validation errors and zero leaks.
//! `weston` is a test dependency (`.ci/install-deps` installs it); without it these tests
//! fail and say so.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use clap::Parser;
use image::RgbaImage;
use vkphong::tools::cli::SceneArgs;
use vkphong::Scene;

/// Same tolerance as the X11 window tests: lavapipe against lavapipe.
const TOLERANCE: u8 = 2;

/// A headless weston with its own runtime directory; killed when dropped.
struct Weston {
    child: Child,
    runtime_dir: PathBuf,
    socket: String,
}

impl Weston {
    fn start(name: &str) -> Weston {
        let runtime_dir = scratch(&format!("runtime-{name}"));
        // The compositor refuses a runtime directory others can read.
        std::fs::set_permissions(
            &runtime_dir,
            std::os::unix::fs::PermissionsExt::from_mode(0o700),
        )
        .unwrap();
        let socket = format!("vkphong-{name}");
        let child = Command::new("weston")
            .args([
                "--backend=headless-backend.so",
                &format!("--socket={socket}"),
                "--width=1024",
                "--height=768",
                "--idle-time=0",
            ])
            .env("XDG_RUNTIME_DIR", &runtime_dir)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| {
                panic!("cannot start weston ({e}): install it (`apt-get install weston`; `make test` and .ci/install-deps do)")
            });
        let weston = Weston {
            child,
            runtime_dir,
            socket,
        };
        let started = Instant::now();
        while !weston.runtime_dir.join(&weston.socket).exists() {
            assert!(
                started.elapsed() < Duration::from_secs(20),
                "weston did not create its socket in 20 s"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        weston
    }

    /// `vkphong window --sync-validate ARGS` on this compositor, and nowhere else.
    fn window(&self, args: &[&str]) -> Output {
        self.window_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
    }

    /// The same, run in the folder `dir`.
    fn window_in(&self, dir: &Path, args: &[&str]) -> Output {
        let output = Command::new(env!("CARGO_BIN_EXE_vkphong"))
            .current_dir(dir)
            .arg("window")
            .arg("--sync-validate")
            .args(args)
            .env_remove("DISPLAY")
            .env_remove("VKPHONG_DEVICE")
            .env("XDG_RUNTIME_DIR", &self.runtime_dir)
            .env("WAYLAND_DISPLAY", &self.socket)
            .output()
            .expect("vkphong runs");
        eprintln!(
            "--- vkphong window {} (Wayland)\n{}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr)
        );
        output
    }
}

impl Drop for Weston {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("wayland-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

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

/// The `key=value` pairs of the binary's summary line, after a clean exit (code 0, no
/// validation errors, nothing leaked).
fn assert_clean(output: &Output) -> HashMap<String, f64> {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "vkphong failed: {stderr}");
    let line = stderr
        .lines()
        .find_map(|l| l.strip_prefix("vkphong: summary "))
        .unwrap_or_else(|| panic!("no summary line in:\n{stderr}"));
    let summary: HashMap<String, f64> = line
        .split_whitespace()
        .filter_map(|pair| pair.split_once('='))
        .map(|(k, v)| (k.to_string(), v.parse().unwrap_or(f64::NAN)))
        .collect();
    assert_eq!(summary["validation_errors"], 0.0, "{summary:?}");
    assert_eq!(summary["leaked_allocations"], 0.0, "{summary:?}");
    summary
}

fn load(path: &Path) -> RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

fn max_difference(a: &RgbaImage, b: &RgbaImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    a.as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

/// Catches: a Wayland surface, swapchain or present path that shows anything other than
/// what the offscreen renderer draws (a swizzled B8G8R8A8 format, a y flip, an unfinished
/// frame), and a window that only works on X11.
#[test]
fn the_wayland_window_shows_the_offscreen_render_and_the_oracle() {
    let weston = Weston::start("offscreen");
    let dir = scratch("offscreen");
    let shot = dir.join("window.png");
    let size = ["--width", "320", "--height", "240"];
    let output = weston.window(
        &[
            &size[..],
            &["--frames", "3", "--screenshot", shot.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_clean(&output);
    let actual = load(&shot);
    let scene = scene(&[]);
    let offscreen = common::with_renderer(|renderer| renderer.render(&scene, 320, 240).unwrap());
    let difference = max_difference(&actual, &offscreen);
    assert!(difference <= TOLERANCE, "window vs offscreen: {difference}");
    common::assert_image_matches_oracle("wayland-window", &actual, &scene);
}

/// Catches: keyboard input lost or misrouted on Wayland (scripted keys go through the same
/// handlers as real ones).
#[test]
fn scripted_keys_on_wayland_change_the_image_as_predicted() {
    let weston = Weston::start("keys");
    let dir = scratch("keys");
    let output = weston.window(&[
        "--width",
        "320",
        "--height",
        "240",
        "--frames",
        "1",
        "--keys",
        "3,p,+,p,4,n,p",
        "--screenshot-dir",
        dir.to_str().unwrap(),
    ]);
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 3.0, "{summary:?}");
    // What each `p` should have captured, stated independently of the key handling code.
    let expected: [&[&str]; 3] = [
        &["--terms", "specular"],
        &["--terms", "specular", "--shininess", "64"],
        &["--shininess", "64", "--scene", "cube"],
    ];
    let scenes: Vec<Scene> = expected.iter().map(|args| scene(args)).collect();
    let images: Vec<RgbaImage> = common::with_renderer(|renderer| {
        scenes
            .iter()
            .map(|scene| renderer.render(scene, 320, 240).unwrap())
            .collect()
    });
    for (number, image) in images.iter().enumerate() {
        let path = dir.join(format!("vkphong-{:03}.png", number + 1));
        let difference = max_difference(&load(&path), image);
        assert!(
            difference <= TOLERANCE,
            "{}: {difference} from {:?}",
            path.display(),
            expected[number]
        );
    }
    assert!(
        max_difference(&images[0], &images[1]) > TOLERANCE,
        "`+` changed nothing"
    );
}

/// Catches: Escape not quitting cleanly on Wayland, and a missing compositor turned into a
/// panic or a hang instead of exit code 2 with the hint.
#[test]
fn wayland_exit_codes() {
    let weston = Weston::start("exit");
    // Esc on the second frame: a clean exit, long before --frames would end it.
    let output = weston.window(&[
        "--width", "160", "--height", "120", "--frames", "500", "--keys", "1,esc",
    ]);
    let summary = assert_clean(&output);
    assert!(summary["frames"] < 10.0, "Esc did not quit: {summary:?}");

    // A socket nobody listens on, and no X11 to fall back to.
    let output = Command::new(env!("CARGO_BIN_EXE_vkphong"))
        .arg("window")
        .env_remove("DISPLAY")
        .env("XDG_RUNTIME_DIR", &weston.runtime_dir)
        .env("WAYLAND_DISPLAY", "vkphong-nobody-listens")
        .output()
        .expect("vkphong runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("vkphong render"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Catches: an installed binary watching the shader folder of the machine it was built on
/// (the old behaviour). Run from a folder without `./shaders`, live reload is off and says
/// how to turn it on; with `--shaders DIR` it compiles DIR at start.
#[test]
fn live_reload_watches_only_a_folder_it_is_given_or_finds_here() {
    let weston = Weston::start("reload");
    let empty = scratch("reload-elsewhere");
    let args = ["--width", "160", "--height", "120", "--frames", "2"];
    let output = weston.window_in(&empty, &args);
    assert_clean(&output);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("live shader reload is off"), "{stderr}");
    assert!(stderr.contains("--shaders DIR"), "{stderr}");
    assert!(!stderr.contains("watching"), "{stderr}");

    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let output = weston.window_in(
        &empty,
        &[&args[..], &["--shaders", shaders.to_str().unwrap()]].concat(),
    );
    let summary = assert_clean(&output);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(&format!("watching {}", shaders.display())),
        "{stderr}"
    );
    assert_eq!(
        summary["shader_reloads"], 1.0,
        "compiled at start: {summary:?}"
    );
}
