//! When to rebuild the swapchain: the window's state machine, free of Vulkan objects.
//!
//! Owns nothing. [`SwapchainState`] hears about resizes and stale swapchains as they happen
//! and, once per frame, [`SwapchainState::plan`] decides: draw, rebuild first, or skip.
//!
//! - A resize storm (hundreds of `Resized` events between two frames) only records the
//!   latest size: at most one rebuild per frame, since `plan` runs once per frame.
//! - Surface capabilities are read again right before a rebuild: the swapchain's extent
//!   comes from them, not from the (possibly already outdated) event.
//! - A window with no area (minimised: winit reports 0×0 on some platforms, the surface's
//!   `currentExtent` is 0×0 on others) draws nothing and creates no swapchain until it has
//!   area again.
//!
//! The capabilities come through [`CapabilitySource`], so the tests below drive the state
//! machine with a fake surface.

use ash::vk;

use crate::error::Result;
use crate::vulkan::swapchain::choose_extent;

/// Where fresh surface capabilities come from (the real surface, or a test's fake).
pub trait CapabilitySource {
    /// `vkGetPhysicalDeviceSurfaceCapabilitiesKHR`, or its stand-in.
    fn capabilities(&self) -> Result<vk::SurfaceCapabilitiesKHR>;
}

/// What to do about the swapchain before this frame's draw.
#[derive(Clone, Debug)]
pub enum Plan {
    /// The swapchain matches the window: draw.
    Draw,
    /// Create a swapchain of `extent` (replacing the current one, if any), then draw.
    Rebuild {
        /// The new size.
        extent: vk::Extent2D,
        /// The capabilities it was derived from, read just now.
        capabilities: vk::SurfaceCapabilitiesKHR,
    },
    /// The window has no area: draw nothing this frame.
    Skip,
}

/// Counters, for the tests and the end-of-run summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ResizeCounters {
    /// `Resized` events received.
    pub resize_events: u64,
    /// Swapchains created (the first one included).
    pub rebuilds: u64,
    /// Frames skipped because the window had no area.
    pub skipped_frames: u64,
    /// Times acquire or present said out of date or suboptimal.
    pub stale_reports: u64,
    /// Lost surfaces (`VK_ERROR_SURFACE_LOST_KHR`) replaced by a new one (counted by the
    /// surface itself, where it is created; the presenter fills it in).
    pub surfaces_recreated: u64,
}

/// The window size we last heard of and whether the live swapchain still fits it.
#[derive(Clone, Debug)]
pub struct SwapchainState {
    window_size: vk::Extent2D,
    live_extent: Option<vk::Extent2D>,
    stale: bool,
    /// What happened so far.
    pub counters: ResizeCounters,
}

impl SwapchainState {
    /// No swapchain yet, for a window of `window_size`.
    pub fn new(window_size: vk::Extent2D) -> Self {
        Self {
            window_size,
            live_extent: None,
            stale: true,
            counters: ResizeCounters::default(),
        }
    }

    /// A `Resized` event. Only remembered: the rebuild happens at the next frame.
    pub fn resized(&mut self, size: vk::Extent2D) {
        self.counters.resize_events += 1;
        if size != self.window_size {
            self.stale = true;
        }
        self.window_size = size;
    }

    /// Acquire or present reported `VK_ERROR_OUT_OF_DATE_KHR` or `VK_SUBOPTIMAL_KHR`.
    pub fn stale(&mut self) {
        self.counters.stale_reports += 1;
        self.stale = true;
    }

    /// The surface was replaced: its swapchain is gone, the next frame builds a new one.
    pub fn surface_recreated(&mut self) {
        self.live_extent = None;
        self.stale = true;
    }

    /// The latest window size.
    pub fn window_size(&self) -> vk::Extent2D {
        self.window_size
    }

    /// The size of the live swapchain, if there is one.
    pub fn live_extent(&self) -> Option<vk::Extent2D> {
        self.live_extent
    }

    /// Whether the window currently has no area.
    #[cfg(test)]
    pub fn minimised(&self) -> bool {
        has_no_area(self.window_size)
    }

