//! The GL objects the bench owns: the offscreen [`Target`] (an FBO) and a [`GpuMesh`] (VAO,
//! VBO, index buffer). Each is deleted by a `destroy` that takes it by value, before the
//! context goes ([`super::context::Egl::destroy`]).

use std::mem::{offset_of, size_of};

use anyhow::{anyhow, ensure, Result};
use glow::HasContext;
use image::RgbaImage;

use vkphong::Vertex;

/// The offscreen target: an FBO with an RGBA8 colour and a 32-bit float depth renderbuffer.
pub struct Target {
    framebuffer: glow::Framebuffer,
    color: glow::Renderbuffer,
    depth: glow::Renderbuffer,
    pub width: u32,
    pub height: u32,
}

impl Target {
    /// Creates the FBO at `width × height`, binds it and sets the viewport to it. It stays
    /// bound until `destroy` (the bench has one target at a time), so draws and reads use it.
    pub fn new(gl: &glow::Context, width: u32, height: u32) -> Result<Self> {
        let size = (i32::try_from(width)?, i32::try_from(height)?);
        // SAFETY: context current (see `Egl`); every handle used is created here.
        unsafe {
            let color = gl.create_renderbuffer().map_err(|e| anyhow!(e))?;
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(color));
            gl.renderbuffer_storage(glow::RENDERBUFFER, glow::RGBA8, size.0, size.1);
            let depth = gl.create_renderbuffer().map_err(|e| anyhow!(e))?;
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(depth));
            gl.renderbuffer_storage(glow::RENDERBUFFER, glow::DEPTH_COMPONENT32F, size.0, size.1);
            let framebuffer = gl.create_framebuffer().map_err(|e| anyhow!(e))?;
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(framebuffer));
            let (c, d) = (glow::COLOR_ATTACHMENT0, glow::DEPTH_ATTACHMENT);
            gl.framebuffer_renderbuffer(glow::FRAMEBUFFER, c, glow::RENDERBUFFER, Some(color));
            gl.framebuffer_renderbuffer(glow::FRAMEBUFFER, d, glow::RENDERBUFFER, Some(depth));
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            ensure!(
                status == glow::FRAMEBUFFER_COMPLETE,
                "framebuffer incomplete: {status:#x}"
            );
            gl.viewport(0, 0, size.0, size.1);
            Ok(Self {
                framebuffer,
                color,
                depth,
                width,
                height,
            })
        }
    }

    /// glReadPixels of the whole colour attachment into `pixels` (width × height × 4 bytes),
    /// bottom row first, as GL's window origin is the lower-left corner.
    pub fn read_pixels(&self, gl: &glow::Context, pixels: &mut [u8]) {
        assert_eq!(pixels.len(), self.width as usize * self.height as usize * 4);
        // SAFETY: context current; our framebuffer is bound; `pixels` holds exactly
        // width × height tightly packed RGBA8 pixels (PACK_ALIGNMENT 4 divides a row).
        unsafe {
            gl.read_pixels(
                0,
                0,
                self.width as i32,
                self.height as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(Some(pixels)),
            );
        }
    }

    /// The colour attachment as an image, top row first.
    pub fn read_back(&self, gl: &glow::Context) -> RgbaImage {
        let row = self.width as usize * 4;
        let mut pixels = vec![0u8; row * self.height as usize];
        self.read_pixels(gl, &mut pixels);
        let flipped: Vec<u8> = pixels.chunks_exact(row).rev().flatten().copied().collect();
        RgbaImage::from_raw(self.width, self.height, flipped).expect("the buffer has w×h pixels")
    }

    pub fn destroy(self, gl: &glow::Context) {
        // SAFETY: context current; the handles are ours and not used after this.
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            gl.delete_framebuffer(self.framebuffer);
            gl.delete_renderbuffer(self.color);
            gl.delete_renderbuffer(self.depth);
        }
    }
}

/// A mesh in GL buffers: a VAO recording the interleaved VBO's layout and the index buffer.
pub struct GpuMesh {
    pub vertex_array: glow::VertexArray,
    vertices: glow::Buffer,
    indices: glow::Buffer,
    pub index_count: i32,
}

impl GpuMesh {
    pub fn upload(gl: &glow::Context, mesh: &vkphong::Mesh) -> Result<Self> {
        let stride = size_of::<Vertex>() as i32;
        let normal_offset = offset_of!(Vertex, normal) as i32;
        let index_count = i32::try_from(mesh.indices.len())?;
        // SAFETY: context current; the buffers are created here, and `buffer_data` copies
        // the slices before returning.
        unsafe {
            let vertex_array = gl.create_vertex_array().map_err(|e| anyhow!(e))?;
            gl.bind_vertex_array(Some(vertex_array));
            let vertices = gl.create_buffer().map_err(|e| anyhow!(e))?;
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vertices));
            let bytes = bytemuck::cast_slice(&mesh.vertices);
            gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, bytes, glow::STATIC_DRAW);
            gl.enable_vertex_attrib_array(0); // Vertex
            gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, stride, 0);
            gl.enable_vertex_attrib_array(1); // Normal
            gl.vertex_attrib_pointer_f32(1, 3, glow::FLOAT, false, stride, normal_offset);
            // The element buffer binding is part of the VAO's state.
            let indices = gl.create_buffer().map_err(|e| anyhow!(e))?;
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(indices));
            let bytes = bytemuck::cast_slice(&mesh.indices);
            gl.buffer_data_u8_slice(glow::ELEMENT_ARRAY_BUFFER, bytes, glow::STATIC_DRAW);
            Ok(Self {
                vertex_array,
                vertices,
                indices,
                index_count,
            })
        }
    }

    pub fn destroy(self, gl: &glow::Context) {
        // SAFETY: context current; the handles are ours and not used after this.
        unsafe {
            gl.bind_vertex_array(None);
            gl.delete_vertex_array(self.vertex_array);
            gl.delete_buffer(self.vertices);
            gl.delete_buffer(self.indices);
        }
    }
}

/// Fails if GL recorded an error since the last call.
pub fn check_gl_error(gl: &glow::Context, during: &str) -> Result<()> {
    // SAFETY: context current.
    let error = unsafe { gl.get_error() };
    ensure!(
        error == glow::NO_ERROR,
        "GL error {error:#x} during {during}"
    );
    Ok(())
}
