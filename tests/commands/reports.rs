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
