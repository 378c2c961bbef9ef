//! The Vulkan exercises (`exercises/10-*` …) and their checker
//! (`vkphong::tools::exercise::vulkan`): every starting program fails with the message its
//! exercise is about, every reference solution passes, and one plausible wrong answer per
//! exercise fails with the message meant for it.
//!
//! The starting programs and the solutions are `[[example]]`s, built by the checker as a
//! student's are. A wrong answer is the solution with one change: the test writes it, with
//! the shared modules it includes, into a scratch package under `CARGO_TARGET_TMPDIR` that
//! builds into this checkout's target folder, so only vkphong itself and the three small
//! programs are compiled, not the dependencies.

use std::path::{Path, PathBuf};
use std::process::Command;

use vkphong::tools::exercise::vulkan::{self, VulkanCheckOptions, VulkanExercise, VulkanReport};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("vulkan-exercises")
        .join(name)
}

fn check(number: u32, solution: bool, binary: Option<(PathBuf, PathBuf)>) -> VulkanReport {
    let exercise = VulkanExercise::find(number).expect("a Vulkan exercise");
    let name = format!("{number}-{solution}-{}", binary.is_some());
    let (binary, source) = binary.map_or((None, None), |(b, s)| (Some(b), Some(s)));
    let options = VulkanCheckOptions {
        root: root(),
        solution,
        binary,
        source,
        out_dir: scratch(&name),
    };
    let report = vulkan::check(exercise, &options).expect("the program builds and runs");
    eprintln!("{report}");
    report
}

/// Whether some sentence of the report contains `words`.
fn says(report: &VulkanReport, words: &str) -> bool {
    report.problems().iter().any(|p| p.contains(words))
}

/// The sentence each starting program must get.
const INTENDED: [(u32, &str); 7] = [
    (
        10,
        "VUID-VkGraphicsPipelineCreateInfo-layout-00756: a uniform block a shader reads at a \
         (set, binding) is not in the pipeline layout",
    ),
    (11, "the shader's block Lighting has no member LightColor"),
    (12, "VUID-vkCmdCopyImageToBuffer-srcImageLayout-00189"),
    // Synchronization validation's own finding, besides the layout the core layer sees.
    (
        12,
        "SYNC-HAZARD-READ-AFTER-WRITE: a read-after-write hazard in vkCmdCopyImageToBuffer",
    ),
    (13, "the far side is drawn over the near side"),
    // The scripted resize makes the early return after the fence reset happen every time.
    (14, "the program did not end within 15 s: it hangs"),
    (
        14,
        "Reset the fence only once the frame is sure to be submitted",
    ),
];

/// The exercises that draw offscreen; the window's (exercise 14) need a display and have
/// their own test, ignored unless asked for.
fn offscreen() -> impl Iterator<Item = &'static VulkanExercise> {
    vulkan::VULKAN_EXERCISES.iter().filter(|e| !e.window)
}

/// Whether `report` fails with every sentence [`INTENDED`] gives its exercise.
fn assert_fails_as_intended(report: &VulkanReport) {
    let number = report.exercise.number;
    assert!(!report.passed(), "exercise {number} passed:\n{report}");
    for (_, words) in INTENDED.iter().filter(|(n, _)| *n == number) {
        assert!(
            says(report, words),
            "exercise {number}: {words:?} not in:\n{report}"
        );
    }
}

#[test]
fn every_starting_program_fails_with_its_intended_message() {
    for e in offscreen() {
        assert_fails_as_intended(&check(e.number, false, None));
    }
}

#[test]
fn every_reference_solution_passes() {
    for e in offscreen() {
        let report = check(e.number, true, None);
        assert!(report.passed(), "{report}");
    }
}

/// One plausible wrong answer per exercise: the solution with `from` replaced by `to`, and
/// the sentence its check must say.
struct WrongAnswer {
    number: u32,
    from: &'static str,
    to: &'static str,
    says: &'static str,
}

