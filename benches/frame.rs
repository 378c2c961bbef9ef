//! `cargo bench`: the steady-state frame of `vkphong bench`, compared with the last run.
//!
//! Measures the sphere-20k and fullscreen scenes with the Phong pipeline at 1920×1080 (clear +
//! draw, submit, wait; no readback) and prints each median next to the previous run's,
//! stored in `target/vkphong-bench/baseline.json`, so a regression shows as a percentage.
//! `VKPHONG_BENCH_FRAMES` sets the number of timed frames (default 30).

use std::collections::BTreeMap;
use std::path::PathBuf;

use vkphong::renderer::FrameWork;
use vkphong::shaders::FragmentShader;
use vkphong::tools::bench::{self, BenchOptions, BenchScene};
use vkphong::{ContextOptions, Renderer};

fn main() -> anyhow::Result<()> {
    // As `vkphong bench` does: the same malloc settings, the same numbers.
    vkphong::tools::process::keep_freed_heap_memory();
    // `cargo bench` passes `--bench`; `cargo test` runs benches only with `--benches`.
    let frames = std::env::var("VKPHONG_BENCH_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    let options = BenchOptions {
        frames,
        ..BenchOptions::default()
    };
    let mut renderer = Renderer::new(&ContextOptions {
        validation: false,
        ..ContextOptions::from_env()
    })?;
    let baseline_path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("vkphong-bench")
        .join("baseline.json");
    let baseline: BTreeMap<String, f64> = std::fs::read(&baseline_path)
        .ok()
        .and_then(|bytes| serde_json::from_slice(&bytes).ok())
        .unwrap_or_default();
    let mut results = BTreeMap::new();
    let aspect = options.width as f32 / options.height as f32;
    for kind in [BenchScene::Sphere20k, BenchScene::Fullscreen] {
        let scene = kind.build(aspect)?;
        let work = FrameWork::Draw(FragmentShader::Phong);
        let row = bench::measure(
            &mut renderer,
            kind.name(),
            &scene,
            work,
            &options,
            &mut || {},
        )?;
        let name = format!("{}/phong/{}x{}", kind.name(), options.width, options.height);
        let change = baseline
            .get(&name)
            .map(|old| {
                format!(
                    "{:+.1}% vs {old:.2} ms",
                    (row.wall_median_ms / old - 1.0) * 100.0
                )
            })
            .unwrap_or_else(|| "no baseline yet".to_string());
        println!(
            "{name:<28} median {:>7.2} ms  min {:>7.2} ms  GPU {:>7} ms  ({change})",
            row.wall_median_ms,
            row.wall_min_ms,
            row.gpu_median_ms.map_or("-".into(), |g| format!("{g:.2}")),
        );
        results.insert(name, row.wall_median_ms);
    }
    let teardown = renderer.shutdown();
    anyhow::ensure!(teardown.leaked_allocations == 0, "leaked GPU allocations");
    if let Some(dir) = baseline_path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&baseline_path, serde_json::to_vec_pretty(&results)?)?;
    Ok(())
}
