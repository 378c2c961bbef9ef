//! The exercises (`exercises/`) and their checker (`vkphong exercise check`): every starting
//! shader fails with the sentence its exercise is about, every reference solution passes,
//! other correct answers pass, and deliberately wrong answers fail.
//!
//! Student files are written under `CARGO_TARGET_TMPDIR`; the checkout's `exercises/` is only
//! read.

use crate::common;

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
const INTENDED: [(u32, &str, &[&str]); 5] = [
    (1, "the diffuse term Ip·kd·(N·L) is missing", LIT),
    (2, "the specular term Ip·ks·(R·V)^n is missing", LIT),
    (3, "where N·L ≤ 0 (the light is behind the surface)", ALL),
    // mat3(Model) is right under a uniform scale: only the stretched sphere shows it.
    (4, "with mat3(Model)", &["stretched"]),
    (5, "the specular cosine is Phong's R·V", LIT),
];

/// The scenes where some of the sphere faces the light (the back light leaves only a dark side).
const LIT: &[&str] = &["front-light", "side-light", "stretched"];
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
    let (name, behind) = EXERCISES[0].scenes().unwrap().remove(2);
    assert_eq!(name, "back-light");
    let mut n_dot_l = behind.clone();
    n_dot_l.view = vkphong::DebugView::NDotL;
    let view = oracle::render_reference(&n_dot_l, 160, 120);
    let dark = (view.image.pixels().zip(&view.triangle_ids))
        .filter(|(p, &id)| id != oracle::BACKGROUND && p[0] == 0)
        .count();
    assert!(dark > 3000, "only {dark} pixels face away from the light");
}

/// `exercises/solutions/SLUG/FILE` with `from` replaced by `to`, written to a scratch file.
fn variant(e: &Exercise, name: &str, from: &str, to: &str) -> PathBuf {
    let source = std::fs::read_to_string(e.solution(root())).unwrap();
    assert_eq!(source.matches(from).count(), 1, "{from:?} in {}", e.slug);
    let dir = scratch(&format!("variant-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(e.file);
    std::fs::write(&path, source.replace(from, to)).unwrap();
    path
}

const GUARDED: &str = "    if (NdotL > 0.0) {
        color += term(DIFFUSE) * LightColor * DiffuseColor * NdotL;
        if (specular_cosine > 0.0) {
            color += term(SPECULAR) * LightColor * SpecularColor * pow(specular_cosine, Shininess);
        }
    }
";

/// Diffuse clamped with max(), but the specular term not guarded by N·L > 0.
const SPECULAR_UNGUARDED: &str =
    "    color += term(DIFFUSE) * LightColor * DiffuseColor * max(NdotL, 0.0);
    if (specular_cosine > 0.0) {
        color += term(SPECULAR) * LightColor * SpecularColor * pow(specular_cosine, Shininess);
    }
";

/// R·V > 0 as an `if`, and the same condition as a max().
const SPECULAR_IF: &str = "        if (specular_cosine > 0.0) {
            color += term(SPECULAR) * LightColor * SpecularColor * pow(specular_cosine, Shininess);
        }
";
const SPECULAR_MAX: &str = "        color += term(SPECULAR) * LightColor * SpecularColor
            * pow(max(specular_cosine, 0.0), Shininess);
";

#[test]
fn wrong_answers_fail_and_other_right_answers_pass() {
    let wrong = [
        // The specular term's first condition forgotten: a highlight on the dark side.
        (
            3,
            "unguarded",
            GUARDED,
            SPECULAR_UNGUARDED,
            &["light is added where N·L ≤ 0"][..],
        ),
        // R with the wrong sign (GLSL's reflect() takes the incident direction, −L).
        (
            2,
            "reflect",
            "unit(2.0 * NdotL * N - L)",
            "reflect(L, N)",
            &[
                "the specular term Ip·ks·(R·V)^n is missing",
                "R = 2N(N·L) − L",
            ],
        ),
        // The inverse without the transpose: right under a uniform scale, wrong only in the
        // stretched scene.
        (
            4,
            "inverse",
            "NormalMatrix * Normal",
            "inverse(mat3(Model)) * Normal",
            &["stretched: FAIL", "FAIL: 1 of 4 scenes differ"],
        ),
        // H not normalised: N·H up to 2.
        (
            5,
            "unnormalised",
            "unit(L + V)",
            "(L + V)",
            &["the highlight is too bright"],
        ),
    ];
    let right = [
        (
            4,
            "in-shader",
            "NormalMatrix * Normal",
            "transpose(inverse(mat3(Model))) * Normal",
        ),
        (2, "max", SPECULAR_IF, SPECULAR_MAX),
    ];
    with_renderer(|renderer| {
        for (number, name, from, to, words) in wrong {
            let e = Exercise::find(number).unwrap();
            let report = check(renderer, e, variant(e, name, from, to), name);
            let text = report.to_string();
            eprintln!("{text}");
            assert!(!report.passed(), "{name} passed:\n{text}");
            for words in words {
                assert!(text.contains(words), "{name}: {words:?} not in:\n{text}");
            }
        }
        for (number, name, from, to) in right {
            let e = Exercise::find(number).unwrap();
            let report = check(renderer, e, variant(e, name, from, to), name);
            assert!(report.passed(), "{name}: {report}");
        }
    });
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
        assert!(e.folder(root()).join("README.md").is_file(), "{}", e.slug);
    }
    let out = scratch("command");
    let out_arg = out.to_str().unwrap();
    let (code, stdout, stderr) = run(&["exercise", "check", "3", "--out", out_arg]);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("where N·L ≤ 0"), "{stdout}");
    assert!(stderr.contains("exercise 3 is not solved yet"), "{stderr}");
    assert!(out.join("front-light-compare.png").is_file(), "{stdout}");
    let solution = "exercises/solutions/3-light-behind";
    let (code, stdout, stderr) = run(&["exercise", "check", "3", "--shader", solution]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("PASS"), "{stdout}");
    let (code, _, stderr) = run(&["exercise", "check", "9"]);
    // No such exercise: the command line is wrong (usage), not the student's shader.
    assert_eq!(code, Some(2));
    assert!(stderr.contains("there is no exercise 9"), "{stderr}");
    let (code, _, stderr) = run(&["exercise", "check", "1", "--shader", "no/such.glsl"]);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("no/such.glsl: no such file"), "{stderr}");
}

#[test]
fn a_shader_that_does_not_compile_is_named_by_file_and_line() {
    let e = Exercise::find(1).unwrap();
    let todo = "        // TODO (exercise 1)";
    let source = std::fs::read_to_string(e.starting_shader(root())).unwrap();
    let line = source[..source.find(todo).unwrap()].matches('\n').count() + 1;
    let dir = scratch("broken");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lighting.glsl");
    std::fs::write(&path, source.replace(todo, "        color += kd;\n// ")).unwrap();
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
        .arg("--out")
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
