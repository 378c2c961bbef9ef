//! `vkphong exercise list`, `check N`, `watch N` and `hint N [K]`: the command line of
//! [`vkphong::tools::exercise`].

use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use vkphong::tools::exercise::{self, hints, CheckOptions, Exercise, EXERCISES};
use vkphong::Renderer;

use crate::args::{
    ExerciseArgs, ExerciseCheckArgs, ExerciseCommand, ExerciseHintArgs, ExerciseWatchArgs,
};
use crate::messages::count;

pub fn run(args: ExerciseArgs) -> anyhow::Result<()> {
    match args.command {
        ExerciseCommand::List => {
            list();
            Ok(())
        }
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

fn list() {
    for e in &EXERCISES {
        let file = e.starting_shader(Path::new(""));
        println!("{}  {:<46} {}", e.number, e.title, file.display());
    }
    println!(
        "The task is in each folder's README.md; check your answer with \
         `vkphong exercise check N`, ask for a hint with `vkphong exercise hint N` \
         (solutions: exercises/solutions/)."
    );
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
        anyhow::bail!(
            "{}: no such file; run from the repository's root folder, or name your shader \
             with --shader PATH",
            shader.display()
        );
    }
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("target/exercises").join(exercise.slug));
    let options = CheckOptions {
        width: args.width,
        height: args.height,
        ..CheckOptions::new(shader, out_dir)
    };
    Ok((exercise, options))
}

fn check(args: &ExerciseCheckArgs) -> anyhow::Result<()> {
    let (exercise, options) = check_options(args)?;
    let mut renderer = Renderer::new(&args.device.options())?;
    let report = exercise::check(&mut renderer, exercise, &options);
    let teardown = renderer.shutdown();
    let report = report?;
    print!("{report}");
    if teardown.validation_errors > 0 {
        anyhow::bail!(
            "{} (see above)",
            count(teardown.validation_errors, "validation error")
        );
    }
    if !report.passed() {
        anyhow::bail!(
            "exercise {} is not solved yet; read the lines above, change {}, and check again",
            exercise.number,
            options.shader.display()
        );
    }
    Ok(())
}

/// What identifies one saved version of a file: its modification time and length (`None`
/// while it is missing, e.g. between an editor's delete and rename).
fn version(path: &Path) -> Option<(SystemTime, u64)> {
    let metadata = std::fs::metadata(path).ok()?;
    Some((metadata.modified().ok()?, metadata.len()))
}

/// Checks once, then again after every save, with one renderer throughout. A shader that does
/// not compile is reported (file:line) and the watch goes on; a validation error ends it.
fn watch(args: &ExerciseWatchArgs) -> anyhow::Result<()> {
    let (exercise, options) = check_options(&args.check)?;
    let mut renderer = Renderer::new(&args.check.device.options())?;
    let log = renderer.validation_log();
    println!(
        "watching {} for exercise {} ({}): save it to check again; Ctrl-C stops",
        options.shader.display(),
        exercise.number,
        exercise.title
    );
    let mut checked = None;
    let mut checks = 0;
    let solved = loop {
        let now = version(&options.shader);
        if now.is_none() || now == checked {
            std::thread::sleep(Duration::from_millis(args.poll_ms));
            continue;
        }
        checked = now;
        checks += 1;
        println!("\n── check {checks} ──");
        let passed = match exercise::check(&mut renderer, exercise, &options) {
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
            Err(error) => {
                println!("{error}");
                false
            }
        };
        if log.error_count() > 0 {
            break false;
        }
        if passed {
            println!("Solved. Exercise {} passes.", exercise.number);
            if args.exit_on_pass {
                break true;
            }
        }
    };
    let teardown = renderer.shutdown();
    if teardown.validation_errors > 0 || !solved {
        anyhow::bail!(
            "{} (see above)",
            count(teardown.validation_errors, "validation error")
        );
    }
    Ok(())
}
