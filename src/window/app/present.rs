//! After a presented frame: the statistics, the title's meter, the settling of freed
//! memory, and the screenshots saved.
//!
//! Owns nothing: `App` methods kept apart from the frame's request (`app.rs`).

use std::path::PathBuf;
use std::time::Instant;

use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::error::Result;
use crate::frame_time::{FramePhases, Triangles};
use crate::output::PendingImage;
use crate::window::presenter::Presenter;

impl App {
    /// Frame statistics, the title and the panel's frame breakdown.
    pub(super) fn presented(
        &mut self,
        drew_panel: bool,
        phases: FramePhases,
        triangles: Triangles,
    ) {
        let now = Instant::now();
        self.stats.frames_presented += 1;
        if self.stats.startup_to_first_present.is_none() {
            self.stats.startup_to_first_present = Some(now - self.process.started);
        }
        self.stats.frame_phases.push(phases);
        self.stats.triangles = triangles;
        if let Some(last) = self.last_present {
            let ms = (now - last).as_secs_f64() * 1e3;
            self.stats.frame_intervals_ms.push(ms);
            self.stats.frame_drew_panel.push(drew_panel);
            if self.meter.push(now, ms, phases, triangles) {
                self.show_title();
            }
        }
        self.last_present = Some(now);
        let work = self.presenter.as_ref().map_or(0, Presenter::heavy_work);
        if let (true, Some(release)) = (
            self.settle.presented(work),
            self.process.release_freed_memory,
        ) {
            release();
            self.stats.memory_releases += 1;
        }
    }

    pub(super) fn after_present(
        &mut self,
        event_loop: &ActiveEventLoop,
        last: bool,
        screenshot: Option<(image::RgbaImage, bool)>,
    ) -> Result<()> {
        // `at_size`: drawn while the window had its requested size.
        if let Some((image, at_size)) = &screenshot {
            if std::mem::take(&mut self.screenshot_pending) {
                let path = self.next_screenshot_path();
                self.save(&path, image)?;
            }
            if last && *at_size {
                if let Some(path) = self.options.screenshot.clone() {
                    self.save(&path, image)?;
                }
            }
        }
        let complete =
            screenshot.is_some_and(|(_, at_size)| at_size) || self.options.screenshot.is_none();
        if last && complete {
            event_loop.exit();
        } else {
            self.check_settling(event_loop);
        }
        Ok(())
    }

    fn next_screenshot_path(&mut self) -> PathBuf {
        loop {
            let name = format!("vkphong-{:03}.png", self.next_screenshot_number);
            self.next_screenshot_number += 1;
            let path = self.options.screenshot_dir.join(name);
            if !path.exists() {
                return path;
            }
        }
    }

    fn save(&mut self, path: &std::path::Path, image: &image::RgbaImage) -> Result<()> {
        PendingImage::create(path)?.finish(image, self.options.png_compression)?;
        log::info!(
            "saved {} ({}×{})",
            path.display(),
            image.width(),
            image.height()
        );
        self.stats.screenshots.push(path.to_path_buf());
        Ok(())
    }
}
