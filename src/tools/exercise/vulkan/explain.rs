//! The layer's messages and the image's differences, in words.
//!
//! A message of the validation layer names the rule broken: a VUID (a sentence of the Vulkan
//! specification, which the message quotes after "The Vulkan spec states:") or a
//! synchronization hazard (`SYNC-HAZARD-READ-AFTER-WRITE`: which access came after which,
//! with no barrier ordering them). [`explain`] says it in plain words: for the messages these
//! exercises are about, what usually causes it; for any other, the rule the spec states.

use image::{Rgba, RgbaImage};

use super::VulkanExercise;
use crate::check::compare::Tolerance;
use crate::check::oracle::Reference;

/// One error the validation layer reported, as the program's messenger printed it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LayerMessage {
    /// The VUID or `SYNC-HAZARD-…` name between the message's `[ ]`, or `?`.
    pub id: String,
    /// The whole message.
    pub text: String,
}

/// The errors in a program's standard error: the lines its messenger
/// (`examples/course/checks.rs`) starts with `validation error: `, each VUID once (once per
/// cause, where `KNOWN` tells one VUID's causes apart): a frame loop repeats its messages.
pub fn layer_messages(stderr: &str) -> Vec<LayerMessage> {
    let messages = stderr
        .lines()
        .filter_map(|line| line.strip_prefix("validation error: "))
        .map(|text| LayerMessage {
            id: between(text, "[ ", " ]").unwrap_or("?").to_string(),
            text: text.to_string(),
        });
    let mut unique: Vec<LayerMessage> = Vec::new();
    for message in messages {
        if !unique
            .iter()
            .any(|m| m.id == message.id && cause(m) == cause(&message))
        {
            unique.push(message);
        }
    }
    unique
}

/// Which entry of [`KNOWN`] explains `message`, if one does.
fn cause(message: &LayerMessage) -> Option<usize> {
    (KNOWN.iter()).position(|(id, part, _)| *id == message.id && message.text.contains(part))
}

fn between<'a>(text: &'a str, start: &str, end: &str) -> Option<&'a str> {
    let from = text.find(start)? + start.len();
    let to = text[from..].find(end)? + from;
    Some(&text[from..to])
}

/// What the causes of the messages these exercises meet usually are: a VUID, a fragment
/// the message's text holds (one VUID covers several mistakes; "" matches any), and the
/// words. The first that matches is said.
const KNOWN: [(&str, &str, &str); 9] = [
    (
        "VUID-vkCmdCopyImageToBuffer-srcImageLayout-00189",
        "",
        "the copy names the image's layout as TRANSFER_SRC_OPTIMAL, but the image is still in \
         the layout the draw left it in: no barrier after the draw moved it there",
    ),
    (
        "VUID-VkGraphicsPipelineCreateInfo-layout-00756",
        "Push constant",
        "a shader reads a push-constant block in a stage that no VkPushConstantRange of the \
         pipeline layout gives to that stage: the range's stageFlags must hold every stage \
         whose shader declares the block, and its offset and size must cover the block's bytes",
    ),
    (
        "VUID-VkGraphicsPipelineCreateInfo-layout-00756",
        "not declared in pipeline layout",
        "a uniform block a shader reads at a (set, binding) is not in the pipeline layout: its \
         descriptor set layout has no such binding. Either the layout gets the binding, or the \
         shader reads the data some other way (a push-constant block has no set or binding)",
    ),
    (
        "VUID-VkGraphicsPipelineCreateInfo-layout-07988",
        "",
        "a uniform block the shaders declare (set, binding) is not in the pipeline layout's \
         descriptor set layout",
    ),
    (
        "VUID-vkCmdPushConstants-offset-01795",
        "",
        "vkCmdPushConstants names a stage (stageFlags) that no push-constant range of the \
         pipeline layout gives those bytes to: push for the stages of the range",
    ),
    (
        "VUID-vkCmdPushConstants-offset-01796",
        "",
        "vkCmdPushConstants must name every stage of each push-constant range its bytes \
         overlap, and its stageFlags leave out a stage the range has",
    ),
    (
        "VUID-vkCmdDrawIndexed-maintenance4-06425",
        "",
        "the draw's pipeline reads push constants, but none were pushed: vkCmdPushConstants, \
         after binding the pipeline and before the draw, with the pipeline's layout",
    ),
    (
        "VUID-vkQueueSubmit2-fence-04894",
        "",
        "the fence given to vkQueueSubmit2 is still signalled: a fence must be reset before it \
         is submitted again, and it is signalled only by the submission that carries it",
    ),
    (
        "VUID-vkCmdDrawIndexed-None-02859",
        "",
        "the draw's pipeline layout and the layout the descriptor set or push constants were \
         bound with do not match",
    ),
];

