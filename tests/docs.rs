//! The teaching text against the code: the docs' quotes (`docs/tour.md` and the others quote code
//! next to `file:line` links; a test fails when a linked line no longer contains the quoted
//! code, and says where it went), every path the docs, READMEs, examples and shader comments
//! name, the constants they quote (timeouts, frames in flight), and the numbers they quote from
//! elsewhere: the Rust version from Cargo.toml, the exit statuses from the binary, no crate count.

use std::path::Path;

/// One "`code` ([path:line](../path#Lline))" in the tour.
#[derive(Debug)]
struct Quote {
    code: String,
    path: String,
    line: usize,
    url: String,
}

/// Every quote in `text`: a code span followed by ` ([` and a `path:line` link.
fn quotes(text: &str) -> Vec<Quote> {
    let mut found = Vec::new();
    for (at, _) in text.match_indices("` ([") {
        // A code span holds no backtick: it opens at the previous one.
        let Some(open) = text[..at].rfind('`') else {
            continue;
        };
        // Table cells escape `|` as `\|`; the source has the plain character.
        let code = text[open + 1..at].replace("\\|", "|");
        let rest = &text[at + 4..];
        let Some((label, rest)) = rest.split_once("](") else {
            continue;
        };
        let Some((url, _)) = rest.split_once(')') else {
            continue;
        };
        let Some((path, line)) = label.rsplit_once(':') else {
            continue;
        };
        found.push(Quote {
            code,
            path: path.to_string(),
            line: line.parse().unwrap_or(0),
            url: url.to_string(),
        });
    }
    found
}

#[test]
fn tour_links_point_at_the_quoted_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut stale = Vec::new();
    let docs = checked_files(root);
    let docs = docs
        .iter()
        .filter(|f| f.starts_with("docs/") && f.ends_with(".md"));
    for doc in docs {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        let quotes = quotes(&text);
        if doc == "docs/tour.md" {
            assert!(quotes.len() >= 40, "only {} quotes found", quotes.len());
        }
        for quote in &quotes {
            assert_eq!(
                quote.url,
                format!("../{}#L{}", quote.path, quote.line),
                "{doc}: link text and target disagree"
            );
            let source = std::fs::read_to_string(root.join(&quote.path))
                .unwrap_or_else(|e| panic!("{doc}: {}: {e}", quote.path));
            let lines: Vec<&str> = source.lines().collect();
            let linked = lines.get(quote.line.wrapping_sub(1)).copied().unwrap_or("");
            if !linked.contains(&quote.code) {
                let now: Vec<usize> = (lines.iter().enumerate())
                    .filter(|(_, l)| l.contains(&quote.code))
                    .map(|(i, _)| i + 1)
                    .collect();
                stale.push(format!(
                    "{doc}: {}:{} does not contain `{}` (found at lines {now:?})",
                    quote.path, quote.line, quote.code
                ));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale links in the docs:\n{}",
        stale.join("\n")
    );
}

#[test]
fn pictures_in_the_docs_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (doc, dir) in [("docs/tour.md", "docs"), ("README.md", "")] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        for (at, _) in text.match_indices("](") {
            let target = &text[at + 2..];
            let target = &target[..target.find(')').unwrap_or(0)];
            if target.ends_with(".png") || target.ends_with(".svg") {
                let path = root.join(dir).join(target);
                assert!(path.exists(), "{doc}: {} is missing", path.display());
            }
        }
    }
}

#[test]
fn the_quote_parser_reads_a_table_cell() {
    let text = "| x | `a \\| b` ([src/lib.rs:3](../src/lib.rs#L3)) |";
    let found = quotes(text);
    assert_eq!(found.len(), 1);
    assert_eq!(found[0].code, "a | b");
    assert_eq!(found[0].line, 3);
}

// ## Paths and constants the teaching text names ----------------------------------------------

/// The folders a repository path in the text starts with.
const PATH_ROOTS: [&str; 6] = [
    "src/",
    "tests/",
    "docs/",
    "examples/",
    "shaders/",
    "exercises/",
];

