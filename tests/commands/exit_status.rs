//! The exit statuses: one table, in `vkphong --help` and in docs/cli.md alike, and the
//! "cannot run here" ones a script falls back on, each its own number.

use crate::common;

/// `code  text` lines of the "Exit status:" block of `vkphong --help`.
fn help_table() -> Vec<(String, String)> {
    let output = common::vkphong_command().arg("--help").output().unwrap();
    let help = String::from_utf8(output.stdout).unwrap();
    let (_, table) = help
        .split_once("\nExit status:\n")
        .expect("an exit status table");
    (table.lines())
        .take_while(|line| line.starts_with("  "))
        .map(|line| {
            let (code, text) = line.trim().split_once("  ").expect("code  text");
            (code.to_string(), text.trim().to_string())
        })
        .collect()
}

#[test]
fn help_and_the_cli_page_give_the_same_exit_statuses() {
    let table = help_table();
    let codes: Vec<&str> = table.iter().map(|(code, _)| code.as_str()).collect();
    assert_eq!(codes, ["0", "1", "2", "3", "4", "5"]);
    let page = include_str!("../../docs/cli.md");
    for (code, text) in &table {
        let row = format!("| {code} | {text} |");
        assert!(page.contains(&row), "docs/cli.md lacks {row:?}");
    }
}

/// No display is status 3, for `window` and for no command at all, with the command that
/// works without one: not 2, which says the command line is wrong.
#[test]
fn no_display_is_its_own_status() {
    for args in [&["window"][..], &["--scene", "cube"]] {
        let output = common::vkphong_command()
            .args(args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(3), "{args:?}: {stderr}");
        assert!(stderr.contains("vkphong render"), "{stderr}");
    }
}

/// Window options before a command would be dropped: a usage error instead.
#[test]
fn window_options_before_a_command_are_a_usage_error() {
    let output = common::vkphong_command()
        .args(["--scene", "cube", "render"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("vkphong render --scene"), "{stderr}");
}

/// A Vulkan exercise whose program does not compile is not solved: status 1, as a shader
/// exercise's shader that does not compile (not 2, which says the command line is wrong),
/// with cargo's own error on standard error. The checkout is a scratch package holding just
/// that program, so the build fails in seconds.
#[test]
fn a_vulkan_exercise_that_does_not_compile_is_not_solved() {
    let exercise = &vkphong::tools::exercise::vulkan::VULKAN_EXERCISES[0];
    let root = tempfile::tempdir().unwrap();
    let folder = exercise.folder(std::path::Path::new(""));
    std::fs::create_dir_all(root.path().join(&folder)).unwrap();
    std::fs::write(
        root.path().join(&folder).join("main.rs"),
        "fn main() {\n    let x = ;\n}\n",
    )
    .unwrap();
    let manifest = format!(
        "[package]\nname = \"student\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n\
         [workspace]\n\n[[example]]\nname = \"{}\"\npath = \"{}\"\n",
        exercise.example(false),
        folder.join("main.rs").display()
    );
    std::fs::write(root.path().join("Cargo.toml"), manifest).unwrap();
    let output = common::vkphong_command()
        .current_dir(root.path())
        .args(["exercise", "check", &exercise.number.to_string()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("your program does not build"), "{stderr}");
    assert!(
        stderr.contains("expected expression"),
        "cargo's error: {stderr}"
    );
}
