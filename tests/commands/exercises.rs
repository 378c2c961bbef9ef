//! The exercises (`exercises/`) and their checker (`vkphong exercise check`): every starting
//! shader fails with the sentence its exercise is about, every reference solution passes,
//! other correct answers pass, and deliberately wrong answers fail.
//!
//! Student files are written under `CARGO_TARGET_TMPDIR`; the checkout's `exercises/` is only
//! read.

use crate::common;

mod answers;

use std::path::{Path, PathBuf};

use common::{vkphong_command, with_renderer};
use vkphong::check::oracle;
use vkphong::tools::exercise::{self, CheckOptions, Exercise, Report, EXERCISES};
use vkphong::Renderer;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("exercises")
        .join(name)
}

fn check(renderer: &mut Renderer, exercise: &Exercise, shader: PathBuf, name: &str) -> Report {
    let options = CheckOptions::new(shader, scratch(name));
    exercise::check(renderer, exercise, &options).expect("the shader compiles and renders")
}

/// The sentence each exercise's starting shader must get, and the scenes it must fail.
const INTENDED: [(u32, &str, &[&str]); 9] = [
    (1, "the diffuse term Ip·kd·(N·L) is missing", LIT),
    (2, "the specular term Ip·ks·(R·V)^n is missing", FRONT_LIT),
    // Only the back light puts a highlight where N·L ≤ 0.
    (3, "light is added where N·L ≤ 0", &["back-light"]),
    // mat3(Model) is right under a uniform scale: only the stretched sphere shows it.
    (4, "with mat3(Model)", &["stretched"]),
    (5, "the specular cosine is Phong's R·V", LIT),
    (
        6,
        "the light does not dim with distance",
        &["near-light", "far-light", "side-light"],
    ),
    (
        7,
        "L is computed from LightPosition",
        &["from-above", "from-left", "stretched"],
    ),
    (
        8,
        "only the first light shines",
        &["left-right", "front-back", "stretched"],
    ),
    (9, "the object is black", ALL),
];

/// The scenes where some of the sphere faces the light (the back light leaves only a dark side).
const LIT: &[&str] = &["front-light", "side-light", "stretched"];
const FRONT_LIT: &[&str] = &["front-light", "from-above", "stretched"];
const ALL: &[&str] = &["front-light", "side-light", "back-light", "stretched"];

#[test]
fn every_starting_shader_fails_with_its_intended_message() {
    with_renderer(|renderer| {
        for (number, words, failing) in INTENDED {
            let e = Exercise::find(number).unwrap();
            let report = check(renderer, e, e.starting_shader(root()), e.slug);
            let text = report.to_string();
            eprintln!("{text}");
            assert!(!report.passed(), "exercise {number} passed:\n{text}");
            for outcome in &report.outcomes {
                let should_fail = failing.contains(&outcome.name);
                assert_eq!(!outcome.passed(), should_fail, "{}:\n{text}", outcome.name);
                if should_fail {
                    assert!(
                        outcome.findings.iter().any(|f| f.contains(words)),
                        "exercise {number}, {}: {words:?} not in:\n{text}",
                        outcome.name
                    );
                    let images = outcome.images.as_ref().expect("a failing scene's PNGs");
                    for path in [&images.actual, &images.expected, &images.diff] {
                        image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                    }
                }
            }
        }
    });
}

#[test]
fn every_reference_solution_passes() {
    with_renderer(|renderer| {
        for e in &EXERCISES {
            let report = check(renderer, e, e.solution(root()), "solutions");
            assert!(report.passed(), "{report}");
        }
    });
}

#[test]
fn the_scenes_show_something_in_every_region() {
    // A check that passes on a black image is a bug: every scene's expected image is lit,
    // and the back-light scene really shows surface that faces away from the light.
    for e in &EXERCISES {
        for (name, scene) in e.scenes().unwrap() {
            let expected = oracle::render_reference(&scene, 160, 120);
            common::assert_not_blank(name, &expected.image, &scene);
        }
    }
    let (name, behind) = EXERCISES[2].scenes().unwrap().remove(2);
    assert_eq!(name, "back-light");
    let mut n_dot_l = behind.clone();
    n_dot_l.view = vkphong::DebugView::NDotL;
    let view = oracle::render_reference(&n_dot_l, 160, 120);
    let dark = (view.image.pixels().zip(&view.triangle_ids))
        .filter(|(p, &id)| id != oracle::BACKGROUND && p[0] == 0)
        .count();
    assert!(dark > 3000, "only {dark} pixels face away from the light");
}

/// The lines of code an exercise's solution adds to its starting file (of some length, so
/// that braces and common declarations do not count).
fn answer_lines(e: &Exercise) -> Vec<String> {
    let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    let start = read(e.starting_shader(root()));
    let code = |line: &str| line.trim().to_string();
    read(e.solution(root()))
        .lines()
        .map(code)
        .filter(|l| l.len() > 16 && !l.starts_with("//") && !start.lines().any(|s| code(s) == *l))
        .collect()
}

