//! `vkphong exercise hint N [K]`: an exercise's hints, one at a time.
//!
//! Any exercise folder (`exercises/N-name/`, of either track) may hold a `hints.md`: a title
//! line, then one `## ` section per hint, in the order to reveal them. [`next`] prints the
//! first hint not yet seen and remembers, in a small file under the state folder (the
//! command uses `target/exercises/`), how many were shown; [`hint`] prints hint K again.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// An exercise's hints, read from its `hints.md`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Hints {
    /// The folder's name, e.g. `1-diffuse`: names the state file.
    pub slug: String,
    /// Each hint's text, its `## ` heading first.
    pub sections: Vec<String>,
}

/// One hint, as shown.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Shown {
    /// 1, 2, …
    pub number: usize,
    /// How many hints the exercise has.
    pub total: usize,
    /// The hint's text.
    pub text: String,
}

impl Hints {
    /// Reads `FOLDER/hints.md`.
    pub fn read(folder: &Path) -> Result<Self> {
        let path = folder.join("hints.md");
        let text = std::fs::read_to_string(&path).map_err(|cause| Error::Io {
            path: path.display().to_string(),
            cause,
        })?;
        let slug = folder
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        Ok(Self {
            slug,
            sections: sections(&text),
        })
    }

    /// Hint `number` (1-based), or an error naming how many there are.
    pub fn get(&self, number: usize) -> Result<Shown> {
        let total = self.sections.len();
        let text = number
            .checked_sub(1)
            .and_then(|i| self.sections.get(i))
            .ok_or_else(|| {
                Error::InvalidInput(format!(
                    "{} has hints 1 to {total}, not {number}",
                    self.slug
                ))
            })?;
        Ok(Shown {
            number,
            total,
            text: text.clone(),
        })
    }
}

/// The `## ` sections of a hints file; what comes before the first is its title.
fn sections(text: &str) -> Vec<String> {
    let mut sections: Vec<String> = Vec::new();
    for line in text.lines() {
        if line.starts_with("## ") {
            sections.push(String::new());
        }
        if let Some(section) = sections.last_mut() {
            section.push_str(line);
            section.push('\n');
        }
    }
    sections.iter().map(|s| s.trim_end().to_string()).collect()
}

/// The folder of exercise `number` under `ROOT/exercises/`: the one named `NUMBER-…`.
pub fn folder_of(root: &Path, number: u32) -> Result<PathBuf> {
    let exercises = root.join("exercises");
    let prefix = format!("{number}-");
    let entries = std::fs::read_dir(&exercises).map_err(|cause| Error::Io {
        path: exercises.display().to_string(),
        cause,
    })?;
    entries
        .filter_map(|entry| entry.ok())
        .map(|entry| entry.path())
        .find(|path| {
            path.is_dir()
                && path
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with(&prefix))
        })
        .ok_or_else(|| {
            Error::InvalidInput(format!(
                "there is no exercise {number} in {} (`vkphong exercise list`)",
                exercises.display()
            ))
        })
}

/// The first hint of `folder` not shown yet, remembered in `STATE/SLUG.hints-seen`; `None`
/// when every hint has been shown (then [`hint`] shows one again).
pub fn next(folder: &Path, state: &Path) -> Result<(Hints, Option<Shown>)> {
    let hints = Hints::read(folder)?;
    let file = state.join(format!("{}.hints-seen", hints.slug));
    // A missing or unreadable count means none seen yet: the worst case repeats a hint.
    let seen: usize = std::fs::read_to_string(&file)
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(0);
    if seen >= hints.sections.len() {
        return Ok((hints, None));
    }
    let shown = hints.get(seen + 1)?;
    std::fs::create_dir_all(state)
        .and_then(|()| std::fs::write(&file, format!("{}\n", seen + 1)))
        .map_err(|cause| Error::Io {
            path: file.display().to_string(),
            cause,
        })?;
    Ok((hints, Some(shown)))
}

/// Hint `number` of `folder`, whether or not it was shown before.
pub fn hint(folder: &Path, number: usize) -> Result<Shown> {
    Hints::read(folder)?.get(number)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_split_at_second_level_headings_and_drop_the_title() {
        let text = "# Hints\n\nintro\n## Hint 1\none\n\n## Hint 2\ntwo\n### not a new one\n";
        assert_eq!(
            sections(text),
            ["## Hint 1\none", "## Hint 2\ntwo\n### not a new one"]
        );
    }

    #[test]
    fn next_reveals_one_hint_at_a_time_then_none() {
        let dir = std::env::temp_dir().join(format!("vkphong-hints-{}", std::process::id()));
        let folder = dir.join("exercises/7-example");
        std::fs::create_dir_all(&folder).unwrap();
        std::fs::write(folder.join("hints.md"), "# t\n## A\na\n## B\nb\n").unwrap();
        let state = dir.join("state");
        let shown = |r: Result<(Hints, Option<Shown>)>| r.unwrap().1.map(|s| s.number);
        assert_eq!(shown(next(&folder, &state)), Some(1));
        assert_eq!(shown(next(&folder, &state)), Some(2));
        assert_eq!(shown(next(&folder, &state)), None);
        assert_eq!(hint(&folder, 1).unwrap().text, "## A\na");
        assert!(hint(&folder, 3).is_err());
        assert_eq!(folder_of(&dir, 7).unwrap(), folder);
        assert!(folder_of(&dir, 8).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
