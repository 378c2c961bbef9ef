//! The data the shaders read, mirrored as Rust structs with their GPU layout spelled out.
//!
//! | what | where | layout | GLSL block |
//! |---|---|---|---|
//! | [`PerDraw`] (CTM, model) | push constants, 128 bytes | std430 | `PerDraw` in `vertextransform.vert` |
//! | [`NormalTransform`] (normal matrix) | uniform buffer, binding 1 | std140 | `NormalTransform` in `vertextransform.vert` |
//! | [`PhongUniforms`] (light, eye, material, term mask, depth range) | uniform buffer, binding 0 | std140 | `PhongUniforms` in `lighting.glsl` (read by both stages: Gouraud lights vertices) |
//!
//! Why the normal matrix is not a push constant: Vulkan guarantees only 128 bytes of push
//! constants (`maxPushConstantsSize`; lavapipe offers exactly 128), and CTM plus Model fill
//! them. A std140 `mat3` takes 48 bytes: three vec3 columns, each padded to a vec4.
//!
//! ```text
//! PhongUniforms (std140)          offset  size
//!   vec3  AmbientLightColor          0     12   + 4 padding
//!   vec3  LightPosition             16     12   + 4 padding
//!   vec3  LightColor                32     12   + 4 padding
//!   vec3  EyePosition               48     12   + 4 padding
//!   vec3  AmbientColor              64     12   + 4 padding
//!   vec3  DiffuseColor              80     12   + 4 padding
//!   vec3  SpecularColor             96     12
//!   float Shininess                108      4   (fills SpecularColor's padding slot)
//!   uint  TermMask                 112      4
//!   float NearPlane                116      4   (the depth view's range)
//!   float FarPlane                 120      4   + 4 padding
//!   vec3  Attenuation              128     12   + 4 padding   (the exercises' light models:
//!   vec3  LightDirection           144     12   + 4 padding    the course program ignores
//!   vec3  LightPositions[2]        160     32   (stride 16)    these four, see
//!   vec3  LightColors[2]           192     32   (stride 16)    scene::LightModel)
//!                                  224 bytes (the Rust struct is padded to 256)
//! ```
//!
//! An array in std140 rounds each element's stride up to 16 bytes, so an element of
//! `vec3 LightPositions[2]` takes a vec4's room: `[[f32; 4]; 2]` in Rust, and
//! `LightColors` starts at 160 + 2·16 = 192, not at 160 + 2·12.
//!
//! Each struct is `#[repr(C)]` + [`bytemuck::Pod`], so it is copied to the GPU byte for byte,
//! and `const` asserts below fail the build if a field moves. A test also reads the offsets
//! that glslang wrote into the SPIR-V and compares them with these.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};
use std::mem::{offset_of, size_of};

use crate::scene::{LightModel, Scene};

/// Per-draw matrices, pushed with `vkCmdPushConstants` (vertex stage).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct PerDraw {
    /// `CTM`: projection · view · model, column-major.
    pub ctm: [[f32; 4]; 4],
    /// `Model`: model → world.
    pub model: [[f32; 4]; 4],
}

const _: () = assert!(size_of::<PerDraw>() == 128);
const _: () = assert!(offset_of!(PerDraw, ctm) == 0);
const _: () = assert!(offset_of!(PerDraw, model) == 64);

impl PerDraw {
    /// The matrices for `scene` drawn into a target of the given aspect ratio.
    pub fn new(scene: &Scene, aspect: f32) -> Self {
        Self::from_matrices(scene.ctm(aspect), scene.model.matrix())
    }

    /// Packs the two matrices (column-major, as GLSL expects).
    pub fn from_matrices(ctm: Mat4, model: Mat4) -> Self {
        Self {
            ctm: ctm.to_cols_array_2d(),
            model: model.to_cols_array_2d(),
        }
    }
}

/// The normal matrix: the uniform buffer at set 0, binding 1 (vertex stage).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct NormalTransform {
    /// `NormalMatrix`: three columns, each padded to a vec4 (the fourth float is ignored).
    pub normal_matrix: [[f32; 4]; 3],
}

const _: () = assert!(size_of::<NormalTransform>() == 48);
const _: () = assert!(offset_of!(NormalTransform, normal_matrix) == 0);

impl NormalTransform {
    /// The normal matrix of `scene` ((M⁻¹)ᵀ unless the scene asks for the wrong one).
    pub fn new(scene: &Scene) -> Self {
        Self::from_matrix(scene.normal_matrix())
    }

