//! What `vkphong exercise check N` answers for a Vulkan exercise.

use std::fmt;
use std::path::PathBuf;

use super::explain::{self, LayerMessage};
use super::run::Ran;
use super::VulkanExercise;
use crate::check::compare::{Comparison, Tolerance};
use crate::tools::exercise::Images;

/// The outcome of one check.
#[derive(Clone, Debug)]
pub struct VulkanReport {
    /// Which exercise.
    pub exercise: VulkanExercise,
    /// The program that ran.
    pub program: PathBuf,
    /// How it ended, and what it printed.
    pub run: Ran,
    /// The validation layer's errors, each once.
    pub messages: Vec<LayerMessage>,
    /// Its image against the oracle's, when it wrote one.
    pub comparison: Option<Comparison>,
    /// What is wrong besides the layer's messages, one sentence each.
    pub findings: Vec<String>,
    /// The PNGs of an image that differs.
    pub images: Option<Images>,
}

impl VulkanReport {
    /// The report of `run`, with the layer's messages read from its standard error.
    pub fn new(exercise: VulkanExercise, program: PathBuf, run: Ran) -> Self {
        let messages = explain::layer_messages(&run.stderr);
        VulkanReport {
            exercise,
            program,
            run,
            messages,
            comparison: None,
            findings: Vec::new(),
            images: None,
        }
    }

    /// It ended by itself with status 0, the layer said nothing, and the image matches.
    pub fn passed(&self) -> bool {
        self.run.finished_cleanly()
            && self.messages.is_empty()
            && (self.comparison.as_ref()).is_some_and(|c| c.passed(Tolerance::STRICT))
            && self.findings.is_empty()
    }

    /// Every sentence the report says is wrong, for the tests and the summary.
    pub fn problems(&self) -> Vec<String> {
        let mut problems: Vec<String> = self.messages.iter().map(explain::explain).collect();
        if self.run.timed_out {
            problems.push(format!(
                "the program did not end within {} s: it hangs. {}",
                self.exercise.timeout().as_secs(),
                hang_words(&self.exercise, &self.run.stdout)
            ));
        } else if self.run.code.is_none() {
            let why = match self.messages.is_empty() {
                true => "",
                // Undefined behaviour: a driver need not survive what the layer reports.
                false => {
                    ": after a validation error the driver may do anything, so read the \
                           layer's first message"
                }
            };
            problems.push(format!(
                "the program crashed (it was ended by a signal){why}"
            ));
        } else if !self.run.finished_cleanly() && self.messages.is_empty() {
            let error = (self.run.stderr.lines().rev())
                .find(|l| l.starts_with("error: "))
                .unwrap_or("it printed no error");
            problems.push(format!("the program failed ({error})"));
        }
        problems.extend(self.findings.iter().cloned());
        problems
    }
}

/// Why a program of this exercise hangs, with the last line it printed.
fn hang_words(exercise: &VulkanExercise, stdout: &str) -> String {
    let last = stdout.lines().last().unwrap_or("(nothing)");
    let why = match exercise.number {
        14 => {
            "It printed last: \"LAST\". A frame loop that stops for good waits on a fence that \
             nothing will signal: a fence reset and then no submission that carries it (an \
             early return, e.g. when the swapchain is rebuilt) leaves the next wait on that \
             slot waiting forever. Reset the fence only once the frame is sure to be submitted."
        }
        _ => "It printed last: \"LAST\".",
    };
    why.replace("LAST", last)
}

impl fmt::Display for VulkanReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = &self.exercise;
        writeln!(
            f,
            "exercise {} ({}): {}",
            e.number,
            e.title,
            self.program.display()
        )?;
        let ended = match (self.run.timed_out, self.run.code) {
            (true, _) => "killed by the timeout".to_string(),
            (false, Some(code)) => format!("exit status {code}"),
            (false, None) => "ended by a signal".to_string(),
        };
        let errors = self.messages.len();
        writeln!(
            f,
            "  ran {:.1} s, {ended}; the validation layer reported {errors} distinct error(s)",
            self.run.elapsed.as_secs_f64()
        )?;
        if let Some(c) = &self.comparison {
            let verdict = if c.passed(Tolerance::STRICT) {
                "matches"
            } else {
                "differs from"
            };
            writeln!(f, "  the image {verdict} the oracle's: {c}")?;
        }
        for problem in self.problems() {
            writeln!(f, "  - {problem}")?;
        }
        if let Some(images) = &self.images {
            writeln!(f, "  actual:     {}", images.actual.display())?;
            writeln!(f, "  expected:   {}", images.expected.display())?;
            writeln!(f, "  all three:  {}", images.side_by_side.display())?;
        }
        if self.passed() {
            writeln!(
                f,
                "PASS: no validation message, and the image matches the oracle."
            )
        } else {
            writeln!(
                f,
                "FAIL: read the lines above, change the program, and check again."
            )
        }
    }
}
