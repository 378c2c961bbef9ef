//! The test mode: input scripted per frame, so tests drive a real window deterministically.
//!
//! Owns nothing. A [`Script`] is a queue of [`Step`]s, one taken before each frame. The
//! window applies a step through the same functions its event handlers call: keys go through
//! `controls::action_for_key`, drags and wheel notches through the mouse handlers' actions,
//! resizes through a real `Window::request_inner_size` (the X server then sends the `Resized`
//! event like any other), and a minimise through the `Resized(0×0)` handler, since Xvfb has no
//! window manager that could iconify a window.
//!
//! Two steps exist only for the tests (the `test-hooks` feature, `window::test_hooks`):
//! `ui:NAME` clicks a widget of the panel, and `wait:PATH`, which is not input, holds the
//! script (the window draws on, and polls its shader files every frame) until `PATH` exists.
//! That is how a test edits files while the window runs and still knows which frame sees the
//! edit: it waits for the screenshot before the `wait`, edits, then creates `PATH`; the steps
//! after it see the edited files.

#[cfg(feature = "test-hooks")]
use std::path::PathBuf;

use winit::keyboard::{Key, NamedKey, SmolStr};

use crate::error::{Error, Result};

/// One frame's scripted input.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// A key press.
    Key(Key),
    /// A drag with the left button, in pixels.
    Drag(f32, f32),
    /// Wheel notches (positive zooms in).
    Wheel(f32),
    /// Ask the window system for these inner sizes, one after another, before one frame
    /// (several per frame is how a storm arrives).
    Resize(Vec<(u32, u32)>),
    /// What a minimised window reports: `Resized(0×0)`.
    Minimise,
    /// What a restored window reports: `Resized(its real size)`.
    Restore,
    /// Hold the script, drawing on, until this file exists (test hook).
    #[cfg(feature = "test-hooks")]
    Wait(PathBuf),
    /// A file dropped onto the window, as winit's `DroppedFile` delivers it (test hook).
    #[cfg(feature = "test-hooks")]
    Drop(PathBuf),
    /// Text typed into the panel's focused field, after a `ui:` click on it (test hook).
    #[cfg(feature = "test-hooks")]
    Type(String),
    /// A click on the parameter panel's widget of this name, at this fraction of its width
    /// from the left (0.5 unless given): egui gets a synthetic press, and a release in its
    /// next run. Held until the panel has been laid out once (test hook).
    #[cfg(feature = "test-hooks")]
    Ui {
        /// The widget's name (`kd.g`, `n`, `specular`, `gouraud`, …; see `window::ui`).
        widget: String,
        /// Where across it, 0 (left edge) to 1 (right edge).
        fraction: f32,
    },
}

/// A queue of steps.
#[derive(Clone, Debug, Default)]
pub struct Script {
    steps: std::collections::VecDeque<Step>,
}

/// How many resizes a storm asks for before each frame.
pub const STORM_RESIZES_PER_FRAME: usize = 3;
/// How often (in storm resizes) the storm minimises the window for a couple of frames.
pub const STORM_MINIMISE_EVERY: usize = 60;

impl Script {
    /// Parses `--keys`: comma-separated key names (`1`, `+`, `n`, `left`, `pageup`, `f1`,
    /// `esc`, …), plus `drag:DX:DY` and `wheel:N`; with the `test-hooks` feature also
    /// `ui:NAME[:FRACTION]`, `type:TEXT`, `drop:PATH` and `wait:PATH` (paths and text without
    /// commas). One entry per frame.
    pub fn parse_keys(text: &str) -> Result<Self> {
        let mut script = Script::default();
        for token in text.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            script.steps.push_back(parse_token(token)?);
        }
        Ok(script)
    }

    /// Appends `count` resizes to random sizes between 1×1 and 2000×2000 (reproducible from
    /// `seed`), with a minimise/restore now and then, and finally back to `final_size`.
    pub fn add_resize_storm(&mut self, count: usize, seed: u64, final_size: (u32, u32)) {
        let mut random = SplitMix64(seed);
        let mut sizes: Vec<(u32, u32)> = (0..count)
            .map(|_| (1 + random.below(2000), 1 + random.below(2000)))
            .collect();
        let mut done = 0;
        while !sizes.is_empty() {
            let batch: Vec<_> = sizes
                .drain(..STORM_RESIZES_PER_FRAME.min(sizes.len()))
                .collect();
            let before = done / STORM_MINIMISE_EVERY;
            done += batch.len();
            self.steps.push_back(Step::Resize(batch));
            if done / STORM_MINIMISE_EVERY > before {
                self.steps
                    .extend([Step::Minimise, Step::Minimise, Step::Restore]);
            }
        }
        self.steps.push_back(Step::Resize(vec![final_size]));
    }

    /// The next frame's step, if any are left.
    pub fn next_step(&mut self) -> Option<Step> {
        self.steps.pop_front()
    }

    /// The next frame's step, left in the queue.
    pub fn peek(&self) -> Option<&Step> {
        self.steps.front()
    }

    /// Whether every step has been taken.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The total number of resizes requested.
    pub fn resize_count(&self) -> usize {
        self.steps
            .iter()
            .map(|step| match step {
                Step::Resize(sizes) => sizes.len(),
                _ => 0,
            })
            .sum()
    }
}