/// The message in plain words: its rule, and what usually breaks it.
pub fn explain(message: &LayerMessage) -> String {
    if message.id.starts_with("SYNC-HAZARD-") {
        return explain_hazard(message);
    }
    let known = cause(message).map(|i| &KNOWN[i]);
    let rule = between(&message.text, "The Vulkan spec states: ", " (http")
        .map(|rule| format!(" The rule (the Vulkan spec): \"{rule}\""))
        .unwrap_or_default();
    let said = layer_says(&message.text)
        .map(|said| format!(" The layer: \"{said}\""))
        .unwrap_or_default();
    match known {
        Some((id, _, words)) => format!("{id}: {words}.{said}{rule}"),
        None => format!("{}:{said}{rule}", message.id),
    }
}

/// What the layer says of this case (which set and binding, which stage, which command):
/// the message's text between its `MessageID = … | ` and the spec's sentence.
fn layer_says(text: &str) -> Option<&str> {
    let from = text.find("MessageID = ")?;
    let start = text[from..].find(" | ")? + from + 3;
    let end = (text[start..].find(" The Vulkan spec states:")).map_or(text.len(), |e| e + start);
    Some(text[start..end].trim()).filter(|said| !said.is_empty())
}

/// A hazard: which access came after which, at which command, with no barrier between.
fn explain_hazard(message: &LayerMessage) -> String {
    let text = &message.text;
    let command = between(text, "| ", ": Hazard").and_then(|s| s.rsplit("| ").next());
    let usage = between(text, "(usage: ", ",").map(access_in_words);
    let prior = between(text, "prior_usage: ", ",").map(access_in_words);
    let kind = message
        .id
        .trim_start_matches("SYNC-HAZARD-")
        .to_lowercase()
        .replace('_', " ");
    let mut words = format!("{}: a {kind} hazard", message.id);
    if let Some(command) = command {
        words += &format!(" in {command}");
    }
    if let (Some(usage), Some(prior)) = (usage, prior) {
        words += &format!(
            ": {usage} is not ordered after {prior}. A barrier between them orders them only \
             if its source scope (srcStageMask, srcAccessMask) holds the earlier access and its \
             destination scope (dstStageMask, dstAccessMask) holds the later one"
        );
    }
    words + "."
}

/// `SYNC_COPY_TRANSFER_READ` → "the copy's read (COPY, TRANSFER_READ)", and so on.
fn access_in_words(sync: &str) -> String {
    let known = [
        (
            "SYNC_COPY_TRANSFER_READ",
            "the copy's read (stage COPY, access TRANSFER_READ)",
        ),
        (
            "SYNC_COPY_TRANSFER_WRITE",
            "the copy's write (stage COPY, access TRANSFER_WRITE)",
        ),
        (
            "SYNC_IMAGE_LAYOUT_TRANSITION",
            "a barrier's layout transition (a write)",
        ),
        (
            "SYNC_COLOR_ATTACHMENT_OUTPUT_COLOR_ATTACHMENT_WRITE",
            "the draw's colour writes (stage COLOR_ATTACHMENT_OUTPUT)",
        ),
        (
            "SYNC_PRESENT_ENGINE_SYNCVAL_PRESENT_ACQUIRE_READ_SYNCVAL",
            "the presentation engine's read",
        ),
    ];
    (known.iter().find(|(name, _)| *name == sync))
        .map_or_else(|| sync.to_string(), |(_, words)| words.to_string())
}

