//! The panel's layout, read from egui's output without a window: what it shows, where it
//! folds, and that the default panel's pixels can be kept.

use super::*;

/// Every text the panel's run of `width`×600 points shows, and where the panel went.
fn run(width: f32) -> (Layout, Vec<String>) {
    run_showing(width, &FrameBreakdown::default())
}

/// [`run`], the panel showing `breakdown`.
fn run_showing(width: f32, breakdown: &FrameBreakdown) -> (Layout, Vec<String>) {
    let context = egui::Context::default();
    let input = egui::RawInput {
        screen_rect: Some(Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(width, 600.0),
        )),
        ..Default::default()
    };
    let mut scene = Scene::new(crate::mesh::uv_sphere(8, 4).unwrap());
    let (mut mesh, mut rects) = (MeshField::default(), HashMap::new());
    let mut layout = Layout::Beside;
    // egui lays a panel out in its second run (the first sizes it).
    let mut output = None;
    for _ in 0..2 {
        output = Some(context.run(input.clone(), |context| {
            layout = show(context, (&mut scene, &mut mesh), breakdown, &mut rects);
        }));
    }
    let mut texts = Vec::new();
    for clipped in output.unwrap().shapes {
        collect_text(&clipped.shape, &mut texts);
    }
    (layout, texts)
}

fn collect_text(shape: &egui::Shape, texts: &mut Vec<String>) {
    match shape {
        egui::Shape::Text(text) => texts.push(text.galley.text().to_string()),
        egui::Shape::Vec(shapes) => shapes.iter().for_each(|s| collect_text(s, texts)),
        _ => {}
    }
}

/// A frame of 12.5 ms: 1 + 4 + 0.5 + 5 + 0.25 ms of steps, 1.75 ms other, 9 ms of GPU.
fn sample_breakdown() -> FrameBreakdown {
    let phases = crate::frame_time::FramePhases {
        record_submit_ms: 1.0,
        fence_wait_ms: 4.0,
        acquire_ms: 0.5,
        present_ms: 5.0,
        panel_ms: 0.25,
        gpu_ms: Some(9.0),
    };
    let triangles = crate::frame_time::Triangles {
        mesh: 20_000,
        submitted: 11_250,
    };
    FrameBreakdown::of([(12.5, &phases)], triangles)
}

/// The panel's frame line is the breakdown: each step named with its time and share of
/// the frame, the GPU's time, the triangles; a dash for what nothing measured yet.
#[test]
fn the_panel_shows_the_frame_step_by_step() {
    let (_, texts) = run_showing(800.0, &sample_breakdown());
    let expected = [
        "frame time 12.50 ms (80 fps)",
        "record + submit",
        "1.00 ms",
        "8 %",
        "fence wait",
        "4.00 ms",
        "32 %",
        "acquire",
        "0.50 ms",
        "present",
        "5.00 ms",
        "40 %",
        "panel (egui)",
        "0.25 ms",
        "other",
        "1.75 ms",
        "14 %",
        "GPU (timestamps)",
        "9.00 ms",
        "72 %",
        "triangles 20\u{2009}000 in the mesh, 11\u{2009}250 submitted",
    ];
    for text in expected {
        assert!(texts.iter().any(|t| t == text), "no {text:?} in {texts:?}");
    }
    let (_, texts) = run_showing(800.0, &FrameBreakdown::default());
    assert!(
        texts.iter().any(|t| t == "frame time – ms (– fps)"),
        "{texts:?}"
    );
    assert!(!texts.iter().any(|t| t == "0.00 ms"), "{texts:?}");
}

#[test]
fn a_window_too_narrow_for_both_folds_the_panel_into_a_note_naming_f1() {
    let (layout, texts) = run(WIDTH + MIN_SCENE_WIDTH - 1.0);
    assert_eq!(layout, Layout::Folded);
    let all = texts.join(" ");
    assert!(all.contains("F1") && all.contains("too narrow"), "{all}");
    assert!(
        !all.contains("Material"),
        "no sliders in the folded note: {all}"
    );
    let (layout, texts) = run(WIDTH + MIN_SCENE_WIDTH);
    assert_eq!(layout, Layout::Beside);
    assert!(texts.iter().any(|t| t == "Material"), "{texts:?}");
}

/// The default window's panel lies inside its column, opaque: the presenter keeps its
/// pixels and copies them instead of drawing egui's triangles every frame.
#[test]
fn the_default_windows_panel_is_kept_in_its_column() {
    let context = egui::Context::default();
    let input = egui::RawInput {
        screen_rect: Some(Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(800.0, 600.0),
        )),
        ..Default::default()
    };
    let mut scene = Scene::new(crate::mesh::uv_sphere(8, 4).unwrap());
    let (mut mesh, mut rects) = (MeshField::default(), HashMap::new());
    let mut output = None;
    let breakdown = sample_breakdown();
    for _ in 0..2 {
        output = Some(context.run(input.clone(), |context| {
            show(context, (&mut scene, &mut mesh), &breakdown, &mut rects);
        }));
    }
    let output = output.unwrap();
    let primitives = context.tessellate(output.shapes, output.pixels_per_point);
    let column = super::super::PanelFrame::column_of(&primitives, rects[PANEL], 1.0);
    assert_eq!(column, Some(300));
}
