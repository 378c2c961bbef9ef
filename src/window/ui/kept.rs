//! How one frame shows the panel: the one decision behind its kept pixels.
//!
//! Owns nothing on the device: [`KeptPanel`] remembers which egui run, at which size, the
//! kept image shows (the image itself belongs to [`super::renderer::UiRenderer`]), and
//! [`KeptPanel::decide`] turns this frame's panel, target and screenshot into one
//! [`PanelDraw`]. Host code only, so its decision table is tested without a GPU.
//!
//! The rules, in order:
//! 1. No panel this frame: [`PanelDraw::Hidden`].
//! 2. A screenshot of the scene alone in a frame that must draw the panel in the scene's
//!    pass: the panel is left out of this frame ([`PanelDraw::Hidden`]), so the image read
//!    back holds the scene alone.
//! 3. Something egui drew reaches over the scene (no [`PanelFrame::column`]), or the
//!    swapchain takes no copies: [`PanelDraw::DrawOver`], egui's triangles in the scene's pass.
//! 4. The kept image shows this egui run at this size and format: [`PanelDraw::Keep`].
//! 5. Otherwise: [`PanelDraw::Redraw`], and from now on the kept image shows this run.

use ash::vk;

use super::PanelFrame;

/// How this frame shows the panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelDraw {
    /// Not at all: no panel asked for, or left out of a screenshot of the scene alone.
    Hidden,
    /// The kept image already shows this egui run: copy its first `columns` pixel columns
    /// over the scene after the scene's pass.
    Keep {
        /// Pixel columns from the left edge.
        columns: u32,
    },
    /// egui ran since the kept image was drawn (or the size or format changed): draw it
    /// again after the scene's pass, then copy it as [`PanelDraw::Keep`] does.
    Redraw {
        /// Pixel columns from the left edge.
        columns: u32,
    },
    /// Draw egui's triangles over the scene, last in the scene's pass.
    DrawOver,
}

impl PanelDraw {
    /// The pixel columns copied in after the scene's pass, if the kept image is used.
    pub fn copied_columns(self) -> Option<u32> {
        match self {
            Self::Keep { columns } | Self::Redraw { columns } => Some(columns),
            Self::Hidden | Self::DrawOver => None,
        }
    }

    /// Whether the panel is in the image the window shows.
    pub fn shown(self) -> bool {
        self != Self::Hidden
    }
}

/// The frame's screenshot, as far as the panel is concerned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Screenshot {
    /// None, or one that holds what the window shows (read at the end of the frame).
    NoneOrAsShown,
    /// The scene alone, read right after the scene's pass (before a kept panel is copied in).
    SceneAlone,
}

/// The swapchain image this frame draws into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Target {
    /// Its size: the kept image has the same.
    pub extent: vk::Extent2D,
    /// Its format: the kept image has the same.
    pub format: vk::Format,
    /// Whether it can be a copy's destination (`TRANSFER_DST` usage).
    pub can_copy_in: bool,
}

/// What the kept image shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Shows {
    extent: vk::Extent2D,
    format: vk::Format,
    /// The egui run ([`PanelFrame::generation`]).
    generation: u64,
}

/// The kept image's contents, between frames. Starts empty: the first kept frame redraws.
#[derive(Debug, Default)]
pub struct KeptPanel {
    shows: Option<Shows>,
}