/// No starting file or README up to exercise N shows a line of N's answer (the mistake:
/// a starting file that still carries the course shader's lines, as exercise 1's once
/// carried the whole specular term).
#[test]
fn no_starting_file_or_readme_shows_the_answer_of_its_exercise_or_a_later_one() {
    for (i, e) in EXERCISES.iter().enumerate() {
        let answer = answer_lines(e);
        assert!(
            !answer.is_empty(),
            "exercise {}: the solution adds nothing",
            e.number
        );
        for earlier in &EXERCISES[..=i] {
            let folder = earlier.folder(root());
            for page in [earlier.starting_shader(root()), folder.join("README.md")] {
                let text = std::fs::read_to_string(&page).unwrap();
                for line in &answer {
                    assert!(
                        !text.lines().any(|l| l.trim() == line),
                        "{} shows exercise {}'s answer line {line:?}",
                        page.display(),
                        e.number
                    );
                }
            }
        }
    }
}

/// `vkphong exercise hint N` shows the hints one at a time and remembers which, `hint N K`
/// shows hint K; every exercise has at least two hints. Run in a scratch copy of the
/// exercise folder, so that the state it writes under target/ is the test's own.
#[test]
fn hints_are_revealed_one_at_a_time() {
    for e in &EXERCISES {
        let hints = exercise::hints::Hints::read(&e.folder(root())).unwrap();
        assert!(
            hints.sections.len() >= 2,
            "{}: {:?}",
            e.slug,
            hints.sections
        );
    }
    let dir = scratch("hints");
    let _ = std::fs::remove_dir_all(&dir);
    let folder = dir.join("exercises/1-diffuse");
    std::fs::create_dir_all(&folder).unwrap();
    let source = Exercise::find(1).unwrap().folder(root()).join("hints.md");
    std::fs::copy(&source, folder.join("hints.md")).unwrap();
    let hints = exercise::hints::Hints::read(&folder).unwrap();
    let run = |args: &[&str]| {
        let output = vkphong_command()
            .current_dir(&dir)
            .args(args)
            .output()
            .unwrap();
        assert!(output.status.success(), "{output:?}");
        String::from_utf8_lossy(&output.stdout).to_string()
    };
    for (k, section) in hints.sections.iter().enumerate() {
        let shown = run(&["exercise", "hint", "1"]);
        assert!(shown.contains(section.as_str()), "hint {}: {shown}", k + 1);
        if k > 0 {
            assert!(!shown.contains(hints.sections[k - 1].as_str()), "{shown}");
        }
    }
    assert!(run(&["exercise", "hint", "1"]).contains("Every hint of exercise 1 has been shown"));
    assert!(run(&["exercise", "hint", "1", "1"]).contains(hints.sections[0].as_str()));
}

#[test]
fn the_command_lists_checks_and_exits_0_only_on_a_pass() {
    let run = |args: &[&str]| {
        let output = vkphong_command()
            .current_dir(root())
            .env("VKPHONG_VALIDATION", "1")
            .args(args)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&output.stdout).to_string();
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        assert!(!stderr.contains("panicked"), "{stderr}");
        (output.status.code(), stdout, stderr)
    };
    let (code, stdout, _) = run(&["exercise", "list"]);
    assert_eq!(code, Some(0));
    for e in &EXERCISES {
        assert!(stdout.contains(e.title), "{stdout}");
        assert!(e.starting_shader(root()).is_file());
        let readme = std::fs::read_to_string(e.folder(root()).join("README.md")).unwrap();
        assert!(
            readme.contains(&format!("vkphong exercise hint {}", e.number)),
            "{}",
            e.slug
        );
        assert!(
            readme.contains("docs/tour.md"),
            "{}: no link into the course",
            e.slug
        );
    }
    let out = scratch("command");
    let out_arg = out.to_str().unwrap();
    let (code, stdout, stderr) = run(&["exercise", "check", "3", "--out-dir", out_arg]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("where N·L ≤ 0"), "{stdout}");
    assert!(stderr.contains("exercise 3 is not solved yet"), "{stderr}");
    assert!(out.join("back-light-compare.png").is_file(), "{stdout}");
    let solution = "exercises/solutions/3-light-behind";
    let (code, stdout, stderr) = run(&["exercise", "check", "3", "--shader", solution]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("PASS"), "{stdout}");
    let (code, _, stderr) = run(&["exercise", "check", "99"]);
    // No such exercise: the command line is wrong (usage), not the student's shader.
    assert_eq!(code, Some(2));
    assert!(stderr.contains("there is no exercise 99"), "{stderr}");
    let (code, _, stderr) = run(&["exercise", "check", "1", "--shader", "no/such.glsl"]);
    assert_eq!(
        code,
        Some(2),
        "a file the command line names is missing: usage"
    );
    assert!(stderr.contains("no/such.glsl: no such file"), "{stderr}");
}

