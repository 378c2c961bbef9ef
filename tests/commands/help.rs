//! Every command's `--help`, as reviewed: each is compared byte for byte with its file under
//! tests/commands/help/ (`vkphong-render.txt` is `vkphong render --help`), and all of them
//! speak one vocabulary: a long option that two commands share means the same in both.
//!
//! After changing an option or its help on purpose, write the files again and review their
//! diff: `VKPHONG_UPDATE_HELP=1 cargo test --release --test commands help::`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::common;

fn help_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/commands/help")
}

/// The output of `vkphong WORDS… FLAG` (`--help` or `-h`).
fn help(words: &[String], flag: &str) -> String {
    let output = common::vkphong_command()
        .args(words)
        .arg(flag)
        .output()
        .expect("run vkphong");
    assert!(output.status.success(), "{words:?} {flag}");
    String::from_utf8(output.stdout).expect("help is UTF-8")
}

/// The command names under `Commands:` in a help text (`help` left out: clap's own).
fn subcommands(help: &str) -> Vec<String> {
    let Some((_, list)) = help.split_once("\nCommands:\n") else {
        return Vec::new();
    };
    (list.lines())
        .take_while(|line| line.starts_with("  "))
        .filter_map(|line| line.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

/// Every command, `vkphong` itself first, as the words that name it.
fn commands() -> Vec<Vec<String>> {
    let mut found = vec![Vec::new()];
    let mut next = 0;
    while next < found.len() {
        let words = found[next].clone();
        for name in subcommands(&help(&words, "--help")) {
            found.push([words.clone(), vec![name]].concat());
        }
        next += 1;
    }
    found
}

fn file_name(words: &[String]) -> String {
    let mut name = String::from("vkphong");
    for word in words {
        name.push('-');
        name.push_str(word);
    }
    name + ".txt"
}

#[test]
fn every_help_is_the_reviewed_one() {
    let update = std::env::var_os("VKPHONG_UPDATE_HELP").is_some();
    let mut expected_files = Vec::new();
    let mut differ = Vec::new();
    for words in commands() {
        let name = file_name(&words);
        let path = help_dir().join(&name);
        let text = help(&words, "--help");
        if update {
            std::fs::create_dir_all(help_dir()).unwrap();
            std::fs::write(&path, &text).unwrap();
        } else if std::fs::read_to_string(&path).ok().as_deref() != Some(text.as_str()) {
            differ.push(name.clone());
            let actual = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(&name);
            std::fs::write(&actual, &text).unwrap();
            eprintln!("{name}: `diff {} {}`", path.display(), actual.display());
        }
        expected_files.push(name);
    }
    let mut files: Vec<String> = std::fs::read_dir(help_dir())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    expected_files.sort();
    assert_eq!(files, expected_files, "one file per command, no other");
    assert!(
        differ.is_empty(),
        "--help differs from the reviewed text for {differ:?}; if the change is meant, run \
         `VKPHONG_UPDATE_HELP=1 cargo test --release --test commands help::` and review the diff"
    );
}

/// One long option as a command's short help (`-h`) shows it.
#[derive(Clone, Debug, PartialEq)]
struct Meaning {
    /// `<PIXELS>`, `[<K>]`, or nothing for a switch.
    value: String,
    /// `[possible values: …]`, or nothing.
    values: String,
    /// The line of help, without its `[default: …]`: defaults may differ between commands.
    help: String,
}

/// The long options of a short help text, in order: name and meaning.
fn long_options(help: &str) -> Vec<(String, Meaning)> {
    let mut options: Vec<(String, Meaning)> = Vec::new();
    let mut open = false;
    for line in help.lines() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        let option = trimmed.strip_prefix("--").or_else(|| {
            (trimmed.starts_with('-') && trimmed.get(2..6) == Some(", --")).then(|| &trimmed[6..])
        });
        match option {
            Some(rest) if indent <= 6 => {
                let (head, text) = rest.split_once("  ").unwrap_or((rest, ""));
                let (name, value) = head.split_once([' ', '=']).unwrap_or((head, ""));
                let meaning = Meaning {
                    value: value.trim().to_string(),
                    values: String::new(),
                    help: text.trim().to_string(),
                };
                options.push((name.to_string(), meaning));
                open = true;
            }
            // Help on the lines below the option (clap's layout when a line would be long).
            _ if open && indent > 6 && !trimmed.is_empty() => {
                let help = &mut options.last_mut().unwrap().1.help;
                if !help.is_empty() {
                    help.push(' ');
                }
                help.push_str(trimmed);
            }
            _ => open = false,
        }
    }
    for (_, meaning) in &mut options {
        let help = std::mem::take(&mut meaning.help);
        let (help, values) = match help.split_once("[possible values: ") {
            Some((help, values)) => (help.to_string(), values.trim_end_matches(']').to_string()),
            None => (help, String::new()),
        };
        let help = match help.split_once("[default: ") {
            Some((before, after)) => {
                let after = after.split_once(']').map_or("", |(_, after)| after);
                format!("{before}{after}")
            }
            None => help,
        };
        meaning.help = help.trim().to_string();
        meaning.values = values;
    }
    options
}

/// A long option that two commands share takes the same kind of value, the same possible
/// values, and says the same in its line of help: `--shading` in `render` and `bench` used to
/// pick a shading model in one and a pipeline in the other.
#[test]
fn a_long_option_means_the_same_in_every_command() {
    let mut seen: BTreeMap<String, (String, Meaning)> = BTreeMap::new();
    let mut clashes = Vec::new();
    for words in commands() {
        let command = format!("vkphong {}", words.join(" "));
        for (name, meaning) in long_options(&help(&words, "-h")) {
            // clap's own: its help text says whether --help shows more.
            if name == "help" || name == "version" {
                continue;
            }
            match seen.get(&name) {
                Some((first, known)) if *known != meaning => {
                    clashes.push(format!(
                        "--{name}: {first}: {known:?}\n    {command}: {meaning:?}"
                    ));
                }
                Some(_) => {}
                None => {
                    seen.insert(name, (command.clone(), meaning));
                }
            }
        }
    }
    // The parser itself: every option of `render` is found, with its value and help.
    let render = &seen["width"].1;
    assert_eq!(render.value, "<PIXELS>");
    assert_eq!(render.help, "Width in pixels");
    assert!(seen["shading"].1.values.contains("blinn-phong"));
    assert!(seen.len() > 40, "{} long options found", seen.len());
    assert!(clashes.is_empty(), "{}", clashes.join("\n"));
}

/// The parser of the test above tells meanings apart: two commands whose `--shading` takes
/// different values, or whose `--frames` takes a different kind of value, are a clash.
#[test]
fn the_vocabulary_check_sees_a_clash() {
    let render = "Options:\n      --shading <SHADING>  Shading model [default: phong] [possible \
                  values: phong, flat]\n      --frames <K>\n          Frames of an animation\n";
    let bench = "Options:\n      --shading <SHADING>  Shading model [default: phong] [possible \
                 values: phong]\n      --frames <N>\n          Frames of an animation\n";
    let (render, bench) = (long_options(render), long_options(bench));
    assert_eq!(render.len(), 2);
    assert_eq!(render[0].1.help, "Shading model");
    assert_eq!(render[1].1.help, "Frames of an animation");
    assert_ne!(render[0].1, bench[0].1);
    assert_ne!(render[1].1, bench[1].1);
    let again = long_options("Options:\n  -o, --out <PATH>  Where to write [default: a.png]\n");
    assert_eq!(again[0].0, "out");
    assert_eq!(again[0].1.value, "<PATH>");
    assert_eq!(again[0].1.help, "Where to write");
}
