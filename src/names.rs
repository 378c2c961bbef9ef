//! Names for the values of the renderer's enums ([`ShadingModel`](crate::ShadingModel),
//! [`DebugView`](crate::DebugView), [`CullMode`](crate::CullMode), …): how a value is written
//! in text, on the command line (`--shading blinn-phong`) and anywhere else.
//!
//! Each enum lists its values, their names and a line on what each means in one
//! `impl Named` beside it; the line is the variant's doc comment (a test keeps the two the
//! same), and `FromStr` and `Display` read and write the names. The renderer knows nothing of
//! the command line: the tools make any [`Named`] enum a command-line value
//! (`tools::cli::named`), its lines becoming `--help`'s list of possible values.

use std::fmt;

/// An enum whose values have names.
pub trait Named: Copy + PartialEq + 'static {
    /// Every value, in the order `--help` lists them.
    const ALL: &'static [Self];

    /// The value's name: lowercase, words joined by `-` (`blinn-phong`).
    fn name(self) -> &'static str;

    /// What the value means, in one line: `--help` shows it beside the name.
    fn help(self) -> &'static str;

    /// The value called `name`, spelt exactly (no case folding).
    fn from_name(name: &str) -> Result<Self, UnknownName> {
        (Self::ALL.iter().copied())
            .find(|value| value.name() == name)
            .ok_or_else(|| UnknownName {
                name: name.to_string(),
                known: Self::ALL.iter().map(|value| value.name()).collect(),
            })
    }
}

/// A word that names no value of a [`Named`] enum.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// The word.
    pub name: String,
    /// The names there are, in [`Named::ALL`]'s order.
    pub known: Vec<&'static str>,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?} is not one of {}", self.name, self.known.join(", "))
    }
}

impl std::error::Error for UnknownName {}

/// `FromStr` and `Display` for [`Named`] enums: a value is read and written as its name.
/// (A blanket `impl<T: Named> FromStr for T` is not allowed: both traits are `std`'s.)
macro_rules! impl_from_str_and_display {
    ($($Enum:ty),+ $(,)?) => {$(
        impl std::str::FromStr for $Enum {
            type Err = $crate::names::UnknownName;

            fn from_str(name: &str) -> Result<Self, Self::Err> {
                <$Enum as $crate::names::Named>::from_name(name)
            }
        }

        impl std::fmt::Display for $Enum {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str($crate::names::Named::name(*self))
            }
        }
    )+};
}
pub(crate) use impl_from_str_and_display;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::PngCompression;
    use crate::scene::{ClusterCull, CullMode, DebugView, NormalMatrixMode, SceneKind};
    use crate::shaders::FragmentShader;
    #[cfg(feature = "window")]
    use crate::vulkan::swapchain::PresentMode;
    use crate::ShadingModel;

    /// Every value's name parses back to it and is what `Display` writes; no two share a
    /// name; every name is lowercase words joined by `-`.
    fn check<T: Named + fmt::Debug + fmt::Display + std::str::FromStr<Err = UnknownName>>() {
        for (index, &value) in T::ALL.iter().enumerate() {
            let name = value.name();
            assert_eq!(T::from_name(name), Ok(value), "{name}");
            assert_eq!(name.parse::<T>(), Ok(value), "{name}");
            assert_eq!(value.to_string(), name);
            let lowercase =
                |word: &str| !word.is_empty() && word.bytes().all(|b| b.is_ascii_lowercase());
            assert!(name.split('-').all(lowercase), "{name}");
            assert!(
                !T::ALL[..index].iter().any(|v| v.name() == name),
                "{name} twice"
            );
        }
    }

    #[test]
    fn every_name_parses_back_to_its_value() {
        check::<PngCompression>();
        check::<SceneKind>();
        check::<CullMode>();
        check::<ClusterCull>();
        check::<NormalMatrixMode>();
        check::<ShadingModel>();
        check::<DebugView>();
        check::<FragmentShader>();
        #[cfg(feature = "window")]
        check::<PresentMode>();
    }

    /// [`Named::ALL`] holds every variant of the enum `enum_name` in `source`, in the order
    /// they are declared, and each value's help is its variant's doc comment as `--help` prints
    /// one: the lines joined, a last full stop dropped. So `--help` lists what the API
    /// documentation lists, and says the same; in words for a terminal, without rustdoc's
    /// links (`[`Terms`]`, `(crate::Terms)`), which `--help` would print as they are.
    fn follows_the_declaration<T: Named + fmt::Debug>(source: &str, enum_name: &str) {
        let (_, body) = (source.split_once(&format!("pub enum {enum_name} {{")))
            .unwrap_or_else(|| panic!("no enum {enum_name}"));
        let body = &body[..body.find("\n}").expect("the enum's end")];
        let mut declared = Vec::new();
        let mut doc = Vec::new();
        for line in body.lines().map(str::trim) {
            if let Some(text) = line.strip_prefix("///") {
                doc.push(text.trim());
            } else if let Some(variant) = line.strip_suffix(',') {
                let doc = std::mem::take(&mut doc).join(" ");
                let help = (doc.strip_suffix('.'))
                    .filter(|d| !d.ends_with('.'))
                    .unwrap_or(&doc);
                declared.push((variant.to_string(), help.to_string()));
            } else if !line.starts_with("#[") {
                doc.clear();
            }
        }
        let listed: Vec<(String, String)> = (T::ALL.iter())
            .map(|value| (format!("{value:?}"), value.help().to_string()))
            .collect();
        assert_eq!(listed, declared, "{enum_name}");
        for (variant, help) in &listed {
            assert!(
                !help.contains("[`") && !help.contains("](") && !help.contains("crate::"),
                "{enum_name}::{variant}'s help has rustdoc syntax: {help}"
            );
        }
    }

    #[test]
    fn every_value_is_listed_with_its_doc_comment() {
        follows_the_declaration::<PngCompression>(include_str!("output.rs"), "PngCompression");
        let builtin = include_str!("scene/builtin.rs");
        follows_the_declaration::<SceneKind>(builtin, "SceneKind");
        let modes = include_str!("scene/modes.rs");
        follows_the_declaration::<CullMode>(modes, "CullMode");
        follows_the_declaration::<ClusterCull>(modes, "ClusterCull");
        follows_the_declaration::<NormalMatrixMode>(modes, "NormalMatrixMode");
        follows_the_declaration::<ShadingModel>(modes, "ShadingModel");
        follows_the_declaration::<DebugView>(modes, "DebugView");
        let shaders = include_str!("shaders.rs");
        follows_the_declaration::<FragmentShader>(shaders, "FragmentShader");
        #[cfg(feature = "window")]
        follows_the_declaration::<PresentMode>(
            include_str!("vulkan/swapchain/choose.rs"),
            "PresentMode",
        );
    }

    /// `--help` prints the threshold as a number (the help is a `&'static str`, a constant
    /// cannot be formatted into it): it must stay the constant's value.
    #[test]
    fn cluster_culling_s_help_names_the_threshold() {
        let threshold = ClusterCull::AUTO_TRIANGLES;
        let written = format!("{},{:03}", threshold / 1000, threshold % 1000);
        assert!(ClusterCull::Auto.help().contains(&written), "{written}");
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones() {
        let error = "toon".parse::<ShadingModel>().unwrap_err();
        assert_eq!(
            error.to_string(),
            "\"toon\" is not one of phong, gouraud, blinn-phong, flat"
        );
        // Exactly as written: the command line does not fold case either.
        assert!("Phong".parse::<ShadingModel>().is_err());
    }
}
