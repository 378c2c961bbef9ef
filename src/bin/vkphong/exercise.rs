//! `vkphong exercise list`, `check N`, `watch N` and `hint N [K]`: the command line of
//! [`vkphong::tools::exercise`].

use std::path::{Path, PathBuf};
use std::time::Duration;

use vkphong::watch::Watch;

use vkphong::tools::exercise::vulkan::{VulkanExercise, VULKAN_EXERCISES};
use vkphong::tools::exercise::{self, hints, CheckOptions, Exercise, EXERCISES};

#[path = "vulkan_exercise.rs"]
mod vulkan_exercise;
use vkphong::Renderer;

use crate::args::{
    ExerciseArgs, ExerciseCheckArgs, ExerciseCommand, ExerciseHintArgs, ExerciseWatchArgs,
};
use crate::args::{ExerciseCheckCommandArgs, ExerciseInitArgs, ExerciseListArgs};
use crate::exit::Failure;
use crate::messages::{check_teardown, count};

pub fn run(args: ExerciseArgs) -> anyhow::Result<()> {
    match args.command {
        ExerciseCommand::List(args) => list(&args),
        ExerciseCommand::Init(args) => init(&args),
        ExerciseCommand::Check(args) => check(&args),
        ExerciseCommand::Watch(args) => watch(&args),
        ExerciseCommand::Hint(args) => hint(&args),
    }
}

/// The next hint, or hint K; run from the repository's root folder, like `check`.
fn hint(args: &ExerciseHintArgs) -> anyhow::Result<()> {
    let folder = hints::folder_of(Path::new(""), args.number)?;
    let shown = match args.hint {
        Some(k) => hints::hint(&folder, k)?,
        None => match hints::next(&folder, Path::new("target/exercises"))? {
            (_, Some(shown)) => shown,
            (all, None) => {
                println!(
                    "Every hint of exercise {} has been shown ({}); `vkphong exercise hint {} K` \
                     shows hint K again.",
                    args.number,
                    all.sections.len(),
                    args.number
                );
                return Ok(());
            }
        },
    };
    println!("{}\n", shown.text);
    if shown.number < shown.total {
        println!(
            "(hint {} of {}; `vkphong exercise hint {}` shows the next)",
            shown.number, shown.total, args.number
        );
    } else {
        println!("(hint {} of {}, the last)", shown.number, shown.total);
    }
    Ok(())
}

fn list(args: &ExerciseListArgs) -> anyhow::Result<()> {
    if args.json {
        println!("{}", serde_json::to_string_pretty(&list_json())?);
        return Ok(());
    }
    for e in &EXERCISES {
        let file = e.starting_shader(Path::new(""));
        println!("{}  {:<46} {}", e.number, e.title, file.display());
    }
    for e in &VULKAN_EXERCISES {
        let folder = e.folder(Path::new(""));
        println!("{}  {:<46} {}/", e.number, e.title, folder.display());
    }
    println!(
        "The task is in each folder's README.md; check your answer with \
         `vkphong exercise check N`, ask for a hint with `vkphong exercise hint N` \
         (solutions: exercises/solutions/)."
    );
    Ok(())
}

/// `exercise list --json`: `{"exercises": [{number, track, title, folder, files}]}`, in
/// order; `track` is `shader` or `vulkan`, the paths relative to the checkout (or to the
/// folder `exercise init` wrote).
fn list_json() -> serde_json::Value {
    let shader = EXERCISES.iter().map(|e| {
        let file = e.starting_shader(Path::new(""));
        let folder = file.parent().unwrap_or(Path::new(""));
        serde_json::json!({
            "number": e.number,
            "track": "shader",
            "title": e.title,
            "folder": folder.display().to_string(),
            "files": [file.display().to_string()],
        })
    });
    let vulkan = VULKAN_EXERCISES.iter().map(|e| {
        let folder = e.folder(Path::new(""));
        let files: Vec<String> = (e.files.iter())
            .map(|f| folder.join(f).display().to_string())
            .collect();
        serde_json::json!({
            "number": e.number,
            "track": "vulkan",
            "title": e.title,
            "folder": folder.display().to_string(),
            "files": files,
        })
    });
    serde_json::json!({ "exercises": shader.chain(vulkan).collect::<Vec<_>>() })
}

/// The student's file: `--shader PATH` (a folder means the exercise's file in it), else the
/// exercise's starting file under the current directory.
fn shader_path(exercise: &Exercise, given: Option<&Path>) -> PathBuf {
    match given {
        Some(path) if path.is_dir() => path.join(exercise.file),
        Some(path) => path.to_path_buf(),
        None => exercise.starting_shader(Path::new("")),
    }
}

/// The exercise and the options `check` and `watch` share, from the command line.
fn check_options(args: &ExerciseCheckArgs) -> anyhow::Result<(&'static Exercise, CheckOptions)> {
    let exercise = Exercise::find(args.number)?;
    let shader = shader_path(exercise, args.shader.as_deref());
    if !shader.is_file() {
        return Err(Failure::Usage(format!(
            "{}: no such file; run in the folder `vkphong exercise init DIR` wrote (or the \
             repository's root folder), or name your shader with --shader PATH",
            shader.display()
        ))
        .into());
    }
    let out_dir = args
        .out_dir
        .clone()
        .unwrap_or_else(|| Path::new("target/exercises").join(exercise.slug));
    let options = CheckOptions {
        width: args.width,
        height: args.height,
        ..CheckOptions::new(shader, out_dir)
    };
    Ok((exercise, options))
}

