//! Frame time in the window next to the offscreen frame time of the same scene and size,
//! measured in one process (the window first: winit wants the main thread).
//!
//! ```text
//! cargo run --release --example window_vs_offscreen -- --width 1920 --height 1080 --frames 300
//! cargo run --release --example window_vs_offscreen -- --width 1920 --height 1080 --frames 150 --rounds 5
//! ```
//!
//! Window frame time: the interval between consecutive `vkQueuePresentKHR`s after the warm-up
//! frames. Offscreen frame time: one `Renderer::render`, which records, submits, waits, and
//! copies the image back to the host (what `vkphong render` does per image). Both as mean and
//! median, and the window frame's host-side steps (fence wait, acquire, record + submit,
//! present: on lavapipe the present waits for the frame and copies it to the X server).

use std::time::Instant;

use clap::Parser;
use vkphong::tools::cli::{named, SceneArgs};
use vkphong::vulkan::swapchain::PresentMode;
use vkphong::window::{Process, WindowOptions, WARMUP_FRAMES};
use vkphong::{ContextOptions, Renderer};

#[derive(Parser)]
struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Width of the window's drawable area and of the offscreen image.
    #[arg(long, default_value_t = 800)]
    width: u32,
    /// Height of both.
    #[arg(long, default_value_t = 600)]
    height: u32,
    /// Frames to time in each path (after the warm-up frames).
    #[arg(long, default_value_t = 300)]
    frames: u64,
    /// The window's present mode.
    #[arg(long, value_parser = named::<PresentMode>(), default_value = "fifo")]
    present_mode: PresentMode,
    /// Without the parameter panel (the offscreen render never has it).
    #[arg(long)]
    no_ui: bool,
    /// Measure this many times, each in a fresh process (winit allows one event loop per
    /// process), and print the median of the rounds' window/offscreen ratios: on a shared
    /// machine one round can be an outlier.
    #[arg(long, default_value_t = 1)]
    rounds: u32,
}

fn main() -> anyhow::Result<()> {
    let started = Instant::now();
    // As the vkphong binary does, for both paths measured here.
    vkphong::tools::process::keep_freed_heap_memory();
    let args = Args::parse();
    if args.rounds > 1 {
        return rounds(args.rounds);
    }
    let mut options = WindowOptions::new(args.scene.build()?);
    options.mesh_source = args.scene.mesh_source();
    options.sphere = args.scene.sphere();
    (options.width, options.height) = (args.width, args.height);
    options.present_mode = args.present_mode;
    options.context = ContextOptions::default();
    options.panel = !args.no_ui;
    options.frames = Some(args.frames + WARMUP_FRAMES as u64 + 1);
    let report = vkphong::window::run_with(options, Process::new(started, None))?;
    let steady = report.stats.frame_intervals_ms.get(WARMUP_FRAMES..);
    let window_ms = Times::of(steady.unwrap_or_default().to_vec());
    let phases = report
        .stats
        .frame_phases
        .get(WARMUP_FRAMES..)
        .unwrap_or_default()
        .to_vec();
    let startup_ms = report
        .stats
        .startup_to_first_present
        .map_or(f64::NAN, |d| d.as_secs_f64() * 1e3);

    let scene = args.scene.build()?;
    let mut renderer = Renderer::new(&ContextOptions::default())?;
    for _ in 0..WARMUP_FRAMES {
        renderer.render(&scene, args.width, args.height)?;
    }
    let mut offscreen = Vec::new();
    for _ in 0..args.frames {
        let start = Instant::now();
        renderer.render(&scene, args.width, args.height)?;
        offscreen.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let offscreen_ms = Times::of(offscreen);
    drop(renderer);

    println!(
        "{}x{} {} triangles, {} frames each, present mode {:?}",
        args.width,
        args.height,
        scene.mesh.triangle_count(),
        args.frames,
        args.present_mode
    );
    println!("window:    {window_ms}");
    println!("offscreen: {offscreen_ms}");
    println!(
        "ratio window/offscreen: mean {:.3}, median {:.3}",
        window_ms.mean / offscreen_ms.mean,
        window_ms.median / offscreen_ms.median
    );
    let median_of = |f: fn(&vkphong::window::FramePhases) -> f64| {
        Times::of(phases.iter().map(f).collect()).median
    };
    println!(
        "window frame, median per step: fence wait {:.3} ms, acquire {:.3} ms, record + submit {:.3} ms, present {:.3} ms",
        median_of(|p| p.fence_wait_ms),
        median_of(|p| p.acquire_ms),
        median_of(|p| p.record_submit_ms),
        median_of(|p| p.present_ms),
    );
    println!("startup to first presented frame: {startup_ms:.1} ms");
    Ok(())
}

/// Runs this program `count` times with `--rounds 1` and the same other arguments, shows each
/// round's output, then the median of the median ratios.
fn rounds(count: u32) -> anyhow::Result<()> {
    let mut forwarded: Vec<String> = Vec::new();
    let mut arguments = std::env::args().skip(1);
    while let Some(argument) = arguments.next() {
        if argument == "--rounds" {
            arguments.next();
        } else if !argument.starts_with("--rounds=") {
            forwarded.push(argument);
        }
    }
    let mut ratios = Vec::new();
    for round in 1..=count {
        let output = std::process::Command::new(std::env::current_exe()?)
            .args(&forwarded)
            .args(["--rounds", "1"])
            .output()?;
        let stdout = String::from_utf8_lossy(&output.stdout);
        anyhow::ensure!(
            output.status.success(),
            "round {round} failed: {}{}",
            stdout,
            String::from_utf8_lossy(&output.stderr)
        );
        println!("round {round}:\n{stdout}");
        let ratio = stdout
            .lines()
            .find_map(|line| line.strip_prefix("ratio window/offscreen: "))
            .and_then(|rest| rest.rsplit("median ").next())
            .and_then(|median| median.trim().parse::<f64>().ok())
            .ok_or_else(|| anyhow::anyhow!("round {round}: no ratio line in its output"))?;
        ratios.push(ratio);
    }
    let listed: Vec<String> = ratios.iter().map(|r| format!("{r:.3}")).collect();
    let median = Times::of(ratios).median;
    println!(
        "median window/offscreen ratio over {count} rounds: {median:.3} (rounds: {})",
        listed.join(", ")
    );
    Ok(())
}

/// Mean and median of frame times in milliseconds. The median shrugs off the frames that
/// another process on the same CPU cores stretched.
struct Times {
    mean: f64,
    median: f64,
}

impl Times {
    fn of(mut ms: Vec<f64>) -> Self {
        ms.sort_by(f64::total_cmp);
        let mean = ms.iter().sum::<f64>() / ms.len().max(1) as f64;
        let median = ms.get(ms.len() / 2).copied().unwrap_or(f64::NAN);
        Self { mean, median }
    }
}

impl std::fmt::Display for Times {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "mean {:7.3} ms ({:6.1} fps), median {:7.3} ms ({:6.1} fps)",
            self.mean,
            1000.0 / self.mean,
            self.median,
            1000.0 / self.median
        )
    }
}
