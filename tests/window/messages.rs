//! What the window says on stderr: its messages are `log` records, which `-q` silences; its
//! summary line is the run's result, which stays.

use crate::harness::*;

/// Lines the window prints at start and when it saves a screenshot, none of them an error.
const INFORMATIONAL: [&str; 3] = ["vkphong: Controls:", "vkphong: device ", "vkphong: saved "];

/// Catches: a window message printed past the logger (`eprintln!`), which `-q` cannot
/// silence, and the summary line turned into a log record, which `-q` would take away from
/// the scripts that read it.
#[test]
#[ignore = "needs a display: `make test` runs it under Xvfb (cargo test -- --include-ignored)"]
fn quiet_leaves_only_the_windows_summary_line() {
    let _display = require_display();
    let _shared = INPUT_FOCUS.read();
    let dir = scratch("messages-quiet");
    let shot = dir.join("quiet.png");
    let shot = shot.to_str().unwrap();
    let args = [
        "--width",
        "64",
        "--height",
        "48",
        "--frames",
        "3",
        "--screenshot",
        shot,
    ];
    // Said without -q: the quiet run's silence is that of the same messages.
    let output = window(&args);
    assert_clean(&output);
    let stderr = String::from_utf8_lossy(&output.stderr);
    for line in INFORMATIONAL {
        assert!(stderr.contains(line), "{line:?} missing from {stderr}");
    }

    std::fs::remove_file(shot).unwrap();
    let quiet: Vec<&str> = ["-q"].iter().chain(&args).copied().collect();
    let output = window(&quiet);
    let summary = assert_clean(&output);
    assert_eq!(summary["screenshots"], 1.0, "{summary:?}");
    assert!(std::path::Path::new(shot).is_file(), "no screenshot");
    let stderr = String::from_utf8_lossy(&output.stderr);
    for line in INFORMATIONAL {
        assert!(!stderr.contains(line), "-q printed {line:?}: {stderr}");
    }
}