const WRONG: [WrongAnswer; 5] = [
    // The push-constant range given to the fragment stage, which does not read it.
    WrongAnswer {
        number: 10,
        from: ".stage_flags(vk::ShaderStageFlags::VERTEX)\n        .size(",
        to: ".stage_flags(vk::ShaderStageFlags::FRAGMENT)\n        .size(",
        says: "VUID-VkGraphicsPipelineCreateInfo-layout-00756: a shader reads a push-constant \
               block in a stage that no VkPushConstantRange of the pipeline layout gives to \
               that stage",
    },
    // The new field before the padding of the vec3 in front of it: 4 bytes early.
    WrongAnswer {
        number: 11,
        from: "    _pad0: f32,\n    light_color: [f32; 3],",
        to: "    light_color: [f32; 3],\n    _pad0: f32,",
        says: "uniform member LightColor: the shader reads it at byte 16 of Lighting (std140, \
               from the SPIR-V) and finds (0.7, 0.4, 0) there, but the scene's value is (1, 0.7, \
               0.4): your Rust struct puts it at byte 12, 4 bytes too early",
    },
    // The barrier's destination stage too early: the fragment shader, not the copy.
    WrongAnswer {
        number: 12,
        from: "            vk::PipelineStageFlags2::COPY,\n            vk::AccessFlags2::TRANSFER_READ,",
        to: "            vk::PipelineStageFlags2::FRAGMENT_SHADER,\n            vk::AccessFlags2::SHADER_READ,",
        says: "the copy's read (stage COPY, access TRANSFER_READ) is not ordered after a \
               barrier's layout transition",
    },
    // Depth cleared to the near plane: LESS then rejects every fragment.
    WrongAnswer {
        number: 13,
        from: "depth: 1.0,",
        to: "depth: 0.0,",
        says: "most of the sphere is missing: its fragments failed the depth test",
    },
    // The fence reset deleted instead of moved: the next submission gets a signalled fence.
    WrongAnswer {
        number: 14,
        from: "    unsafe { device.reset_fences(&[fence])? };\n",
        to: "",
        says: "VUID-vkQueueSubmit2-fence-04894: the fence given to vkQueueSubmit2 is still \
               signalled",
    },
];

