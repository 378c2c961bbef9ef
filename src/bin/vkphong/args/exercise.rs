//! `vkphong exercise …`: the subcommands of both exercise tracks and their options.

use std::path::PathBuf;

use clap::Subcommand;

use super::help::{examples, EXIT_CODES};
use super::DeviceArgs;

#[derive(clap::Args, Debug)]
pub struct ExerciseArgs {
    #[command(subcommand)]
    pub command: ExerciseCommand,
}

#[derive(Subcommand, Debug)]
pub enum ExerciseCommand {
    /// List the exercises and the file each one asks you to edit.
    #[command(after_help = examples::section(examples::EXERCISE_LIST))]
    List(ExerciseListArgs),
    /// Write the exercises' starting files into DIR (kept where they exist): then, in DIR,
    /// `vkphong exercise check 1`. For an installed vkphong, with no checkout.
    #[command(after_help = examples::section(examples::EXERCISE_INIT))]
    Init(ExerciseInitArgs),
    /// Draw exercise N with your shader and compare it with the CPU oracle: exit 0 when
    /// every scene matches, 1 when not (with what is wrong, and PNGs of the difference).
    #[command(
        after_help = examples::section(examples::EXERCISE_CHECK),
        after_long_help = format!("{EXIT_CODES}\n\n{}", examples::section(examples::EXERCISE_CHECK))
    )]
    Check(ExerciseCheckCommandArgs),
    /// Check exercise N again every time you save your shader: the verdict in the terminal,
    /// and for each scene that differs, your image beside the oracle's and their difference
    /// (the `*-compare.png` files) rewritten. Ctrl-C stops.
    #[command(after_help = examples::section(examples::EXERCISE_WATCH))]
    Watch(ExerciseWatchArgs),
    /// Show exercise N's next hint, one at a time (remembered in target/exercises/), or
    /// hint K again.
    #[command(after_help = examples::section(examples::EXERCISE_HINT))]
    Hint(ExerciseHintArgs),
}

#[derive(clap::Args, Debug)]
pub struct ExerciseListArgs {
    /// Print the report as JSON on stdout.
    ///
    /// Each exercise: its number, track, title, and the files it asks you to edit.
    #[arg(long)]
    pub json: bool,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseInitArgs {
    /// The folder to write into (created if missing).
    pub dir: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseCheckCommandArgs {
    #[command(flatten)]
    pub check: ExerciseCheckArgs,
    /// Print the report as JSON on stdout.
    ///
    /// Each scene: passed or not, the findings in words, the PNGs written.
    #[arg(long)]
    pub json: bool,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseHintArgs {
    /// Which exercise.
    pub number: u32,
    /// Which hint (1, 2, …); without it, the first one not shown yet.
    pub hint: Option<usize>,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseWatchArgs {
    #[command(flatten)]
    pub check: ExerciseCheckArgs,
    /// Stop (exit 0) as soon as a check passes.
    #[arg(long)]
    pub exit_on_pass: bool,
    /// Print the report as JSON on stdout.
    ///
    /// One line per check, each of `exercise check --json`'s shape (JSON Lines).
    #[arg(long)]
    pub json: bool,
    /// How often to look at the file's modification time, in milliseconds.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(10..=10_000))]
    pub poll_ms: u64,
}

#[derive(clap::Args, Debug)]
pub struct ExerciseCheckArgs {
    /// Which exercise (1, 2, …; see `vkphong exercise list`).
    pub number: u32,
    /// Your shader (default: exercises/N-NAME/FILE under the current directory, as
    /// `vkphong exercise init` writes it). A folder means the exercise's file in that folder.
    #[arg(long, value_name = "PATH")]
    pub shader: Option<PathBuf>,
    /// The folder to write the files into.
    ///
    /// The PNGs of a failing scene (default: target/exercises/N-NAME).
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Width in pixels.
    ///
    /// Each scene's image is this wide (the tests pin the default).
    #[arg(long, value_name = "PIXELS", default_value_t = 160)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 120)]
    pub height: u32,
    #[command(flatten)]
    pub device: DeviceArgs,
}