/// Writes the starting files, and says what to do next.
fn init(args: &ExerciseInitArgs) -> anyhow::Result<()> {
    let done = exercise::init::init(&args.dir)?;
    for path in &done.kept {
        log::info!("kept {} (it was there already)", path.display());
    }
    log::info!(
        "wrote {} into {}",
        count(done.written.len(), "file"),
        args.dir.display()
    );
    println!(
        "The exercises are in {}: start with its README.md, then, in {}, `vkphong exercise \
         check 1`. The Vulkan track builds your program with cargo inside vkphong's source: \
         clone the repository for those.",
        args.dir.join("exercises").display(),
        args.dir.display()
    );
    Ok(())
}

fn check(command: &ExerciseCheckCommandArgs) -> anyhow::Result<()> {
    let args = &command.check;
    if let Some(exercise) = VulkanExercise::find(args.number) {
        return vulkan_exercise::check(exercise, args, command.json);
    }
    let (exercise, options) = check_options(args)?;
    let mut renderer = Renderer::new(&args.device.options())?;
    let report = exercise::check(&mut renderer, exercise, &options);
    let teardown = renderer.shutdown();
    let report = report.map_err(not_solved_if_it_does_not_compile)?;
    if command.json {
        println!("{}", serde_json::to_string_pretty(&report_json(&report))?);
    } else {
        print!("{report}");
    }
    check_teardown(&teardown)?;
    if !report.passed() {
        return Err(Failure::Check(format!(
            "exercise {} is not solved yet; read the lines above, change {}, and check again",
            exercise.number,
            options.shader.display()
        ))
        .into());
    }
    Ok(())
}

/// The student's shader failing to compile is the exercise not solved (status 1), with the
/// compiler's file:line; a compiler that is missing is the machine's.
fn not_solved_if_it_does_not_compile(error: vkphong::Error) -> anyhow::Error {
    use vkphong::shaders::ShaderError;
    match error {
        vkphong::Error::Shader(ShaderError::CompilerMissing { .. }) => error.into(),
        vkphong::Error::Shader(_) => Failure::Check(error.to_string()).into(),
        error => error.into(),
    }
}

/// `exercise check --json`, one shape for both tracks: `{exercise, title, track, shader,
/// program, run, passed, scenes: [{name, passed, comparison, findings, images}]}`. The shader
/// track fills `shader` and one scene per scene drawn (`program` and `run` null); the Vulkan
/// track `program`, `run` (`{code, timed_out, elapsed_ms}`) and one scene, the program's image.
fn report_json(report: &exercise::Report) -> serde_json::Value {
    let scenes: Vec<serde_json::Value> = (report.outcomes.iter())
        .map(|outcome| {
            serde_json::json!({
                "name": outcome.name,
                "passed": outcome.passed(),
                "comparison": outcome.comparison.to_string(),
                "findings": outcome.findings,
                "images": outcome.images.as_ref().map(images_json),
            })
        })
        .collect();
    serde_json::json!({
        "exercise": report.exercise.number,
        "title": report.exercise.title,
        "track": "shader",
        "shader": report.shader,
        "program": null,
        "run": null,
        "passed": report.passed(),
        "scenes": scenes,
    })
}

/// The PNGs of a scene that differs.
fn images_json(images: &exercise::Images) -> serde_json::Value {
    serde_json::json!({
        "actual": images.actual,
        "expected": images.expected,
        "diff": images.diff,
        "side_by_side": images.side_by_side,
    })
}

/// A watch's line for a check that did not get as far as an image: a shader or a program that
/// does not compile (`error` says where), in `exercise check --json`'s shape.
fn not_built_json(number: u32, error: &dyn std::fmt::Display) -> serde_json::Value {
    serde_json::json!({
        "exercise": number,
        "passed": false,
        "error": error.to_string(),
        "scenes": [],
    })
}

/// Checks once, then again after every save, with one renderer throughout. A shader that does
/// not compile is reported (file:line) and the watch goes on; a validation error ends it.
fn watch(args: &ExerciseWatchArgs) -> anyhow::Result<()> {
    if let Some(exercise) = VulkanExercise::find(args.check.number) {
        return vulkan_exercise::watch(exercise, args);
    }
    let (exercise, options) = check_options(&args.check)?;
    let mut renderer = Renderer::new(&args.check.device.options())?;
    let log = renderer.validation_log();
    let json = args.json;
    if !json {
        println!(
            "watching {} for exercise {} ({}): save it to check again; Ctrl-C stops",
            options.shader.display(),
            exercise.number,
            exercise.title
        );
    }
    let mut shader = Watch::new([options.shader.clone()]);
    let mut checks = 0;
    let solved = loop {
        if !shader.changed() {
            std::thread::sleep(Duration::from_millis(args.poll_ms));
            continue;
        }
        checks += 1;
        if !json {
            println!("\n── check {checks} ──");
        }
        let passed = match exercise::check(&mut renderer, exercise, &options) {
            Ok(report) if json => {
                println!("{}", report_json(&report));
                report.passed()
            }
            Ok(report) => {
                print!("{report}");
                if !report.passed() {
                    println!(
                        "Not solved yet: each *-compare.png under {} shows your image, the \
                         oracle's and their difference, side by side.",
                        options.out_dir.display()
                    );
                }
                report.passed()
            }
            // A compile error names file:line; the renderer kept its last good program.
            Err(error) if json => {
                println!("{}", not_built_json(exercise.number, &error));
                false
            }
            Err(error) => {
                println!("{error}");
                false
            }
        };
        if log.error_count() > 0 {
            break false;
        }
        if passed {
            if !json {
                println!("Solved. Exercise {} passes.", exercise.number);
            }
            if args.exit_on_pass {
                break true;
            }
        }
    };
    let teardown = renderer.shutdown();
    if teardown.validation_errors > 0 || !solved {
        let errors = count(teardown.validation_errors, "validation error");
        return Err(Failure::Check(format!("{errors} (see above)")).into());
    }
    Ok(())
}