fn parse_token(token: &str) -> Result<Step> {
    let invalid = || {
        Error::InvalidInput(format!(
            "--keys: cannot read {token:?} (see `vkphong window --help`)"
        ))
    };
    let number = |text: &str| {
        text.parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(invalid)
    };
    if let Some(rest) = token.strip_prefix("drag:") {
        let (dx, dy) = rest.split_once(':').ok_or_else(invalid)?;
        return Ok(Step::Drag(number(dx)?, number(dy)?));
    }
    #[cfg(feature = "test-hooks")]
    if let Some(rest) = token.strip_prefix("drop:") {
        return Ok(Step::Drop(PathBuf::from(rest)));
    }
    #[cfg(feature = "test-hooks")]
    if let Some(rest) = token.strip_prefix("type:") {
        return Ok(Step::Type(rest.to_string()));
    }
    if let Some(rest) = token.strip_prefix("wheel:") {
        return Ok(Step::Wheel(number(rest)?));
    }
    #[cfg(feature = "test-hooks")]
    if let Some(rest) = token.strip_prefix("ui:") {
        let (widget, fraction) = match rest.rsplit_once(':') {
            Some((widget, fraction)) => (widget, number(fraction)?),
            None => (rest, 0.5),
        };
        if widget.is_empty() || !(0.0..=1.0).contains(&fraction) {
            return Err(invalid());
        }
        let widget = widget.to_string();
        return Ok(Step::Ui { widget, fraction });
    }
    #[cfg(feature = "test-hooks")]
    if let Some(rest) = token.strip_prefix("wait:") {
        if rest.is_empty() {
            return Err(invalid());
        }
        return Ok(Step::Wait(PathBuf::from(rest)));
    }
    let named = match token.to_lowercase().as_str() {
        "left" => Some(NamedKey::ArrowLeft),
        "right" => Some(NamedKey::ArrowRight),
        "up" => Some(NamedKey::ArrowUp),
        "down" => Some(NamedKey::ArrowDown),
        "pageup" => Some(NamedKey::PageUp),
        "pagedown" => Some(NamedKey::PageDown),
        "esc" | "escape" => Some(NamedKey::Escape),
        "f1" => Some(NamedKey::F1),
        _ => None,
    };
    match named {
        Some(named) => Ok(Step::Key(Key::Named(named))),
        None if token.chars().count() == 1 => Ok(Step::Key(Key::Character(SmolStr::new(token)))),
        None => Err(invalid()),
    }
}

/// A tiny, well-known generator (Steele, Lea, Flood 2014): enough for reproducible sizes.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..bound` (the modulo bias is irrelevant here).
    fn below(&mut self, bound: u32) -> u32 {
        (self.next() % u64::from(bound)) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(feature = "test-hooks")]
    fn keys_parse_into_steps() {
        let mut script = Script::parse_keys(
            "1, +,left,N,drag:10:-5,wheel:2,wait:/tmp/a:b,ui:kd.g:1,ui:n,f1,esc",
        )
        .unwrap();
        assert_eq!(
            script.next_step(),
            Some(Step::Key(Key::Character(SmolStr::new("1"))))
        );
        assert_eq!(
            script.next_step(),
            Some(Step::Key(Key::Character(SmolStr::new("+"))))
        );
        assert_eq!(
            script.next_step(),
            Some(Step::Key(Key::Named(NamedKey::ArrowLeft)))
        );
        assert_eq!(
            script.next_step(),
            Some(Step::Key(Key::Character(SmolStr::new("N"))))
        );
        assert_eq!(script.next_step(), Some(Step::Drag(10.0, -5.0)));
        assert_eq!(script.next_step(), Some(Step::Wheel(2.0)));
        assert_eq!(script.peek(), Some(&Step::Wait(PathBuf::from("/tmp/a:b"))));
        assert_eq!(
            script.next_step(),
            Some(Step::Wait(PathBuf::from("/tmp/a:b")))
        );
        let ui = |widget: &str, fraction| {
            Some(Step::Ui {
                widget: widget.to_string(),
                fraction,
            })
        };
        assert_eq!(script.next_step(), ui("kd.g", 1.0));
        assert_eq!(script.next_step(), ui("n", 0.5));
        assert_eq!(
            script.next_step(),
            Some(Step::Key(Key::Named(NamedKey::F1)))
        );
        assert_eq!(
            script.next_step(),
            Some(Step::Key(Key::Named(NamedKey::Escape)))
        );
        assert!(script.is_empty());
        assert!(Script::parse_keys("ui:").is_err());
        assert!(Script::parse_keys("ui:kd.g:2").is_err());
        assert!(Script::parse_keys("shift").is_err());
        assert!(Script::parse_keys("drag:1").is_err());
        assert!(Script::parse_keys("wheel:nan").is_err());
        assert!(Script::parse_keys("wait:").is_err());
    }

    #[test]
    fn a_storm_is_reproducible_in_range_and_ends_at_the_final_size() {
        let mut a = Script::default();
        a.add_resize_storm(200, 7, (320, 240));
        let mut b = Script::default();
        b.add_resize_storm(200, 7, (320, 240));
        assert_eq!(a.steps, b.steps);
        assert_eq!(a.resize_count(), 201);
        let sizes: Vec<(u32, u32)> = a
            .steps
            .iter()
            .flat_map(|s| match s {
                Step::Resize(sizes) => sizes.clone(),
                _ => Vec::new(),
            })
            .collect();
        assert!(sizes
            .iter()
            .all(|&(w, h)| (1..=2000).contains(&w) && (1..=2000).contains(&h)));
        assert!(sizes.iter().any(|&(w, _)| w > 1500) && sizes.iter().any(|&(w, _)| w < 500));
        assert_eq!(sizes.last(), Some(&(320, 240)));
        assert!(a.steps.contains(&Step::Minimise));
        assert_eq!(a.steps.back(), Some(&Step::Resize(vec![(320, 240)])));
    }
}
