//! What `vkphong` writes for other programs and people to read: the shells' completion
//! scripts, the man pages, the `--json` reports, and where `figure` puts its PNG.

use std::path::PathBuf;
use std::process::Output;

use crate::common;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkphong-reports-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], dir: &std::path::Path) -> Output {
    let output = common::vkphong_command()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run vkphong");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{args:?}: {stderr}");
    output
}

/// Catches: a completion script or man page that leaves out a command or an option (they
/// are made from the parser's own description, so a new option must show up in both).
#[test]
fn completions_and_man_pages_know_every_command() {
    let dir = scratch("manual");
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let script = String::from_utf8(run(&["completions", shell], &dir).stdout).unwrap();
        for word in ["render", "exercise", "pipeline", "animation"] {
            assert!(script.contains(word), "{shell} completions lack {word}");
        }
    }
    let page = String::from_utf8(run(&["man"], &dir).stdout).unwrap();
    assert!(
        page.starts_with(".ie") || page.contains(".TH vkphong 1"),
        "{page}"
    );
    assert!(page.contains("render"), "{page}");
    run(&["man", "--out-dir", "pages"], &dir);
    for page in ["vkphong.1", "vkphong-render.1", "vkphong-exercise-check.1"] {
        let text = std::fs::read_to_string(dir.join("pages").join(page)).unwrap();
        assert!(text.contains(".TH"), "{page}: {text}");
    }
    let render = std::fs::read_to_string(dir.join("pages/vkphong-render.1")).unwrap();
    assert!(render.contains("animation"), "{render}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// `figure` writes NAME.png into the folder it runs in, outside any checkout too.
#[test]
fn figure_writes_into_the_current_folder() {
    let dir = scratch("figure");
    run(&["figure", "terms", "--width", "8", "--height", "8"], &dir);
    let image = image::open(dir.join("terms.png")).unwrap();
    assert_eq!((image.width(), image.height()), (32, 8));
    assert!(!dir.join("docs").exists());
    std::fs::remove_dir_all(dir).unwrap();
}

/// `info --json` is one JSON document on stdout naming the device a command would use.
#[test]
fn info_json_names_the_device_it_would_use() {
    let dir = scratch("info");
    let output = run(&["info", "--json"], &dir);
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let devices = report["devices"].as_array().unwrap();
    let would_use = report["would_use"].as_str().unwrap();
    assert!(
        devices.iter().any(|device| device["name"] == would_use),
        "{report:#}"
    );
    assert!(would_use.contains(&common::test_device()), "{report:#}");
    assert!(report["instance_version"]
        .as_str()
        .unwrap()
        .starts_with("1."));
    std::fs::remove_dir_all(dir).unwrap();
}

/// `figure --json` names the figure, the file and the size it wrote, and one `vkphong render`
/// command per panel; with `--print-commands` the same shape, with no file.
#[test]
fn figure_json_reports_the_file_and_its_panels() {
    let dir = scratch("figure-json");
    let output = run(
        &[
            "figure", "shading", "--width", "40", "--height", "30", "--json", "--out", "f.png",
        ],
        &dir,
    );
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(report["figure"], "shading", "{report:#}");
    assert!(
        report["out"].as_str().unwrap().ends_with("f.png"),
        "{report:#}"
    );
    let panels = report["panels"].as_array().unwrap();
    assert_eq!(
        panels.len(),
        4,
        "Phong, Gouraud, Blinn-Phong, flat: {report:#}"
    );
    let image = image::open(dir.join("f.png")).unwrap();
    assert_eq!(report["width"], image.width());
    assert_eq!(report["height"], image.height());
    let printed = run(
        &[
            "figure",
            "shading",
            "--width",
            "40",
            "--height",
            "30",
            "--print-commands",
            "--json",
        ],
        &dir,
    );
    let printed: serde_json::Value = serde_json::from_slice(&printed.stdout).unwrap();
    assert_eq!(printed["panels"], report["panels"]);
    assert!(
        printed["out"].is_null() && printed["width"].is_null(),
        "{printed:#}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// `exercise list --json` lists both tracks in order, each exercise's files existing in the
/// checkout.
#[test]
fn exercise_list_json_lists_both_tracks() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let output = run(&["exercise", "list", "--json"], root);
    let list: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let exercises = list["exercises"].as_array().unwrap();
    let numbers: Vec<u64> = exercises
        .iter()
        .map(|e| e["number"].as_u64().unwrap())
        .collect();
    assert!(
        numbers.windows(2).all(|w| w[0] < w[1]),
        "in order: {numbers:?}"
    );
    for track in ["shader", "vulkan"] {
        assert!(exercises.iter().any(|e| e["track"] == track), "{list:#}");
    }
    for exercise in exercises {
        for file in exercise["files"].as_array().unwrap() {
            let path = root.join(file.as_str().unwrap());
            assert!(path.is_file(), "{path:?}");
        }
    }
}

/// `exercise check N --json` on the Vulkan track: the shader track's shape, with the program
/// and how its run ended; the starting program is not solved (exit 1).
#[test]
fn a_vulkan_check_reports_json_too() {
    let exercise = &vkphong::tools::exercise::vulkan::VULKAN_EXERCISES[0];
    let out = scratch("vulkan-json");
    let output = common::vkphong_command()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "exercise",
            "check",
            &exercise.number.to_string(),
            "--json",
            "--out-dir",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&output.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&output.stdout)));
    assert_eq!(report["track"], "vulkan", "{report:#}");
    assert_eq!(report["exercise"], exercise.number);
    assert_eq!(report["passed"], false);
    assert_eq!(report["run"]["timed_out"], false, "{report:#}");
    let findings = report["scenes"][0]["findings"].as_array().unwrap();
    assert!(!findings.is_empty(), "{report:#}");
    std::fs::remove_dir_all(out).unwrap();
}

/// `exercise watch N --json`: one JSON line per check, of `check --json`'s shape, and nothing
/// else on stdout; the solution passes and `--exit-on-pass` ends the watch with 0.
#[test]
fn exercise_watch_json_prints_one_line_per_check() {
    use vkphong::tools::exercise::EXERCISES;
    let exercise = &EXERCISES[0];
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = scratch("watch-json");
    let shader = dir.join(exercise.file);
    std::fs::copy(exercise.solution(root), &shader).unwrap();
    let number = exercise.number.to_string();
    let output = common::vkphong_command()
        .args([
            "exercise",
            "watch",
            &number,
            "--json",
            "--exit-on-pass",
            "--shader",
        ])
        .arg(&shader)
        .arg("--out-dir")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "one check, one line: {stdout}");
    let report: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(report["track"], "shader");
    assert_eq!(report["exercise"], exercise.number);
    assert_eq!(report["passed"], true, "{report:#}");
    std::fs::remove_dir_all(dir).unwrap();
}
