//! The exercises with an installed `vkphong` (as `cargo install` puts it: the binary alone,
//! no checkout around it): `exercise init DIR` writes the starting files, and `list`,
//! `check`, `watch` and `hint` work in DIR.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common;

/// The binary copied into `ROOT/bin`, and an empty `ROOT/work` to run it in.
fn installed(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let root =
        std::env::temp_dir().join(format!("vkphong-installed-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let (bin, work) = (root.join("bin"), root.join("work"));
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(&work).unwrap();
    let binary = bin.join("vkphong");
    std::fs::copy(env!("CARGO_BIN_EXE_vkphong"), &binary).unwrap();
    (root, binary, work)
}

fn run(binary: &Path, dir: &Path, args: &[&str]) -> Output {
    common::vkphong_command_at(binary)
        .args(args)
        .current_dir(dir)
        .env("VKPHONG_VALIDATION", "1")
        .output()
        .expect("run vkphong")
}

fn text(output: &Output) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    format!("{stdout}{stderr}")
}

/// Catches: starting files read from the checkout at run time, a `check` that only works in
/// the repository's root, or `init` overwriting a student's work.
#[test]
fn an_installed_binary_starts_and_checks_an_exercise_in_an_empty_folder() {
    let (root, binary, work) = installed("exercise");
    let init = run(&binary, &work, &["exercise", "init", "course"]);
    assert_eq!(init.status.code(), Some(0), "{}", text(&init));
    let course = work.join("course");
    assert!(course.join("exercises/README.md").is_file());
    assert!(
        course.join("docs/tour.md").is_file(),
        "the course the READMEs link to"
    );
    assert!(
        !course.join("exercises/solutions").exists(),
        "no answers handed out"
    );

    let list = run(&binary, &course, &["exercise", "list"]);
    assert!(
        text(&list).contains("exercises/1-diffuse/lighting.glsl"),
        "{}",
        text(&list)
    );
    // The starting file: not solved yet, status 1.
    let start = run(&binary, &course, &["exercise", "check", "1"]);
    assert_eq!(start.status.code(), Some(1), "{}", text(&start));
    assert!(text(&start).contains("not solved yet"), "{}", text(&start));
    let hint = run(&binary, &course, &["exercise", "hint", "1"]);
    assert_eq!(hint.status.code(), Some(0), "{}", text(&hint));

    // The student's answer (the repository's solution), then check, check --json and watch.
    let solution =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("exercises/solutions/1-diffuse/lighting.glsl");
    let answer = course.join("exercises/1-diffuse/lighting.glsl");
    std::fs::copy(&solution, &answer).unwrap();
    let solved = run(&binary, &course, &["exercise", "check", "1"]);
    assert_eq!(solved.status.code(), Some(0), "{}", text(&solved));
    let json = run(&binary, &course, &["exercise", "check", "1", "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(report["passed"], true, "{report:#}");
    assert_eq!(report["exercise"], 1);
    let watch = run(
        &binary,
        &course,
        &["exercise", "watch", "1", "--exit-on-pass"],
    );
    assert_eq!(watch.status.code(), Some(0), "{}", text(&watch));

    // init again: the student's file is kept.
    let again = run(&binary, &work, &["exercise", "init", "course"]);
    assert_eq!(again.status.code(), Some(0), "{}", text(&again));
    assert_eq!(
        std::fs::read(&answer).unwrap(),
        std::fs::read(&solution).unwrap()
    );
    std::fs::remove_dir_all(root).unwrap();
}

/// `check` outside such a folder says how to get one: a usage error, status 2.
#[test]
fn check_without_the_files_says_how_to_get_them() {
    let (root, binary, work) = installed("no-files");
    let output = run(&binary, &work, &["exercise", "check", "1"]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(
        text(&output).contains("vkphong exercise init"),
        "{}",
        text(&output)
    );
    std::fs::remove_dir_all(root).unwrap();
}
