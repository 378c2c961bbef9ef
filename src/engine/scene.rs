//! The scene's draw, recorded in one place for the offscreen renderer and the window:
//! [`Engine::prepare_scene`] (pipeline, uniforms, push constants: everything that can fail,
//! before recording starts) and [`Engine::record_scene`] (the cluster ranges, the
//! [`DrawCall`], the rendering pass).
//!
//! Owns nothing: a [`SceneDraw`] is plain values for one frame.

use ash::vk;

use super::Engine;
use crate::error::{Error, Result};
use crate::frame_time::Triangles;
use crate::scene::Scene;
use crate::shaders::FragmentShader;
use crate::uniforms::PerDraw;
use crate::vulkan::draw::{self, DrawCall, DrawTarget};
use crate::vulkan::pipeline::PipelineKey;
use crate::vulkan::timestamps::StartTimestamp;

/// What [`Engine::prepare_scene`] set up for one frame's scene draw.
#[derive(Clone, Copy, Debug)]
pub struct SceneDraw {
    /// The frame slot: whose uniforms and descriptor set the draw uses.
    slot: usize,
    pipeline: vk::Pipeline,
    per_draw: PerDraw,
    clear_color: [f32; 4],
}

impl SceneDraw {
    /// The clear colour: the scene's background, opaque.
    pub fn clear_color(&self) -> [f32; 4] {
        self.clear_color
    }
}

/// A scene draw recorded before there is a mesh: the owner uploads one first
/// ([`Engine::set_mesh`]), so this is the caller's mistake, said as such.
const NO_MESH: &str = "there is no mesh to draw: the scene's mesh was not uploaded first";

impl Engine {
    /// The scene's pipeline (`fragment_shader` specialised for the scene's shading model and
    /// debug view, for `color_format`), slot `slot`'s uniforms written, and the push
    /// constants for an area of `aspect` (width ÷ height).
    pub fn prepare_scene(
        &mut self,
        slot: usize,
        scene: &Scene,
        fragment_shader: FragmentShader,
        (color_format, aspect): (vk::Format, f32),
    ) -> Result<SceneDraw> {
        if self.mesh.is_none() {
            return Err(Error::InvalidInput(NO_MESH.to_string()));
        }
        let key = PipelineKey::new(scene, fragment_shader, color_format);
        let pipeline = self.shading.pipeline(&self.context.device.device, key)?;
        self.last_key = Some(key);
        self.shading.write_uniforms(slot, scene)?;
        let b = scene.background;
        Ok(SceneDraw {
            slot,
            pipeline,
            per_draw: PerDraw::new(scene, aspect),
            clear_color: [b.x, b.y, b.z, 1.0],
        })
    }

    /// Records the scene's pass into `area` of `target`: the layout barriers, the clear, the
    /// scene's draw (only the clusters that can face the camera), then `in_pass` records
    /// more into the same pass (the window's light marker and panel). Remembers the
    /// triangles, and returns them.
    pub fn record_scene(
        &mut self,
        cmd: vk::CommandBuffer,
        (scene_draw, scene): (&SceneDraw, &Scene),
        (target, area): (&DrawTarget, vk::Rect2D),
        start: Option<StartTimestamp>,
        in_pass: &mut dyn FnMut(vk::CommandBuffer),
    ) -> Result<Triangles> {
        let Some((_, mesh)) = &self.mesh else {
            return Err(Error::InvalidInput(NO_MESH.to_string()));
        };
        let ranges = mesh.cull_clusters(scene, &mut self.visible);
        let triangles = Triangles::of(mesh.index_count, ranges);
        let call = DrawCall {
            pipeline: scene_draw.pipeline,
            pipeline_layout: self.shading.layout.pipeline_layout,
            descriptor_set: self.shading.frames[scene_draw.slot].descriptor_set,
            push_constants: bytemuck::bytes_of(&scene_draw.per_draw),
            mesh,
            ranges,
            clear_color: scene_draw.clear_color,
        };
        let device = &self.context.device.device;
        draw::record_draws_in(device, cmd, (target, area), &[call], start, in_pass);
        self.triangles = triangles;
        Ok(triangles)
    }
}
