//! The frame meter: the frames of the last quarter second, averaged step by step
//! ([`FrameBreakdown`], the code `vkphong bench` averages its frames with), for the title and
//! the panel.
//!
//! Owns nothing but numbers. A quarter second is long enough for the numbers to be read and
//! short enough for them to follow a change (a bigger window, a heavier mesh).

use std::time::Instant;

use crate::frame_time::{FrameBreakdown, FramePhases, Triangles};

/// How often the title and the panel's frame breakdown are refreshed.
pub(super) const PERIOD_S: f64 = 0.25;

/// The frames since the last refresh, and the breakdown shown until the next.
pub(super) struct FrameMeter {
    since: Instant,
    frames: Vec<(f64, FramePhases)>,
    shown: FrameBreakdown,
}

impl FrameMeter {
    pub(super) fn new() -> Self {
        Self {
            since: Instant::now(),
            frames: Vec::new(),
            shown: FrameBreakdown::default(),
        }
    }

    /// Adds a presented frame: its present-to-present time, its steps and triangles. Returns
    /// whether a period ended, so that what is shown changed.
    pub(super) fn push(
        &mut self,
        now: Instant,
        frame_ms: f64,
        phases: FramePhases,
        triangles: Triangles,
    ) -> bool {
        self.frames.push((frame_ms, phases));
        if (now - self.since).as_secs_f64() < PERIOD_S {
            return false;
        }
        let frames = self.frames.iter().map(|(ms, phases)| (*ms, phases));
        self.shown = FrameBreakdown::of(frames, triangles);
        self.frames.clear();
        self.since = now;
        true
    }

    /// The last period's breakdown (all zeros before the first period ends).
    pub(super) fn shown(&self) -> &FrameBreakdown {
        &self.shown
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    /// The breakdown changes once a period, to the mean of that period's frames only.
    #[test]
    fn each_period_shows_the_mean_of_its_own_frames() {
        let mut meter = FrameMeter::new();
        let start = meter.since;
        let at = |ms: u64| start + Duration::from_millis(ms);
        let phases = |present_ms| FramePhases {
            present_ms,
            ..FramePhases::default()
        };
        let triangles = Triangles {
            mesh: 8,
            submitted: 4,
        };
        assert!(!meter.push(at(100), 10.0, phases(6.0), triangles));
        assert_eq!(
            meter.shown().frames,
            0,
            "nothing shown before a period ends"
        );
        assert!(meter.push(at(260), 20.0, phases(8.0), triangles));
        let shown = *meter.shown();
        assert_eq!((shown.frames, shown.frame_ms), (2, 15.0));
        assert_eq!((shown.mean.present_ms, shown.triangles), (7.0, triangles));
        assert!(!meter.push(at(400), 30.0, phases(1.0), triangles));
        assert_eq!(*meter.shown(), shown, "kept until the next period ends");
        assert!(meter.push(at(520), 50.0, phases(3.0), triangles));
        assert_eq!((meter.shown().frames, meter.shown().frame_ms), (2, 40.0));
    }
}
