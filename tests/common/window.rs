//! The window tests' harness: the offscreen images they are compared with, the display
//! they open windows on (chosen in one place, [`Display::find`]), running `vkphong window`,
//! its summary line, and screenshot comparison.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::sync::RwLock;
use std::time::{Duration, Instant};

use image::RgbaImage;
use vkphong::check::compare;
use vkphong::{Renderer, Scene};

/// Same tolerance as the offscreen tests: lavapipe against lavapipe should be exact, but the
/// window and the offscreen target may differ in rounding of the UNORM conversion.
pub const TOLERANCE: u8 = 2;

/// Real keyboard and mouse input goes to the focused window: the test that sends it holds
/// this for writing, every other window test for reading, so no window opens meanwhile.
pub static INPUT_FOCUS: RwLock<()> = RwLock::new(());

/// The scene the command-line options `args` describe (`common::scene_from_args`).
pub fn scene(args: &[&str]) -> Scene {
    crate::common::scene_from_args(args)
}

/// The offscreen renderer's image of the scene, with validation on.
pub fn offscreen(args: &[&str], width: u32, height: u32) -> RgbaImage {
    let options = crate::common::options();
    let mut renderer = Renderer::new(&options).expect("offscreen renderer");
    let image = renderer
        .render(&scene(args), width, height)
        .expect("offscreen render");
    let report = renderer.shutdown();
    assert_eq!(
        report.undestroyed_objects, 0,
        "offscreen objects dropped without destroy"
    );
    assert_eq!(report.validation_errors, 0, "offscreen validation errors");
    image
}

/// The offscreen renderer's images of several scenes, from one renderer.
pub fn offscreen_each(scenes: &[&[&str]], width: u32, height: u32) -> Vec<RgbaImage> {
    let options = crate::common::options();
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
    assert_eq!(
        report.undestroyed_objects, 0,
        "offscreen objects dropped without destroy"
    );
    assert_eq!(report.validation_errors, 0, "offscreen validation errors");
    images
}

/// The display the window tests open their windows on. The one place that chooses it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Display {
    /// An X server, by its `DISPLAY` name (Xvfb under `make test`).
    X11(String),
    /// A Wayland compositor, by its `WAYLAND_DISPLAY` socket name (e.g. headless weston).
    Wayland(String),
}

impl Display {
    /// The reachable display: `DISPLAY` if an X server answers there, else `WAYLAND_DISPLAY`
    /// if a compositor's socket answers, else `None`.
    pub fn find() -> Option<Display> {
        let var = |name| std::env::var(name).ok().filter(|v: &String| !v.is_empty());
        if let Some(display) = var("DISPLAY").filter(|d| display_socket_answers(d)) {
            return Some(Display::X11(display));
        }
        var("WAYLAND_DISPLAY")
            .filter(|socket| wayland_socket_answers(socket))
            .map(Display::Wayland)
    }

    /// Points `command` at this display, and only at it (winit prefers Wayland when both
    /// are set).
    pub fn apply(&self, command: &mut Command) {
        match self {
            Display::X11(display) => command
                .env("DISPLAY", display)
                .env_remove("WAYLAND_DISPLAY"),
            Display::Wayland(socket) => {
                command.env("WAYLAND_DISPLAY", socket).env_remove("DISPLAY")
            }
        };
    }
}

/// The display, or a failure that says how to get one: a window test never passes without
/// having opened its window. (They are `#[ignore]`d, so a plain `cargo test` lists them as
/// ignored; `make test` runs them under Xvfb.)
pub fn require_display() -> Display {
    Display::find().unwrap_or_else(|| {
        panic!(
            "no display: no X server answers at DISPLAY={:?} and no Wayland compositor at \
             WAYLAND_DISPLAY={:?}; run `make test` (Xvfb)",
            std::env::var("DISPLAY").unwrap_or_default(),
            std::env::var("WAYLAND_DISPLAY").unwrap_or_default()
        )
    })
}

/// An X11 display, for the tests that drive real input with xdotool.
pub fn require_x11() -> Display {
    match require_display() {
        x11 @ Display::X11(_) => x11,
        other => {
            panic!("this test drives X11 input (xdotool) and needs an X server, not {other:?}")
        }
    }
}

