//! The measurements as text: what `vkphong bench` prints without `--json`.

use super::{AnimationRun, ProcessRun, Report, Row};
use crate::frame_time::FramePhases;

/// The report as a readable table.
pub fn table(report: &Report) -> String {
    let mut out = format!(
        "vkphong bench: {} ({}), {}×{}\n\n",
        report.device, report.driver, report.width, report.height
    );
    out += &format!(
        "{:<12} {:<6} {:>10} {:>10} {:>10} {:>9} {:>9} {:>9} {:>10} {:>10} {:>8}\n",
        "scene",
        "pipe",
        "triangles",
        "submitted",
        "median ms",
        "min ms",
        "record ms",
        "wait ms",
        "CPU ms/fr",
        "GPU ms",
        "÷ clear"
    );
    let floor = report.clear.wall_median_ms;
    for row in std::iter::once(&report.clear).chain(&report.rows) {
        out += &format!(
            "{:<12} {:<6} {:>10} {:>10} {:>10.2} {:>9.2} {:>9} {:>9} {:>10.2} {:>10} {:>8.1}\n",
            row.scene,
            row.shading,
            row.triangles,
            row.drawn_triangles,
            row.wall_median_ms,
            row.wall_min_ms,
            mean_of(row, |phases| phases.record_submit_ms),
            mean_of(row, |phases| phases.fence_wait_ms),
            row.cpu_ms_per_frame,
            row.gpu_median_ms
                .map_or("-".to_string(), |g| format!("{g:.2}")),
            row.wall_median_ms / floor,
        );
    }
    let ratios: Vec<String> = report
        .rows
        .iter()
        .filter(|r| r.shading == "phong")
        .filter_map(|phong| {
            let flat = report
                .rows
                .iter()
                .find(|r| r.scene == phong.scene && r.shading == "flat")?;
            Some(format!(
                "{}: phong/flat {:.2}×, flat/clear {:.2}×",
                phong.scene,
                phong.wall_median_ms / flat.wall_median_ms,
                flat.wall_median_ms / floor
            ))
        })
        .collect();
    if !ratios.is_empty() {
        out += &format!("\n{}\n", ratios.join("\n"));
    }
    if !report.orders.is_empty() {
        out +=
            "\ndrawing order (meshoptimizer; ACMR: vertices shaded per triangle, 16-entry FIFO):\n";
        for order in &report.orders {
            out += &format!(
                "{:<12} {:>9} triangles in {:>6} clusters: ACMR {:.3} as loaded → {:.3} drawn ({:.0} ms at upload)\n",
                order.scene,
                order.triangles,
                order.clusters,
                order.acmr_loaded,
                order.acmr_drawn,
                order.reorder_ms
            );
        }
    }
    if let Some(output) = &report.output {
        out += &format!(
            "\nreadback (copy + map): {:.2} ms; the frame it follows: {:.2} ms\n",
            output.readback_ms, output.frame_ms
        );
        for (name, ms, bytes) in &output.png_encode {
            out += &format!(
                "png encode {name:<7}: {ms:>7.2} ms  ({:.2}× the frame, {} KiB)\n",
                ms / output.frame_ms,
                bytes / 1024
            );
        }
    }
    out
}

/// The cold-start runs as a table.
pub fn cold_start_table(runs: &[ProcessRun]) -> String {
    let mut out = String::from(
        "
vkphong render --scene sphere, as a new process (ms):
",
    );
    let keys = [
        "instance_ms",
        "device_ms",
        "renderer_setup_ms",
        "prepare_ms",
        "first_frame_ms",
        "readback_ms",
        "encode_ms",
        "teardown_ms",
        "total_ms",
    ];
    out += &format!("{:<6} {:>9}", "run", "process");
    for key in keys {
        out += &format!(" {:>10}", key.trim_end_matches("_ms"));
    }
    out += "
";
    for run in runs {
        out += &format!("{:<6} {:>9.1}", run.label, run.process_wall_ms);
        for key in keys {
            let value = run.timings.get(key).and_then(|v| v.as_f64());
            out += &format!(
                " {:>10}",
                value.map_or("-".to_string(), |v| format!("{v:.1}"))
            );
        }
        out += "
";
    }
    out
}

/// The animation comparison as text.
pub fn animation_table(run: &AnimationRun) -> String {
    format!(
        "\nanimation, {} frames to PNG (sphere-20k, fast PNG): serial {:.1} frames/s, overlapped {:.1} frames/s ({:.2}×); identical files: {}\n",
        run.frames,
        run.serial_fps,
        run.overlapped_fps,
        run.overlapped_fps / run.serial_fps,
        run.identical
    )
}

/// A step's mean over the row's frames, or "-" where the row has no breakdown.
fn mean_of(row: &Row, step: fn(&FramePhases) -> f64) -> String {
    row.breakdown.map_or("-".to_string(), |breakdown| {
        format!("{:.2}", step(&breakdown.mean))
    })
}
