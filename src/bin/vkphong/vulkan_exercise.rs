//! `vkphong exercise check N` and `watch N` for the Vulkan track (N ≥ 10): the command line
//! of [`vkphong::tools::exercise::vulkan`].

use std::path::{Path, PathBuf};
use std::time::Duration;

use vkphong::tools::exercise::vulkan::{self, VulkanCheckOptions, VulkanExercise, VulkanReport};

use crate::args::{ExerciseCheckArgs, ExerciseWatchArgs};
use crate::exit::Failure;

/// The options from the command line: the checkout is the current directory.
fn options(
    exercise: &VulkanExercise,
    args: &ExerciseCheckArgs,
) -> anyhow::Result<VulkanCheckOptions> {
    let root = PathBuf::from(".");
    if !exercise.folder(&root).is_dir() {
        return Err(Failure::Usage(format!(
            "{}: no such folder; the Vulkan track builds your program inside vkphong's source: \
             run from a checkout's root folder (`vkphong exercise init` writes the shader \
             track only)",
            exercise.folder(Path::new("")).display()
        ))
        .into());
    }
    let solution = vulkan::choose_program(exercise, &root, args.shader.as_deref())?;
    let out_dir =
        (args.out_dir.clone()).unwrap_or_else(|| Path::new("target/exercises").join(exercise.slug));
    Ok(VulkanCheckOptions {
        root,
        solution,
        binary: None,
        source: None,
        out_dir,
    })
}

pub fn check(
    exercise: &VulkanExercise,
    args: &ExerciseCheckArgs,
    json: bool,
) -> anyhow::Result<()> {
    let report = vulkan::check(exercise, &options(exercise, args)?)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report_json(&report))?);
    } else {
        print!("{report}");
    }
    if !report.passed() {
        return Err(not_solved(exercise));
    }
    Ok(())
}

pub fn watch(exercise: &VulkanExercise, args: &ExerciseWatchArgs) -> anyhow::Result<()> {
    let options = options(exercise, &args.check)?;
    let poll = Duration::from_millis(args.poll_ms);
    if !args.json {
        println!(
            "watching {} for exercise {} ({}): save to check again; Ctrl-C stops",
            vulkan::watched_files(exercise, &options)[0]
                .parent()
                .unwrap_or(Path::new("."))
                .display(),
            exercise.number,
            exercise.title
        );
    }
    let checked = |outcome: Result<&VulkanReport, &vkphong::Error>| match (outcome, args.json) {
        (Ok(report), true) => println!("{}", report_json(report)),
        (Ok(report), false) => print!("{report}"),
        (Err(error), true) => println!("{}", super::not_built_json(exercise.number, error)),
        (Err(error), false) => println!("{error}"),
    };
    if !vulkan::watch(exercise, &options, poll, args.exit_on_pass, &checked)? {
        return Err(not_solved(exercise));
    }
    Ok(())
}

/// `exercise check --json` on the Vulkan track: the shader track's shape (see
/// `super::report_json`), its one scene the program's image, `program` and `run` filled in.
fn report_json(report: &VulkanReport) -> serde_json::Value {
    let images = report.images.as_ref().map(super::images_json);
    let scene = serde_json::json!({
        "name": "image",
        "passed": report.passed(),
        "comparison": report.comparison.as_ref().map(ToString::to_string),
        "findings": report.problems(),
        "images": images,
    });
    serde_json::json!({
        "exercise": report.exercise.number,
        "title": report.exercise.title,
        "track": "vulkan",
        "shader": null,
        "program": report.program,
        "run": {
            "code": report.run.code,
            "timed_out": report.run.timed_out,
            "elapsed_ms": report.run.elapsed.as_secs_f64() * 1e3,
        },
        "passed": report.passed(),
        "scenes": [scene],
    })
}

fn not_solved(exercise: &VulkanExercise) -> anyhow::Error {
    Failure::Check(format!("exercise {} is not solved yet", exercise.number)).into()
}