/// Connects to the compositor's socket in `XDG_RUNTIME_DIR` (or the absolute path given).
pub fn wayland_socket_answers(socket: &str) -> bool {
    let path = Path::new(socket);
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        let Some(runtime) = std::env::var_os("XDG_RUNTIME_DIR") else {
            return false;
        };
        Path::new(&runtime).join(path)
    };
    std::os::unix::net::UnixStream::connect(path).is_ok()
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
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("window-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// The binary on the test device with the test cache folder (`common::vkphong_command`).
pub fn vkphong() -> Command {
    crate::common::vkphong_command()
}

/// What winit says when a loaded Xvfb refuses a connection outright.
pub const X_REFUSED: &str = "Failed to open connection to X server";

/// Whether a run whose stderr is `stderr` had its window refused by the X server
/// ([`X_REFUSED`], seen under load with the server up and answering) and may be tried again:
/// at most twice; says so when it retries.
fn retry_refused(stderr: &[u8], attempt: &mut u32) -> bool {
    let refused = String::from_utf8_lossy(stderr).contains(X_REFUSED);
    if !(refused && *attempt < 3) {
        return false;
    }
    eprintln!("--- the X server refused the connection; retrying (attempt {attempt} of 2)");
    *attempt += 1;
    std::thread::sleep(Duration::from_millis(500));
    true
}

/// Runs `command()` to completion, again when the X server refused its window
/// ([`retry_refused`]). Every other outcome is returned as it is.
pub fn output_retrying_refused(command: impl Fn() -> Command) -> Output {
    let mut attempt = 1;
    loop {
        let output = command().output().expect("the program runs");
        if !retry_refused(&output.stderr, &mut attempt) {
            return output;
        }
    }
}

/// Runs `run` — one attempt that starts a window, drives it (the `Result` of catching the
/// driver's panics) and returns the program's output — again when the driving failed and the
/// X server had refused the window ([`retry_refused`]). Returns the output of the attempt
/// that drove the window; any other failure's panic goes on.
pub fn drive_retrying_refused(
    mut run: impl FnMut() -> (std::thread::Result<()>, Output),
) -> Output {
    let mut attempt = 1;
    loop {
        let (driven, output) = run();
        match driven {
            Ok(()) => return output,
            Err(_) if retry_refused(&output.stderr, &mut attempt) => {}
            Err(panic) => std::panic::resume_unwind(panic),
        }
    }
}

/// Runs `vkphong window ARGS` with synchronization validation to completion.
///
/// Under a heavily loaded CI machine, Xvfb has been seen to refuse a connection while a dozen
/// test windows open at once ("Failed to open connection to X server", with the server up and
/// answering). Such a run is retried, at most twice, and says so; any other failure is final.
pub fn window(args: &[&str]) -> Output {
    window_with_hooks("", args)
}

/// [`window`] with the test hooks `hooks` (`VKPHONG_TEST_HOOKS`, `;`-separated:
/// `vkphong::window::test_hooks`), which the binary a test build spawns reads; `""`: none.
pub fn window_with_hooks(hooks: &str, args: &[&str]) -> Output {
    let output = output_retrying_refused(|| {
        let mut command = vkphong();
        if let Some(display) = Display::find() {
            display.apply(&mut command);
        }
        command.env(vkphong::window::test_hooks::ENV, hooks);
        command.arg("window").arg("--sync-validate").args(args);
        command
    });
    let stderr = String::from_utf8_lossy(&output.stderr);
    let hooks = match hooks {
        "" => String::new(),
        hooks => format!("{}={hooks:?} ", vkphong::window::test_hooks::ENV),
    };
    eprintln!("--- {hooks}vkphong window {}\n{stderr}", args.join(" "));
    output
}

/// The `key=value` pairs of the binary's summary line.
pub fn summary(output: &Output) -> HashMap<String, f64> {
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

/// Asserts a clean exit: code 0, no validation errors, nothing leaked, no object left for
/// its owner to destroy.
pub fn assert_clean(output: &Output) -> HashMap<String, f64> {
    assert!(
        output.status.success(),
        "vkphong failed: {:?}",
        output.status
    );
    let summary = summary(output);
    assert_eq!(summary["validation_errors"], 0.0);
    assert_eq!(summary["leaked_allocations"], 0.0);
    assert_eq!(summary["undestroyed_objects"], 0.0);
    summary
}

/// The largest per-channel difference of two images of the same size.
pub fn max_difference(a: &RgbaImage, b: &RgbaImage) -> u8 {
    compare::max_difference(a, b).expect("image sizes differ")
}

/// Fraction of pixels that differ by more than [`TOLERANCE`] in some channel.
pub fn differing_fraction(a: &RgbaImage, b: &RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let differing = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > TOLERANCE))
        .count();
    differing as f64 / f64::from(a.width() * a.height())
}

pub fn load(path: &Path) -> RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

/// In a sequence of screenshots: asserts that `image` (saved at `path`) differs from the one
/// before it, if there was one, by more than [`TOLERANCE`] — the step between them did
/// something.
pub fn assert_changed_from(previous: Option<&RgbaImage>, image: &RgbaImage, path: &Path) {
    if let Some(previous) = previous {
        assert!(
            max_difference(previous, image) > TOLERANCE,
            "{} did not change the image",
            path.display()
        );
    }
}

/// Asserts `actual` equals `expected` within [`TOLERANCE`]; on failure writes both and a
/// difference image next to `actual`.
pub fn assert_matches(actual_path: &Path, expected: &RgbaImage) {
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

pub fn wait_for_exit(child: &mut Child, timeout: Duration) -> Output {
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

/// Whether, within 10 s, some window's title matches the regular expression `pattern`.
pub fn window_titled(pattern: &str) -> bool {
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
pub fn wait_for_exit_status(child: &mut Child, timeout: Duration) -> std::process::ExitStatus {
    let deadline = Instant::now() + timeout;
    while child.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    if child.try_wait().ok().flatten().is_none() {
        let _ = child.kill();
    }
    child.wait().expect("child status")
}

/// The X window id of the first window titled `vkphong…`, as `xdotool search` finds it
/// (within 20 s, or the test fails).
pub fn xdotool_window_id() -> String {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let found = Command::new("xdotool")
            .args(["search", "--name", "^vkphong"])
            .output()
            .expect("xdotool runs");
        if let Some(id) = String::from_utf8_lossy(&found.stdout).lines().next() {
            return id.to_string();
        }
        assert!(Instant::now() < deadline, "the window never appeared");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Waits (at most `timeout`, or the test fails) until `path` exists, e.g. a screenshot.
pub fn wait_for_file(path: &Path, timeout: Duration) {
    let deadline = Instant::now() + timeout;
    while !path.exists() {
        assert!(
            Instant::now() < deadline,
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}
