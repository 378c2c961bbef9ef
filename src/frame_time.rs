//! Where a frame's time goes: one clock, one record of a frame's steps and one way of
//! averaging them, for `vkphong bench` (the offscreen renderer's frames) and the window (its
//! panel, title and summary line) alike.
//!
//! A frame, seen from the host, is a sequence of steps, each timed by one
//! [`PhaseClock::lap`], back to back, so that the steps add up to the frame:
//!
//! ```text
//! offscreen (Renderer::frame):  record + submit → fence wait (for this frame)
//! window (Presenter::draw_frame): fence wait (this slot's previous frame) → acquire
//!                                 → record + submit → present
//! ```
//!
//! The window's frame also runs the parameter panel (egui) before it draws, and the event
//! loop between two frames; what is not one of the timed steps is the breakdown's
//! [`FrameBreakdown::other_ms`]. The GPU's own time comes from two timestamps around the
//! frame's commands (`vulkan::timestamps`): the GPU works while the host records the next
//! frame or waits, so that time overlaps the host's steps and is not one of the parts.

use std::time::Instant;

use serde::Serialize;

use crate::mesh::clusters::IndexRange;

/// Milliseconds between successive [`PhaseClock::lap`]s.
#[derive(Clone, Copy, Debug)]
pub struct PhaseClock(Instant);

impl PhaseClock {
    /// A clock whose first lap starts now.
    pub fn start() -> Self {
        Self(Instant::now())
    }

    /// Time since the previous lap (or the start), in milliseconds.
    pub fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let ms = (now - self.0).as_secs_f64() * 1e3;
        self.0 = now;
        ms
    }
}

/// One frame's steps, milliseconds of host time (and the GPU's, from timestamps). A step the
/// frame does not have (offscreen: acquire, present, the panel) is 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FramePhases {
    /// Uniforms, recording the command buffer, `vkQueueSubmit2`.
    pub record_submit_ms: f64,
    /// `vkWaitForFences`: offscreen on this frame, in the window on the frame slot's previous
    /// frame, before its command buffer and uniforms are used again; then reading that
    /// frame's timestamps (`vkGetQueryPoolResults`, which waits for them to be available).
    pub fence_wait_ms: f64,
    /// `vkAcquireNextImageKHR`.
    pub acquire_ms: f64,
    /// `vkQueuePresentKHR` (plus the screenshot's readback, on a screenshot frame). On
    /// lavapipe this includes waiting for the frame to be rendered and copying it to the X
    /// server: its software presentation does both inside the call.
    pub present_ms: f64,
    /// The window's parameter panel: running egui's widgets and tessellating them.
    pub panel_ms: f64,
    /// GPU time between the frame's first and last command, from timestamps (`None` when the
    /// queue has no timestamps, or they were not written). In the window this is the frame
    /// slot's previous frame, read once its fence has signalled.
    pub gpu_ms: Option<f64>,
}

impl FramePhases {
    /// The host steps' sum: everything but the GPU time, which overlaps them.
    pub fn host_ms(&self) -> f64 {
        self.record_submit_ms
            + self.fence_wait_ms
            + self.acquire_ms
            + self.present_ms
            + self.panel_ms
    }
}

/// How many triangles a frame had and gave to the pipeline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Triangles {
    /// The mesh's triangles.
    pub mesh: usize,
    /// Triangles in the draw calls: fewer than `mesh` when cluster culling left out clusters
    /// that face away from the camera (the pipeline's back-face culling then discards more).
    pub submitted: usize,
}

impl Triangles {
    /// The counts for a mesh of `index_count` indices drawn as `ranges` (`None`: whole), the
    /// index ranges of the draw calls (`GpuMesh::cull_clusters`'s answer).
    pub fn of(index_count: u32, ranges: Option<&[IndexRange]>) -> Self {
        let submitted = ranges.map_or(index_count, |ranges| ranges.iter().map(|r| r.count).sum());
        Self {
            mesh: index_count as usize / 3,
            submitted: submitted as usize / 3,
        }
    }
}

/// The mean of a run of frames: the frame time, the mean of each step, the last frame's
/// triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FrameBreakdown {
    /// Frames averaged.
    pub frames: usize,
    /// Mean frame time: present to present in the window, the frame call offscreen.
    pub frame_ms: f64,
    /// Mean of each step; `gpu_ms` over the frames that have it.
    pub mean: FramePhases,
    /// The last frame's triangles.
    pub triangles: Triangles,
}