/// Course text: where a bare "timeout (60 s)" or "two frames in flight" is checked as well.
fn is_course_text(path: &str) -> bool {
    let pages = [
        "README.md",
        "docs/tour.md",
        "docs/learn.md",
        "docs/window.md",
    ];
    pages.contains(&path) || (path.starts_with("exercises/") && path.ends_with(".md"))
}

/// Every file whose text names paths and constants, relative to the root: the READMEs, the
/// docs, the examples, the shaders, the exercises' files and `src/lib.rs`'s header.
fn checked_files(root: &Path) -> Vec<String> {
    let mut files = vec![
        "README.md".to_string(),
        "CONTRIBUTING.md".to_string(),
        "src/lib.rs".to_string(),
    ];
    let mut stack = vec![
        root.join("docs"),
        root.join("examples"),
        root.join("shaders"),
        root.join("exercises"),
    ];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let text = [".md", ".rs", ".glsl", ".vert", ".frag"];
            if text.iter().any(|ext| name.ends_with(ext)) {
                let relative = path.strip_prefix(root).unwrap();
                files.push(relative.to_string_lossy().into_owned());
            }
        }
    }
    files.sort();
    files
}

/// The part of a file a reader reads as text: all of a Markdown file; the comments of Rust
/// files (whole-line `//`, `///`, `//!`) and of shaders (`//` to the end of the line).
/// Lines keep their numbers, so messages can point at them.
fn prose(path: &str, source: &str) -> Vec<(usize, String)> {
    let lines = source.lines().enumerate().map(|(i, line)| (i + 1, line));
    if path.ends_with(".md") {
        return lines.map(|(n, line)| (n, line.to_string())).collect();
    }
    let rust = path.ends_with(".rs");
    lines
        .filter_map(|(n, line)| {
            let comment = if rust {
                line.trim_start().strip_prefix("//")
            } else {
                line.find("//").map(|at| &line[at + 2..])
            };
            comment.map(|c| (n, c.to_string()))
        })
        .collect()
}

/// Repository paths named in `line` (backticked or bare): `src/…`, `docs/…` and the other
/// roots, not inside a longer path or a URL. Ends at the first character a path here does
/// not use, so `file:line` and trailing punctuation are left out.
fn named_paths(line: &str) -> Vec<String> {
    let mut found = Vec::new();
    for root in PATH_ROOTS {
        for (at, _) in line.match_indices(root) {
            let before = line[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || "/._-".contains(c)) {
                continue;
            }
            let token: String = line[at..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || "_./-".contains(*c))
                .collect();
            found.push(token.trim_end_matches(['.', ',']).to_string());
        }
    }
    found
}

/// A path written as a pattern, not a file: `exercises/solutions/N-NAME`, `shaders/FILE`.
fn is_placeholder(path: &str) -> bool {
    let words = ["N", "NAME", "FILE", "DIR", "PATH", "SCENE", "NNN", "OUT"];
    path.split(['/', '-', '_', '.'])
        .any(|part| words.contains(&part))
}

/// Relative Markdown links, `[text](target)`, without their `#anchor`.
fn relative_links(line: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (at, _) in line.match_indices("](") {
        let rest = &line[at + 2..];
        let Some(end) = rest.find(')') else { continue };
        let target = &rest[..end];
        let external = ["http://", "https://", "mailto:", "#"];
        if target.is_empty() || external.iter().any(|e| target.starts_with(e)) {
            continue;
        }
        found.push(target.split('#').next().unwrap().to_string());
    }
    found
}

/// Every path a reader is sent to, as "file:line: problem".
fn broken_paths(root: &Path) -> Vec<String> {
    let mut broken = Vec::new();
    for file in checked_files(root) {
        let source = std::fs::read_to_string(root.join(&file)).unwrap();
        let dir = Path::new(&file).parent().unwrap();
        for (n, line) in prose(&file, &source) {
            for path in named_paths(&line) {
                if !root.join(&path).exists() && !is_placeholder(&path) {
                    broken.push(format!("{file}:{n}: `{path}` does not exist"));
                }
            }
            if file.ends_with(".md") {
                for link in relative_links(&line) {
                    if !root.join(dir).join(&link).exists() {
                        broken.push(format!("{file}:{n}: link ({link}) leads nowhere"));
                    }
                }
            }
        }
    }
    broken
}

