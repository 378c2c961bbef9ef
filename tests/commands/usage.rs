//! What a newcomer meets first: `--out` writes the format its extension names, error messages
//! name each cause once, counts read as English, the binary works from any folder, and
//! nothing in the repository points outside it.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

use image::RgbaImage;

/// Runs `binary` with validation on, in `dir`, on the test device with the test cache.
fn run_in(binary: &Path, dir: &Path, args: &[&str]) -> Output {
    common::vkphong_command_at(binary)
        .args(args)
        .current_dir(dir)
        .env("VKPHONG_VALIDATION", "1")
        .output()
        .expect("run vkphong")
}

fn vkphong(dir: &Path, args: &[&str]) -> Output {
    run_in(Path::new(env!("CARGO_BIN_EXE_vkphong")), dir, args)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkphong-usage-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn assert_success(output: &Output) {
    assert!(output.status.success(), "failed: {}", stderr(output));
}

/// A failure that is an error message and the usage status (2: a file the command line names
/// cannot be written), not a panic.
fn assert_clean_failure(output: &Output) -> String {
    let message = stderr(output);
    assert_eq!(output.status.code(), Some(2), "{message}");
    assert!(!message.contains("panicked"), "{message}");
    message
}

const SMALL: [&str; 7] = [
    "render", "--scene", "sphere", "--width", "96", "--height", "72",
];

/// Catches: `--out x.jpg` writing PNG bytes into a file named `.jpg` (or any format mixed
/// up), and a lossless format that changes pixels.
#[test]
fn the_extension_picks_the_format() {
    let dir = scratch("formats");
    let mut decoded: Vec<(&str, RgbaImage)> = Vec::new();
    for (name, format) in [
        ("out.png", image::ImageFormat::Png),
        ("out.jpg", image::ImageFormat::Jpeg),
        ("out.JPEG", image::ImageFormat::Jpeg),
        ("out.bmp", image::ImageFormat::Bmp),
        ("out.tga", image::ImageFormat::Tga),
        ("out.ppm", image::ImageFormat::Pnm),
    ] {
        let output = vkphong(&dir, &[&SMALL[..], &["--out", name]].concat());
        assert_success(&output);
        let bytes = std::fs::read(dir.join(name)).unwrap();
        // TGA has no magic number to guess by: decode each file as the format it must be.
        if format != image::ImageFormat::Tga {
            assert_eq!(image::guess_format(&bytes).unwrap(), format, "{name}");
        }
        let image = image::load_from_memory_with_format(&bytes, format).unwrap();
        decoded.push((name, image.to_rgba8()));
    }
    let png = &decoded[0].1;
    let lit = png.pixels().filter(|p| p.0[0] > 100).count();
    assert!(lit > 500, "the sphere is missing: {lit} lit pixels");
    for (name, image) in &decoded[1..] {
        let max = png
            .pixels()
            .zip(image.pixels())
            .flat_map(|(a, b)| (0..3).map(move |c| a.0[c].abs_diff(b.0[c])))
            .max()
            .unwrap();
        // JPEG at quality 95 is lossy but close; every other format is exact.
        let bound = if name.to_lowercase().contains("jp") {
            40
        } else {
            0
        };
        assert!(max <= bound, "{name}: differs from the PNG by {max}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: an unknown extension discovered only after rendering, or the old file lost.
#[test]
fn an_unknown_extension_fails_before_rendering_and_keeps_the_old_file() {
    let dir = scratch("unknown");
    std::fs::write(dir.join("out.gif"), b"old").unwrap();
    let output = vkphong(&dir, &[&SMALL[..], &["--out", "out.gif"]].concat());
    let message = assert_clean_failure(&output);
    assert!(message.contains("cannot write .gif"), "{message}");
    assert!(
        message.contains(".png, .jpg/.jpeg, .bmp, .tga or .ppm"),
        "{message}"
    );
    assert!(
        !message.contains("vkphong: device"),
        "rendered first: {message}"
    );
    assert_eq!(std::fs::read(dir.join("out.gif")).unwrap(), b"old");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "a temporary file was left"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: an error chain printed with each cause twice ("No such file or directory (os
/// error 2): No such file or directory (os error 2)").
#[test]
fn error_messages_name_each_cause_once() {
    let dir = scratch("messages");
    for (out, cause) in [
        (
            "/nonexistent-vkphong-dir/x.png",
            "No such file or directory",
        ),
        (dir.to_str().unwrap(), "is a directory"),
    ] {
        let message = assert_clean_failure(&vkphong(&dir, &["render", "--out", out]));
        assert_eq!(message.matches(cause).count(), 1, "{message}");
        assert!(message.contains(out), "names the path: {message}");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: the command line's starting camera drifting from the one the library names for
/// it (`--eye`'s default is a string in `tools::cli`, the constant is in `scene::camera`).
#[test]
fn the_command_lines_default_eye_is_the_named_one() {
    use clap::Parser;
    #[derive(Parser)]
    struct Scene {
        #[command(flatten)]
        args: vkphong::tools::cli::SceneArgs,
    }
    let parsed = Scene::parse_from(["vkphong"]);
    assert_eq!(parsed.args.eye, vkphong::scene::camera::COMMAND_LINE_EYE);
    assert_eq!(
        vkphong::scene::Camera::default().eye,
        vkphong::scene::camera::DEFAULT_EYE
    );
}

/// Catches: "1 triangles".
#[test]
fn counts_read_as_english() {
    let dir = scratch("grammar");
    for (scene, expected) in [("triangle", "1 triangle)"), ("cube", "12 triangles)")] {
        let args = [
            "render", "--scene", scene, "--width", "32", "--height", "24",
        ];
        let output = vkphong(&dir, &args);
        assert_success(&output);
        assert!(stderr(&output).contains(expected), "{}", stderr(&output));
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: a binary that needs its source tree at run time (shaders read from the build
/// machine's checkout, figures or models found through `CARGO_MANIFEST_DIR`). The binary is
/// copied into an empty folder, as `cargo install` would put it, and run from another one.
#[test]
fn the_binary_works_from_an_empty_folder() {
    let dir = scratch("installed");
    let bin = dir.join("bin");
    let work = dir.join("work");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(&work).unwrap();
    let installed = bin.join("vkphong");
    std::fs::copy(env!("CARGO_BIN_EXE_vkphong"), &installed).unwrap();

    let args = [&SMALL[..], &["--out", "here.png"]].concat();
    assert_success(&run_in(&installed, &work, &args));
    let checkout = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference_dir = scratch("installed-reference");
    let reference = [&SMALL[..], &["--out"]].concat();
    let out = reference_dir.join("there.png");
    assert_success(&run_in(
        &installed,
        checkout,
        &[&reference[..], &[out.to_str().unwrap()]].concat(),
    ));
    let here = image::open(work.join("here.png")).unwrap().to_rgba8();
    let there = image::open(&out).unwrap().to_rgba8();
    assert!(here == there, "the render depends on the folder it runs in");

    let figure = run_in(
        &installed,
        &work,
        &["figure", "terms", "--out", "terms.png"],
    );
    assert_success(&figure);
    assert!(work.join("terms.png").is_file());
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(reference_dir).unwrap();
}

/// Catches: a test, script or README line that reads a folder beside the checkout (the
/// team's shared folder) or a path on the machine it was written on. Users clone only the
/// repository. Walks the source tree (not `target/` or `.git/`), text files only.
#[test]
fn no_project_file_points_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut offenders = Vec::new();
    let mut files = 0;
    for path in common::files_under([root.to_path_buf()]) {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue; // not UTF-8 text: a picture, a model's binary
        };
        files += 1;
        // Spelled in two halves so that this file does not match itself.
        let needles = [concat!("../", "shared"), concat!("/work", "/")];
        for needle in needles {
            if text.contains(needle) && !path.ends_with("Cargo.lock") {
                offenders.push(format!("{} mentions {needle}", path.display()));
            }
        }
    }
    assert!(
        files > 50,
        "walked only {files} files from {}",
        root.display()
    );
    assert!(offenders.is_empty(), "{offenders:#?}");
}

/// Catches: a loader that offers `VK_KHR_portability_enumeration` (as the Vulkan loader does
/// since 1.3.216, and as MoltenVK needs) without the instance asking for it. The test asks
/// the loader itself, through ash, whether it offers the extension.
#[test]
fn portability_enumeration_is_asked_for_where_the_loader_offers_it() {
    // SAFETY: loads the system's Vulkan loader, as the renderer does; only a global command
    // (which needs no instance) is called.
    let entry = unsafe { ash::Entry::load() }.expect("a Vulkan loader");
    // SAFETY: a global command of a loaded loader; needs no instance.
    let extensions = unsafe { entry.enumerate_instance_extension_properties(None) }.unwrap();
    let offered = extensions
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(ash::khr::portability_enumeration::NAME));
    let dir = scratch("info");
    let output = vkphong(&dir, &["info"]);
    assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let expected = if offered {
        "portability enumeration: on"
    } else {
        "portability enumeration: off"
    };
    assert!(
        stdout.contains(expected),
        "vulkaninfo says offered={offered}; vkphong info says:\n{stdout}"
    );
    assert!(
        stdout.contains("shaders at build time: the system's glslc"),
        "{stdout}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: a caption (or `--print-commands` line) that does not reproduce its picture —
/// an option the figure sets by itself left out, a rounded number, a wrong default. Runs
/// every printed `vkphong render` command and compares its image with that panel of
/// `vkphong figure`, byte for byte.
#[test]
fn every_figure_panel_is_reproduced_by_its_printed_command() {
    let dir = scratch("figure-commands");
    let (width, height) = (96u32, 80u32);
    let size = [
        "--width".to_string(),
        width.to_string(),
        "--height".to_string(),
        height.to_string(),
    ];
    for figure in ["terms", "shading", "normal-matrix", "views"] {
        let out = dir.join(format!("{figure}.png"));
        let mut args = vec!["figure", figure, "--out", out.to_str().unwrap()];
        args.extend(size.iter().map(String::as_str));
        assert_success(&vkphong(&dir, &args));
        let row = image::open(&out).unwrap().to_rgba8();

        let mut print = vec!["figure", figure, "--print-commands"];
        print.extend(size.iter().map(String::as_str));
        let printed = vkphong(&dir, &print);
        assert_success(&printed);
        let commands = String::from_utf8(printed.stdout).unwrap();
        let commands: Vec<&str> = commands.lines().collect();
        assert_eq!(
            row.width(),
            width * commands.len() as u32,
            "{figure}: one command per panel"
        );
        for (index, command) in commands.iter().enumerate() {
            let words: Vec<&str> = command.split_whitespace().collect();
            assert_eq!(words[..2], ["vkphong", "render"], "{command}");
            assert_success(&vkphong(&dir, &words[1..]));
            let out = words[words.iter().position(|w| *w == "--out").unwrap() + 1];
            let panel = image::open(dir.join(out)).unwrap().to_rgba8();
            let x = width * index as u32;
            let expected = image::imageops::crop_imm(&row, x, 0, width, height).to_image();
            assert!(
                panel == expected,
                "{figure} panel {}: `{command}` draws something else",
                index + 1
            );
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: a caption in the docs that quotes a `vkphong render` command for a panel which
/// is not the command that panel is made with (a hand-written caption gone stale). Every
/// such quoted command must be one that `vkphong figure NAME --print-commands` prints
/// (less its `--out`), and those are checked against the pictures above.
#[test]
fn captions_quote_the_printed_commands() {
    let dir = scratch("captions");
    let mut printed = Vec::new();
    for figure in ["terms", "shading", "normal-matrix", "views"] {
        let output = vkphong(&dir, &["figure", figure, "--print-commands"]);
        assert_success(&output);
        for line in String::from_utf8(output.stdout).unwrap().lines() {
            let (command, _out) = line.rsplit_once(" --out ").unwrap();
            printed.push(command.to_string());
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut quoted = 0;
    for doc in ["README.md", "docs/tour.md"] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        // Captions are italic paragraphs; join their lines, then take each `code` span.
        for caption in text.split("\n\n").filter(|p| p.starts_with('*')) {
            let caption = caption.split_whitespace().collect::<Vec<_>>().join(" ");
            for span in caption.split('`').skip(1).step_by(2) {
                if span.starts_with("vkphong render --scene") {
                    quoted += 1;
                    assert!(
                        printed.iter().any(|p| p == span),
                        "{doc}: `{span}` is no panel's command"
                    );
                }
            }
        }
    }
    assert!(quoted >= 2, "found only {quoted} quoted panel commands");
    std::fs::remove_dir_all(dir).unwrap();
}

/// Catches: `vkphong … | head -1` panicking ("failed printing to stdout: Broken pipe", exit
/// 101) when the reader has closed the pipe. The program must end quietly instead, as Unix
/// tools do: killed by SIGPIPE. The pipe's read end is closed before the program starts, so
/// its first line already meets the closed pipe.
#[test]
fn a_closed_pipe_ends_the_program_quietly() {
    use std::os::fd::FromRawFd;
    use std::os::unix::process::ExitStatusExt;
    let mut fds = [0; 2];
    // SAFETY: `fds` has room for the two descriptors pipe(2) writes.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // SAFETY: fds[0] is the read end just created and owned by nothing else; fds[1] is the
    // write end, handed to an OwnedFd that closes it.
    let writer = unsafe {
        libc::close(fds[0]);
        std::os::fd::OwnedFd::from_raw_fd(fds[1])
    };
    let output = common::vkphong_command()
        .args(["figure", "views", "--print-commands"])
        .stdout(std::process::Stdio::from(writer))
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        output.status.signal(),
        Some(libc::SIGPIPE),
        "{:?}: {stderr}",
        output.status
    );
}
