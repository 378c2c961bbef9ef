//! The exit status: what a script reads from `vkphong`, one number per kind of outcome
//! (`args::EXIT_CODES` prints the table in `--help`, docs/cli.md repeats it).

use std::process::ExitCode;

use vkphong::error::Fault;
use vkphong::Error;

/// The outcomes a script can tell apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Done: everything asked for was written or printed.
    Done = 0,
    /// A check failed: an exercise not solved (a Vulkan exercise's program that does not
    /// compile included), validation errors counted during the run.
    CheckFailed = 1,
    /// The command line is wrong (clap exits with this code itself), or a file or value it
    /// names: a mesh that does not parse, an unwritable output, a value out of range.
    Usage = 2,
    /// No display to open the window on: `vkphong render` still works.
    NoDisplay = 3,
    /// No Vulkan here: no loader, no device the renderer can use, no validation layer.
    NoVulkan = 4,
    /// The run failed on the way: a Vulkan call, the GPU, or vkphong itself.
    Failed = 5,
}

impl From<Status> for ExitCode {
    fn from(status: Status) -> Self {
        ExitCode::from(status as u8)
    }
}

/// The binary's own failures that are not the library's [`Error`]s.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// A check did not pass; the message says which and what to do.
    #[error("{0}")]
    Check(String),
    /// An option's value that only the command itself can judge.
    #[error("{0}")]
    Usage(String),
}

/// The status that `error`, ending the program, exits with.
pub fn status_of(error: &anyhow::Error) -> Status {
    if let Some(failure) = error.downcast_ref::<Failure>() {
        return match failure {
            Failure::Check(_) => Status::CheckFailed,
            Failure::Usage(_) => Status::Usage,
        };
    }
    match error.downcast_ref::<Error>() {
        Some(error) => status_of_library_error(error),
        None => Status::Failed,
    }
}

fn status_of_library_error(error: &Error) -> Status {
    match error {
        Error::NoDisplay(_) => Status::NoDisplay,
        // A student's program that does not compile has not solved its exercise.
        Error::ProgramDoesNotBuild { .. } => Status::CheckFailed,
        Error::NoLoader(_)
        | Error::NoDevice
        | Error::NoValidationLayer
        | Error::Unsupported { .. } => Status::NoVulkan,
        _ if error.fault() == Fault::Input => Status::Usage,
        _ => Status::Failed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_of_error_has_its_status() {
        let status = |error: Error| status_of(&anyhow::Error::new(error));
        assert_eq!(status(Error::NoDisplay("x".into())), Status::NoDisplay);
        assert_eq!(status(Error::NoDevice), Status::NoVulkan);
        assert_eq!(status(Error::NoLoader("x".into())), Status::NoVulkan);
        assert_eq!(status(Error::NoValidationLayer), Status::NoVulkan);
        assert_eq!(status(Error::InvalidInput("x".into())), Status::Usage);
        let lost = Error::DeviceLost {
            call: "vkQueueSubmit",
        };
        assert_eq!(status(lost), Status::Failed);
        assert_eq!(status(Error::Internal("x")), Status::Failed);
        let subprocess = Error::Subprocess {
            command: "cargo metadata".into(),
            message: "x".into(),
        };
        assert_eq!(status(subprocess), Status::Failed);
        let not_built = Error::ProgramDoesNotBuild {
            command: "cargo build".into(),
        };
        assert_eq!(status(not_built), Status::CheckFailed);
        let check = anyhow::Error::new(Failure::Check("x".into()));
        assert_eq!(status_of(&check), Status::CheckFailed);
        // Context added on the way keeps the status of the error underneath.
        let wrapped = anyhow::Error::new(Error::NoDevice).context("while starting");
        assert_eq!(status_of(&wrapped), Status::NoVulkan);
        assert_eq!(status_of(&anyhow::anyhow!("x")), Status::Failed);
    }
}
