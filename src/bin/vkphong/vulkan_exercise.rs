//! `vkphong exercise check N` and `watch N` for the Vulkan track (N ≥ 10): the command line
//! of [`vkphong::tools::exercise::vulkan`].

use std::path::{Path, PathBuf};
use std::time::Duration;

use vkphong::tools::exercise::vulkan::{self, VulkanCheckOptions, VulkanExercise};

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

pub fn check(exercise: &VulkanExercise, args: &ExerciseCheckArgs) -> anyhow::Result<()> {
    let report = vulkan::check(exercise, &options(exercise, args)?)?;
    print!("{report}");
    if !report.passed() {
        return Err(not_solved(exercise));
    }
    Ok(())
}

pub fn watch(exercise: &VulkanExercise, args: &ExerciseWatchArgs) -> anyhow::Result<()> {
    let options = options(exercise, &args.check)?;
    let poll = Duration::from_millis(args.poll_ms);
    if !vulkan::watch(exercise, &options, poll, args.exit_on_pass)? {
        return Err(not_solved(exercise));
    }
    Ok(())
}

fn not_solved(exercise: &VulkanExercise) -> anyhow::Error {
    Failure::Check(format!("exercise {} is not solved yet", exercise.number)).into()
}
