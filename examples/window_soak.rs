//! A scripted window soak: `vkphong window` for FRAMES frames of random input (keys, drags,
//! wheel), then a resize storm with minimises (0×0), while this program rewrites the phong
//! fragment shader in the window's `--shader-dir` every 2 s, alternately broken and
//! valid, so live reload fails and recovers again and again (and 1% of the keys are `R`,
//! reload now). It samples the window's resident
//! memory (`/proc/PID/statm`) and reads its summary line.
//!
//! ```text
//! cargo build && xvfb-run -a cargo run --example window_soak [FRAMES] [RESIZES] [SEED] [MS]
//! ```
//!
//! Defaults: 10,000 frames, 200 resizes, seed 1, a shader rewrite every 2,000 ms. It exits with 1 unless the window ends
//! normally with 0 validation errors and 0 leaked allocations. It finds the `vkphong` binary
//! next to its own folder (`target/<profile>/`), so build that first.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

/// The keys a user might press (no Esc, which quits, no P, which writes screenshots, and R,
/// reload, only now and then: each reload compiles three shaders and rebuilds pipelines).
const KEYS: [&str; 22] = [
    "1", "2", "3", "4", "+", "-", "a", "d", "w", "s", "q", "e", "n", "c", "g", "v", "left",
    "right", "up", "down", "pageup", "pagedown",
];

/// SplitMix64: a small deterministic generator, so a seed repeats a run.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// One `--keys` token per frame: mostly keys, some drags and wheel notches.
fn random_keys(frames: usize, random: &mut Random) -> String {
    // One command-line argument holds at most 128 KiB on Linux: a longer run gets input for
    // its first ~20,000 frames only.
    let mut length = 0;
    let tokens: Vec<String> = (0..frames)
        .map(|_| match random.below(100) {
            0 => "r".to_string(),
            1..=10 => format!(
                "drag:{}:{}",
                random.below(81) as i64 - 40,
                random.below(81) as i64 - 40
            ),
            11..=20 => format!("wheel:{}", random.below(7) as i64 - 3),
            _ => KEYS[random.below(KEYS.len() as u64) as usize].to_string(),
        })
        .take_while(|token| {
            length += token.len() + 1;
            length < 120_000
        })
        .collect();
    tokens.join(",")
}

fn resident_mib(pid: u32) -> Option<f64> {
    let statm = std::fs::read_to_string(format!("/proc/{pid}/statm")).ok()?;
    let pages: f64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    #[cfg(unix)]
    // SAFETY: sysconf only reads a system constant.
    let page_size = unsafe { libc::sysconf(libc::_SC_PAGESIZE) } as f64;
    // Linux only, like /proc: elsewhere the size reads as not measured.
    #[cfg(not(unix))]
    let page_size = f64::NAN;
    Some(pages * page_size / (1024.0 * 1024.0))
}

/// A copy of the repository's shaders to edit, so the checkout's own are never touched.
fn scratch_shaders() -> std::io::Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("vkphong-soak-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    // The GLSL files; not shaders/spirv/, the SPIR-V the package ships.
    for entry in std::fs::read_dir(shaders)? {
        let path = entry?.path();
        if path.is_file() {
            std::fs::copy(&path, dir.join(path.file_name().unwrap_or_default()))?;
        }
    }
    Ok(dir)
}