/// Writes each wrong answer into a scratch package (beside copies of the modules the
/// exercise programs include, at the same relative paths) and builds those of `wanted` at
/// once; returns each one's program and source folder, in the order of `wanted`.
fn build_wrong_answers(wanted: &[&WrongAnswer]) -> Vec<(PathBuf, PathBuf)> {
    let package = scratch("wrong-answers");
    let copy = |relative: &str, text: Option<String>| {
        let to = package.join(relative);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        let text = text.unwrap_or_else(|| std::fs::read_to_string(root().join(relative)).unwrap());
        // Unchanged files keep their time stamps, so cargo does not rebuild what it built.
        if std::fs::read_to_string(&to).ok() != Some(text.clone()) {
            std::fs::write(&to, text).unwrap();
        }
    };
    for shared in [
        "exercises/common/offscreen.rs",
        "exercises/common/frame.rs",
        "exercises/common/sphere.rs",
        "exercises/common/windowed.rs",
        "exercises/common/checks.rs",
        "exercises/solutions/common/offscreen.rs",
        "exercises/solutions/common/windowed.rs",
        "examples/course/checks.rs",
        "examples/course/stage1.rs",
        "examples/course/swapchain.rs",
        "examples/course/window.rs",
    ] {
        copy(shared, None);
    }
    let mut manifest = String::from(
        "[package]\nname = \"wrong-answers\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n\
         [workspace]\n\n[dependencies]\n",
    );
    manifest += &format!("vkphong = {{ path = {:?} }}\n", root());
    // The exercise programs' own dependencies, as Cargo.toml states them.
    let cargo_toml = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    for name in [
        "ash",
        "ash-window",
        "bytemuck",
        "clap",
        "glam",
        "gpu-allocator",
        "image",
        "raw-window-handle",
        "winit",
    ] {
        let line = (cargo_toml.lines())
            .find(|l| l.starts_with(&format!("{name} = ")))
            .unwrap_or_else(|| panic!("{name} in Cargo.toml"));
        // Optional in vkphong (its features); here plain dependencies of the programs.
        manifest += &line.replace(", optional = true", "");
        manifest += "\n";
    }
    // The checkout's profile settings, every one of them: with the same settings for every
    // package, vkphong and its dependencies are the very units `make render` built (the same
    // hashes in the same target folder), and nothing is compiled again but the programs.
    manifest += &profile_sections(&cargo_toml);
    let mut built = Vec::new();
    let mut build: Vec<String> = ["build", "--release", "--quiet", "--offline"]
        .map(String::from)
        .to_vec();
    for wrong in &WRONG {
        let e = VulkanExercise::find(wrong.number).unwrap();
        let folder = format!("exercises/solutions/{}", e.slug);
        for file in e.files.iter().filter(|f| **f != "main.rs") {
            copy(&format!("{folder}/{file}"), None);
        }
        for extra in ["transform.vert"] {
            if root().join(&folder).join(extra).is_file() {
                copy(&format!("{folder}/{extra}"), None);
            }
        }
        let solution = std::fs::read_to_string(root().join(&folder).join("main.rs")).unwrap();
        assert!(
            solution.contains(wrong.from),
            "{folder}/main.rs has no {:?}",
            wrong.from
        );
        copy(
            &format!("{folder}/main.rs"),
            Some(solution.replacen(wrong.from, wrong.to, 1)),
        );
        let name = format!("wrong{}", wrong.number);
        manifest += &format!("\n[[bin]]\nname = \"{name}\"\npath = \"{folder}/main.rs\"\n");
        if wanted.iter().any(|w| w.number == wrong.number) {
            build.extend(["--bin".to_string(), name.clone()]);
            built.push((name, package.join(&folder)));
        }
    }
    let lock = std::fs::read_to_string(root().join("Cargo.lock")).unwrap();
    for (file, text) in [("Cargo.toml", manifest), ("Cargo.lock", lock)] {
        if std::fs::read_to_string(package.join(file)).ok() != Some(text.clone()) {
            std::fs::write(package.join(file), text).unwrap();
        }
    }
    let target = Path::new(env!("CARGO_TARGET_TMPDIR")).parent().unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(&build)
        .env("CARGO_TARGET_DIR", target)
        .current_dir(&package)
        .status()
        .expect("run cargo build");
    assert!(status.success(), "building the wrong answers failed");
    (built.into_iter())
        .map(|(name, source)| (target.join("release").join(name), source))
        .collect()
}

/// The `[profile…]` sections of a manifest, each with its lines up to the next section.
fn profile_sections(manifest: &str) -> String {
    let mut out = String::new();
    let mut in_profile = false;
    for line in manifest.lines() {
        if line.starts_with('[') {
            in_profile = line.starts_with("[profile");
            out.push('\n');
        }
        if in_profile && !line.trim_start().starts_with('#') {
            out += line;
            out.push('\n');
        }
    }
    out
}

#[test]
fn a_wrong_answer_of_each_exercise_fails_with_its_message() {
    let wanted: Vec<&WrongAnswer> = (WRONG.iter())
        .filter(|w| offscreen().any(|e| e.number == w.number))
        .collect();
    for (wrong, built) in wanted.iter().zip(build_wrong_answers(&wanted)) {
        let report = check(wrong.number, false, Some(built));
        assert!(
            !report.passed(),
            "exercise {}'s wrong answer passed",
            wrong.number
        );
        assert!(
            says(&report, wrong.says),
            "exercise {}: {:?} not in:\n{report}",
            wrong.number,
            wrong.says
        );
    }
}

/// Exercise 14 opens a window: its starting program hangs (the timeout ends it, and the
/// report says why), its solution passes, its wrong answer fails with its message. Needs a
/// display: `xvfb-run … cargo test --release --test commands -- --include-ignored`.
#[test]
#[ignore = "opens a window: run under xvfb-run with --include-ignored"]
fn the_window_exercise_hangs_as_intended_and_its_solution_passes() {
    for e in vulkan::VULKAN_EXERCISES.iter().filter(|e| e.window) {
        assert_fails_as_intended(&check(e.number, false, None));
        let report = check(e.number, true, None);
        assert!(report.passed(), "{report}");
        let wanted: Vec<&WrongAnswer> = WRONG.iter().filter(|w| w.number == e.number).collect();
        for (wrong, built) in wanted.iter().zip(build_wrong_answers(&wanted)) {
            let report = check(wrong.number, false, Some(built));
            assert!(
                !report.passed(),
                "exercise {}'s wrong answer passed",
                e.number
            );
            assert!(
                says(&report, wrong.says),
                "exercise {}: {:?} not in:\n{report}",
                e.number,
                wrong.says
            );
        }
    }
}