impl KeptPanel {
    /// How this frame shows `panel` (`None`: no panel this frame) in `target`, given its
    /// screenshot. A [`PanelDraw::Redraw`] answer counts as done: the caller draws the kept
    /// image before this frame is submitted, or the frame fails.
    pub fn decide(
        &mut self,
        panel: Option<&PanelFrame>,
        target: Target,
        screenshot: Screenshot,
    ) -> PanelDraw {
        let Some(panel) = panel else {
            return PanelDraw::Hidden;
        };
        let column = panel.column.filter(|_| target.can_copy_in);
        let left_out = match screenshot {
            Screenshot::NoneOrAsShown => false,
            Screenshot::SceneAlone => column.is_none(),
        };
        if left_out {
            return PanelDraw::Hidden;
        }
        let Some(column) = column else {
            return PanelDraw::DrawOver;
        };
        let columns = column.min(target.extent.width);
        let shows = Shows {
            extent: target.extent,
            format: target.format,
            generation: panel.generation,
        };
        if self.shows == Some(shows) {
            return PanelDraw::Keep { columns };
        }
        self.shows = Some(shows);
        PanelDraw::Redraw { columns }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TARGET: Target = Target {
        extent: vk::Extent2D {
            width: 640,
            height: 480,
        },
        format: vk::Format::B8G8R8A8_UNORM,
        can_copy_in: true,
    };

    /// A panel of egui run `generation`, kept in `column` pixels or reaching over the scene.
    fn panel(generation: u64, column: Option<u32>) -> PanelFrame {
        PanelFrame {
            generation,
            column,
            ..PanelFrame::default()
        }
    }

    fn decide(kept: &mut KeptPanel, panel: Option<&PanelFrame>, target: Target) -> PanelDraw {
        kept.decide(panel, target, Screenshot::NoneOrAsShown)
    }

    #[test]
    fn a_kept_panel_is_drawn_once_per_egui_run_then_copied() {
        let mut kept = KeptPanel::default();
        let run = panel(1, Some(300));
        let columns = 300;
        assert_eq!(
            decide(&mut kept, Some(&run), TARGET),
            PanelDraw::Redraw { columns }
        );
        assert_eq!(
            decide(&mut kept, Some(&run), TARGET),
            PanelDraw::Keep { columns }
        );
        assert_eq!(
            decide(&mut kept, Some(&panel(2, Some(300))), TARGET),
            PanelDraw::Redraw { columns }
        );
        assert_eq!(
            decide(&mut kept, Some(&panel(2, Some(300))), TARGET),
            PanelDraw::Keep { columns }
        );
    }

    #[test]
    fn a_new_size_or_format_draws_the_kept_panel_again() {
        let mut kept = KeptPanel::default();
        let run = panel(1, Some(300));
        decide(&mut kept, Some(&run), TARGET);
        let taller = Target {
            extent: vk::Extent2D {
                height: 900,
                ..TARGET.extent
            },
            ..TARGET
        };
        let other_format = Target {
            format: vk::Format::R8G8B8A8_UNORM,
            ..TARGET
        };
        for target in [taller, other_format, TARGET] {
            assert_eq!(
                decide(&mut kept, Some(&run), target),
                PanelDraw::Redraw { columns: 300 },
                "{target:?}"
            );
        }
    }

    #[test]
    fn a_panel_over_the_scene_or_a_swapchain_without_copies_draws_over_the_scene() {
        let mut kept = KeptPanel::default();
        assert_eq!(
            decide(&mut kept, Some(&panel(1, None)), TARGET),
            PanelDraw::DrawOver
        );
        let no_copies = Target {
            can_copy_in: false,
            ..TARGET
        };
        assert_eq!(
            decide(&mut kept, Some(&panel(1, Some(300))), no_copies),
            PanelDraw::DrawOver
        );
        // Drawing over the scene does not touch the kept image: it still needs drawing.
        assert_eq!(
            decide(&mut kept, Some(&panel(1, Some(300))), TARGET),
            PanelDraw::Redraw { columns: 300 }
        );
        // …and once drawn, a run that reaches over the scene and one that comes back inside
        // the column (a new run) do not reuse it.
        assert_eq!(
            decide(&mut kept, Some(&panel(2, None)), TARGET),
            PanelDraw::DrawOver
        );
        assert_eq!(
            decide(&mut kept, Some(&panel(3, Some(300))), TARGET),
            PanelDraw::Redraw { columns: 300 }
        );
    }

    #[test]
    fn no_panel_is_hidden_and_a_column_wider_than_the_window_is_cut_to_it() {
        let mut kept = KeptPanel::default();
        assert_eq!(decide(&mut kept, None, TARGET), PanelDraw::Hidden);
        assert_eq!(
            decide(&mut kept, Some(&panel(1, Some(1000))), TARGET),
            PanelDraw::Redraw { columns: 640 }
        );
        assert_eq!(PanelDraw::Hidden.copied_columns(), None);
        assert_eq!(PanelDraw::DrawOver.copied_columns(), None);
        assert!(!PanelDraw::Hidden.shown() && PanelDraw::DrawOver.shown());
    }

    /// The screenshot rules: the scene alone is read before a kept panel is copied in (the
    /// panel stays in the window's frame); a panel drawn in the scene's pass leaves the
    /// panel out of that one frame.
    #[test]
    fn a_screenshot_of_the_scene_alone_leaves_out_only_a_panel_it_cannot_read_before() {
        let kept_run = panel(1, Some(300));
        let over = panel(1, None);
        let cases = [
            (
                &kept_run,
                Screenshot::SceneAlone,
                PanelDraw::Redraw { columns: 300 },
            ),
            (&over, Screenshot::SceneAlone, PanelDraw::Hidden),
            (&over, Screenshot::NoneOrAsShown, PanelDraw::DrawOver),
        ];
        for (frame, screenshot, expected) in cases {
            let mut kept = KeptPanel::default();
            assert_eq!(
                kept.decide(Some(frame), TARGET, screenshot),
                expected,
                "{screenshot:?}, column {:?}",
                frame.column
            );
        }
    }

    /// A frame that leaves the panel out does not draw the kept image, so the next frame
    /// still has to: keeping it would copy an image nothing drew.
    #[test]
    fn a_frame_that_leaves_the_panel_out_does_not_count_as_drawn() {
        let mut kept = KeptPanel::default();
        let over = panel(1, None);
        assert_eq!(
            kept.decide(Some(&over), TARGET, Screenshot::SceneAlone),
            PanelDraw::Hidden
        );
        let run = panel(1, Some(300));
        assert_eq!(
            decide(&mut kept, Some(&run), TARGET),
            PanelDraw::Redraw { columns: 300 }
        );
    }
}