/// Where the image differs from the oracle's, in words: how many pixels, in which
/// rectangle, and of which kind (nothing drawn where the oracle draws, drawn where it shows
/// background, or drawn with another colour); for exercises 10 and 13 what that suggests.
pub fn image_findings(
    exercise: &VulkanExercise,
    actual: &RgbaImage,
    expected: &Reference,
) -> Vec<String> {
    if actual.dimensions() != expected.image.dimensions() {
        let (w, h) = expected.image.dimensions();
        return vec![format!(
            "the image is {}×{}, the oracle's {w}×{h}",
            actual.width(),
            actual.height()
        )];
    }
    let background = expected.background;
    let (mut missing, mut extra, mut recoloured) = (0, 0, 0);
    let mut rectangle: Option<(u32, u32, u32, u32)> = None;
    for (x, y, a) in actual.enumerate_pixels() {
        let e = expected.image.get_pixel(x, y);
        if pixel_error(a, e) <= Tolerance::STRICT.max_channel_error {
            continue;
        }
        let covered = expected.triangle_id(x, y).is_some();
        let drawn = pixel_error(a, &background) > Tolerance::STRICT.max_channel_error;
        match (covered, drawn) {
            (true, false) => missing += 1,
            (false, true) => extra += 1,
            _ => recoloured += 1,
        }
        let r = rectangle.get_or_insert((x, y, x, y));
        *r = (r.0.min(x), r.1.min(y), r.2.max(x), r.3.max(y));
    }
    let Some((x0, y0, x1, y1)) = rectangle else {
        return Vec::new();
    };
    let total = missing + extra + recoloured;
    let mut findings = vec![format!(
        "{total} pixels differ from the oracle's, between ({x0}, {y0}) and ({x1}, {y1}): \
         {missing} show the background where the oracle draws the sphere, {extra} are drawn \
         where the oracle shows the background, {recoloured} are drawn in another colour"
    )];
    if exercise.number == 10 && missing * 10 >= total * 9 {
        findings.push(
            "almost none of the sphere is drawn: the vertices land outside the view, as they \
             do when CTM is all zeros. Does the program push CTM and Model \
             (vkCmdPushConstants, after binding the pipeline and before the draw), at the \
             offsets the shader's push-constant block reads them from?"
                .into(),
        );
    }
    if exercise.number == 13 {
        if missing * 2 > total {
            findings.push(
                "most of the sphere is missing: its fragments failed the depth test. What does \
                 the depth image hold before the draw (the attachment's clear value), and how \
                 does depthCompareOp compare a fragment with it?"
                    .into(),
            );
        } else if recoloured * 2 > total {
            findings.push(
                "inside the sphere the colour is that of another surface than the nearest: the \
                 far side is drawn over the near side, in the order of the triangles. Is there \
                 a depth test (a depth attachment, depthTestEnable, depthWriteEnable)?"
                    .into(),
            );
        }
    }
    findings
}

/// The largest difference of the three colour channels.
fn pixel_error(a: &Rgba<u8>, b: &Rgba<u8>) -> u8 {
    (0..3).map(|c| a.0[c].abs_diff(b.0[c])).max().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two messages of validation layer 1.3.239 with the same VUID and two causes, as the
    /// exercise 10 programs print them (handles shortened).
    const DESCRIPTOR: &str = "validation error: Validation Error: [ \
        VUID-VkGraphicsPipelineCreateInfo-layout-00756 ] Object 0: handle = 0x8, type = \
        VK_OBJECT_TYPE_SHADER_MODULE; | MessageID = 0x45717876 | Set 0 Binding 2 in shader \
        (VK_SHADER_STAGE_VERTEX_BIT) uses descriptor slot (expected \
        `VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER`) but not declared in pipeline layout The Vulkan \
        spec states: layout must be consistent with all shaders specified in pStages \
        (https://www.khronos.org/registry/vulkan/specs/1.3-extensions/html/vkspec.html)";
    const PUSH: &str = "validation error: Validation Error: [ \
        VUID-VkGraphicsPipelineCreateInfo-layout-00756 ] Object 0: handle = 0x8, type = \
        VK_OBJECT_TYPE_SHADER_MODULE; | MessageID = 0x45717876 | Push constant is used in \
        VK_SHADER_STAGE_VERTEX_BIT of VkShaderModule 0x8[]. But VkPipelineLayout 0x7[] doesn't \
        set VK_SHADER_STAGE_VERTEX_BIT. The Vulkan spec states: layout must be consistent with \
        all shaders specified in pStages (https://www.khronos.org)";

    #[test]
    fn one_vuid_with_two_causes_gets_the_words_of_its_own() {
        let messages = layer_messages(&format!("{DESCRIPTOR}\nother output\n"));
        let words = explain(&messages[0]);
        assert!(words.contains("a uniform block a shader reads at a (set, binding)"));
        assert!(words.contains("The layer: \"Set 0 Binding 2 in shader"));
        assert!(words.contains("The rule (the Vulkan spec): \"layout must be consistent"));
        let words = explain(&layer_messages(PUSH)[0]);
        assert!(words.contains("a shader reads a push-constant block in a stage"));
        assert!(words.contains("doesn't set VK_SHADER_STAGE_VERTEX_BIT.\""));
    }

    #[test]
    fn a_message_is_listed_once_however_often_the_layer_repeats_it() {
        let messages = layer_messages(&format!("{PUSH}\n{PUSH}\n{DESCRIPTOR}\n{PUSH}\n"));
        let texts: Vec<&str> = messages.iter().map(|m| m.text.as_str()).collect();
        let expected: Vec<&str> = [PUSH, DESCRIPTOR]
            .map(|m| m.strip_prefix("validation error: ").unwrap())
            .to_vec();
        assert_eq!(texts, expected, "one VUID, two causes, each once");
    }
}
