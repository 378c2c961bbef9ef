//! The course's stages, `examples/01-triangle.rs` … `examples/05-depth-and-phong.rs`: every
//! stage builds; each runs with the validation layer and synchronization validation on and
//! the layer says nothing; each draws what the CPU oracle draws; and in each, one mistake made
//! on purpose is reported and makes it exit non-zero, so the silence means the layer is
//! listening. Which mistake each is, and what it would catch, is the header of its patch.
//!
//! The test machinery stays outside the lessons. A provoked mistake is a patch in
//! `tests/stage-mistakes/`, applied to a scratch copy of the stage, which is built as an
//! example of a scratch package beside `target/` (it shares `target/`, so only vkphong and the
//! patched stages are compiled again). The window stages' pictures are read from the X server:
//! each run gets its own Xvfb, whose windows the test redirects into pixmaps (the Composite
//! extension), so that the last frame a stage presented can be read after it ended; a resize
//! is the X server's (ConfigureWindow), as a user's window manager would do it; Escape is a
//! key press (xdotool).
//!
//! The window tests need `Xvfb` and `xdotool` (`.ci/install-deps`): they are `#[ignore]`d, so
//! a plain `cargo test` lists them as ignored instead of passing them unrun, and `make test`
//! runs them (`-- --include-ignored`).

mod common;

use common::example_binary;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use glam::Vec3;
use image::RgbaImage;
use std::io::IoSlice;
use vkphong::check::compare::{self, Tolerance};
use vkphong::check::oracle;
use vkphong::{mesh, CullMode, Scene};
use x11rb::connection::{Connection, RequestConnection};
use x11rb::protocol::xproto::{
    ConfigureWindowAux, ConnectionExt, GetInputFocusReply, ImageFormat, MapState, Pixmap, Window,
};
use x11rb::rust_connection::RustConnection;

/// The stages, in reading order.
const STAGES: [&str; 5] = [
    "01-triangle",
    "02-present",
    "03-frames-in-flight",
    "04-resize",
    "05-depth-and-phong",
];

/// The size the window stages open their window at (`examples/course/window.rs`).
const WINDOW: (u32, u32) = (640, 480);

/// A scratch directory for one test, under target/.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("example-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Compares `actual` with the oracle's picture of `scene` at the strict tolerance; on a
/// failure the comparator writes actual, expected and diff PNGs under target/.
fn assert_matches_oracle(name: &str, actual: &RgbaImage, scene: &Scene) {
    let reference = oracle::render_reference(scene, actual.width(), actual.height());
    // A test that passes on an empty picture proves nothing: the scene must show something.
    let background = oracle::to_unorm8(scene.background);
    let lit = (reference.image.pixels())
        .filter(|p| p.0[..3] != background)
        .count();
    assert!(
        lit * 200 >= reference.image.len() / 4,
        "{name}: the scene shows nothing"
    );
    match compare::check(name, actual, &reference, Tolerance::STRICT) {
        Ok(comparison) => eprintln!("{name}: {comparison}"),
        Err(message) => panic!("{name}: {message}"),
    }
}

/// Stage 1's and 2's scene: the triangle, the light at (0.5, 1, 2).
fn triangle_scene() -> Scene {
    let mut scene = Scene::new(mesh::triangle());
    scene.light.position = Vec3::new(0.5, 1.0, 2.0);
    scene
}

/// Where stages 3 to 5 put the light at frame `frame`, from the parameters their doc
/// comments state (a circle of radius 1.5 about the view axis at z = 2.5, 3° per frame),
/// not with their code.
fn moving_light(frame: u64) -> Vec3 {
    let angle = (3.0 * frame as f64).to_radians();
    Vec3::new((1.5 * angle.cos()) as f32, (1.5 * angle.sin()) as f32, 2.5)
}

