//! The window on Wayland: each test starts its own headless compositor (Debian's `weston
//! --backend=headless-backend.so`) and points the window at its socket alone
//! ([`Display::Wayland`]), so winit cannot fall back to X11. lavapipe presents through
//! `wl_shm` there, a different WSI path from X11's `XPutImage`.
//!
//! The same checks as the X11 tests that need no X11-only tool (xdotool): the screenshot
//! equals the offscreen render and the CPU oracle, scripted keys change the image as the
//! offscreen renderer predicts, the exit codes, and where live reload looks; and one of
//! Wayland's own: a clean run prints no `error:` line, though winit's Wayland decorations log
//! at Error level (a dependency's records are warnings under its name). Every window runs
//! with synchronization validation and must end with zero validation errors and zero leaks.
//! They need `weston` (`.ci/install-deps` installs it), not a display: `#[ignore]`d like the
//! other window tests, `make test` runs them.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use image::RgbaImage;

use crate::harness::*;

/// A headless weston with its own runtime directory; killed when dropped.
struct Weston {
    child: Child,
    runtime_dir: PathBuf,
    socket: String,
}

impl Weston {
    fn start(name: &str) -> Weston {
        let runtime_dir = scratch(&format!("wayland-runtime-{name}"));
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

    /// `vkphong` (test device and cache) pointed at this compositor alone.
    fn command(&self) -> Command {
        let mut command = vkphong();
        Display::Wayland(self.socket.clone()).apply(&mut command);
        command.env("XDG_RUNTIME_DIR", &self.runtime_dir);
        command
    }

    /// The same, run in the folder `dir`.
    fn window_in(&self, dir: &Path, args: &[&str]) -> Output {
        let output = self
            .command()
            .current_dir(dir)
            .arg("window")
            .arg("--sync-validate")
            .args(args)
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

/// Catches: a Wayland surface, swapchain or present path that shows anything other than
/// what the offscreen renderer draws (a swizzled B8G8R8A8 format, a y flip, an unfinished
/// frame), and a window that only works on X11.
#[test]
#[ignore = "needs weston: `make test` runs it (cargo test -- --include-ignored)"]
fn the_wayland_window_shows_the_offscreen_render_and_the_oracle() {
    let weston = Weston::start("offscreen");
    let dir = scratch("wayland-offscreen");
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
    assert_matches(&shot, &offscreen(&[], 320, 240));
    crate::common::assert_image_matches_oracle("wayland-window", &actual, &scene(&[]));
}

/// Catches: on Wayland, a scene drawn under the panel, a projection of the window's aspect,
/// or `P` saving other pixels than the scene's area (the checks of `area.rs`).
#[test]
#[ignore = "needs weston: `make test` runs it (cargo test -- --include-ignored)"]
fn p_on_wayland_saves_the_scene_beside_the_panel_as_vkphong_render_draws_it() {
    let weston = Weston::start("area");
    let dir = scratch("wayland-area");
    crate::area::check_the_scene_beside_the_panel(&dir, |args| weston.window(args));
}

/// Catches: keyboard input lost or misrouted on Wayland (scripted keys go through the same
/// handlers as real ones).
#[test]
#[ignore = "needs weston: `make test` runs it (cargo test -- --include-ignored)"]
fn scripted_keys_on_wayland_change_the_image_as_predicted() {
    let weston = Weston::start("keys");
    let dir = scratch("wayland-keys");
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
    let images: Vec<RgbaImage> = offscreen_each(&expected, 320, 240);
    for (number, image) in images.iter().enumerate() {
        assert_matches(&dir.join(format!("vkphong-{:03}.png", number + 1)), image);
    }
    assert!(
        max_difference(&images[0], &images[1]) > TOLERANCE,
        "`+` changed nothing"
    );
}

/// Catches: Escape not quitting cleanly on Wayland, and a missing compositor turned into a
/// panic or a hang instead of exit code 2 with the hint.
#[test]
#[ignore = "needs weston: `make test` runs it (cargo test -- --include-ignored)"]
fn wayland_exit_codes() {
    let weston = Weston::start("exit");
    // Esc on the second frame: a clean exit, long before --frames would end it.
    let output = weston.window(&[
        "--width", "160", "--height", "120", "--frames", "500", "--keys", "1,esc",
    ]);
    let summary = assert_clean(&output);
    assert!(summary["frames"] < 10.0, "Esc did not quit: {summary:?}");

    // A socket nobody listens on, and no X11 to fall back to.
    let mut command = weston.command();
    Display::Wayland("vkphong-nobody-listens".to_string()).apply(&mut command);
    let output = command.arg("window").output().expect("vkphong runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("vkphong render"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// Catches: an installed binary watching the shader folder of the machine it was built on
/// (the old behaviour). Run from a folder without `./shaders`, live reload is off and says
/// how to turn it on; with `--shaders DIR` it compiles DIR at start.
#[test]
#[ignore = "needs weston: `make test` runs it (cargo test -- --include-ignored)"]
fn live_reload_watches_only_a_folder_it_is_given_or_finds_here() {
    let weston = Weston::start("reload");
    let empty = scratch("wayland-reload-elsewhere");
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

/// Catches: a dependency's log record printed as vkphong's own error. With no settings
/// portal to ask (no session bus, as on a bare compositor), winit's Wayland decorations
/// (sctk-adwaita) log at Error level that the portal did not answer, and the window works on:
/// a clean run prints no `error:` line, and the dependency's line names its crate.
#[test]
#[ignore = "needs weston: `make test` runs it (cargo test -- --include-ignored)"]
fn a_clean_wayland_run_prints_no_error() {
    let weston = Weston::start("messages");
    let no_bus = weston.runtime_dir.join("no-session-bus");
    let output = weston
        .command()
        .env(
            "DBUS_SESSION_BUS_ADDRESS",
            format!("unix:path={}", no_bus.display()),
        )
        .args(["window", "--sync-validate", "--frames", "3"])
        .args(["--width", "160", "--height", "120"])
        .output()
        .expect("vkphong runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    eprintln!("--- vkphong window --frames 3 (Wayland, no session bus)\n{stderr}");
    assert_clean(&output);
    let errors: Vec<&str> = stderr.lines().filter(|l| l.contains("error:")).collect();
    assert!(errors.is_empty(), "error lines in a clean run: {errors:#?}");
    for line in stderr.lines().filter(|l| l.contains("XDG Settings Portal")) {
        assert!(
            line.starts_with("vkphong: warning: [sctk_adwaita"),
            "not under its crate: {line}"
        );
    }
}
