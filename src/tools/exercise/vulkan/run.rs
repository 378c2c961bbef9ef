//! Building the student's program with cargo and running it with a timeout.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::error::{Error, Result};

/// `cargo build --release --example NAME` in `root`: the release profile, so the program
/// reuses the dependencies `make render` and `make test` built. Cargo's progress and compiler
/// messages go straight to standard error as it builds (a first build takes minutes; the
/// student reads the errors there). Returns the program's path,
/// `TARGET/release/examples/NAME`, the target folder as cargo reports it.
pub fn build(root: &Path, example: &str) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let command = format!("cargo build --release --example {example}");
    log::info!("building your program: {command}");
    let status = Command::new(&cargo)
        .args(["build", "--release", "--example", example])
        .current_dir(root)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .status()
        .map_err(|cause| Error::Io {
            path: "cargo".into(),
            cause,
        })?;
    if !status.success() {
        return Err(Error::ProgramDoesNotBuild { command });
    }
    Ok(target_dir(root, &cargo)?
        .join("release/examples")
        .join(example))
}

/// The target folder of the package at `root`: `cargo metadata` knows where
/// `CARGO_TARGET_DIR` or a config file put it.
fn target_dir(root: &Path, cargo: &std::ffi::OsStr) -> Result<PathBuf> {
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(root)
        .output()
        .map_err(|cause| Error::Io {
            path: "cargo metadata".into(),
            cause,
        })?;
    let failed = |message: String| Error::Subprocess {
        command: "cargo metadata".into(),
        message,
    };
    if !output.status.success() {
        return Err(failed(format!(
            "{}: {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim_end()
        )));
    }
    let metadata: serde_json::Value =
        serde_json::from_slice(&output.stdout).map_err(|e| failed(e.to_string()))?;
    match metadata["target_directory"].as_str() {
        Some(dir) => Ok(PathBuf::from(dir)),
        None => Err(failed("no target_directory in its output".into())),
    }
}

/// How a run ended.
#[derive(Clone, Debug)]
pub struct Ran {
    /// The exit code; `None` when the run was killed (the timeout) or ended by a signal.
    pub code: Option<i32>,
    /// Whether the timeout ended it.
    pub timed_out: bool,
    /// How long it ran.
    pub elapsed: Duration,
    /// What it printed to standard output.
    pub stdout: String,
    /// What it printed to standard error: the layer's messages among it.
    pub stderr: String,
}

impl Ran {
    /// Exit code 0, not killed.
    pub fn finished_cleanly(&self) -> bool {
        self.code == Some(0) && !self.timed_out
    }
}

/// Runs `program` with `args`, killing it after `timeout`; both output streams are read as
/// it runs, so a chatty layer cannot block it on a full pipe.
pub fn run(program: &Path, args: &[String], timeout: Duration) -> Result<Ran> {
    let io_error = |cause| Error::Io {
        path: program.display().to_string(),
        cause,
    };
    let start = Instant::now();
    let mut child = Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(io_error)?;
    let drain = |stream: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut stream) = stream {
                let _ = stream.read_to_end(&mut bytes);
            }
            String::from_utf8_lossy(&bytes).into_owned()
        })
    };
    let stdout = drain(
        child
            .stdout
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    );
    let stderr = drain(
        child
            .stderr
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    );
    let (status, timed_out) = loop {
        if let Some(status) = child.try_wait().map_err(io_error)? {
            break (Some(status), false);
        }
        if start.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            break (None, true);
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ok(Ran {
        code: status.and_then(|s| s.code()),
        timed_out,
        elapsed: start.elapsed(),
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    })
}
