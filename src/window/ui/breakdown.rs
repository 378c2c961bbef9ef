//! The panel's frame breakdown: where the last quarter second's frames spent their time,
//! step by step, in the words of the frame the student just read about
//! (`presenter/frame.rs`): record + submit, fence wait, acquire, present; the panel's own
//! egui run; what no step accounts for; the GPU's time from timestamps; the triangles.
//!
//! Owns nothing. The numbers are a [`FrameBreakdown`], the type `vkphong bench` reports its
//! frames with; the host steps and "other" add up to the frame time, and the GPU time runs
//! alongside them (the GPU draws one frame while the host records the next).

use egui::{Grid, RichText, Ui};

use crate::frame_time::FrameBreakdown;

/// The rows of the breakdown: label, milliseconds (`None`: not measured), and what the step is.
pub fn rows(breakdown: &FrameBreakdown) -> Vec<(&'static str, Option<f64>, &'static str)> {
    let mean = &breakdown.mean;
    vec![
        (
            "record + submit",
            Some(mean.record_submit_ms),
            "CPU: writing the uniforms, recording the command buffer, vkQueueSubmit2",
        ),
        (
            "fence wait",
            Some(mean.fence_wait_ms),
            "CPU blocked in vkWaitForFences until this frame slot's previous frame is done, \
             then reading its timestamps",
        ),
        (
            "acquire",
            Some(mean.acquire_ms),
            "vkAcquireNextImageKHR: the next swapchain image to draw into",
        ),
        (
            "present",
            Some(mean.present_ms),
            "vkQueuePresentKHR: hands the image to the window system (lavapipe copies it \
             to the X server inside this call)",
        ),
        (
            "panel (egui)",
            Some(mean.panel_ms),
            "this panel: running its widgets and tessellating them, when what it shows changed",
        ),
        (
            "other",
            Some(breakdown.other_ms()),
            "the frame time no step above accounts for: window events, bookkeeping",
        ),
        (
            "GPU (timestamps)",
            mean.gpu_ms,
            "between two timestamps around the frame's commands; the GPU works while the \
             CPU records the next frame, so this overlaps the steps above",
        ),
    ]
}

/// The frame time, its steps in a grid, and the triangle counts.
pub fn show(ui: &mut Ui, breakdown: &FrameBreakdown) {
    let measured = breakdown.frames > 0 && breakdown.frame_ms > 0.0;
    let fps = if measured {
        format!("{:.0} fps", 1e3 / breakdown.frame_ms)
    } else {
        "– fps".to_string()
    };
    ui.label(format!(
        "frame time {} ({fps})",
        ms(measured.then_some(breakdown.frame_ms))
    ));
    Grid::new("vkphong-frame-breakdown")
        .num_columns(3)
        .spacing([12.0, 2.0])
        .show(ui, |ui| {
            for (label, value, meaning) in rows(breakdown) {
                ui.label(label).on_hover_text(meaning);
                let value = value.filter(|_| measured);
                ui.label(ms(value));
                let share = value.map_or(String::new(), |value| {
                    format!("{:.0} %", 100.0 * value / breakdown.frame_ms)
                });
                ui.label(RichText::new(share).weak());
                ui.end_row();
            }
        });
    let triangles = breakdown.triangles;
    ui.label(format!(
        "triangles {} in the mesh, {} submitted",
        thousands(triangles.mesh),
        thousands(triangles.submitted)
    ))
    .on_hover_text(
        "submitted: in the draw calls, after cluster culling left out the clusters that \
         face away from the camera; back-face culling then discards more",
    );
}

/// Milliseconds with two decimals, or a dash.
fn ms(value: Option<f64>) -> String {
    value.map_or("– ms".to_string(), |ms| format!("{ms:.2} ms"))
}

/// `n` with thin spaces between groups of three digits: 1 234 567.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, digit) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push('\u{2009}');
        }
        out.push(digit);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame_time::{FramePhases, Triangles};

    #[test]
    fn thousands_groups_digits() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1\u{2009}000");
        assert_eq!(thousands(1_234_567), "1\u{2009}234\u{2009}567");
    }

    /// Every step of the frame is a row, with its own number, and the host rows add up to
    /// the frame time.
    #[test]
    fn the_rows_are_the_steps_and_the_host_rows_add_up_to_the_frame() {
        let phases = FramePhases {
            record_submit_ms: 1.0,
            fence_wait_ms: 2.0,
            acquire_ms: 3.0,
            present_ms: 4.0,
            panel_ms: 5.0,
            gpu_ms: Some(6.0),
        };
        let breakdown = FrameBreakdown::of([(20.0, &phases)], Triangles::default());
        let rows = rows(&breakdown);
        let values: Vec<Option<f64>> = rows.iter().map(|row| row.1).collect();
        let expected = [1.0, 2.0, 3.0, 4.0, 5.0, 5.0, 6.0].map(Some);
        assert_eq!(values, expected);
        let host: f64 = rows[..6].iter().filter_map(|row| row.1).sum();
        assert_eq!(host, breakdown.frame_ms);
    }
}
