//! The texts at the end of `--help`: the exit statuses and each command's examples.

/// What each exit status means, for `--help` (docs/cli.md has the same table).
pub const EXIT_CODES: &str = "\
Exit status:
  0  Done.
  1  A check failed: the exercise is not solved, or the validation layer reported errors.
  2  Usage: the command line, or a file or value it names, is wrong.
  3  Cannot run here: no display to open the window on (`vkphong render` needs none).
  4  Cannot run here: no Vulkan loader, no usable device, or no validation layer.
  5  The run failed: a Vulkan call, the GPU, or vkphong itself.";

/// Each command's examples: a command line, and what it does. Every `--help` ends with its
/// list ([`section`]); the tests below parse every line and count each list.
pub mod examples {
    /// One example: the command line, and what it does.
    pub type Example = (&'static str, &'static str);

    pub const VKPHONG: &[Example] = &[
        (
            "vkphong",
            "open the window on the default scene (the sphere)",
        ),
        (
            "vkphong render --scene cube --out cube.png",
            "render the cube offscreen, to cube.png",
        ),
        ("vkphong exercise list", "the exercises, in order"),
        (
            "vkphong info",
            "the Vulkan devices, and which one vkphong uses",
        ),
    ];
    pub const WINDOW: &[Example] = &[
        (
            "vkphong window --scene cube --light -2,3,2",
            "the cube, lit from the upper left",
        ),
        (
            "vkphong window --mesh assets/models/spot.obj",
            "a Wavefront OBJ mesh (a checkout's cow)",
        ),
        (
            "vkphong window --frames 100 --screenshot shot.png",
            "100 frames, then the last one saved to shot.png, and exit",
        ),
    ];
    pub const RENDER: &[Example] = &[
        ("vkphong render", "the sphere, 800×600, to vkphong.png"),
        (
            "vkphong render --scene triangle --shininess 50 --out triangle.png",
            "one triangle with a tighter highlight",
        ),
        (
            "vkphong render --width 1920 --height 1080 --out sphere.jpg",
            "full HD, as a JPEG (the extension picks the format)",
        ),
        (
            "vkphong render --animation 60 --out turn.png",
            "a 60-frame turntable: turn-0000.png … turn-0059.png",
        ),
    ];
    pub const INFO: &[Example] = &[
        (
            "vkphong info",
            "the Vulkan version, the devices, the one used",
        ),
        ("vkphong info --json", "the same, for a script"),
    ];
    pub const FIGURE: &[Example] = &[
        (
            "vkphong figure terms --out terms.png",
            "ambient, diffuse, specular and their sum, side by side",
        ),
        (
            "vkphong figure views --print-commands",
            "the `vkphong render` command of each panel",
        ),
    ];
    pub const BENCH: &[Example] = &[
        ("vkphong bench", "every workload at 1920×1080, as tables"),
        (
            "vkphong bench --workload sphere-200k --timed-frames 100",
            "one workload, more frames",
        ),
        (
            "vkphong bench --cold-start --animation 30 --json",
            "start-up and a 30-frame animation too, as JSON",
        ),
    ];
    pub const EXERCISE: &[Example] = &[
        (
            "vkphong exercise list",
            "the exercises and the file each asks you to edit",
        ),
        (
            "vkphong exercise check 1",
            "check your shader for exercise 1",
        ),
        ("vkphong exercise hint 1", "exercise 1's next hint"),
    ];
    pub const EXERCISE_LIST: &[Example] = &[
        ("vkphong exercise list", "the exercises, in order"),
        ("vkphong exercise list --json", "the same, for a script"),
    ];
    pub const EXERCISE_INIT: &[Example] = &[
        (
            "vkphong exercise init vkphong-exercises",
            "the shader track's starting files, for an installed vkphong",
        ),
        (
            "vkphong exercise check 1 --shader vkphong-exercises/exercises",
            "then check exercise 1 from outside that folder",
        ),
    ];
    pub const EXERCISE_CHECK: &[Example] = &[
        (
            "vkphong exercise check 1",
            "your shader for exercise 1, against the oracle",
        ),
        (
            "vkphong exercise check 1 --shader my-phong.frag",
            "a shader somewhere else",
        ),
        (
            "vkphong exercise check 2 --json",
            "the verdict as JSON, for a script",
        ),
        (
            "vkphong exercise check 10",
            "the Vulkan track: builds and runs your program (in a checkout)",
        ),
    ];
    pub const EXERCISE_HINT: &[Example] = &[
        ("vkphong exercise hint 1", "the next hint you have not seen"),
        ("vkphong exercise hint 1 2", "hint 2 again"),
    ];
    pub const EXERCISE_WATCH: &[Example] = &[
        ("vkphong exercise watch 1", "check again at every save"),
        (
            "vkphong exercise watch 1 --exit-on-pass",
            "stop at the first pass",
        ),
    ];
    pub const COMPLETIONS: &[Example] = &[
        (
            "vkphong completions bash",
            "bash's script (save it as ~/.local/share/bash-completion/completions/vkphong)",
        ),
        (
            "vkphong completions zsh",
            "zsh's (save it as ~/.zfunc/_vkphong)",
        ),
    ];
    pub const MAN: &[Example] = &[
        (
            "vkphong man",
            "the man page on stdout (pipe it to `man -l -`)",
        ),
        (
            "vkphong man --out-dir man",
            "one page per command, into man/",
        ),
    ];