    /// Decides this frame's plan. Call once per frame, and [`SwapchainState::rebuilt`] after
    /// acting on a [`Plan::Rebuild`].
    pub fn plan(&mut self, surface: &impl CapabilitySource) -> Result<Plan> {
        if has_no_area(self.window_size) {
            self.counters.skipped_frames += 1;
            return Ok(Plan::Skip);
        }
        if !self.stale && self.live_extent.is_some() {
            return Ok(Plan::Draw);
        }
        let capabilities = surface.capabilities()?;
        let extent = choose_extent(&capabilities, self.window_size);
        if has_no_area(extent) {
            self.counters.skipped_frames += 1;
            return Ok(Plan::Skip);
        }
        Ok(Plan::Rebuild {
            extent,
            capabilities,
        })
    }

    /// A swapchain of `extent` now exists.
    pub fn rebuilt(&mut self, extent: vk::Extent2D) {
        self.counters.rebuilds += 1;
        self.live_extent = Some(extent);
        self.stale = false;
    }
}

fn has_no_area(extent: vk::Extent2D) -> bool {
    extent.width == 0 || extent.height == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// A surface whose `currentExtent` the test sets, counting how often it is asked.
    struct FakeSurface {
        current_extent: Cell<vk::Extent2D>,
        queries: Cell<u32>,
    }

    impl FakeSurface {
        fn new(width: u32, height: u32) -> Self {
            Self {
                current_extent: Cell::new(extent(width, height)),
                queries: Cell::new(0),
            }
        }
    }

    impl CapabilitySource for FakeSurface {
        fn capabilities(&self) -> Result<vk::SurfaceCapabilitiesKHR> {
            self.queries.set(self.queries.get() + 1);
            Ok(vk::SurfaceCapabilitiesKHR {
                current_extent: self.current_extent.get(),
                min_image_extent: extent(1, 1),
                max_image_extent: extent(16384, 16384),
                min_image_count: 2,
                ..Default::default()
            })
        }
    }

    fn extent(width: u32, height: u32) -> vk::Extent2D {
        vk::Extent2D { width, height }
    }

    /// What a frame did.
    #[derive(Debug, PartialEq)]
    enum Did {
        Draw,
        Rebuild(vk::Extent2D),
        Skip,
    }

    /// One frame of the window loop: plan, and act on a rebuild as the presenter does.
    fn frame(state: &mut SwapchainState, surface: &FakeSurface) -> Did {
        match state.plan(surface).expect("fake surface never fails") {
            Plan::Draw => Did::Draw,
            Plan::Rebuild { extent, .. } => {
                state.rebuilt(extent);
                Did::Rebuild(extent)
            }
            Plan::Skip => Did::Skip,
        }
    }

    /// The window resizes to `size`, and the surface follows (as X11 does).
    fn resize(state: &mut SwapchainState, surface: &FakeSurface, size: vk::Extent2D) {
        surface.current_extent.set(size);
        state.resized(size);
    }

    #[test]
    fn the_first_frame_creates_the_swapchain_and_later_ones_just_draw() {
        let surface = FakeSurface::new(320, 240);
        let mut state = SwapchainState::new(extent(320, 240));
        assert_eq!(frame(&mut state, &surface), Did::Rebuild(extent(320, 240)));
        for _ in 0..10 {
            assert_eq!(frame(&mut state, &surface), Did::Draw);
        }
        // Steady frames do not even query the surface.
        assert_eq!(surface.queries.get(), 1);
        assert_eq!(state.counters.rebuilds, 1);
    }

    #[test]
    fn a_resize_storm_between_frames_costs_one_rebuild_at_the_latest_size() {
        let surface = FakeSurface::new(320, 240);
        let mut state = SwapchainState::new(extent(320, 240));
        frame(&mut state, &surface);
        let mut seed = 12345u64;
        for round in 0..20 {
            let mut last = extent(0, 0);
            for _ in 0..250 {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                last = extent(
                    1 + (seed >> 33) as u32 % 2000,
                    1 + (seed >> 13) as u32 % 2000,
                );
                resize(&mut state, &surface, last);
            }
            let rebuilds = state.counters.rebuilds;
            assert_eq!(
                frame(&mut state, &surface),
                Did::Rebuild(last),
                "round {round}"
            );
            assert_eq!(state.counters.rebuilds, rebuilds + 1);
            assert_eq!(frame(&mut state, &surface), Did::Draw);
        }
        assert_eq!(state.counters.resize_events, 20 * 250);
        assert_eq!(state.counters.rebuilds, 21);
    }

    #[test]
    fn a_minimised_window_skips_frames_and_creates_no_swapchain() {
        let surface = FakeSurface::new(320, 240);
        let mut state = SwapchainState::new(extent(320, 240));
        frame(&mut state, &surface);
        // winit reports 0×0 (Windows does this when minimising).
        resize(&mut state, &surface, extent(0, 0));
        for _ in 0..5 {
            assert_eq!(frame(&mut state, &surface), Did::Skip);
        }
        assert!(state.minimised());
        assert_eq!(state.counters.rebuilds, 1);
        assert_eq!(state.counters.skipped_frames, 5);
        // Restored to a new size: exactly one rebuild.
        resize(&mut state, &surface, extent(400, 300));
        assert_eq!(frame(&mut state, &surface), Did::Rebuild(extent(400, 300)));
        assert_eq!(frame(&mut state, &surface), Did::Draw);
        assert_eq!(state.counters.rebuilds, 2);
    }

    #[test]
    fn a_zero_current_extent_skips_even_when_the_window_reports_area() {
        // Some platforms keep the window's size but report currentExtent 0×0 while minimised.
        let surface = FakeSurface::new(0, 0);
        let mut state = SwapchainState::new(extent(320, 240));
        for _ in 0..3 {
            assert_eq!(frame(&mut state, &surface), Did::Skip);
        }
        assert_eq!(state.live_extent(), None);
        assert_eq!(state.counters.rebuilds, 0);
        surface.current_extent.set(extent(320, 240));
        assert!(matches!(frame(&mut state, &surface), Did::Rebuild(_)));
    }

    #[test]
    fn minimise_and_restore_to_the_same_size_rebuilds_once() {
        let surface = FakeSurface::new(320, 240);
        let mut state = SwapchainState::new(extent(320, 240));
        frame(&mut state, &surface);
        state.resized(extent(0, 0));
        assert_eq!(frame(&mut state, &surface), Did::Skip);
        state.resized(extent(320, 240));
        assert!(matches!(frame(&mut state, &surface), Did::Rebuild(_)));
        assert_eq!(frame(&mut state, &surface), Did::Draw);
        assert_eq!(state.counters.rebuilds, 2);
    }

    #[test]
    fn a_resize_to_the_current_size_changes_nothing() {
        let surface = FakeSurface::new(320, 240);
        let mut state = SwapchainState::new(extent(320, 240));
        frame(&mut state, &surface);
        state.resized(extent(320, 240));
        assert_eq!(frame(&mut state, &surface), Did::Draw);
        assert_eq!(state.counters.rebuilds, 1);
    }

    #[test]
    fn out_of_date_or_suboptimal_rebuilds_once_even_at_the_same_size() {
        let surface = FakeSurface::new(320, 240);
        let mut state = SwapchainState::new(extent(320, 240));
        frame(&mut state, &surface);
        state.stale();
        state.stale();
        assert_eq!(frame(&mut state, &surface), Did::Rebuild(extent(320, 240)));
        assert_eq!(frame(&mut state, &surface), Did::Draw);
        assert_eq!(state.counters.rebuilds, 2);
        assert_eq!(state.counters.stale_reports, 2);
    }

    #[test]
    fn the_extent_comes_from_capabilities_read_at_rebuild_time() {
        // The event said 500×500 but by the time we rebuild the surface is 640×480.
        let surface = FakeSurface::new(640, 480);
        let mut state = SwapchainState::new(extent(320, 240));
        state.resized(extent(500, 500));
        assert_eq!(frame(&mut state, &surface), Did::Rebuild(extent(640, 480)));
    }
}
