//! The benchmark's moving parts produce correct images and sane numbers: the steady-state
//! frame API, the clear-only frame, timestamps, the animation loops, `vkphong bench --json`.

use crate::common;

use std::process::Command;

use vkphong::output::PngCompression;
use vkphong::renderer::FrameWork;
use vkphong::shaders::FragmentShader;
use vkphong::tools::animation::{numbered, render_overlapped, render_serial, turntable};
use vkphong::tools::bench::BenchScene;

#[test]
fn steady_state_frame_then_readback_equals_a_render_and_the_oracle() {
    let scene = BenchScene::Sphere20k.build(160.0 / 90.0).unwrap();
    common::with_renderer(|renderer| {
        let work = FrameWork::Draw(FragmentShader::Phong);
        renderer.prepare(&scene, 160, 90, work).unwrap();
        // Timestamps are written only when asked for.
        let gpu_ms = renderer.frame(&scene, work).unwrap().gpu_ms;
        assert_eq!(gpu_ms, None, "GPU time without set_gpu_time(true)");
        renderer.set_gpu_time(true);
        let gpu_ms = renderer.frame(&scene, work).unwrap().gpu_ms;
        renderer.set_gpu_time(false);
        assert!(gpu_ms.is_some_and(|ms| ms > 0.0), "no GPU time: {gpu_ms:?}");
        let read = renderer.read_back().unwrap();
        common::assert_image_matches_oracle("bench-sphere-20k", &read, &scene);
        let rendered = renderer.render(&scene, 160, 90).unwrap();
        assert_eq!(read.as_raw(), rendered.as_raw());
    });
}

#[test]
fn clear_only_frame_is_the_background_everywhere() {
    let scene = BenchScene::Fullscreen.build(2.0).unwrap();
    common::with_renderer(|renderer| {
        renderer.prepare(&scene, 64, 32, FrameWork::Clear).unwrap();
        renderer.frame(&scene, FrameWork::Clear).unwrap();
        let image = renderer.read_back().unwrap();
        let background = vkphong::check::oracle::to_unorm8(scene.background);
        assert!(image.pixels().all(|p| p.0[..3] == background));
    });
}

#[test]
fn fullscreen_scene_matches_the_oracle_in_both_pipelines() {
    let scene = BenchScene::Fullscreen.build(96.0 / 54.0).unwrap();
    common::with_renderer(|renderer| {
        common::assert_matches_oracle("bench-fullscreen", renderer, &scene, 96, 54);
        // The constant-colour pipeline paints every pixel the diffuse colour (0.3 · 255 =
        // 76.5 sits on a rounding tie, hence one step of slack).
        let flat = renderer
            .render_with(&scene, 96, 54, FragmentShader::Flat)
            .unwrap();
        let diffuse = vkphong::check::oracle::to_unorm8(scene.material.diffuse);
        for pixel in flat.pixels() {
            let off = (0..3)
                .map(|c| pixel.0[c].abs_diff(diffuse[c]))
                .max()
                .unwrap();
            assert!(off <= 1, "{pixel:?} vs {diffuse:?}");
        }
    });
}

