//! `vkphong bench --cold-start`: whole `vkphong render` processes, timed from outside with
//! cold and then warm shader caches.

use std::time::Instant;

use serde::Serialize;

use super::scratch_dir;
use crate::error::{Error, Result};

/// One `vkphong render` process timed from outside.
#[derive(Clone, Debug, Serialize)]
pub struct ProcessRun {
    /// "cold" (empty Mesa shader cache and pipeline cache) or "warm" (second run).
    pub label: String,
    /// Spawn → exit, ms.
    pub process_wall_ms: f64,
    /// The breakdown the process printed under `timings` with `--json`.
    pub timings: serde_json::Value,
}

/// Runs `exe render --scene sphere` at `width × height` twice with fresh, then warm, caches:
/// Mesa's shader cache (`MESA_SHADER_CACHE_DIR`) and vkphong's pipeline cache
/// (`VKPHONG_CACHE_DIR`), both in a temporary directory.
pub fn cold_start(exe: &std::path::Path, width: u32, height: u32) -> Result<Vec<ProcessRun>> {
    let dir = scratch_dir("cold")?;
    let mut runs = Vec::new();
    for label in ["cold", "warm", "warm"] {
        let start = Instant::now();
        let output = std::process::Command::new(exe)
            .args(["render", "--scene", "sphere", "--json"])
            .args([
                "--width",
                &width.to_string(),
                "--height",
                &height.to_string(),
            ])
            .arg("--out")
            .arg(dir.path().join("cold.png"))
            .env("MESA_SHADER_CACHE_DIR", dir.path().join("mesa"))
            .env("VKPHONG_CACHE_DIR", dir.path().join("vkphong"))
            .env_remove("VKPHONG_VALIDATION")
            .env_remove("VKPHONG_SYNC_VALIDATION")
            .output()
            .map_err(|source| Error::Io {
                path: exe.display().to_string(),
                cause: source,
            })?;
        let process_wall_ms = start.elapsed().as_secs_f64() * 1e3;
        if !output.status.success() {
            return Err(Error::Subprocess {
                command: format!("{} render (the cold-start run)", exe.display()),
                message: String::from_utf8_lossy(&output.stderr)
                    .trim_end()
                    .to_string(),
            });
        }
        let report: serde_json::Value =
            serde_json::from_slice(&output.stdout).unwrap_or(serde_json::Value::Null);
        let timings = report["timings"].clone();
        runs.push(ProcessRun {
            label: label.to_string(),
            process_wall_ms,
            timings,
        });
    }
    Ok(runs)
}