#[test]
fn every_path_the_text_names_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let broken = broken_paths(root);
    assert!(
        broken.is_empty(),
        "paths in the docs, READMEs and comments that do not exist:\n{}",
        broken.join("\n")
    );
}

/// `const NAME: T = VALUE;` in the examples, the exercises and `src/`, as (file, VALUE) by
/// name.
fn constants(root: &Path) -> std::collections::HashMap<String, Vec<(String, String)>> {
    let mut found: std::collections::HashMap<String, Vec<(String, String)>> = Default::default();
    let mut stack = vec![
        root.join("examples"),
        root.join("exercises"),
        root.join("src"),
    ];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let file = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            for line in std::fs::read_to_string(&path).unwrap().lines() {
                let line = line.trim_start();
                let line = line.strip_prefix("pub ").unwrap_or(line);
                let Some(rest) = line.strip_prefix("const ") else {
                    continue;
                };
                let (Some((name, rest)), true) = (rest.split_once(':'), line.ends_with(';')) else {
                    continue;
                };
                let Some((_, value)) = rest.split_once('=') else {
                    continue;
                };
                let value = value.trim().trim_end_matches(';').to_string();
                let entry = found.entry(name.trim().to_string()).or_default();
                entry.push((file.clone(), value));
            }
        }
    }
    found
}

/// A constant's value as a number, in seconds for the timeouts (`…_NS`, `Duration`).
fn value_of(name: &str, expression: &str) -> Option<f64> {
    let number = |text: &str| text.trim().replace('_', "").parse::<f64>().ok();
    for (call, scale) in [
        ("Duration::from_secs(", 1.0),
        ("Duration::from_millis(", 1e-3),
    ] {
        if let Some(inner) = expression.trim().strip_prefix(call) {
            return Some(number(inner.trim_end_matches(')'))? * scale);
        }
    }
    let number = number(expression)?;
    Some(if name.ends_with("_NS") {
        number / 1e9
    } else {
        number
    })
}

/// A number as the text writes it: "60 s", "2", "two".
fn stated_number(text: &str) -> Option<f64> {
    let words = [
        "zero", "one", "two", "three", "four", "five", "six", "seven", "eight",
    ];
    let text = text.trim().trim_end_matches(" s").trim();
    if let Some(n) = words.iter().position(|w| *w == text) {
        return Some(n as f64);
    }
    text.replace(['_', ','], "").parse().ok()
}

