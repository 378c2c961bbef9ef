//! From a failed comparison to words a student understands: which term or region is wrong.
//!
//! Two ways, both through the oracle ([`crate::check::oracle`]), never through the GPU path:
//!
//! - **Known mistakes.** The oracle renders the scene with one thing changed the way a
//!   student's shader often gets it wrong (a term left out, or all of them, `mat3(Model)` for
//!   the normals, Phong's R·V instead of Blinn-Phong's N·H or the reverse, no attenuation or
//!   1/d instead of 1/d², a directional light treated as a point light or from the wrong
//!   side, one of two lights missing, the two lights' arrays read with the wrong stride). If the student's image
//!   matches that rendering at the strict tolerance, the mistake is named.
//! - **Regions.** Otherwise the failing pixels are sorted into regions from the oracle's debug
//!   views of the same scene: where N·L ≤ 0 (the light is behind the surface), the highlight
//!   (where the specular term Ip·ks·(R·V)^n adds at least [`HIGHLIGHT_STEPS`]), the rest of
//!   the lit side, and the background. Each region that fails says whether it is too bright
//!   or too dark there.

use image::RgbaImage;

use crate::check::compare::{self, Tolerance};
use crate::check::oracle::{self, PixelClass, Reference, BACKGROUND};
use glam::Vec3;

use crate::scene::{DebugView, LightModel, NormalMatrixMode, Scene, ShadingModel, Terms};

/// A pixel is in the highlight when the specular term adds at least this many 8-bit steps.
pub const HIGHLIGHT_STEPS: f64 = 4.0;

/// A mistake the oracle can reproduce by changing the scene.
struct Mistake {
    words: &'static str,
    applies: fn(&Scene) -> bool,
    make: fn(&mut Scene),
}

const MISTAKES: [Mistake; 14] = [
    Mistake {
        words: "the object is black: no term is added at all. With Gouraud shading the \
                fragment shader only interpolates GouraudColor: the vertex shader must set \
                it to lighting(N, P) at each vertex",
        applies: |s| s.terms.mask() != 0,
        make: |s| s.terms = Terms::NONE,
    },
    Mistake {
        words: "the diffuse term Ip·kd·(N·L) is missing: your image equals the expected one \
                without it",
        applies: |s| s.terms.diffuse,
        make: |s| s.terms.diffuse = false,
    },
    Mistake {
        words: "the specular term Ip·ks·(R·V)^n is missing (there is no highlight): your image \
                equals the expected one without it; if you add it, check that R = 2N(N·L) − L \
                points away from the surface, so that R·V > 0 near the highlight",
        applies: |s| s.terms.specular,
        make: |s| s.terms.specular = false,
    },
    Mistake {
        words: "the ambient term Ia·ka is missing: your image equals the expected one without it",
        applies: |s| s.terms.ambient,
        make: |s| s.terms.ambient = false,
    },
    Mistake {
        words: "the normals are carried to world space with mat3(Model): under this scene's \
                non-uniform scale that tilts them (use the inverse transpose, NormalMatrix)",
        applies: |s| s.normal_matrix_mode == NormalMatrixMode::InverseTranspose && stretched(s),
        make: |s| s.normal_matrix_mode = NormalMatrixMode::Model,
    },
    Mistake {
        words: "the specular cosine is Phong's R·V: Blinn-Phong uses N·H, with H the unit half \
                vector between L and V",
        applies: |s| s.shading_model == ShadingModel::BlinnPhong,
        make: |s| s.shading_model = ShadingModel::Phong,
    },
    Mistake {
        words: "the specular cosine is Blinn-Phong's N·H: the Phong model uses R·V, with \
                R = 2N(N·L) − L",
        applies: |s| s.shading_model == ShadingModel::Phong,
        make: |s| s.shading_model = ShadingModel::BlinnPhong,
    },
    Mistake {
        words: "the light does not dim with distance: your image equals the one with Ip \
                undimmed. Divide Ip by a + b·d + c·d² (Attenuation), with d the distance \
                from P to LightPosition, in the diffuse and the specular term",
        applies: |s| matches!(s.light_model, LightModel::Attenuated { .. }),
        make: |s| s.light_model = LightModel::Point,
    },
    Mistake {
        words: "the light dims as 1 / (a + b·d + c·d): the quadratic term is c·d², d times d",
        applies: |s| matches!(s.light_model, LightModel::Attenuated { .. }),
        make: |s| {
            let c = s.light_model.attenuation();
            s.light_model = LightModel::Attenuated {
                constants: Vec3::new(c.x, c.y + c.z, 0.0),
            };
        },
    },
    Mistake {
        words: "L is computed from LightPosition, as for a point light: a directional light \
                has the same L at every point, the unit vector against LightDirection",
        applies: |s| matches!(s.light_model, LightModel::Directional { .. }),
        make: |s| s.light_model = LightModel::Point,
    },
    Mistake {
        words: "the light comes from the wrong side: LightDirection is the way the light \
                travels, and L points towards the light: L = unit(−LightDirection)",
        applies: |s| matches!(s.light_model, LightModel::Directional { .. }),
        make: |s| {
            let direction = -s.light_model.direction();
            s.light_model = LightModel::Directional { direction };
        },
    },
    Mistake {
        words: "only the first light shines (LightPositions[0], LightColors[0]): add the \
                second one's diffuse and specular terms. If you have, the arrays are read \
                16 bytes early, the second light where the first is: the block must declare \
                every member the renderer writes before them, LightDirection included, so \
                that LightPositions starts at offset 160",
        applies: |s| matches!(s.light_model, LightModel::TwoPoints { .. }),
        make: |s| two_points(s, |[p0, p1], [c0, _]| ([p0, p1], [c0, Vec3::ZERO])),
    },
    Mistake {
        words: "only the second light shines (LightPositions[1], LightColors[1]): add the \
                first one's diffuse and specular terms",
        applies: |s| matches!(s.light_model, LightModel::TwoPoints { .. }),
        make: |s| two_points(s, |[p0, p1], [_, c1]| ([p0, p1], [Vec3::ZERO, c1])),
    },
    Mistake {
        words: "the lights are read from the wrong offsets: your image equals the one where \
                the first light's colour is LightPositions[1] and the second light's position \
                is LightColors[0], as when the block declares one array of {position, colour} \
                pairs (32 bytes per element). The renderer writes two arrays, LightPositions \
                at offset 160 and LightColors at 192, each with std140's 16-byte stride",
        applies: |s| matches!(s.light_model, LightModel::TwoPoints { .. }),
        make: |s| two_points(s, |[p0, p1], [c0, c1]| ([p0, c0], [p1, c1])),
    },
];