/// The scene stage `stage` draws at frame `frame`.
fn stage_scene(stage: &str, frame: u64) -> Scene {
    match stage {
        "01-triangle" | "02-present" => triangle_scene(),
        "03-frames-in-flight" | "04-resize" => {
            let mut scene = Scene::new(mesh::triangle());
            scene.light.position = moving_light(frame);
            scene
        }
        _ => {
            let mut scene = Scene::new(mesh::uv_sphere(64, 32).unwrap());
            scene.cull = CullMode::Back;
            scene.light.position = moving_light(frame);
            scene
        }
    }
}

// ## Every stage builds --------------------------------------------------------------------

#[test]
fn every_stage_builds() {
    for stage in STAGES {
        assert!(example_binary(stage).exists(), "{stage} was not built");
    }
}

// ## Stage 1, offscreen ---------------------------------------------------------------------

fn run_triangle(binary: &Path, name: &str) -> (Output, PathBuf) {
    let out = scratch(name).join("triangle.png");
    let output = Command::new(binary)
        .arg(&out)
        .output()
        .expect("run the example");
    (output, out)
}

#[test]
fn stage_1_writes_what_the_oracle_draws() {
    let (output, out) = run_triangle(&example_binary("01-triangle"), "01-triangle");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    // Without a debug messenger the layer prints to standard output.
    assert!(
        stdout.contains("validation layer: on (standard + synchronization)"),
        "{stdout}"
    );
    // No message at all: errors, warnings and performance warnings all start so.
    assert!(!stdout.contains("Validation "), "{stdout}");
    let image = image::open(&out).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (320, 240));
    assert_matches_oracle("stage-1", &image, &triangle_scene());
}

/// Stage 1 with `tests/stage-mistakes/01-copy-without-its-barrier.patch`: the layer reports
/// the layout and the hazard. Catches a layer that is not on, or not synchronization.
#[test]
fn stage_1_reports_a_copy_without_its_barrier() {
    let mistake = &stage_mistakes()[0];
    assert_eq!(mistake.stage, "01-triangle");
    let (output, _) = run_triangle(&mistake.binary, &mistake.name);
    let stdout = String::from_utf8_lossy(&output.stdout);
    for expected in &mistake.expect {
        assert!(
            stdout.contains(expected.as_str()),
            "{}: {stdout}",
            mistake.name
        );
    }
}

// ## The provoked mistakes: patches applied to scratch copies of the stages -----------------

/// One patch of `tests/stage-mistakes/`, built.
struct StageMistake {
    /// The patch's name, and the scratch example's.
    name: String,
    /// The stage it changes.
    stage: String,
    /// What the layer must say (the patch's `Expect:` lines).
    expect: Vec<String>,
    binary: PathBuf,
}

/// Every patch of `tests/stage-mistakes/`, in name order, each applied to a fresh copy of its
/// stage and all built once (the first test to ask waits for the build; the others reuse it).
fn stage_mistakes() -> &'static [StageMistake] {
    static BUILT: OnceLock<Vec<StageMistake>> = OnceLock::new();
    BUILT.get_or_init(build_stage_mistakes)
}