#[test]
fn a_shader_that_does_not_compile_is_named_by_file_and_line() {
    let e = Exercise::find(1).unwrap();
    let todo = "    // TODO (exercise 1)";
    let source = std::fs::read_to_string(e.starting_shader(root())).unwrap();
    let line = source[..source.find(todo).unwrap()].matches('\n').count() + 1;
    let dir = scratch("broken");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lighting.glsl");
    std::fs::write(&path, source.replace(todo, "    color += kd;\n// ")).unwrap();
    let output = vkphong_command()
        .args(["exercise", "check", "1", "--shader"])
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    let located = format!("{}:{line}: error", path.display());
    assert!(stderr.contains(&located), "{located:?} not in: {stderr}");
    assert!(
        !stderr.contains("vkphong-exercise-"),
        "scratch path shown: {stderr}"
    );
}

#[test]
fn the_docs_figure_is_what_the_checker_writes_now() {
    // docs/exercise-check.png is `vkphong exercise check 4 --width 320 --height 240`'s
    // stretched-compare.png; regenerate it with that command when the check changes.
    let e = Exercise::find(4).unwrap();
    let options = CheckOptions {
        width: 320,
        height: 240,
        ..CheckOptions::new(e.starting_shader(root()), scratch("figure"))
    };
    let report = with_renderer(|renderer| exercise::check(renderer, e, &options).unwrap());
    let stretched = report
        .outcomes
        .iter()
        .find(|o| o.name == "stretched")
        .unwrap();
    let images = stretched
        .images
        .as_ref()
        .expect("the stretched sphere fails");
    let fresh = image::open(&images.side_by_side).unwrap().to_rgba8();
    let checked_in = image::open(root().join("docs/exercise-check.png"))
        .unwrap()
        .to_rgba8();
    let difference = vkphong::check::compare::max_difference(&fresh, &checked_in);
    assert!(
        difference.is_some_and(|d| d <= 2),
        "docs/exercise-check.png is stale (max difference {difference:?})"
    );
}

/// `vkphong exercise watch`: checks at start, reports a shader that does not compile and keeps
/// watching, checks again after each save, and with --exit-on-pass exits 0 once the saved
/// file is a solution. Mistakes it catches: a watch that checks only once, that dies on a
/// compile error, or that never notices a save.
#[test]
fn watch_checks_again_after_every_save() {
    use std::io::{BufRead, BufReader};
    use std::sync::mpsc;
    use std::time::Duration;

    let e = Exercise::find(1).unwrap();
    let dir = scratch("watch");
    std::fs::create_dir_all(&dir).unwrap();
    let shader = dir.join("lighting.glsl");
    std::fs::copy(e.starting_shader(root()), &shader).unwrap();
    /// Kills the watch when the test fails, so no process outlives it.
    struct Watch(std::process::Child);
    impl Drop for Watch {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut child = vkphong_command()
        .args([
            "exercise",
            "watch",
            "1",
            "--exit-on-pass",
            "--poll-ms",
            "50",
            "--shader",
        ])
        .arg(&shader)
        .arg("--out-dir")
        .arg(dir.join("out"))
        .env("VKPHONG_VALIDATION", "1")
        .stdout(std::process::Stdio::piped())
        .spawn()
        .map(Watch)
        .unwrap();
    let (lines, received) = mpsc::channel();
    let stdout = child.0.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if lines.send(line).is_err() {
                break;
            }
        }
    });
    let mut seen = String::new();
    let mut wait_for = |needle: &str| {
        while !seen.contains(needle) {
            match received.recv_timeout(Duration::from_secs(60)) {
                Ok(line) => seen += &(line + "\n"),
                Err(_) => panic!("no {needle:?} within 60 s; output so far:\n{seen}"),
            }
        }
    };
    wait_for("FAIL: ");
    wait_for("the diffuse term Ip·kd·(N·L) is missing");
    // A save that does not compile: named by file and line, and the watch goes on.
    std::fs::write(&shader, "this is not GLSL\n").unwrap();
    wait_for("── check 2 ──");
    wait_for("lighting.glsl:1: error");
    std::fs::copy(e.solution(root()), &shader).unwrap();
    wait_for("── check 3 ──");
    wait_for("Solved. Exercise 1 passes.");
    let status = child.0.wait().unwrap();
    assert!(status.success(), "{status}; output:\n{seen}");
}

/// No hint of a shader exercise spells out a line of its solution: the hints lead a step at a
/// time, and even the last one leaves the line to write (the mistake: a hint that is the
/// formula itself, as exercise 4's second once was).
#[test]
fn no_hint_spells_out_its_solution() {
    let mut spelled = Vec::new();
    for e in &EXERCISES {
        let hints = std::fs::read_to_string(e.folder(root()).join("hints.md")).unwrap();
        let hints: String = hints.split_whitespace().collect::<Vec<_>>().join(" ");
        for line in answer_lines(e) {
            let line: String = line.split_whitespace().collect::<Vec<_>>().join(" ");
            if hints.contains(&line) {
                spelled.push(format!("exercise {}: {line:?}", e.number));
            }
        }
    }
    assert!(
        spelled.is_empty(),
        "hints that give the answer:\n{}",
        spelled.join("\n")
    );
}