/// What the text says of constants, against the code, as "file:line: problem". A claim is
/// `` `NAME` (VALUE) `` or `` `NAME = VALUE` ``; in the course text also a bare
/// "timeout (N s)" (which must name its constant) and "N frames in flight".
fn wrong_constants(root: &Path) -> Vec<String> {
    let constants = constants(root);
    let mut wrong = Vec::new();
    let check = |wrong: &mut Vec<String>, place: &str, name: &str, stated: &str| {
        let Some(definitions) = constants.get(name) else {
            wrong.push(format!(
                "{place}: `{name}` is not a constant in examples/ or src/"
            ));
            return;
        };
        for (file, expression) in definitions {
            let (Some(code), Some(text)) = (value_of(name, expression), stated_number(stated))
            else {
                continue;
            };
            if (code - text).abs() > 1e-9 * code.abs().max(1.0) {
                wrong.push(format!(
                    "{place}: says {name} is {stated}, {file} says `{expression}`"
                ));
            }
        }
    };
    let is_name = |s: &str| {
        s.len() >= 3
            && s.chars()
                .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
    };
    for file in checked_files(root) {
        let source = std::fs::read_to_string(root.join(&file)).unwrap();
        for (n, line) in prose(&file, &source) {
            let place = format!("{file}:{n}");
            let spans: Vec<&str> = line.split('`').collect();
            for (i, span) in spans.iter().enumerate().skip(1).step_by(2) {
                if let Some((name, value)) = span.split_once(" = ") {
                    if is_name(name.trim()) {
                        check(&mut wrong, &place, name.trim(), value);
                    }
                } else if is_name(span) {
                    let after = spans.get(i + 1).copied().unwrap_or("");
                    if let Some(inner) = after.strip_prefix(" (") {
                        let inner = inner.split(')').next().unwrap_or("");
                        if stated_number(inner).is_some() {
                            check(&mut wrong, &place, span, inner);
                        }
                    }
                }
            }
            if !is_course_text(&file) {
                continue;
            }
            let lower = line.to_lowercase();
            for (at, _) in lower.match_indices("timeout") {
                let near: String = line[at..].chars().take(40).collect();
                let has_seconds = near.contains(" s)") || near.contains(" s,");
                if has_seconds && !near.contains('`') {
                    wrong.push(format!(
                        "{place}: a timeout in seconds without its constant: write `NAME` (N s)"
                    ));
                }
            }
            for (at, _) in lower.match_indices(" frames in flight") {
                let count = lower[..at].rsplit(' ').next().unwrap_or("");
                if stated_number(count).is_some() {
                    check(&mut wrong, &place, "MAX_FRAMES_IN_FLIGHT", count);
                }
            }
        }
    }
    wrong
}

#[test]
fn the_constants_the_text_quotes_are_the_codes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let wrong = wrong_constants(root);
    assert!(
        wrong.is_empty(),
        "constants the text states differently from the code:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_path_and_constant_readers_find_what_they_should() {
    let line = "see `src/lib.rs:12`, docs/tour.md. and https://x.org/src/a.rs or ../src/b.rs";
    assert_eq!(named_paths(line), ["src/lib.rs", "docs/tour.md"]);
    assert_eq!(
        relative_links("[a](../x.md#top) [b](https://y) [c](#z)"),
        ["../x.md"]
    );
    assert!(is_placeholder("exercises/solutions/N-NAME"));
    assert!(!is_placeholder("tests/MISTAKES.md"));
    assert_eq!(value_of("GPU_TIMEOUT_NS", "60_000_000_000"), Some(60.0));
    assert_eq!(value_of("T", "Duration::from_secs(60)"), Some(60.0));
    assert_eq!(stated_number("60 s"), Some(60.0));
    assert_eq!(stated_number("two"), Some(2.0));
}

// ## Numbers the text quotes from Cargo.toml and the binary ---------------------------------

/// Every "Rust ≥ X.Y" in the checked text, as "file:line: problem" where it is not
/// `Cargo.toml`'s `rust-version`.
fn wrong_rust_versions(root: &Path) -> Vec<String> {
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let msrv = (manifest.lines())
        .find_map(|line| line.strip_prefix("rust-version = "))
        .expect("Cargo.toml names its rust-version")
        .trim_matches('"')
        .to_string();
    let mut wrong = Vec::new();
    for file in checked_files(root) {
        let source = std::fs::read_to_string(root.join(&file)).unwrap();
        for (n, line) in prose(&file, &source) {
            for (at, _) in line.match_indices("Rust ≥ ") {
                let stated: String = line[at + "Rust ≥ ".len()..]
                    .chars()
                    .take_while(|c| c.is_ascii_digit() || *c == '.')
                    .collect();
                let stated = stated.trim_end_matches('.');
                if stated != msrv {
                    wrong.push(format!(
                        "{file}:{n}: says Rust ≥ {stated}, Cargo.toml's rust-version is {msrv}"
                    ));
                }
            }
        }
    }
    wrong
}

#[test]
fn the_rust_version_the_text_quotes_is_cargo_tomls() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let wrong = wrong_rust_versions(root);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    let install = std::fs::read_to_string(root.join("docs/install.md")).unwrap();
    assert!(
        install.contains("Rust ≥ "),
        "docs/install.md names no Rust version"
    );
}