impl FrameBreakdown {
    /// The mean of `frames`, each its frame time and its steps; `triangles` of the last one.
    pub fn of<'a>(
        frames: impl IntoIterator<Item = (f64, &'a FramePhases)>,
        triangles: Triangles,
    ) -> Self {
        let mut sum = FramePhases::default();
        let (mut count, mut frame_ms, mut gpu_ms, mut gpu_count) = (0usize, 0.0, 0.0, 0usize);
        for (ms, phases) in frames {
            count += 1;
            frame_ms += ms;
            sum.record_submit_ms += phases.record_submit_ms;
            sum.fence_wait_ms += phases.fence_wait_ms;
            sum.acquire_ms += phases.acquire_ms;
            sum.present_ms += phases.present_ms;
            sum.panel_ms += phases.panel_ms;
            if let Some(gpu) = phases.gpu_ms {
                gpu_ms += gpu;
                gpu_count += 1;
            }
        }
        if count == 0 {
            return Self {
                triangles,
                ..Self::default()
            };
        }
        let n = count as f64;
        let mean = FramePhases {
            record_submit_ms: sum.record_submit_ms / n,
            fence_wait_ms: sum.fence_wait_ms / n,
            acquire_ms: sum.acquire_ms / n,
            present_ms: sum.present_ms / n,
            panel_ms: sum.panel_ms / n,
            gpu_ms: (gpu_count > 0).then(|| gpu_ms / gpu_count as f64),
        };
        Self {
            frames: count,
            frame_ms: frame_ms / n,
            mean,
            triangles,
        }
    }

    /// The frame time no step accounts for: in the window the event loop between frames and
    /// the frame's own bookkeeping; offscreen only the clock's overhead.
    pub fn other_ms(&self) -> f64 {
        self.frame_ms - self.mean.host_ms()
    }
}

/// The median of `values` (sorted in place); NaN when there are none.
pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    if values.len() % 2 == 1 {
        values[mid]
    } else {
        (values[mid - 1] + values[mid]) / 2.0
    }
}

/// User + system CPU time of the whole process (every thread, the driver's too), ms.
/// Unix only (`getrusage`); elsewhere NaN, and the tables show `NaN` for it.
#[cfg(unix)]
pub fn process_cpu_ms() -> f64 {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: getrusage writes a rusage into the pointer we pass; RUSAGE_SELF is valid.
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, usage.as_mut_ptr()) } == 0;
    if !ok {
        return f64::NAN;
    }
    // SAFETY: getrusage succeeded, so the struct is initialised.
    let usage = unsafe { usage.assume_init() };
    let ms = |t: libc::timeval| t.tv_sec as f64 * 1e3 + t.tv_usec as f64 / 1e3;
    ms(usage.ru_utime) + ms(usage.ru_stime)
}

/// User + system CPU time of the whole process: not measured on this platform (NaN).
#[cfg(not(unix))]
pub fn process_cpu_ms() -> f64 {
    f64::NAN
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn the_breakdown_is_the_mean_of_each_step_and_gpu_time_only_where_measured() {
        let a = FramePhases {
            record_submit_ms: 1.0,
            fence_wait_ms: 2.0,
            acquire_ms: 0.5,
            present_ms: 3.0,
            panel_ms: 0.5,
            gpu_ms: Some(4.0),
        };
        let b = FramePhases {
            record_submit_ms: 3.0,
            gpu_ms: None,
            ..a
        };
        let triangles = Triangles {
            mesh: 10,
            submitted: 6,
        };
        let breakdown = FrameBreakdown::of([(8.0, &a), (10.0, &b)], triangles);
        assert_eq!(breakdown.frames, 2);
        assert_eq!(breakdown.frame_ms, 9.0);
        assert_eq!(breakdown.mean.record_submit_ms, 2.0);
        assert_eq!(breakdown.mean.fence_wait_ms, 2.0);
        // Only `a` has a GPU time: the mean is its, not half of it.
        assert_eq!(breakdown.mean.gpu_ms, Some(4.0));
        assert_eq!(breakdown.mean.host_ms(), 8.0);
        assert_eq!(breakdown.other_ms(), 1.0);
        assert_eq!(breakdown.triangles, triangles);
        let empty = FrameBreakdown::of([], triangles);
        assert_eq!(
            (empty.frames, empty.frame_ms, empty.mean.gpu_ms),
            (0, 0.0, None)
        );
    }

    #[test]
    fn triangles_submitted_are_the_ranges_counts_or_the_whole_mesh() {
        let range = |first, count| IndexRange { first, count };
        let whole = Triangles::of(30, None);
        assert_eq!(
            whole,
            Triangles {
                mesh: 10,
                submitted: 10
            }
        );
        let culled = Triangles::of(30, Some(&[range(0, 6), range(12, 9)]));
        assert_eq!(
            culled,
            Triangles {
                mesh: 10,
                submitted: 5
            }
        );
    }

    #[test]
    fn laps_follow_each_other_without_gaps() {
        let mut clock = PhaseClock::start();
        let outer = Instant::now();
        std::thread::sleep(std::time::Duration::from_millis(2));
        let first = clock.lap();
        std::thread::sleep(std::time::Duration::from_millis(3));
        let second = clock.lap();
        let total = outer.elapsed().as_secs_f64() * 1e3;
        assert!(first >= 2.0 && second >= 3.0, "{first} {second}");
        // The two laps cover the whole time, each instant once.
        assert!(
            first + second <= total + 0.05,
            "{first} + {second} > {total}"
        );
    }
}