fn argument(index: usize, default: u64) -> Result<u64, String> {
    match std::env::args().nth(index) {
        Some(text) => text
            .parse()
            .map_err(|_| format!("argument {index} must be a whole number, got {text:?}")),
        None => Ok(default),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(error) => {
            eprintln!("window_soak: error: {error}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, String> {
    let frames = argument(1, 10_000)? as usize;
    let resizes = argument(2, 200)?;
    let seed = argument(3, 1)?;
    let rewrite_every = Duration::from_millis(argument(4, 2_000)?);
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let binary = exe
        .parent()
        .and_then(Path::parent)
        .map(|dir| dir.join("vkphong"))
        .filter(|path| path.exists())
        .ok_or("no vkphong binary next to target/<profile>/examples; run `cargo build` first")?;
    let shaders = scratch_shaders().map_err(|e| format!("copying the shaders: {e}"))?;
    let shader = shaders.join("phong.frag");
    let valid = std::fs::read_to_string(&shader).map_err(|e| e.to_string())?;
    let broken = format!("{valid}\nthis is not GLSL;\n");

    let keys = random_keys(frames, &mut Random(seed));
    let frame_count = frames + resizes as usize;
    // WINDOW_SOAK_WRAP="heaptrack -o FILE" runs the window under another program (the
    // resident figures are then that program's, not the window's).
    let wrap = std::env::var("WINDOW_SOAK_WRAP").unwrap_or_default();
    let mut wrap = wrap.split_whitespace();
    let mut child = match wrap.next() {
        Some(program) => {
            let mut command = Command::new(program);
            command.args(wrap).arg(binary);
            command
        }
        None => Command::new(binary),
    };
    let mut child = child
        .args(["window", "--validate", "--width", "320", "--height", "240"])
        .args(["--frames", &frame_count.to_string(), "--keys", &keys])
        .args([
            "--resize-storm",
            &resizes.to_string(),
            "--seed",
            &seed.to_string(),
        ])
        .arg("--shader-dir")
        .arg(&shaders)
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("starting vkphong window: {e}"))?;
    let pid = child.id();
    let started = Instant::now();
    let (mut samples, mut writes) = (Vec::new(), 0u32);
    let mut last_write = Instant::now();
    while child.try_wait().map_err(|e| e.to_string())?.is_none() {
        std::thread::sleep(Duration::from_millis(50));
        if last_write.elapsed() >= rewrite_every {
            let source = if writes.is_multiple_of(2) {
                &broken
            } else {
                &valid
            };
            if std::fs::write(&shader, source).is_ok() {
                writes += 1;
            }
            last_write = Instant::now();
        }
        // A process that has exited but not been reaped reports 0 pages.
        if let Some(mib) = resident_mib(pid).filter(|&mib| mib > 0.0) {
            samples.push((started.elapsed().as_secs_f64(), mib));
        }
    }
    let output = child.wait_with_output().map_err(|e| e.to_string())?;
    let _ = std::fs::remove_dir_all(&shaders);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let summary = stderr
        .lines()
        .find_map(|line| line.strip_prefix("vkphong: summary "))
        .unwrap_or("(none)");
    let field = |name: &str| {
        summary
            .split_whitespace()
            .find_map(|pair| pair.strip_prefix(&format!("{name}=")))
            .unwrap_or("?")
            .to_string()
    };
    let inputs = keys.split(',').count();
    println!(
        "window_soak: seed {seed}: {frame_count} frames, {inputs} of them with random input, \
         then {resizes} resizes"
    );
    println!("window_soak: {writes} shader rewrites (alternately broken and valid)");
    println!("window_soak: summary {summary}");
    // The first second is start-up (device, pipelines, first JIT): compare from then on.
    let steady: Vec<f64> = samples
        .iter()
        .filter(|(t, _)| *t >= 1.0)
        .map(|s| s.1)
        .collect();
    let timeline: Vec<String> = (0..=10)
        .filter_map(|tenth| samples.get((samples.len().saturating_sub(1)) * tenth / 10))
        .map(|(t, mib)| format!("{t:.0}s:{mib:.0}"))
        .collect();
    println!("window_soak: resident MiB over time {}", timeline.join(" "));
    if let (Some(first), Some(last)) = (steady.first(), steady.last()) {
        let max = steady.iter().copied().fold(f64::MIN, f64::max);
        println!(
            "window_soak: resident {first:.1} MiB after 1 s, {last:.1} MiB at the end, max \
             {max:.1} MiB ({} samples over {:.1} s)",
            steady.len(),
            started.elapsed().as_secs_f64()
        );
    }
    let clean = output.status.success()
        && field("validation_errors") == "0"
        && field("leaked_allocations") == "0";
    if !clean {
        eprintln!("window_soak: the window did not end cleanly:\n{stderr}");
    }
    Ok(clean)
}
