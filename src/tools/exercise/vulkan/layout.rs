//! Exercise 11's diagnosis: the std140 offsets of the shader's `Lighting` block, read from
//! the SPIR-V that glslang compiled it to (`OpMemberName` and `OpMemberDecorate … Offset`),
//! against the bytes the program uploaded (it writes them with `--uniforms FILE`). For each
//! member the scene gives the value it must hold; a member whose value is not at the offset
//! the shader reads is named, with the offset where the program did write it.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use crate::scene::Scene;
use crate::shader_compiler;

/// The light's colour in exercise 11's scene: orange, so a white light shows.
pub const LIGHT_COLOR: Vec3 = Vec3::new(1.0, 0.7, 0.4);

/// The uniform block of exercise 11.
pub const BLOCK: &str = "Lighting";

/// The member the exercise adds.
pub const NEW_MEMBER: &str = "LightColor";

const OP_NAME: u32 = 5;
const OP_MEMBER_NAME: u32 = 6;
const OP_MEMBER_DECORATE: u32 = 72;
const DECORATION_OFFSET: u32 = 35;

/// The members of the struct type named `block`, with their byte offsets, in the order the
/// SPIR-V declares them.
pub fn member_offsets(words: &[u32], block: &str) -> Vec<(String, u32)> {
    let mut type_id = None;
    let mut names = HashMap::new();
    let mut offsets = HashMap::new();
    let mut at = 5; // the header
    while at < words.len() {
        let (count, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if count == 0 || at + count > words.len() {
            break;
        }
        let operands = &words[at + 1..at + count];
        match opcode {
            OP_NAME if operands.len() > 1 && string(&operands[1..]) == block => {
                type_id = Some(operands[0]);
            }
            OP_MEMBER_NAME if operands.len() > 2 => {
                names.insert((operands[0], operands[1]), string(&operands[2..]));
            }
            OP_MEMBER_DECORATE if operands.len() > 3 && operands[2] == DECORATION_OFFSET => {
                offsets.insert((operands[0], operands[1]), operands[3]);
            }
            _ => {}
        }
        at += count;
    }
    let Some(id) = type_id else {
        return Vec::new();
    };
    (0..)
        .map_while(|member| {
            Some((
                names.get(&(id, member))?.clone(),
                *offsets.get(&(id, member))?,
            ))
        })
        .collect()
}

/// A SPIR-V literal string: UTF-8, NUL-terminated, packed into words.
fn string(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

/// The value each member of `Lighting` must hold in `scene`, by its GLSL name.
fn expected_value(name: &str, scene: &Scene) -> Option<Vec<f32>> {
    let vector = |v: Vec3| Some(v.to_array().to_vec());
    match name {
        "LightPosition" => vector(scene.light.position),
        "LightColor" => vector(scene.light.color),
        "AmbientLightColor" => vector(scene.light.ambient),
        "EyePosition" => vector(scene.camera.eye),
        "AmbientColor" => vector(scene.material.ambient),
        "DiffuseColor" => vector(scene.material.diffuse),
        "SpecularColor" => vector(scene.material.specular),
        "Shininess" => Some(vec![scene.material.shininess]),
        _ => None,
    }
}

fn floats_at(bytes: &[u8], offset: usize, count: usize) -> Option<Vec<f32>> {
    let slice = bytes.get(offset..offset + 4 * count)?;
    Some(
        slice
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect(),
    )
}

fn same(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-6)
}

fn show(values: &[f32]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
    format!("({})", parts.join(", "))
}

/// What is wrong with the block and the uploaded bytes, one sentence each; empty when every
/// member holds its value where the shader reads it.
pub fn diagnose(shader: &Path, uniforms: &Path, scene: &Scene) -> Vec<String> {
    let words = match shader_compiler::compile_glsl(shader) {
        Ok(words) => words,
        Err(error) => return vec![format!("{} does not compile:\n{error}", shader.display())],
    };
    let members = member_offsets(&words, BLOCK);
    let mut findings = Vec::new();
    if members.is_empty() {
        findings.push(format!(
            "{} declares no uniform block named {BLOCK}",
            shader.display()
        ));
        return findings;
    }
    if !members.iter().any(|(name, _)| name == NEW_MEMBER) {
        let listed: Vec<String> = members.iter().map(|(n, o)| format!("{n} at {o}")).collect();
        findings.push(format!(
            "the shader's block {BLOCK} has no member {NEW_MEMBER} (its members, at their \
             std140 byte offsets: {}): the light's colour Ip is not a uniform yet",
            listed.join(", ")
        ));
    }
    let Ok(bytes) = std::fs::read(uniforms) else {
        return findings;
    };
    let mut off = 0;
    for (name, offset) in &members {
        let Some(want) = expected_value(name, scene) else {
            continue;
        };
        let offset = *offset as usize;
        let found = floats_at(&bytes, offset, want.len());
        if found.as_deref().is_some_and(|f| same(f, &want)) {
            continue;
        }
        off += 1;
        if off > 1 {
            continue; // the first one is named in full; the others are counted
        }
        let read = found.map_or_else(
            || format!("nothing: your buffer is only {} bytes", bytes.len()),
            |f| show(&f),
        );
        let written = (0..bytes.len().saturating_sub(4 * want.len() - 1))
            .step_by(4)
            .find(|&at| floats_at(&bytes, at, want.len()).is_some_and(|f| same(&f, &want)));
        let mut sentence = format!(
            "uniform member {name}: the shader reads it at byte {offset} of {BLOCK} (std140, \
             from the SPIR-V) and finds {read} there, but the scene's value is {}",
            show(&want)
        );
        if let Some(at) = written {
            let by = at.abs_diff(offset);
            let way = if at < offset { "early" } else { "late" };
            sentence += &format!(
                ": your Rust struct puts it at byte {at}, {by} bytes too {way}. In std140 a \
                 vec3 starts at a multiple of 16 and a float may fill the 4 bytes after a vec3; \
                 spell out each padding field"
            );
        } else {
            sentence += ": your program does not upload that value anywhere in the buffer";
        }
        findings.push(sentence);
    }
    if off > 1 {
        findings.push(format!(
            "{} more members of {BLOCK} are not where the shader reads them (a member out of \
             place moves the ones after it)",
            off - 1
        ));
    }
    findings
}
