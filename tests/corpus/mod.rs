//! The loader's properties as one check ([`check_load`]), and the regression corpus: every
//! OBJ input that ever failed a property or troubled a dependency, in `tests/corpus/obj/`.
//!
//! Each corpus file starts with a line saying what it must give:
//! `# expect: ok N` (loads, with N triangles) or `# expect: error TEXT` (fails, and the
//! message contains TEXT). Add a file here for each new failure, with what it must give once
//! fixed.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use vkphong::mesh::{self, LoadReport, Mesh};
use vkphong::Error;

/// How long one load may take before it counts as a hang. Inputs are at most a few hundred
/// kilobytes, which load in milliseconds; the margin is for a loaded CI machine.
pub const LOAD_DEADLINE: Duration = Duration::from_secs(20);

/// Messages that concern the whole file rather than one line.
const WHOLE_FILE_ERRORS: [&str; 2] = ["contains no triangles", "have zero area"];

pub enum LoadOutcome {
    Loaded(Mesh, LoadReport),
    Failed(String),
}

/// Writes `bytes` to a file and loads it on another thread; panics unless the load returns
/// within [`LOAD_DEADLINE`], without panicking, with a mesh that is drawable (valid, unit
/// normals, no zero-area triangle) or an `Error::Mesh` that names the file and, for a
/// line's fault, an existing line.
pub fn check_load(name: &str, bytes: &[u8]) -> LoadOutcome {
    let file = TempObj::new(name, bytes);
    let path = file.0.to_path_buf();
    let (sender, receiver) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = sender.send(mesh::load_obj_report(&path));
    });
    let shown = String::from_utf8_lossy(&bytes[..bytes.len().min(2000)]).into_owned();
    let result = match receiver.recv_timeout(LOAD_DEADLINE) {
        Ok(result) => result,
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!("load took over {LOAD_DEADLINE:?}: {shown:?}")
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("the loader panicked on {shown:?}"),
    };
    match result {
        Ok((mesh, report)) => {
            assert_drawable(&mesh, &shown);
            LoadOutcome::Loaded(mesh, report)
        }
        Err(error @ Error::Mesh { .. }) => {
            let message = error.to_string();
            assert_names_file_and_line(&message, &file.0, bytes);
            LoadOutcome::Failed(message)
        }
        Err(other) => panic!("not an Error::Mesh: {other:?} for {shown:?}"),
    }
}

fn assert_drawable(mesh: &Mesh, shown: &str) {
    mesh.validate()
        .unwrap_or_else(|e| panic!("{e} for {shown:?}"));
    for (i, vertex) in mesh.vertices.iter().enumerate() {
        let length = glam::Vec3::from_array(vertex.normal).length();
        assert!(
            (length - 1.0).abs() < 1e-5,
            "normal {i} has length {length} for {shown:?}"
        );
    }
    let mut copy = mesh.clone();
    assert_eq!(
        mesh::drop_zero_area_triangles(&mut copy),
        0,
        "zero-area triangle left in {shown:?}"
    );
}

fn assert_names_file_and_line(message: &str, path: &Path, bytes: &[u8]) {
    let rest = message
        .strip_prefix(&path.display().to_string())
        .unwrap_or_else(|| panic!("{message:?} does not start with the file"));
    let numbered = rest
        .strip_prefix(':')
        .filter(|r| r.starts_with(|c: char| c.is_ascii_digit()));
    if let Some(numbered) = numbered {
        let (line, _) = numbered
            .split_once(": ")
            .unwrap_or_else(|| panic!("{message:?}: no `: ` after the line"));
        let line: usize = line
            .parse()
            .unwrap_or_else(|_| panic!("{message:?}: bad line"));
        let lines = 1 + bytes.iter().filter(|&&b| b == b'\n').count();
        assert!(
            (1..=lines).contains(&line),
            "{message:?}: line {line} of {lines}"
        );
    } else {
        let whole = rest.strip_prefix(": ").unwrap_or_default();
        assert!(
            WHOLE_FILE_ERRORS.iter().any(|e| whole.contains(e)),
            "{message:?} names no line and is not a whole-file error"
        );
    }
}

/// A file under the temporary folder, removed when dropped.
/// A file of its own for each load (tempfile's name), removed when dropped: tests that load
/// in parallel never read or delete each other's.
struct TempObj(tempfile::TempPath);

impl TempObj {
    fn new(name: &str, contents: &[u8]) -> Self {
        let file = tempfile::Builder::new()
            .prefix(&format!("vkphong-properties-{name}-"))
            .suffix(".obj")
            .tempfile()
            .unwrap();
        std::fs::write(file.path(), contents).unwrap();
        TempObj(file.into_temp_path())
    }
}

#[test]
fn every_corpus_file_gives_what_it_says() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/obj");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 10, "the corpus has {} files", files.len());
    for file in &files {
        let bytes = std::fs::read(file).unwrap();
        let name = file.file_stem().unwrap().to_string_lossy();
        let first = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
        let expect = String::from_utf8_lossy(first);
        let expect = expect.trim_start_matches('\u{feff}').trim_end();
        let expect = expect.strip_prefix("# expect: ").unwrap_or_else(|| {
            panic!("{name}: the first line must be `# expect: ok N` or `# expect: error TEXT`")
        });
        match (expect.split_once(' '), check_load(&name, &bytes)) {
            (Some(("ok", count)), LoadOutcome::Loaded(mesh, _)) => {
                assert_eq!(mesh.triangle_count().to_string(), count, "{name}");
            }
            (Some(("error", text)), LoadOutcome::Failed(message)) => {
                assert!(message.contains(text), "{name}: {message:?} lacks {text:?}");
            }
            (_, LoadOutcome::Loaded(mesh, _)) => {
                panic!(
                    "{name}: expected {expect:?}, loaded {} triangles",
                    mesh.triangle_count()
                )
            }
            (_, LoadOutcome::Failed(message)) => {
                panic!("{name}: expected {expect:?}, got {message}")
            }
        }
    }
}
