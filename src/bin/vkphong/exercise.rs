//! `vkphong exercise list` and `vkphong exercise check N`: the command line of
//! [`vkphong::tools::exercise`].

use std::path::{Path, PathBuf};

use vkphong::tools::exercise::{self, CheckOptions, Exercise, EXERCISES};
use vkphong::Renderer;

use crate::args::{ExerciseArgs, ExerciseCheckArgs, ExerciseCommand};
use crate::messages::count;

pub fn run(args: ExerciseArgs) -> anyhow::Result<()> {
    match args.command {
        ExerciseCommand::List => {
            list();
            Ok(())
        }
        ExerciseCommand::Check(args) => check(&args),
    }
}

fn list() {
    for e in &EXERCISES {
        let file = e.starting_shader(Path::new(""));
        println!("{}  {:<46} {}", e.number, e.title, file.display());
    }
    println!(
        "The task is in each folder's README.md; check your answer with \
         `vkphong exercise check N` (solutions: exercises/solutions/)."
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

fn check(args: &ExerciseCheckArgs) -> anyhow::Result<()> {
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