fn build_stage_mistakes() -> Vec<StageMistake> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let package = Path::new(env!("CARGO_TARGET_TMPDIR")).join("stage-mistakes");
    let _ = std::fs::remove_dir_all(&package);
    let examples = package.join("examples");
    std::fs::create_dir_all(examples.join("course")).unwrap();
    for entry in std::fs::read_dir(root.join("examples/course")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(
            &path,
            examples.join("course").join(path.file_name().unwrap()),
        )
        .unwrap();
    }
    let mut patches: Vec<PathBuf> = std::fs::read_dir(root.join("tests/stage-mistakes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "patch"))
        .collect();
    patches.sort();
    let mut mistakes = Vec::new();
    let mut targets = String::new();
    for patch in &patches {
        let name = patch.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(patch).unwrap();
        let expect: Vec<String> = (text.lines())
            .filter_map(|l| l.strip_prefix("Expect: ").map(str::to_string))
            .collect();
        assert!(!expect.is_empty(), "{name}: no `Expect:` line");
        let stage = STAGES
            .iter()
            .find(|s| text.contains(&format!("+++ b/examples/{s}.rs")))
            .unwrap_or_else(|| panic!("{name}: patches no stage"));
        // A fresh copy of the stage, the patch applied to it, then moved beside the others.
        let work = package.join("patched").join(&name);
        std::fs::create_dir_all(work.join("examples")).unwrap();
        let file = format!("examples/{stage}.rs");
        std::fs::copy(root.join(&file), work.join(&file)).unwrap();
        let applied = Command::new("git")
            .args(["apply", patch.to_str().unwrap()])
            .current_dir(&work)
            // Inside target/, git would take the copy for a folder of this repository.
            .env("GIT_CEILING_DIRECTORIES", package.join("patched"))
            .output()
            .expect("run git apply");
        assert!(
            applied.status.success(),
            "{name} does not apply to {file}: {}",
            String::from_utf8_lossy(&applied.stderr)
        );
        let example = format!("stage-mistake-{name}");
        std::fs::rename(work.join(&file), examples.join(format!("{example}.rs"))).unwrap();
        targets +=
            &format!("\n[[example]]\nname = \"{example}\"\npath = \"examples/{example}.rs\"\n");
        let binary = example_binary_path(&example);
        mistakes.push((name, stage.to_string(), expect, binary));
    }
    std::fs::write(
        package.join("Cargo.toml"),
        scratch_manifest(root) + &targets,
    )
    .unwrap();
    std::fs::copy(root.join("Cargo.lock"), package.join("Cargo.lock")).unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let mut build = Command::new(cargo);
    build
        .args(["build", "--quiet", "--examples"])
        .args(common::profile_args())
        .current_dir(&package)
        .env("CARGO_TARGET_DIR", target_dir());
    // Set by cargo for this test; the scratch package is a build of its own.
    for key in [
        "CARGO_MANIFEST_DIR",
        "CARGO_PKG_NAME",
        "CARGO_PRIMARY_PACKAGE",
    ] {
        build.env_remove(key);
    }
    let status = build.status().expect("run cargo build");
    assert!(status.success(), "building the patched stages failed");
    mistakes
        .into_iter()
        .map(|(name, stage, expect, binary)| StageMistake {
            name,
            stage,
            expect,
            binary,
        })
        .collect()
}

/// `target/`, the folder above this test binary's `<profile>/deps/`.
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let deps = exe.parent().expect("target/<profile>/deps");
    deps.parent()
        .and_then(Path::parent)
        .expect("target/")
        .to_path_buf()
}

fn example_binary_path(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let profile = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>");
    profile.join("examples").join(name)
}