    /// Packs a 3×3 matrix in the std140 layout.
    pub fn from_matrix(normal_matrix: Mat3) -> Self {
        let column = |c: Vec3| [c.x, c.y, c.z, 0.0];
        Self {
            normal_matrix: [
                column(normal_matrix.x_axis),
                column(normal_matrix.y_axis),
                column(normal_matrix.z_axis),
            ],
        }
    }
}

/// Light, eye, material, term mask and depth range: the uniform buffer at set 0, binding 0
/// (vertex and fragment stages).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct PhongUniforms {
    /// `AmbientLightColor` (Ia).
    pub ambient_light_color: [f32; 3],
    _pad0: f32,
    /// `LightPosition`, world space.
    pub light_position: [f32; 3],
    _pad1: f32,
    /// `LightColor` (Ip).
    pub light_color: [f32; 3],
    _pad2: f32,
    /// `EyePosition`, world space.
    pub eye_position: [f32; 3],
    _pad3: f32,
    /// `AmbientColor` (ka).
    pub ambient_color: [f32; 3],
    _pad4: f32,
    /// `DiffuseColor` (kd).
    pub diffuse_color: [f32; 3],
    _pad5: f32,
    /// `SpecularColor` (ks).
    pub specular_color: [f32; 3],
    /// `Shininess` (n): sits in the vec3's padding slot, as std140 allows for a scalar.
    pub shininess: f32,
    /// `TermMask`: 1 = ambient, 2 = diffuse, 4 = specular.
    pub term_mask: u32,
    /// `NearPlane`: the camera's near distance (the depth view maps it to black).
    pub near_plane: f32,
    /// `FarPlane`: the camera's far distance (the depth view maps it to white).
    pub far_plane: f32,
    _pad6: u32,
    /// `Attenuation`: (a, b, c) of Ip / (a + b·d + c·d²); (1, 0, 0) unless the scene's
    /// light model is attenuated.
    pub attenuation: [f32; 3],
    _pad7: f32,
    /// `LightDirection`: the way a directional light travels; zero unless directional.
    pub light_direction: [f32; 3],
    _pad8: f32,
    /// `LightPositions[2]`: array stride 16, so each element is padded to a vec4.
    pub light_positions: [[f32; 4]; 2],
    /// `LightColors[2]`: the same stride.
    pub light_colors: [[f32; 4]; 2],
    /// Not in the GLSL block, which ends at 224: room up to 256 bytes, a size that
    /// `bytemuck` copies as a byte array (the window keeps one to show the block).
    _reserved: [u32; 8],
}

const _: () = assert!(size_of::<PhongUniforms>() == 256);
const _: () = assert!(offset_of!(PhongUniforms, ambient_light_color) == 0);
const _: () = assert!(offset_of!(PhongUniforms, light_position) == 16);
const _: () = assert!(offset_of!(PhongUniforms, light_color) == 32);
const _: () = assert!(offset_of!(PhongUniforms, eye_position) == 48);
const _: () = assert!(offset_of!(PhongUniforms, ambient_color) == 64);
const _: () = assert!(offset_of!(PhongUniforms, diffuse_color) == 80);
const _: () = assert!(offset_of!(PhongUniforms, specular_color) == 96);
const _: () = assert!(offset_of!(PhongUniforms, shininess) == 108);
const _: () = assert!(offset_of!(PhongUniforms, term_mask) == 112);
const _: () = assert!(offset_of!(PhongUniforms, near_plane) == 116);
const _: () = assert!(offset_of!(PhongUniforms, far_plane) == 120);
const _: () = assert!(offset_of!(PhongUniforms, attenuation) == 128);
const _: () = assert!(offset_of!(PhongUniforms, light_direction) == 144);
const _: () = assert!(offset_of!(PhongUniforms, light_positions) == 160);
const _: () = assert!(offset_of!(PhongUniforms, light_colors) == 192);