/// The two lights' positions and colours.
type TwoLights = ([Vec3; 2], [Vec3; 2]);

/// Replaces a two-light scene's positions and colours with `change`'s.
fn two_points(scene: &mut Scene, change: fn([Vec3; 2], [Vec3; 2]) -> TwoLights) {
    if let LightModel::TwoPoints { positions, colors } = scene.light_model {
        let (positions, colors) = change(positions, colors);
        scene.light_model = LightModel::TwoPoints { positions, colors };
    }
}

/// Whether the model's scale differs between axes (where `mat3(Model)` goes wrong).
pub fn stretched(scene: &Scene) -> bool {
    let scale = scene.model.scale.abs();
    scale.max_element() != scale.min_element()
}

/// What is wrong with `actual`, the student's rendering of `scene`, which failed against
/// `expected`: one sentence per finding, at least one.
pub fn diagnose(scene: &Scene, actual: &RgbaImage, expected: &Reference) -> Vec<String> {
    explain(scene, actual, expected).0
}

/// [`diagnose`]'s findings, and whether a known mistake explains the image.
pub fn explain(scene: &Scene, actual: &RgbaImage, expected: &Reference) -> (Vec<String>, bool) {
    if let Some(words) = known_mistake(scene, actual) {
        return (vec![words.to_string()], true);
    }
    let findings = region_findings(scene, actual, expected);
    if findings.is_empty() {
        // Only ties failed, or the sizes differ: the comparison's numbers say which.
        let words = "the image differs from the expected one (see the numbers)";
        return (vec![words.to_string()], false);
    }
    (findings, false)
}

/// The known mistake whose rendering by the oracle `actual` matches, if any: [`diagnose`]'s
/// first way.
pub fn known_mistake(scene: &Scene, actual: &RgbaImage) -> Option<&'static str> {
    let (width, height) = actual.dimensions();
    MISTAKES
        .iter()
        .filter(|m| (m.applies)(scene))
        .find(|mistake| {
            let mut wrong = scene.clone();
            (mistake.make)(&mut wrong);
            let reference = oracle::render_reference(&wrong, width, height);
            compare::compare(actual, &reference, Tolerance::STRICT).passed(Tolerance::STRICT)
        })
        .map(|mistake| mistake.words)
}

/// The regions of [`diagnose`]'s second way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Region {
    Background,
    Behind,
    Lit,
    Highlight,
}

const REGIONS: [Region; 4] = [
    Region::Behind,
    Region::Highlight,
    Region::Lit,
    Region::Background,
];

/// Per region: pixels judged strictly, and how many of them are too bright or too dark.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    pixels: usize,
    brighter: usize,
    darker: usize,
    failing: usize,
}

/// Which region each pixel is in, from the oracle's N·L and R·V views of `scene`.
fn regions(scene: &Scene, expected: &Reference) -> Vec<Region> {
    let (width, height) = expected.image.dimensions();
    let view = |view: DebugView| {
        let mut s = scene.clone();
        s.view = view;
        oracle::render_reference(&s, width, height).image
    };
    let (n_dot_l, r_dot_v) = (view(DebugView::NDotL), view(DebugView::RDotV));
    let strength = f64::from(scene.light.color.max_element())
        * f64::from(scene.material.specular.max_element())
        * 255.0;
    let shininess = f64::from(scene.material.shininess);
    let pixels = n_dot_l.pixels().zip(r_dot_v.pixels());
    pixels
        .zip(&expected.triangle_ids)
        .map(|((n_dot_l, r_dot_v), &id)| {
            let specular = strength * (f64::from(r_dot_v[0]) / 255.0).powf(shininess);
            if id == BACKGROUND {
                Region::Background
            } else if n_dot_l[0] == 0 {
                Region::Behind
            } else if specular >= HIGHLIGHT_STEPS {
                Region::Highlight
            } else {
                Region::Lit
            }
        })
        .collect()
}