#[test]
fn overlapped_animation_writes_the_same_frames_as_the_serial_loop() {
    let dir = std::env::temp_dir().join(format!("vkphong-anim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut scene = vkphong::Scene::new(vkphong::mesh::cube());
    scene.cull = vkphong::CullMode::Back;
    scene.model.rotate_degrees.x = 25.0;
    scene.camera.eye.z = 4.5;
    let frames = 5;
    let serial: Vec<_> = (0..frames)
        .map(|i| numbered(&dir.join("s.png"), i))
        .collect();
    let overlapped: Vec<_> = (0..frames)
        .map(|i| numbered(&dir.join("o.png"), i))
        .collect();
    common::with_renderer(|renderer| {
        let size = (80, 60);
        render_serial(
            renderer,
            turntable(&scene, frames),
            size,
            &serial,
            PngCompression::Fast,
            &|| {},
        )
        .unwrap();
        render_overlapped(
            renderer,
            turntable(&scene, frames),
            size,
            &overlapped,
            PngCompression::Fast,
            &|| {},
        )
        .unwrap();
        for (i, (a, b)) in serial.iter().zip(&overlapped).enumerate() {
            let a = image::open(a).unwrap().to_rgba8();
            let b = image::open(b).unwrap().to_rgba8();
            assert_eq!(a.as_raw(), b.as_raw(), "frame {i}");
            // And each frame is the turntable's frame i, right by the oracle.
            let frame = turntable(&scene, frames).nth(i).unwrap();
            common::assert_image_matches_oracle(&format!("turntable-{i}"), &a, &frame);
        }
        // The frames really differ (the model turns).
        let first = std::fs::read(&serial[0]).unwrap();
        assert_ne!(first, std::fs::read(&serial[1]).unwrap());
    });
    std::fs::remove_dir_all(dir).unwrap();
}

/// Runs `command` and fails the test, showing its stderr, unless it succeeded.
fn run_ok(command: &mut Command) -> std::process::Output {
    let output = command.output().expect("run vkphong");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// Every leaf of a JSON value as `path: type`, arrays by their first element (`[]`) and
/// their length (`#`), sorted.
fn schema(value: &serde_json::Value) -> Vec<String> {
    fn walk(value: &serde_json::Value, path: String, out: &mut Vec<String>) {
        use serde_json::Value;
        let kind = match value {
            Value::Object(map) => {
                for (key, child) in map {
                    walk(child, format!("{path}.{key}"), out);
                }
                return;
            }
            Value::Array(items) => {
                out.push(format!("{path}#: {}", items.len()));
                if let Some(first) = items.first() {
                    walk(first, format!("{path}[]"), out);
                }
                return;
            }
            Value::Null => "null",
            Value::Bool(_) => "bool",
            Value::Number(n) if n.is_u64() => "integer",
            Value::Number(_) => "number",
            Value::String(_) => "string",
        };
        out.push(format!("{path}: {kind}"));
    }
    let mut out = Vec::new();
    walk(value, String::new(), &mut out);
    out.sort();
    out
}

/// The bench JSON's schema, names and types, as a snapshot (what scripts reading it rely
/// on); and every time in it positive.
#[test]
fn bench_json_has_the_documented_schema_and_positive_times() {
    let mut command = common::vkphong_command();
    command
        .args([
            "bench",
            "--width",
            "64",
            "--height",
            "36",
            "--timed-frames",
            "3",
            "--warmup-frames",
            "1",
        ])
        .args([
            "--workload",
            "sphere-20k,fullscreen",
            "--gpu-time",
            "--json",
        ])
        .env("VKPHONG_VALIDATION", "1")
        .env("VKPHONG_PIPELINE_CACHE", "0")
        .env_remove("LP_NUM_THREADS");
    let output = run_ok(&mut command);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let row = |prefix: &str| {
        [
            "cpu_ms_per_frame: number",
            "frames: integer",
            "gpu_median_ms: number",
            "scene: string",
            "shading: string",
            "triangles: integer",
            "drawn_triangles: integer",
            "wall_median_ms: number",
            "wall_min_ms: number",
            "breakdown.frames: integer",
            "breakdown.frame_ms: number",
            "breakdown.mean.record_submit_ms: number",
            "breakdown.mean.fence_wait_ms: number",
            "breakdown.mean.acquire_ms: number",
            "breakdown.mean.present_ms: number",
            "breakdown.mean.panel_ms: number",
            "breakdown.mean.gpu_ms: number",
            "breakdown.triangles.mesh: integer",
            "breakdown.triangles.submitted: integer",
        ]
        .map(|field| format!("{prefix}.{field}"))
    };
    let mut expected: Vec<String> = [
        // Null without --animation, --cold-start, LP_NUM_THREADS.
        ".animation: null",
        ".cold_start: null",
        ".bench.lp_num_threads: null",
        ".bench.device: string",
        ".bench.driver: string",
        ".bench.width: integer",
        ".bench.height: integer",
        ".bench.output.frame_ms: number",
        ".bench.output.readback_ms: number",
        ".bench.output.png_encode#: 3",
        ".bench.output.png_encode[]#: 3",
        ".bench.output.png_encode[][]: string",
        ".bench.rows#: 4",
        ".bench.orders#: 2",
        ".bench.orders[].scene: string",
        ".bench.orders[].triangles: integer",
        ".bench.orders[].clusters: integer",
        ".bench.orders[].acmr_loaded: number",
        ".bench.orders[].acmr_drawn: number",
        ".bench.orders[].reorder_ms: number",
    ]
    .map(String::from)
    .into_iter()
    .chain(row(".bench.clear"))
    .chain(row(".bench.rows[]"))
    .collect();
    expected.sort();
    assert_eq!(schema(&json), expected, "{json:#}");

    for row in json["bench"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .chain([&json["bench"]["clear"]])
    {
        for key in [
            "wall_median_ms",
            "wall_min_ms",
            "cpu_ms_per_frame",
            "gpu_median_ms",
        ] {
            let value = row[key].as_f64().unwrap_or(-1.0);
            assert!(value > 0.0, "{key} = {value} in {row}");
        }
        assert_steps_add_up(row);
    }
    // Each PNG setting: name, milliseconds, bytes.
    for setting in json["bench"]["output"]["png_encode"].as_array().unwrap() {
        assert!(setting[1].as_f64().is_some_and(|ms| ms > 0.0), "{setting}");
        assert!(
            setting[2].as_u64().is_some_and(|bytes| bytes > 0),
            "{setting}"
        );
    }
}

/// A bench row's breakdown: its two steps, each timed, cover the frame (what is left is the
/// clock's and the call's overhead, and reading the timestamps); the triangles are the row's.
fn assert_steps_add_up(row: &serde_json::Value) {
    let breakdown = &row["breakdown"];
    let number = |value: &serde_json::Value| value.as_f64().unwrap_or(f64::NAN);
    let frame_ms = number(&breakdown["frame_ms"]);
    let mean = &breakdown["mean"];
    let (record, wait) = (
        number(&mean["record_submit_ms"]),
        number(&mean["fence_wait_ms"]),
    );
    assert!(record > 0.0 && wait > 0.0, "{breakdown}");
    let other = frame_ms - record - wait;
    assert!(
        (0.0..=0.1 + 0.05 * frame_ms).contains(&other),
        "record + submit {record} ms and fence wait {wait} ms leave {other} ms of a {frame_ms} ms frame: {row}"
    );
    for step in ["acquire_ms", "present_ms", "panel_ms"] {
        assert_eq!(
            number(&mean[step]),
            0.0,
            "{step}: an offscreen frame has none: {row}"
        );
    }
    assert!(number(&mean["gpu_ms"]) <= frame_ms, "{row}");
    assert_eq!(breakdown["frames"], row["frames"], "{row}");
    assert_eq!(breakdown["triangles"]["mesh"], row["triangles"], "{row}");
    assert_eq!(
        breakdown["triangles"]["submitted"], row["drawn_triangles"],
        "{row}"
    );
}

#[test]
fn render_timings_json_breaks_the_run_down() {
    let dir = std::env::temp_dir().join(format!("vkphong-timings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut command = common::vkphong_command();
    command
        .args([
            "render", "--width", "64", "--height", "48", "--json", "--out",
        ])
        .arg(dir.join("t.png"))
        .env("VKPHONG_PIPELINE_CACHE", "0");
    let output = run_ok(&mut command);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["width"], 64);
    let out = json["out"].as_array().unwrap();
    assert_eq!(out.len(), 1, "{json}");
    assert!(out[0].as_str().unwrap().ends_with("t.png"), "{json}");
    assert_eq!(json["frames"], 1, "{json}");
    assert_eq!(json["loop"], "single", "{json}");
    let json = &json["timings"];
    let total = json["total_ms"].as_f64().unwrap();
    let parts: f64 = [
        "instance_ms",
        "device_ms",
        "prepare_ms",
        "first_frame_ms",
        "readback_ms",
        "encode_ms",
    ]
    .iter()
    .map(|k| json[k].as_f64().unwrap())
    .sum();
    assert!(parts > 0.0 && parts <= total, "parts {parts} total {total}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn render_frames_writes_numbered_files() {
    let dir = std::env::temp_dir().join(format!("vkphong-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut command = common::vkphong_command();
    command
        .args([
            "render",
            "--width",
            "64",
            "--height",
            "48",
            "--animation",
            "3",
            "--scene",
            "cube",
            "--out",
        ])
        .arg(dir.join("anim.png"))
        .env("VKPHONG_VALIDATION", "1")
        .env("VKPHONG_PIPELINE_CACHE", "0");
    run_ok(&mut command);
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["anim-0000.png", "anim-0001.png", "anim-0002.png"]);
    // Frame i is the scene with the model turned 360°·i/3 about Y (set here by hand, not by
    // the animation code), against the oracle.
    let base = common::scene_from_args(&["--scene", "cube"]);
    for (i, name) in names.iter().enumerate() {
        let frame = image::open(dir.join(name)).unwrap().to_rgba8();
        let mut scene = base.clone();
        scene.model.rotate_degrees.y += 120.0 * i as f32;
        common::assert_image_matches_oracle(&format!("render-frames-{i}"), &frame, &scene);
        if i > 0 {
            let unturned = vkphong::check::oracle::render_reference(&base, 64, 48);
            let tolerance = vkphong::check::compare::Tolerance::STRICT;
            let comparison = vkphong::check::compare::compare(&frame, &unturned, tolerance);
            assert!(
                !comparison.passed(tolerance),
                "frame {i} is not turned: {comparison}"
            );
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

/// The file's inode: a save replaces the file (temporary file, then rename), so an
/// unchanged inode means the run did not write it.
fn inode(path: &std::path::Path) -> u64 {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).expect("cache file").ino()
}

/// The first run writes the cache file; the second loads it and, its data unchanged, leaves
/// the file alone (a run that did not load it would find its data new and rewrite it); a
/// foreign file is not loaded but replaced by this device's.
#[test]
fn the_pipeline_cache_file_is_written_and_reused() {
    let dir = std::env::temp_dir().join(format!("vkphong-pcache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let options = vkphong::ContextOptions {
        pipeline_cache_dir: Some(dir.clone()),
        ..common::options()
    };
    let scene = vkphong::Scene::new(vkphong::mesh::triangle());
    let run = || {
        let mut renderer = vkphong::Renderer::new(&options).unwrap();
        renderer.render(&scene, 16, 16).unwrap();
        let info = renderer.device_info().clone();
        let report = renderer.shutdown();
        assert_eq!(report.validation_errors, 0);
        let file = vkphong::vulkan::pipeline_cache::file_for(&dir, &info);
        let data = std::fs::read(&file).expect("cache file written");
        assert!(vkphong::vulkan::pipeline_cache::header_matches(
            &data, &info
        ));
        file
    };
    let file = run();
    let written = inode(&file);
    assert_eq!(run(), file);
    assert_eq!(
        inode(&file),
        written,
        "the second run rewrote the cache it should have loaded"
    );

    std::fs::write(&file, [0u8; 64]).unwrap();
    let foreign = inode(&file);
    run();
    assert_ne!(
        inode(&file),
        foreign,
        "a foreign cache file was kept as if loaded"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// `vkphong bench --mesh PATH` times the user's mesh alone (no built-in scene without
/// `--scene`), reports its drawing order, and a file that is not a mesh is an error.
#[test]
fn bench_times_a_mesh_file_and_rejects_a_bad_one() {
    let teapot = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/models/teapot.obj");
    let mut command = common::vkphong_command();
    command
        .args([
            "bench",
            "--width",
            "64",
            "--height",
            "36",
            "--timed-frames",
            "2",
        ])
        .args([
            "--warmup-frames",
            "1",
            "--no-output",
            "--json",
            "--mesh",
            teapot,
        ])
        .args(["--pipeline", "phong", "--cluster-cull", "on"])
        .env("VKPHONG_PIPELINE_CACHE", "0");
    let output = run_ok(&mut command);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    let rows = json["bench"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1, "{json:#}");
    assert_eq!(rows[0]["scene"], "teapot.obj");
    let triangles = rows[0]["triangles"].as_u64().unwrap();
    let drawn = rows[0]["drawn_triangles"].as_u64().unwrap();
    assert!(
        triangles > 1000 && drawn < triangles,
        "{triangles} triangles, {drawn} drawn"
    );
    let order = &json["bench"]["orders"][0];
    assert!(
        order["acmr_drawn"].as_f64() < order["acmr_loaded"].as_f64(),
        "{order}"
    );

    let dir = std::env::temp_dir().join(format!("vkphong-bench-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
    let output = common::vkphong_command()
        .args(["bench", "--timed-frames", "1", "--no-output", "--mesh"])
        .arg(&bad)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    // A file the command line names is wrong: the usage status.
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("bad.obj"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `render --animation K` draws a bar of the files written on a terminal (a pty from
/// `script`), and nothing where stderr is a pipe: a script's log holds no control codes.
/// Catches a bar drawn everywhere (or never), and a bar left on the screen at the end.
#[test]
fn an_animation_shows_its_progress_on_a_terminal_only() {
    let dir = tempfile::tempdir().unwrap();
    let args = |name: &str| -> Vec<String> {
        [
            "render",
            "--animation",
            "6",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
        ]
        .map(String::from)
        .into_iter()
        .chain([dir.path().join(name).display().to_string()])
        .collect()
    };
    let piped = run_ok(common::vkphong_command().args(args("piped.png")));
    let stderr = String::from_utf8_lossy(&piped.stderr);
    assert!(!stderr.contains("frames written"), "{stderr}");
    assert!(
        !stderr.contains('\u{1b}'),
        "no control codes in a pipe: {stderr:?}"
    );

    // `script` runs the command on a pseudo-terminal and copies what it writes to ours.
    let line = std::iter::once(env!("CARGO_BIN_EXE_vkphong").to_string())
        .chain(args("tty.png"))
        .collect::<Vec<_>>()
        .join(" ");
    let tty = Command::new("script")
        .args(["-qec", &line, "/dev/null"])
        .env("VKPHONG_DEVICE", common::test_device())
        .env("VKPHONG_CACHE_DIR", common::test_cache_dir())
        .output()
        .expect("script(1), from util-linux");
    let shown = String::from_utf8_lossy(&tty.stdout);
    assert!(tty.status.success(), "{shown}");
    // indicatif redraws at most 20 times a second: some count of the six is shown.
    assert!(shown.contains("/6 frames written"), "{shown:?}");
    assert!(dir.path().join("tty-0005.png").is_file());
}