/// The binary's exit statuses, `Name = N,` in `enum Status` of `src/bin/vkphong/exit.rs`.
fn exit_statuses(root: &Path) -> Vec<(String, u8)> {
    let source = std::fs::read_to_string(root.join("src/bin/vkphong/exit.rs")).unwrap();
    let (_, body) = source.split_once("pub enum Status {").expect("enum Status");
    let (body, _) = body.split_once('}').unwrap();
    (body.lines())
        .filter_map(|line| {
            let (name, value) = line.trim().trim_end_matches(',').split_once(" = ")?;
            Some((name.to_string(), value.parse().ok()?))
        })
        .collect()
}

/// The rows `| N | text |` of the exit-status table of `docs/cli.md`.
fn exit_table(page: &str) -> Vec<u8> {
    let (_, table) = page
        .split_once("| exit status | meaning |\n|---|---|\n")
        .expect("docs/cli.md has the exit-status table");
    (table.lines())
        .take_while(|line| line.starts_with("| "))
        .map(|line| line[2..].split(' ').next().unwrap().parse().unwrap())
        .collect()
}

/// "exits with code N" where the text speaks of a missing display, as "file:line: problem"
/// unless N is `Status::NoDisplay`.
fn wrong_display_codes(root: &Path, no_display: u8) -> Vec<String> {
    let mut wrong = Vec::new();
    for file in checked_files(root) {
        let source = std::fs::read_to_string(root.join(&file)).unwrap();
        let prose: Vec<(usize, String)> = prose(&file, &source);
        // A sentence may break after "code": read each line with the next.
        for (i, (n, line)) in prose.iter().enumerate() {
            let next = prose.get(i + 1).map_or("", |(_, l)| l.as_str());
            let text = format!("{line} {next}");
            let display = text.contains("DISPLAY") || text.contains("display");
            let Some(at) = line.find("exits with code ") else {
                continue;
            };
            let code: String = text[at + "exits with code ".len()..]
                .chars()
                .take_while(char::is_ascii_digit)
                .collect();
            if display && code.parse() != Ok(no_display) {
                wrong.push(format!(
                    "{file}:{n}: a missing display exits with {code}, the code says {no_display}"
                ));
            }
        }
    }
    wrong
}

#[test]
fn the_exit_statuses_the_text_quotes_are_the_binarys() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let statuses = exit_statuses(root);
    let codes: Vec<u8> = statuses.iter().map(|(_, code)| *code).collect();
    assert_eq!(codes.len(), 6, "enum Status: {statuses:?}");
    let page = std::fs::read_to_string(root.join("docs/cli.md")).unwrap();
    assert_eq!(
        exit_table(&page),
        codes,
        "docs/cli.md's table against exit.rs"
    );
    let no_display = (statuses.iter())
        .find(|(name, _)| name == "NoDisplay")
        .expect("Status::NoDisplay")
        .1;
    let wrong = wrong_display_codes(root, no_display);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    let window = std::fs::read_to_string(root.join("docs/window.md")).unwrap();
    assert!(
        window.contains("exits with code "),
        "docs/window.md: no status"
    );
}

/// A count of crates changes with every dependency update: the teaching text and the user
/// pages quote none (docs/performance.md, where measurements live, says when it measured).
#[test]
fn the_text_quotes_no_crate_count() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut quoted = Vec::new();
    for file in checked_files(root) {
        if file == "docs/performance.md" {
            continue;
        }
        let source = std::fs::read_to_string(root.join(&file)).unwrap();
        for (n, line) in prose(&file, &source) {
            let words: Vec<&str> = line.split_whitespace().collect();
            for pair in words.windows(2) {
                let number = pair[0].trim_matches(|c: char| !c.is_ascii_digit());
                if !number.is_empty() && pair[1].starts_with("crates") {
                    quoted.push(format!("{file}:{n}: {} {}", pair[0], pair[1]));
                }
            }
        }
    }
    assert!(
        quoted.is_empty(),
        "crate counts quoted:\n{}",
        quoted.join("\n")
    );
}
