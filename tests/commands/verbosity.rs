//! `-q`, `-v` and `RUST_LOG`: how much `vkphong` says on stderr, the same for every command.

use std::process::Output;

use crate::common;

fn render(dir: &std::path::Path, extra: &[&str], rust_log: Option<&str>) -> Output {
    let mut command = common::vkphong_command();
    command
        .args(extra)
        .args(["render", "--width", "16", "--height", "12", "--out"])
        .arg(dir.join("quiet.png"))
        .env_remove("RUST_LOG");
    if let Some(filters) = rust_log {
        command.env("RUST_LOG", filters);
    }
    let output = command.output().expect("run vkphong");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{extra:?} {rust_log:?}: {stderr}");
    assert!(dir.join("quiet.png").is_file(), "{extra:?}: no image");
    output
}

/// Catches: `-q` parsed but not given to the logger, `-v` adding nothing, or `RUST_LOG`
/// ignored.
#[test]
fn quiet_and_verbose_and_rust_log_set_what_stderr_shows() {
    let dir = std::env::temp_dir().join(format!("vkphong-verbosity-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stderr = |output: Output| String::from_utf8(output.stderr).unwrap();

    let normal = stderr(render(&dir, &[], None));
    assert!(normal.contains("vkphong: wrote "), "{normal}");
    assert!(!normal.contains("vkphong: debug: "), "{normal}");
    // Before the command or after it: -q and -v belong to every command.
    for quiet in [&["-q"][..], &["--quiet"]] {
        assert_eq!(stderr(render(&dir, quiet, None)), "", "{quiet:?}");
    }
    let verbose = stderr(render(&dir, &["-v"], None));
    assert!(verbose.contains("vkphong: wrote "), "{verbose}");
    assert!(
        verbose.contains("vkphong: debug: timings (ms)"),
        "{verbose}"
    );
    // RUST_LOG decides instead of the flags.
    assert_eq!(stderr(render(&dir, &[], Some("error"))), "");
    let debug = stderr(render(&dir, &["-q"], Some("vkphong=debug")));
    assert!(debug.contains("vkphong: debug: timings (ms)"), "{debug}");

    let both = common::vkphong_command()
        .args(["-q", "-v", "info"])
        .output()
        .unwrap();
    assert_eq!(both.status.code(), Some(2), "-q with -v is a usage error");
    std::fs::remove_dir_all(dir).unwrap();
}