fn region_findings(scene: &Scene, actual: &RgbaImage, expected: &Reference) -> Vec<String> {
    if actual.dimensions() != expected.image.dimensions() {
        return Vec::new();
    }
    let regions = regions(scene, expected);
    let slack = i32::from(Tolerance::STRICT.max_channel_error);
    let mut tallies = [Tally::default(); 4];
    let pairs = actual.pixels().zip(expected.image.pixels());
    for (i, (a, e)) in pairs.enumerate() {
        if expected.classes[i] == PixelClass::Tie {
            continue;
        }
        let tally = &mut tallies[regions[i] as usize];
        tally.pixels += 1;
        let differences = (0..3).map(|c| i32::from(a[c]) - i32::from(e[c]));
        let (low, high) = differences.fold((0, 0), |(l, h), d| (l.min(d), h.max(d)));
        tally.brighter += usize::from(high > slack);
        tally.darker += usize::from(low < -slack);
        tally.failing += usize::from(high > slack || low < -slack);
    }
    let tally = |region: Region| tallies[region as usize];
    let mut findings = Vec::new();
    let (mut highlight, lit) = (tally(Region::Highlight), tally(Region::Lit));
    if highlight.darker > 0 && (lit.brighter > 0 || tally(Region::Behind).brighter > 0) {
        findings.push(Finding {
            words: format!(
                "the highlight is in the wrong place or has the wrong size: {} of its {} \
                 pixels are too dark, and light appears where there should be no highlight \
                 (is R = 2N(N·L) − L, and is the exponent n applied to the specular cosine, \
                 not to N·L?)",
                highlight.darker, highlight.pixels
            ),
            share: 1.0,
        });
        // Said above.
        highlight.darker = 0;
    }
    for region in REGIONS {
        let t = if region == Region::Highlight {
            highlight
        } else {
            tally(region)
        };
        findings.extend(words(region, t));
    }
    if matches!(scene.light_model, LightModel::Directional { .. }) && lit.brighter > 0 {
        findings.push(Finding {
            words: "a directional light's LightDirection need not be unit length: is L \
                    normalised?"
                .to_string(),
            share: 1.0,
        });
    }
    // A sentence about 1% of a region or less is noise beside the others (a region's mask
    // comes from an 8-bit debug view): keep it only when nothing larger is wrong.
    if findings.iter().any(|f| f.share > 0.01) {
        findings.retain(|f| f.share > 0.01);
    }
    findings.into_iter().map(|f| f.words).collect()
}

/// One sentence, and the share of its region's pixels it is about.
struct Finding {
    words: String,
    share: f64,
}

/// The sentences for one region's tally.
fn words(region: Region, tally: Tally) -> Vec<Finding> {
    let of = |n: usize| format!("{n} of {} pixels", tally.pixels);
    let share = |n: usize| n as f64 / tally.pixels.max(1) as f64;
    let (bright, dark) = (tally.brighter, tally.darker);
    let (too_bright, too_dark) = match region {
        Region::Behind => (
            format!(
                "light is added where N·L ≤ 0 (the light is behind the surface): there only \
                 the ambient term Ia·ka may remain ({} too bright)",
                of(bright)
            ),
            format!(
                "where N·L ≤ 0 (the light is behind the surface) the colour is darker than \
                 the ambient term Ia·ka alone ({} too dark): is a negative N·L added?",
                of(dark)
            ),
        ),
        Region::Highlight => (
            format!("the highlight is too bright ({})", of(bright)),
            format!(
                "the highlight is missing or too weak ({} too dark)",
                of(dark)
            ),
        ),
        Region::Lit => (
            format!(
                "the lit side (N·L > 0, away from the highlight) is too bright ({})",
                of(bright)
            ),
            format!(
                "the lit side (N·L > 0, away from the highlight) is too dark ({}): is the \
                 diffuse term Ip·kd·(N·L) missing or too weak?",
                of(dark)
            ),
        ),
        Region::Background => {
            let words = format!(
                "the object covers background pixels ({}): is gl_Position right?",
                of(tally.failing)
            );
            let failing = tally.failing;
            return (failing > 0)
                .then(|| Finding {
                    words,
                    share: share(failing),
                })
                .into_iter()
                .collect();
        }
    };
    let mut out = Vec::new();
    if bright > 0 {
        out.push(Finding {
            words: too_bright,
            share: share(bright),
        });
    }
    if dark > 0 {
        out.push(Finding {
            words: too_dark,
            share: share(dark),
        });
    }
    out
}