/// A manifest with this package's dependencies (the optional ones too) and profiles, and
/// vkphong itself by path: the patched stages build against the same crates the stages do.
fn scratch_manifest(root: &Path) -> String {
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let table = |name: &str| -> String {
        let start = manifest
            .find(&format!("\n{name}\n"))
            .unwrap_or_else(|| panic!("Cargo.toml has no {name}"));
        let body = &manifest[start + name.len() + 2..];
        let end = body.find("\n[").unwrap_or(body.len());
        body[..end].to_string()
    };
    let dependencies = table("[dependencies]").replace(", optional = true", "");
    // A crate in both tables (anyhow: the binary's, and the tests') is listed once.
    let key = |line: &str| line.split_once(" = ").map(|(name, _)| name.to_string());
    let listed: Vec<String> = dependencies.lines().filter_map(key).collect();
    let dev: String = (table("[dev-dependencies]").lines())
        .filter(|line| !line.starts_with("vkphong "))
        .filter(|line| key(line).is_none_or(|name| !listed.contains(&name)))
        .map(|line| format!("{line}\n"))
        .collect();
    let unix = table("[target.'cfg(unix)'.dependencies]");
    // Every `[profile.…]` table, header and body.
    let mut profiles = String::new();
    let mut in_profile = false;
    for line in manifest.lines() {
        if line.starts_with('[') {
            in_profile = line.starts_with("[profile.");
        }
        if in_profile {
            profiles += &format!("{line}\n");
        }
    }
    let path = root.display();
    format!(
        "[package]\nname = \"stage-mistakes\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
         publish = false\n\n[workspace]\n\n[dependencies]\n\
         vkphong = {{ path = \"{path}\", features = [\"test-hooks\"] }}\n{dependencies}\n{dev}\n\
         [target.'cfg(unix)'.dependencies]\n{unix}\n{profiles}\n"
    )
}

// ## Stages 2 to 5, in a window of their own X server ------------------------------------------

/// An Xvfb of this test's own, stopped when dropped, so that no other window covers the
/// stage's and no other test's input reaches it.
struct Xvfb {
    server: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        static NEXT: AtomicU32 = AtomicU32::new(0);
        for _ in 0..50 {
            let next = NEXT.fetch_add(1, Ordering::Relaxed) % 50;
            let n = 500 + (std::process::id() % 100) * 50 + next;
            let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
            if socket.exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists() {
                continue;
            }
            let mut server = Command::new("Xvfb")
                .arg(format!(":{n}"))
                .args([
                    "-screen",
                    "0",
                    "1024x768x24",
                    "-nolisten",
                    "tcp",
                    "-noreset",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("Xvfb is installed (.ci/install-deps)");
            let display = format!(":{n}");
            let deadline = Instant::now() + Duration::from_secs(20);
            while Instant::now() < deadline {
                if server.try_wait().unwrap().is_some() {
                    break; // another server took the number meanwhile
                }
                if socket.exists() && x11rb::connect(Some(&display)).is_ok() {
                    return Xvfb { server, display };
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = server.kill();
            let _ = server.wait();
        }
        panic!("no Xvfb started");
    }

    /// A stage running on this server, its output captured.
    fn spawn(&self, binary: &Path, args: &[&str]) -> Child {
        Command::new(binary)
            .args(args)
            .env("DISPLAY", &self.display)
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start the stage")
    }
}

/// The test's own client of an Xvfb. It redirects the top-level windows into off-screen
/// pixmaps (the Composite extension, automatic mode: the server still shows them as before),
/// so that it can name a window's pixmap, which then outlives the window: what the stage
/// presented last can be read after it has closed its window and ended.
struct Watcher {
    connection: RustConnection,
    root: Window,
    composite: u8,
}

impl Watcher {
    fn new(xvfb: &Xvfb) -> Watcher {
        let (connection, screen) = x11rb::connect(Some(&xvfb.display)).expect("connect");
        let root = connection.setup().roots[screen].root;
        let composite = (connection.extension_information("Composite").unwrap())
            .expect("the X server has the Composite extension")
            .major_opcode;
        let watcher = Watcher {
            connection,
            root,
            composite,
        };
        // QueryVersion (0): this client speaks Composite 0.4. The reply is not read further.
        let bytes = watcher.composite_request(0, &[0, 4]);
        let cookie = (watcher.connection)
            .send_request_with_reply::<GetInputFocusReply>(&[IoSlice::new(&bytes)], vec![])
            .unwrap();
        cookie.raw_reply().expect("CompositeQueryVersion");
        // RedirectSubwindows (2) of the root, update 0: automatic.
        watcher.composite(2, &[watcher.root, 0]);
        watcher
    }

    /// A Composite request's bytes: major opcode, minor, length in words, then `body`.
    fn composite_request(&self, minor: u8, body: &[u32]) -> Vec<u8> {
        let length = 1 + body.len() as u32;
        let header = u32::from(self.composite) | (u32::from(minor) << 8) | (length << 16);
        let words = std::iter::once(header).chain(body.iter().copied());
        words.flat_map(u32::to_le_bytes).collect()
    }

    /// Sends a Composite request without a reply and waits for its outcome.
    fn composite(&self, minor: u8, body: &[u32]) {
        let bytes = self.composite_request(minor, body);
        let cookie = (self.connection)
            .send_request_without_reply(&[IoSlice::new(&bytes)], vec![])
            .unwrap();
        cookie.check().expect("a Composite request");
    }

    /// The first top-level window once it is mapped.
    fn mapped_window(&self, stage: &mut Child) -> Window {
        let deadline = Instant::now() + Duration::from_secs(60);
        while Instant::now() < deadline {
            assert!(
                stage.try_wait().unwrap().is_none(),
                "the stage ended too soon"
            );
            let tree = self
                .connection
                .query_tree(self.root)
                .unwrap()
                .reply()
                .unwrap();
            for window in tree.children {
                let attributes = self
                    .connection
                    .get_window_attributes(window)
                    .unwrap()
                    .reply();
                if attributes.is_ok_and(|a| a.map_state == MapState::VIEWABLE) {
                    return window;
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("no window was mapped");
    }

    /// Waits until `window` shows `color` at its corner: the stage has presented a frame (its
    /// clear colour is the background there).
    fn wait_for_a_frame(&self, window: Window, color: [u8; 3], stage: &mut Child) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while Instant::now() < deadline {
            assert!(
                stage.try_wait().unwrap().is_none(),
                "the stage ended too soon"
            );
            let corner = (self.connection)
                .get_image(ImageFormat::Z_PIXMAP, window, 0, 0, 1, 1, !0)
                .unwrap()
                .reply();
            if corner.is_ok_and(|c| [c.data[2], c.data[1], c.data[0]] == color) {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("the window showed no frame");
    }

    /// Names the pixmap `window` draws into now (NameWindowPixmap, 6): it keeps what the
    /// window shows until the window is resized, and outlives the window.
    fn name_pixmap(&self, window: Window) -> Pixmap {
        let pixmap = self.connection.generate_id().unwrap();
        self.composite(6, &[window, pixmap]);
        pixmap
    }

    /// Gives `window` a new size, as a window manager would.
    fn resize(&self, window: Window, (width, height): (u32, u32)) {
        let size = ConfigureWindowAux::new().width(width).height(height);
        self.connection.configure_window(window, &size).unwrap();
        self.connection.flush().unwrap();
    }

    /// The pixels of `drawable`'s top-left `width`×`height`.
    fn image(&self, drawable: u32, (width, height): (u32, u32)) -> RgbaImage {
        let (w, h) = (width as u16, height as u16);
        let reply = (self.connection)
            .get_image(ImageFormat::Z_PIXMAP, drawable, 0, 0, w, h, !0)
            .expect("GetImage")
            .reply()
            .expect("the window's pixels");
        // Depth 24 in 32-bit pixels, least significant byte first: B, G, R, unused.
        assert_eq!(
            reply.data.len(),
            (width * height * 4) as usize,
            "a 24-bit window"
        );
        let mut pixels = reply.data;
        for pixel in pixels.chunks_exact_mut(4) {
            pixel.swap(0, 2);
            pixel[3] = 255;
        }
        RgbaImage::from_raw(width, height, pixels).unwrap()
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

/// Waits for a stage to end, for at most two minutes.
fn wait(mut stage: Child, name: &str) -> Output {
    let deadline = Instant::now() + Duration::from_secs(120);
    while stage.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = stage.kill();
            panic!("{name} did not end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    stage.wait_with_output().expect("the stage's output")
}

/// Checks that a stage ended cleanly after `frames` frames, with both kinds of validation on
/// and no message; returns its stdout.
fn assert_clean_run(stage: &str, output: &Output, frames: u64) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stage}: {stdout}\n{stderr}");
    let both = "validation layer: on (standard + synchronization)";
    assert!(stdout.contains(both), "{stage}: {stdout}");
    let summary = format!("frames: {frames}, validation errors: 0");
    assert!(stdout.contains(&summary), "{stage}: {stdout}");
    assert!(!stderr.contains("validation"), "{stage}: {stderr}");
    stdout
}

/// Runs `stage` for `frames` frames on its own X server; returns the last frame it presented,
/// read from its window's pixmap after it ended, and its stdout.
fn last_frame(stage: &str, frames: u64, extra: &[&str]) -> (RgbaImage, String) {
    let xvfb = Xvfb::start();
    let watcher = Watcher::new(&xvfb);
    let frames_arg = frames.to_string();
    let mut args = vec!["--frames", &frames_arg];
    args.extend_from_slice(extra);
    let mut child = xvfb.spawn(&example_binary(stage), &args);
    let pixmap = watcher.name_pixmap(watcher.mapped_window(&mut child));
    let output = wait(child, stage);
    let stdout = assert_clean_run(stage, &output, frames);
    let image = watcher.image(pixmap, WINDOW);
    // Kept for a reader who wants to see what was compared.
    let name = format!("{stage}{}", extra.join(""));
    image.save(scratch(&name).join("last-frame.png")).unwrap();
    (image, stdout)
}

/// Each window stage's last frame, read from the X server, against the oracle's picture of
/// the scene that stage draws at that frame: a wrong swapchain format, viewport, uniforms of
/// the wrong slot or a missing depth test would show.
#[test]
#[ignore = "needs Xvfb: `make test` runs it (cargo test -- --include-ignored)"]
fn every_window_stage_shows_what_the_oracle_draws() {
    for stage in &STAGES[1..] {
        let (image, _) = last_frame(stage, 30, &[]);
        assert_matches_oracle(stage, &image, &stage_scene(stage, 29));
        if *stage == "05-depth-and-phong" {
            assert_has_highlight(stage, &image);
        }
    }
}

/// Proof that stage 5's picture is lit, not just non-empty: a specular highlight. With the
/// default material ambient + diffuse give at most green 0.4 and blue 0.3 (102 and 77 of
/// 255); only the specular term lifts both above 150.
fn assert_has_highlight(name: &str, image: &RgbaImage) {
    let highlight = (image.pixels())
        .filter(|p| p.0[1] > 150 && p.0[2] > 150)
        .count();
    assert!(
        highlight >= 4,
        "{name}: no specular highlight ({highlight} pixels)"
    );
}

/// Stage 5 with `--no-cull`: the sphere's far side is drawn too, and only the depth test
/// hides it. (With back faces culled the convex sphere never overlaps itself, so the test
/// above would pass without a depth test.)
#[test]
#[ignore = "needs Xvfb: `make test` runs it (cargo test -- --include-ignored)"]
fn stage_5_hides_the_far_side_by_depth() {
    let stage = "05-depth-and-phong";
    let (image, _) = last_frame(stage, 30, &["--no-cull"]);
    let mut scene = stage_scene(stage, 29);
    scene.cull = CullMode::None;
    assert_matches_oracle("05-depth-and-phong-no-cull", &image, &scene);
}

/// Stages 4 and 5 rebuild the swapchain when the window changes size: a stale swapchain,
/// depth buffer, viewport or aspect ratio would not match the oracle at the new size (3:2,
/// where the window opened at 4:3). The X server resizes the window once the stage has
/// presented its first frame.
#[test]
#[ignore = "needs Xvfb: `make test` runs it (cargo test -- --include-ignored)"]
fn stages_4_and_5_rebuild_the_swapchain_on_resize() {
    let size = (480, 320);
    let frames = 300;
    for stage in ["04-resize", "05-depth-and-phong"] {
        let xvfb = Xvfb::start();
        let watcher = Watcher::new(&xvfb);
        let frames_arg = frames.to_string();
        let mut child = xvfb.spawn(&example_binary(stage), &["--frames", &frames_arg]);
        let window = watcher.mapped_window(&mut child);
        let background = oracle::to_unorm8(stage_scene(stage, 0).background);
        watcher.wait_for_a_frame(window, background, &mut child);
        watcher.resize(window, size);
        // After the resize (the server handles this client's requests in order): the pixmap
        // of the new size.
        let pixmap = watcher.name_pixmap(window);
        let output = wait(child, stage);
        let stdout = assert_clean_run(stage, &output, frames);
        assert!(
            stdout.contains("swapchain recreated: 480×320"),
            "{stage}: the resize came after the last frame: {stdout}"
        );
        let image = watcher.image(pixmap, size);
        let name = format!("{stage}-resized");
        image.save(scratch(&name).join("last-frame.png")).unwrap();
        assert_matches_oracle(&name, &image, &stage_scene(stage, frames - 1));
    }
}

/// One mistake per window stage, each in what that stage adds, and the message the layer
/// must give for it (`tests/stage-mistakes/`). Each run must exit non-zero and say the layer
/// reported an error; stage 5's second mistake only synchronization validation sees.
#[test]
#[ignore = "needs Xvfb: `make test` runs it (cargo test -- --include-ignored)"]
fn every_window_stage_reports_its_provoked_mistake() {
    let mistakes = stage_mistakes();
    let stages: Vec<&str> = mistakes.iter().map(|m| m.stage.as_str()).collect();
    for stage in &STAGES[1..] {
        assert!(stages.contains(stage), "{stage} has no provoked mistake");
    }
    for mistake in mistakes.iter().filter(|m| m.stage != "01-triangle") {
        let xvfb = Xvfb::start();
        let output = wait(
            xvfb.spawn(&mistake.binary, &["--frames", "3"]),
            &mistake.name,
        );
        let stdout = String::from_utf8_lossy(&output.stdout);
        let stderr = String::from_utf8_lossy(&output.stderr);
        let name = &mistake.name;
        assert!(!output.status.success(), "{name} succeeded:\n{stdout}");
        for expected in &mistake.expect {
            assert!(stderr.contains(expected.as_str()), "{name}:\n{stderr}");
        }
        let reported = "the validation layer reported";
        assert!(stderr.contains(reported), "{name}:\n{stderr}");
    }
}

/// A real Escape key press (xdotool) ends stage 5, with every object destroyed and no
/// validation message.
#[test]
#[ignore = "needs Xvfb and xdotool: `make test` runs it (cargo test -- --include-ignored)"]
fn stage_5_quits_on_escape() {
    let xvfb = Xvfb::start();
    // No --frames: only Escape (or closing the window) ends it.
    let watcher = Watcher::new(&xvfb);
    let mut child = xvfb.spawn(&example_binary("05-depth-and-phong"), &[]);
    let window = watcher.mapped_window(&mut child);
    let background = oracle::to_unorm8(stage_scene("05-depth-and-phong", 0).background);
    watcher.wait_for_a_frame(window, background, &mut child);
    let window = window.to_string();
    let xdotool = |args: &[&str]| {
        Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &xvfb.display)
            .output()
            .expect("xdotool is installed (.ci/install-deps)");
    };
    // The window may exist before winit listens for keys: press Escape once a second until
    // the program ends, for at most 20 s.
    let deadline = Instant::now() + Duration::from_secs(20);
    'pressing: loop {
        xdotool(&["windowfocus", "--sync", &window]);
        xdotool(&["key", "--window", &window, "Escape"]);
        for _ in 0..20 {
            if child.try_wait().expect("poll the stage").is_some() {
                break 'pressing;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("Escape did not end stage 5");
        }
    }
    let output = child.wait_with_output().expect("the stage's output");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains(", validation errors: 0"), "{stdout}");
    assert!(
        !stdout.contains("frames: 0,"),
        "no frame was drawn: {stdout}"
    );
}