    /// The `Examples:` section: each command line, and under it what it does.
    pub fn section(examples: &[Example]) -> String {
        let mut text = String::from("Examples:");
        for (command, what) in examples {
            text.push_str(&format!("\n  {command}\n      {what}"));
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, Parser};

    use crate::args::Cli;

    /// Each command's name and the command lines of the `Examples:` that end its `--help`
    /// and its `-h`, in order; vkphong and every command but clap's `help`.
    fn examples_shown() -> Vec<(String, Vec<String>)> {
        fn walk(command: &mut clap::Command, path: &str, found: &mut Vec<(String, Vec<String>)>) {
            let name = format!("{path} {}", command.get_name()).trim().to_string();
            if name.ends_with(" help") {
                return;
            }
            for help in [
                command.render_long_help().to_string(),
                command.render_help().to_string(),
            ] {
                let (_, section) = help
                    .rsplit_once("\nExamples:\n")
                    .unwrap_or_else(|| panic!("`{name} --help` has no examples:\n{help}"));
                let lines: Vec<&str> = section.lines().collect();
                let commands: Vec<String> = (lines.iter())
                    .filter_map(|line| line.strip_prefix("  vkphong"))
                    .map(|rest| format!("vkphong{rest}"))
                    .collect();
                assert_eq!(
                    lines.len(),
                    2 * commands.len(),
                    "{name}: nothing after them"
                );
                found.push((name.clone(), commands));
            }
            for sub in command.get_subcommands_mut() {
                walk(sub, &name, found);
            }
        }
        let mut found = Vec::new();
        walk(&mut Cli::command(), "", &mut found);
        found
    }

    /// Every command's `--help`, and `-h`, ends with an `Examples:` section of two to four
    /// command lines.
    #[test]
    fn every_help_ends_with_two_to_four_examples() {
        let shown = examples_shown();
        for (name, commands) in &shown {
            assert!((2..=4).contains(&commands.len()), "{name}: {commands:?}");
        }
        assert_eq!(
            shown.len(),
            2 * 14,
            "vkphong and its 13 commands, --help and -h"
        );
    }

    /// Catches an example that no longer works: an option renamed, a value that is not one.
    /// The lines parsed are the ones `--help` shows.
    #[test]
    fn every_example_is_a_command_line_vkphong_accepts() {
        for (_, commands) in examples_shown() {
            for command in commands {
                let words: Vec<&str> = command.split_whitespace().collect();
                if let Err(error) = Cli::try_parse_from(&words) {
                    panic!("{command}: {error}");
                }
            }
        }
    }
}
