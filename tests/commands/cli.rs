//! The `vkphong` binary as a user runs it: good runs write correct PNGs, bad input gets a
//! one-line error and a non-zero exit (never a panic), and nothing the user had is lost.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn vkphong(args: &[&str]) -> Output {
    common::vkphong_command()
        .args(args)
        .env("VKPHONG_VALIDATION", "1")
        .output()
        .expect("run vkphong")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkphong-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The exit statuses of `vkphong --help`'s table (docs/cli.md's "Exit status").
const USAGE: i32 = 2;
const NO_VULKAN: i32 = 4;

/// Fails unless the run failed cleanly: exit status `code`, a message containing `needle`,
/// and no panic or backtrace.
fn assert_clean_failure(output: &Output, code: i32, needle: &str) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success(),
        "expected failure, got success; stderr: {stderr}"
    );
    assert_eq!(output.status.code(), Some(code), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "panicked: {stderr}");
    assert!(
        stderr.to_lowercase().contains(&needle.to_lowercase()),
        "stderr lacks {needle:?}: {stderr}"
    );
}

fn render_to(dir: &Path, extra: &[&str]) -> (Output, PathBuf) {
    let out = dir.join("out.png");
    let mut args = vec!["render", "--out", out.to_str().unwrap()];
    for (flag, value) in [("--width", "64"), ("--height", "48")] {
        if !extra.contains(&flag) {
            args.extend([flag, value]);
        }
    }
    args.extend_from_slice(extra);
    (vkphong(&args), out)
}

#[test]
fn default_render_writes_a_lit_png() {
    let dir = scratch("default");
    let out = dir.join("vkphong.png");
    let output = common::vkphong_command()
        .args(["render", "--width", "200", "--height", "150"])
        .current_dir(&dir)
        .env("VKPHONG_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("device"),
        "the chosen device is printed: {stderr}"
    );
    let image = image::open(&out).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (200, 150));
    // The default scene, as the options describe it, against the oracle.
    common::assert_image_matches_oracle("cli-default", &image, &common::scene_from_args(&[]));
    std::fs::remove_dir_all(dir).unwrap();
}

