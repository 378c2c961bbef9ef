//! The pictures in the docs are what vkphong renders now: each `docs/NAME.png` matches a fresh
//! `vkphong figure NAME` (run `make docs` after changing what a figure shows), and no two
//! panels of a figure are the same picture.

mod common;

use std::path::Path;

use vkphong::check::compare;
use vkphong::tools::figures::{self, Figure};

/// `vkphong figure`'s default panel size.
const PANEL: u32 = 240;

#[test]
fn checked_in_figures_match_a_fresh_render() {
    common::with_renderer(|renderer| {
        for figure in Figure::ALL {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("docs")
                .join(format!("{}.png", figure.name()));
            let checked_in = image::open(&path)
                .unwrap_or_else(|e| panic!("{}: {e}; run `make docs`", path.display()))
                .to_rgba8();
            let fresh = figures::render(renderer, figure, PANEL, PANEL).unwrap();
            let panels = figure.panels().unwrap().len() as u32;
            assert_eq!(fresh.dimensions(), (PANEL * panels, PANEL));
            let difference = compare::max_difference(&fresh, &checked_in);
            assert!(
                difference.is_some_and(|d| d <= 2),
                "{} is stale (max difference {difference:?}); run `make docs`",
                path.display()
            );
            for a in 0..panels {
                for b in a + 1..panels {
                    let panel = |i| image::imageops::crop_imm(&fresh, i * PANEL, 0, PANEL, PANEL);
                    let (pa, pb) = (panel(a).to_image(), panel(b).to_image());
                    assert!(
                        compare::max_difference(&pa, &pb).is_some_and(|d| d >= 10),
                        "{}: panels {a} and {b} are alike",
                        figure.name()
                    );
                }
            }
        }
    });
}