/// The Vulkan track's folders, `exercises/N-NAME` for N ≥ 10, in order.
fn vulkan_track() -> Vec<(u32, PathBuf)> {
    let mut track: Vec<(u32, PathBuf)> = std::fs::read_dir(root().join("exercises"))
        .unwrap()
        .filter_map(|entry| {
            let path = entry.unwrap().path();
            let name = path.file_name()?.to_str()?.to_string();
            let number: u32 = name.split('-').next()?.parse().ok()?;
            (number >= 10).then_some((number, path))
        })
        .collect();
    track.sort();
    track
}

/// The files of an exercise a student edits or reads as code: all but the README and hints.
fn code_files(folder: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|p| !p.ends_with("README.md") && !p.ends_with("hints.md"))
        .collect();
    files.sort();
    files
}

/// The lines of code a solution adds to its exercise's starting files: lines of some length
/// (braces and common declarations do not count), neither comments nor imports, in no
/// starting file of the same name.
fn added_lines(folder: &Path, solution: &Path) -> Vec<String> {
    let mut added = Vec::new();
    for file in code_files(solution) {
        let start =
            std::fs::read_to_string(folder.join(file.file_name().unwrap())).unwrap_or_default();
        let start: Vec<&str> = start.lines().map(str::trim).collect();
        for line in std::fs::read_to_string(&file).unwrap().lines() {
            let line = line.trim();
            let code = line.len() > 16 && !line.starts_with("//") && !line.starts_with("use ");
            if code && !start.contains(&line) {
                added.push(line.to_string());
            }
        }
    }
    added
}

/// No starting file of the Vulkan track holds a line that a later exercise's solution adds
/// (the mistake: the depth exercise's program carrying the barrier exercise's barrier, or
/// exercise 11's shader already reading its matrices as exercise 10's push constants).
#[test]
fn no_starting_file_holds_a_later_exercises_answer() {
    let track = vulkan_track();
    assert_eq!(track.len(), 5, "{track:?}");
    let solutions = root().join("exercises/solutions");
    let mut found = Vec::new();
    for (i, (number, folder)) in track.iter().enumerate() {
        let solution = solutions.join(folder.file_name().unwrap());
        // Exercise 14's solution moves a line: it adds none, and gives nothing away.
        let added = added_lines(folder, &solution);
        for (earlier, earlier_folder) in &track[..i] {
            for file in code_files(earlier_folder) {
                let text = std::fs::read_to_string(&file).unwrap();
                let lines: Vec<&str> = text.lines().map(str::trim).collect();
                for line in added.iter().filter(|l| lines.contains(&l.as_str())) {
                    let file = file.strip_prefix(root()).unwrap().display();
                    found.push(format!("{file} (exercise {earlier}): {number}'s {line:?}"));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "starting files holding a later exercise's answer:\n{}",
        found.join("\n")
    );
}

/// No hint of a Vulkan exercise spells out a line its solution adds (the mistake: a hint that
/// hands over the shader's block or the call itself).
#[test]
fn no_hint_spells_out_its_solution() {
    let solutions = root().join("exercises/solutions");
    let mut spelled = Vec::new();
    for (number, folder) in vulkan_track() {
        let hints = std::fs::read_to_string(folder.join("hints.md")).unwrap();
        let hints: String = hints.split_whitespace().collect::<Vec<_>>().join(" ");
        for line in added_lines(&folder, &solutions.join(folder.file_name().unwrap())) {
            let line: String = line.split_whitespace().collect::<Vec<_>>().join(" ");
            if hints.contains(&line) {
                spelled.push(format!("exercise {number}: {line:?}"));
            }
        }
    }
    assert!(
        spelled.is_empty(),
        "hints that give the answer:\n{}",
        spelled.join("\n")
    );
}