/// `--light -2,3,2` is a vector with a negative x, not an option `-2`: the light lands on
/// the left, where the oracle puts it (and the same image does not match a light at
/// x = +2, so the comparison can tell where it landed).
#[test]
fn negative_vectors_parse_as_typed() {
    let dir = scratch("negative");
    let (output, out) = render_to(
        &dir,
        &[
            "--light", "-2,3,2", "--eye", "-1,0.5,3", "--scene", "triangle",
        ],
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let image = image::open(&out).unwrap().to_rgba8();
    // Only the scene comes from the parser; the two vectors are set here by hand.
    let mut scene = common::scene_from_args(&["--scene", "triangle"]);
    scene.light.position = glam::Vec3::new(-2.0, 3.0, 2.0);
    scene.camera.eye = glam::Vec3::new(-1.0, 0.5, 3.0);
    common::assert_image_matches_oracle("cli-negative-vectors", &image, &scene);
    let mut mirrored = scene.clone();
    mirrored.light.position.x = 2.0;
    let reference = vkphong::check::oracle::render_reference(&mirrored, 64, 48);
    let tolerance = vkphong::check::compare::Tolerance::STRICT;
    let comparison = vkphong::check::compare::compare(&image, &reference, tolerance);
    assert!(
        !comparison.passed(tolerance),
        "a light at +2 matches too: {comparison}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_options_fail_cleanly() {
    let dir = scratch("bad-options");
    for (args, needle) in [
        (&["--scene", "teapot"][..], "invalid value"),
        (&["--light", "1,2"], "three"),
        (&["--light", "1,nan,2"], "finite"),
        (&["--shininess", "inf"], "finite"),
        (&["--shininess", "-1"], "shininess"),
        (&["--scale", "1,0,1"], "singular"),
        (&["--width", "0"], "at least 1"),
        (&["--width", "20000"], "maxImageDimension2D"),
        (&["--width", "-5"], "unexpected argument '-5'"),
        (&["--terms", "shiny"], "unknown term"),
        (&["--fov", "180"], "fov"),
        (&["--near", "0"], "near"),
        (&["--segments", "2"], "segments"),
    ] {
        let (output, out) = render_to(&dir, args);
        assert_clean_failure(&output, USAGE, needle);
        assert!(!out.exists(), "{args:?} wrote an image");
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// A word that names no value of one of the renderer's enums gets clap's own message (the
/// flag, the possible values, a near miss), although the enums are the library's, not clap's.
#[test]
fn a_bad_value_names_the_flag_and_the_possible_values() {
    let output = vkphong(&["render", "--shading", "phon"]);
    assert_eq!(output.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&output.stderr),
        "error: invalid value 'phon' for '--shading <SHADING>'\n  \
         [possible values: phong, gouraud, blinn-phong, flat]\n\n  \
         tip: a similar value exists: 'phong'\n\nFor more information, try '--help'.\n"
    );
    for (args, expected) in [
        (
            &["window", "--present-mode", "vsync"][..],
            "'vsync' for '--present-mode <PRESENT_MODE>'\n  \
             [possible values: fifo, mailbox, immediate]",
        ),
        (
            &["bench", "--pipeline", "phong,toon"],
            "'toon' for '--pipeline <PIPELINE>'\n  [possible values: phong, flat]",
        ),
        (
            &["render", "--png-compression", "max"],
            "'max' for '--png-compression <PNG_COMPRESSION>'\n  \
             [possible values: fast, default, best]",
        ),
        (
            &["render", "--cull", "front"],
            "'front' for '--cull <CULL>'\n  [possible values: none, back]",
        ),
    ] {
        let output = vkphong(args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.starts_with(&format!("error: invalid value {expected}\n")),
            "{args:?}: {stderr}"
        );
    }
}

/// `--help` lists each value of an enum option with its line of help, aligned.
#[test]
fn help_lists_each_value_with_its_help() {
    let output = vkphong(&["render", "--help"]);
    assert!(output.status.success());
    let help = String::from_utf8_lossy(&output.stdout);
    for line in [
        "          - phong:       Per fragment, with the interpolated and renormalised vertex \
         normal: the course program\n",
        "          - blinn-phong: Like Phong, with the half-vector specular Ip·ks·(N·H)^n, \
         H = normalize(L + V)\n",
        "          - n-dot-l: max(N·L, 0) as grey: the diffuse cosine\n",
        "          - inverse-transpose: (M⁻¹)ᵀ of the model matrix's upper 3×3: correct under any \
         invertible transform\n",
        "          - cube:      A flat-faced cube\n",
    ] {
        assert!(help.contains(line), "--help lacks {line:?}:\n{help}");
    }
    let short = String::from_utf8_lossy(&vkphong(&["render", "-h"]).stdout).into_owned();
    assert!(
        short.contains("[possible values: phong, gouraud, blinn-phong, flat]"),
        "{short}"
    );
}

#[test]
fn bad_meshes_fail_cleanly_naming_the_file() {
    let dir = scratch("bad-mesh");
    let missing = dir.join("missing.obj");
    let garbage = dir.join("garbage.obj");
    std::fs::write(&garbage, "v 1 2 3\nv 1 x 3\nv 0 0 0\nf 1 2 3\n").unwrap();
    let no_triangles = dir.join("points.obj");
    std::fs::write(&no_triangles, "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    for (path, needle) in [
        (&missing, "missing.obj"),
        (&garbage, "garbage.obj:2"),
        (&no_triangles, "no triangles"),
    ] {
        let (output, out) = render_to(&dir, &["--mesh", path.to_str().unwrap()]);
        assert_clean_failure(&output, USAGE, needle);
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_unwritable_output_fails_before_rendering() {
    let output = vkphong(&["render", "--out", "/nonexistent-dir/out.png"]);
    assert_clean_failure(&output, USAGE, "/nonexistent-dir/out.png");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("device"),
        "rendered before failing: {stderr}"
    );
}

#[test]
fn a_failed_render_leaves_the_existing_file_untouched() {
    let dir = scratch("untouched");
    let out = dir.join("out.png");
    std::fs::write(&out, b"precious").unwrap();
    // Fails after the output was opened: the size check needs the device.
    let output = vkphong(&["render", "--width", "99999", "--out", out.to_str().unwrap()]);
    assert_clean_failure(&output, USAGE, "maxImageDimension2D");
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "a temporary file was left"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn missing_driver_and_missing_layer_are_explained() {
    let no_driver = common::vkphong_command()
        .args(["info"])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert_clean_failure(&no_driver, NO_VULKAN, "mesa-vulkan-drivers");

    let dir = scratch("no-layer");
    let no_layer = common::vkphong_command()
        .args([
            "render",
            "--validate",
            "--out",
            dir.join("x.png").to_str().unwrap(),
        ])
        .env("VK_LAYER_PATH", &dir)
        .env_remove("VK_INSTANCE_LAYERS")
        .output()
        .unwrap();
    assert_clean_failure(&no_layer, NO_VULKAN, "vulkan-validationlayers");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn info_lists_the_device_that_would_be_used() {
    let output = vkphong(&["info"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(stdout.contains("Vulkan instance version: 1."), "{stdout}");
    assert!(stdout.contains("maxImageDimension2D"), "{stdout}");
    assert!(stdout.contains("would use: "), "{stdout}");
}

#[test]
fn an_unknown_device_name_is_an_error_listing_the_devices() {
    let output = vkphong(&["info", "--device", "no-such-gpu"]);
    assert_clean_failure(&output, USAGE, "no-such-gpu");
}

#[test]
fn figure_puts_the_four_term_panels_side_by_side() {
    let dir = scratch("figure");
    let out = dir.join("terms.png");
    let output = vkphong(&[
        "figure",
        "terms",
        "--width",
        "40",
        "--height",
        "30",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let image = image::open(&out).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (160, 30));
    // The ambient panel is flat: its centre equals a point right of the centre; the full
    // panel is not.
    let centre = |panel: u32, dx: u32| image.get_pixel(panel * 40 + 20 + dx, 15).0;
    assert_eq!(centre(0, 0), centre(0, 5));
    assert_ne!(centre(3, 0), centre(3, 5));
    std::fs::remove_dir_all(dir).unwrap();
}

/// `--shading`, `--view` and `--normal-matrix` reach the renderer: each PNG the command writes
/// matches the oracle's rendering of the scene that the same arguments describe, and not the
/// default scene's.
#[test]
fn shading_view_and_normal_matrix_flags_reach_the_renderer() {
    use clap::Parser;
    use vkphong::check::compare::{self, Tolerance};
    use vkphong::tools::cli::SceneArgs;

    #[derive(Parser)]
    struct Args {
        #[command(flatten)]
        scene: SceneArgs,
    }
    let scene_of = |args: &[&str]| {
        let argv = std::iter::once("vkphong").chain(args.iter().copied());
        Args::parse_from(argv).scene.build().unwrap()
    };
    let dir = scratch("variants");
    // Big enough that the ties between facets, judged against the facets the oracle finds
    // there, stay within the comparator's bound on their number.
    let size = ["--width", "128", "--height", "96"];
    let coarse = ["--segments", "24", "--rings", "16"];
    let default_reference = vkphong::check::oracle::render_reference(&scene_of(&coarse), 128, 96);
    for flags in [
        &["--shading", "gouraud"][..],
        &["--shading", "blinn-phong"],
        &["--shading", "flat"],
        &["--view", "normal"],
        &["--view", "n-dot-l"],
        &["--view", "r-dot-v"],
        &["--view", "depth", "--near", "2", "--far", "4.5"],
        &["--scale", "1,0.35,0.6", "--normal-matrix", "model"],
    ] {
        let args: Vec<&str> = coarse.iter().chain(flags).copied().collect();
        let with_size: Vec<&str> = args.iter().chain(&size).copied().collect();
        let (output, out) = render_to(&dir, &with_size);
        assert!(
            output.status.success(),
            "{flags:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        let image = image::open(&out).unwrap().to_rgba8();
        let reference = vkphong::check::oracle::render_reference(&scene_of(&args), 128, 96);
        let comparison = compare::compare(&image, &reference, Tolerance::STRICT);
        assert!(
            comparison.passed(Tolerance::STRICT),
            "{flags:?}: {comparison}"
        );
        let against_default = compare::compare(&image, &default_reference, Tolerance::STRICT);
        assert!(
            !against_default.passed(Tolerance::STRICT),
            "{flags:?} looks like the default scene"
        );
    }
    for (args, needle) in [
        (&["--shading", "toon"][..], "invalid value"),
        (&["--view", "albedo"], "invalid value"),
        (&["--normal-matrix", "transpose"], "invalid value"),
    ] {
        std::fs::remove_file(dir.join("out.png")).ok();
        let (output, out) = render_to(&dir, args);
        assert_clean_failure(&output, USAGE, needle);
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(dir).unwrap();
}
