//! Plausible wrong answers to each exercise fail with the sentence meant for them, and other
//! right answers pass: each is an edit of the reference solution.

use std::path::PathBuf;

use super::{check, root, scratch};
use crate::common::with_renderer;
use vkphong::tools::exercise::Exercise;

/// `exercises/solutions/SLUG/FILE` with each `from` replaced by its `to` (each must occur
/// once), written to a scratch file.
fn variant(e: &Exercise, name: &str, edits: Edits) -> PathBuf {
    let mut source = std::fs::read_to_string(e.solution(root())).unwrap();
    for (from, to) in edits {
        assert_eq!(source.matches(from).count(), 1, "{from:?} in {}", e.slug);
        source = source.replace(from, to);
    }
    let dir = scratch(&format!("variant-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(e.file);
    std::fs::write(&path, source).unwrap();
    path
}

/// Edits of a solution: each `from` replaced by its `to`.
type Edits = &'static [(&'static str, &'static str)];

/// Exercise 8's arrays declared as one array of structs: 32 bytes per light instead of two
/// arrays with a 16-byte stride.
const STRUCT_ARRAY: Edits = &[
    (
        "layout(set = 0, binding = 0, std140)",
        "struct PointLight {\n    vec3 Position;\n    vec3 Color;\n};\nlayout(set = 0, binding = 0, std140)",
    ),
    (
        "    vec3 LightPositions[2]; // offset 160\n    vec3 LightColors[2];    // offset 192\n",
        "    PointLight Lights[2];\n",
    ),
    ("LightPositions[i], LightColors[i]", "Lights[i].Position, Lights[i].Color"),
];

/// Plausible wrong answers, one or more per exercise: (exercise, name, edits of the
/// solution, words the report must contain).
const WRONG: &[(u32, &str, Edits, &[&str])] = &[
    // Diffuse without the clamp: the dark side darker than the ambient light.
    (
        1,
        "unclamped",
        &[("max(NdotL, 0.0)", "NdotL")],
        &["is a negative N·L added?"],
    ),
    // R with the wrong sign: the highlight on the dark side.
    (
        2,
        "minus-r",
        &[("2.0 * NdotL * N - L", "L - 2.0 * NdotL * N")],
        &["the highlight is in the wrong place", "R = 2N(N·L) − L"],
    ),
    // The exponent on N·L instead of R·V.
    (
        2,
        "exponent-on-n-dot-l",
        &[("pow(RdotV, Shininess)", "pow(NdotL, Shininess)")],
        &["the highlight is in the wrong place", "not to N·L"],
    ),
    // The guard tests the eye's side (N·V) instead of the light's.
    (
        3,
        "n-dot-v",
        &[("if (NdotL > 0.0) {", "if (dot(N, V) > 0.0) {")],
        &["light is added where N·L ≤ 0", "is a negative N·L added?"],
    ),
    // The cofactor matrix transposed: the inverse without the transpose.
    (
        4,
        "inverse",
        &[(
            "return mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]))",
            "return transpose(mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])))",
        )],
        &[
            "stretched: FAIL",
            "FAIL: 1 of 4 scenes differ",
            "not the inverse alone",
        ],
    ),
    // H not normalised: N·H up to 2.
    (
        5,
        "unnormalised",
        &[("unit(L + V)", "(L + V)")],
        &["the highlight is too bright"],
    ),
    // Attenuation by d instead of d².
    (
        6,
        "linear",
        &[("Attenuation.z * d * d", "Attenuation.z * d")],
        &["the light dims as 1 / (a + b·d + c·d)"],
    ),
    // L along the way the light travels.
    (
        7,
        "not-negated",
        &[("unit(-LightDirection)", "unit(LightDirection)")],
        &["the light comes from the wrong side"],
    ),
    // L not normalised.
    (
        7,
        "not-normalised",
        &[("unit(-LightDirection)", "-LightDirection")],
        &["is L normalised?"],
    ),
    // The second light's stride wrong: one array of {position, colour}.
    (
        8,
        "struct-array",
        STRUCT_ARRAY,
        &["32 bytes per element", "16-byte stride"],
    ),
    // LightDirection left out of the block: the arrays start 16 bytes early.
    (
        8,
        "offset",
        &[(
            "    vec3 LightDirection;    // offset 144  the way the light travels\n",
            "",
        )],
        &["LightPositions starts at offset 160"],
    ),
    // Gouraud's normal not normalised: only the stretched sphere's are not unit length.
    (
        9,
        "unnormalised",
        &[(
            "lighting(unit(WorldNormal), WorldPosition)",
            "lighting(WorldNormal, WorldPosition)",
        )],
        &[
            "stretched: FAIL",
            "FAIL: 1 of 4 scenes differ",
            "normalise N",
        ],
    ),
];

/// Other right answers: (exercise, name, edits of the solution).
const RIGHT: &[(u32, &str, Edits)] = &[
    // GLSL's own inverse and transpose.
    (
        4,
        "in-shader",
        &[(
            "normal_matrix(mat3(Model)) * Normal",
            "transpose(inverse(mat3(Model))) * Normal",
        )],
    ),
    // R·V > 0 as a max() instead of an `if`.
    (
        2,
        "max",
        &[(
            "    if (RdotV > 0.0) {\n        color += term(SPECULAR) * LightColor * SpecularColor * pow(RdotV, Shininess);\n    }\n",
            "    color += term(SPECULAR) * LightColor * SpecularColor * pow(max(RdotV, 0.0), Shininess);\n",
        )],
    ),
    // d² as dot(v, v).
    (
        6,
        "dot",
        &[("Attenuation.z * d * d", "Attenuation.z * dot(LightPosition - P, LightPosition - P)")],
    ),
];

#[test]
fn wrong_answers_fail_and_other_right_answers_pass() {
    with_renderer(|renderer| {
        for &(number, name, edits, words) in WRONG {
            let e = Exercise::find(number).unwrap();
            let report = check(renderer, e, variant(e, name, edits), name);
            let text = report.to_string();
            eprintln!("{text}");
            assert!(!report.passed(), "{name} passed:\n{text}");
            for words in words {
                assert!(text.contains(words), "{name}: {words:?} not in:\n{text}");
            }
        }
        for &(number, name, edits) in RIGHT {
            let e = Exercise::find(number).unwrap();
            let report = check(renderer, e, variant(e, name, edits), name);
            assert!(report.passed(), "{name}: {report}");
        }
    });
}