impl PhongUniforms {
    /// The uniform values for `scene`.
    pub fn new(scene: &Scene) -> Self {
        // Two lights when the model has them, else the course's light and a black second one.
        let (positions, colors) = match scene.light_model {
            LightModel::TwoPoints { positions, colors } => (positions, colors),
            _ => (
                [scene.light.position, Vec3::ZERO],
                [scene.light.color, Vec3::ZERO],
            ),
        };
        Self {
            ambient_light_color: scene.light.ambient.to_array(),
            light_position: scene.light.position.to_array(),
            light_color: scene.light.color.to_array(),
            eye_position: scene.camera.eye.to_array(),
            ambient_color: scene.material.ambient.to_array(),
            diffuse_color: scene.material.diffuse.to_array(),
            specular_color: scene.material.specular.to_array(),
            shininess: scene.material.shininess,
            term_mask: scene.terms.mask(),
            near_plane: scene.camera.near,
            far_plane: scene.camera.far,
            attenuation: scene.light_model.attenuation().to_array(),
            light_direction: scene.light_model.direction().to_array(),
            light_positions: positions.map(|p| p.extend(0.0).to_array()),
            light_colors: colors.map(|c| c.extend(0.0).to_array()),
            ..Zeroable::zeroed()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders;
    use std::collections::HashMap;

    /// Reads `OpMemberName` and `OpMemberDecorate … Offset` from a SPIR-V module: the layout
    /// glslang actually chose, keyed by member name.
    fn member_offsets(spirv: &[u8]) -> HashMap<String, u32> {
        const OP_MEMBER_NAME: u32 = 6;
        const OP_MEMBER_DECORATE: u32 = 72;
        const DECORATION_OFFSET: u32 = 35;
        let words = shaders::words(spirv).expect("valid SPIR-V");
        let mut names = HashMap::new();
        let mut offsets = HashMap::new();
        let mut at = 5; // skip the header
        while at < words.len() {
            let (count, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
            let operands = &words[at + 1..at + count];
            if opcode == OP_MEMBER_NAME {
                let bytes: Vec<u8> = bytemuck::cast_slice(&operands[2..]).to_vec();
                let name = String::from_utf8_lossy(&bytes)
                    .trim_end_matches('\0')
                    .to_string();
                names.insert((operands[0], operands[1]), name);
            } else if opcode == OP_MEMBER_DECORATE && operands[2] == DECORATION_OFFSET {
                offsets.insert((operands[0], operands[1]), operands[3]);
            }
            at += count;
        }
        offsets
            .into_iter()
            .filter_map(|(key, offset)| Some((names.get(&key)?.clone(), offset)))
            .collect()
    }

    /// Every shader that declares `PhongUniforms` (all three include it from lighting.glsl),
    /// so that none can carry a stale copy of the block.
    #[test]
    fn phong_uniforms_match_the_offsets_glslang_chose_in_every_shader() {
        let expected = [
            (
                "AmbientLightColor",
                offset_of!(PhongUniforms, ambient_light_color),
            ),
            ("LightPosition", offset_of!(PhongUniforms, light_position)),
            ("LightColor", offset_of!(PhongUniforms, light_color)),
            ("EyePosition", offset_of!(PhongUniforms, eye_position)),
            ("AmbientColor", offset_of!(PhongUniforms, ambient_color)),
            ("DiffuseColor", offset_of!(PhongUniforms, diffuse_color)),
            ("SpecularColor", offset_of!(PhongUniforms, specular_color)),
            ("Shininess", offset_of!(PhongUniforms, shininess)),
            ("TermMask", offset_of!(PhongUniforms, term_mask)),
            ("NearPlane", offset_of!(PhongUniforms, near_plane)),
            ("FarPlane", offset_of!(PhongUniforms, far_plane)),
            ("Attenuation", offset_of!(PhongUniforms, attenuation)),
            ("LightDirection", offset_of!(PhongUniforms, light_direction)),
            ("LightPositions", offset_of!(PhongUniforms, light_positions)),
            ("LightColors", offset_of!(PhongUniforms, light_colors)),
        ];
        let all_shaders = [
            ("vertextransform.vert", shaders::VERTEXTRANSFORM_VERT),
            ("phong.frag", shaders::PHONG_FRAG),
            ("flat.frag", shaders::FLAT_FRAG),
        ];
        for (shader, spirv) in all_shaders {
            let offsets = member_offsets(spirv);
            for (name, rust_offset) in expected {
                let offset = offsets.get(name);
                assert_eq!(offset, Some(&(rust_offset as u32)), "{shader}: {name}");
            }
        }
    }

    /// The `ArrayStride` glslang gave the type of each array member of a block, by member
    /// name: `OpMemberName` gives (struct, index), `OpTypeStruct` the member's type,
    /// `OpDecorate … ArrayStride` its stride.
    fn array_strides(spirv: &[u8]) -> HashMap<String, u32> {
        const OP_MEMBER_NAME: u32 = 6;
        const OP_TYPE_STRUCT: u32 = 30;
        const OP_DECORATE: u32 = 71;
        const DECORATION_ARRAY_STRIDE: u32 = 6;
        let words = shaders::words(spirv).expect("valid SPIR-V");
        let (mut names, mut members, mut strides) = (Vec::new(), HashMap::new(), HashMap::new());
        let mut at = 5;
        while at < words.len() {
            let (count, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
            let operands = &words[at + 1..at + count];
            match opcode {
                OP_MEMBER_NAME => {
                    let bytes: Vec<u8> = bytemuck::cast_slice(&operands[2..]).to_vec();
                    let name = String::from_utf8_lossy(&bytes);
                    let name = name.trim_end_matches('\0').to_string();
                    names.push((operands[0], operands[1], name));
                }
                OP_TYPE_STRUCT => {
                    members.insert(operands[0], operands[1..].to_vec());
                }
                OP_DECORATE if operands[1] == DECORATION_ARRAY_STRIDE => {
                    strides.insert(operands[0], operands[2]);
                }
                _ => {}
            }
            at += count;
        }
        names
            .into_iter()
            .filter_map(|(structure, index, name)| {
                let member_type = members.get(&structure)?.get(index as usize)?;
                Some((name, *strides.get(member_type)?))
            })
            .collect()
    }

    /// std140 rounds an array element up to 16 bytes: the Rust mirror's elements are vec4s.
    #[test]
    fn light_arrays_have_the_stride_glslang_chose() {
        let strides = array_strides(shaders::PHONG_FRAG);
        let element = size_of::<[f32; 4]>() as u32;
        assert_eq!(strides.get("LightPositions"), Some(&element), "{strides:?}");
        assert_eq!(strides.get("LightColors"), Some(&element), "{strides:?}");
    }

    #[test]
    fn per_draw_matches_the_offsets_glslang_chose() {
        let offsets = member_offsets(shaders::VERTEXTRANSFORM_VERT);
        assert_eq!(offsets.get("CTM"), Some(&(offset_of!(PerDraw, ctm) as u32)));
        assert_eq!(
            offsets.get("Model"),
            Some(&(offset_of!(PerDraw, model) as u32))
        );
        assert_eq!(
            offsets.get("NormalMatrix"),
            Some(&(offset_of!(NormalTransform, normal_matrix) as u32))
        );
    }

    /// `OpName` and `OpDecorate … SpecId` from a SPIR-V module: specialization constant ids
    /// by name.
    fn specialization_ids(spirv: &[u8]) -> HashMap<String, u32> {
        const OP_NAME: u32 = 5;
        const OP_DECORATE: u32 = 71;
        const DECORATION_SPEC_ID: u32 = 1;
        let words = shaders::words(spirv).expect("valid SPIR-V");
        let (mut names, mut ids) = (HashMap::new(), HashMap::new());
        let mut at = 5;
        while at < words.len() {
            let (count, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
            let operands = &words[at + 1..at + count];
            if opcode == OP_NAME {
                let bytes: Vec<u8> = bytemuck::cast_slice(&operands[1..]).to_vec();
                let name = String::from_utf8_lossy(&bytes)
                    .trim_end_matches('\0')
                    .to_string();
                names.insert(operands[0], name);
            } else if opcode == OP_DECORATE && operands[1] == DECORATION_SPEC_ID {
                ids.insert(operands[0], operands[2]);
            }
            at += count;
        }
        ids.into_iter()
            .filter_map(|(target, id)| Some((names.get(&target)?.clone(), id)))
            .collect()
    }

    /// The pipeline sets constant 0 to the shading model and 1 to the debug view
    /// (`vulkan::pipeline`); both shaders must declare them with those ids.
    #[test]
    fn specialization_constant_ids_match_the_pipeline() {
        for spirv in [shaders::VERTEXTRANSFORM_VERT, shaders::PHONG_FRAG] {
            let ids = specialization_ids(spirv);
            assert_eq!(ids.get("SHADING_MODEL"), Some(&0), "{ids:?}");
            assert_eq!(ids.get("DEBUG_VIEW"), Some(&1), "{ids:?}");
        }
    }

    #[test]
    fn normal_matrix_columns_are_padded() {
        let m = Mat3::from_cols_array(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        let packed = NormalTransform::from_matrix(m);
        assert_eq!(packed.normal_matrix[1], [4.0, 5.0, 6.0, 0.0]);
    }
}
