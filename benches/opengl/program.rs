//! The two GL programs of the bench, in GLSL 330 core, and the state and uniforms vkphong's
//! pipelines and buffers hold, set the GL way. The programs are deleted by
//! [`Programs::destroy`].

use anyhow::{anyhow, ensure, Context as _, Result};
use glow::HasContext;

use vkphong::shaders::FragmentShader;
use vkphong::uniforms::PhongUniforms;
use vkphong::Scene;

/// `shaders/vertextransform.vert` in GLSL 330: the course program's `gl_Position = CTM *
/// vec4(Vertex, 1.0)`, plus the world-space position and normal for lighting.
pub const VERTEX_SHADER: &str = r#"#version 330 core
uniform mat4 CTM;          // projection * view * model
uniform mat4 Model;        // model -> world
uniform mat3 NormalMatrix; // (M^-1)^T of mat3(Model)

layout(location = 0) in vec3 Vertex;
layout(location = 1) in vec3 Normal;

out vec3 WorldPosition;
out vec3 WorldNormal;

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    WorldNormal = NormalMatrix * Normal;
}
"#;

/// `shaders/lighting.glsl`'s `lighting()` for Phong shading with R·V, called as
/// `shaders/phong.frag` calls it: I = Ia*ka + Ip*kd*(N.L) + Ip*ks*(R.V)^n, R = 2N(N.L) - L.
/// Written the same way, `term()` and `unit()` included, so that both APIs compile the same
/// GLSL (see lighting.glsl for why those two exist).
pub const PHONG_FRAG: &str = r#"#version 330 core
uniform vec3 AmbientLightColor; // Ia
uniform vec3 LightPosition;
uniform vec3 LightColor;        // Ip
uniform vec3 EyePosition;
uniform vec3 AmbientColor;      // ka
uniform vec3 DiffuseColor;      // kd
uniform vec3 SpecularColor;     // ks
uniform float Shininess;        // n
uniform uint TermMask;          // 1 = ambient, 2 = diffuse, 4 = specular

const uint AMBIENT = 1u;
const uint DIFFUSE = 2u;
const uint SPECULAR = 4u;

in vec3 WorldPosition;
in vec3 WorldNormal;

layout(location = 0) out vec4 FragColor;

float term(uint bit) {
    return (TermMask & bit) != 0u ? 1.0 : 0.0;
}

vec3 unit(vec3 v) {
    return v * inversesqrt(dot(v, v));
}

vec3 lighting(vec3 N, vec3 P) {
    vec3 L = unit(LightPosition - P);
    vec3 V = unit(EyePosition - P);
    float NdotL = dot(N, L);
    vec3 R = unit(2.0 * NdotL * N - L);
    float specular_cosine = dot(R, V);

    vec3 color = term(AMBIENT) * AmbientLightColor * AmbientColor;
    if (NdotL > 0.0) {
        color += term(DIFFUSE) * LightColor * DiffuseColor * NdotL;
        if (specular_cosine > 0.0) {
            color += term(SPECULAR) * LightColor * SpecularColor * pow(specular_cosine, Shininess);
        }
    }
    return color;
}

void main() {
    // Interpolation shortens normals; renormalise per fragment (that is Phong shading).
    FragColor = vec4(lighting(unit(WorldNormal), WorldPosition), 1.0);
}
"#;

/// `shaders/flat.frag`: the constant diffuse colour, same interface as [`PHONG_FRAG`].
pub const FLAT_FRAG: &str = r#"#version 330 core
uniform vec3 DiffuseColor;

in vec3 WorldPosition;
in vec3 WorldNormal;

layout(location = 0) out vec4 FragColor;

void main() {
    FragColor = vec4(DiffuseColor, 1.0);
}
"#;

/// The two programs of the bench: the course program and the constant colour.
pub struct Programs {
    phong: glow::Program,
    flat: glow::Program,
}

impl Programs {
    pub fn new(gl: &glow::Context) -> Result<Self> {
        Ok(Self {
            phong: link(gl, VERTEX_SHADER, PHONG_FRAG).context("phong program")?,
            flat: link(gl, VERTEX_SHADER, FLAT_FRAG).context("flat program")?,
        })
    }

    pub fn get(&self, shading: FragmentShader) -> glow::Program {
        match shading {
            FragmentShader::Phong => self.phong,
            FragmentShader::Flat => self.flat,
            // A fragment shader added to vkphong needs its GLSL 3.30 twin here first.
            other => panic!("the OpenGL reference has no program for the {other} shader"),
        }
    }

    pub fn destroy(self, gl: &glow::Context) {
        // SAFETY: context current; the programs are ours and not used after this.
        unsafe {
            gl.use_program(None);
            gl.delete_program(self.phong);
            gl.delete_program(self.flat);
        }
    }
}

/// Compiles and links a vertex and a fragment shader, returning the info log on failure.
fn link(gl: &glow::Context, vertex: &str, fragment: &str) -> Result<glow::Program> {
    // SAFETY: context current; the shaders and program are created here, and the shaders
    // are deleted once linked (the program keeps what it needs).
    unsafe {
        let program = gl.create_program().map_err(|e| anyhow!(e))?;
        let mut shaders = Vec::new();
        for (stage, source) in [
            (glow::VERTEX_SHADER, vertex),
            (glow::FRAGMENT_SHADER, fragment),
        ] {
            let shader = gl.create_shader(stage).map_err(|e| anyhow!(e))?;
            gl.shader_source(shader, source);
            gl.compile_shader(shader);
            ensure!(
                gl.get_shader_compile_status(shader),
                "GLSL compile error: {}",
                gl.get_shader_info_log(shader)
            );
            gl.attach_shader(program, shader);
            shaders.push(shader);
        }
        gl.link_program(program);
        ensure!(
            gl.get_program_link_status(program),
            "GLSL link error: {}",
            gl.get_program_info_log(program)
        );
        for shader in shaders {
            gl.detach_shader(program, shader);
            gl.delete_shader(shader);
        }
        Ok(program)
    }
}

/// Makes `program` current and gives it the scene's uniforms, the values vkphong pushes and
/// writes into its uniform buffers. Uniforms a program does not use have no location and are
/// skipped.
pub fn set_uniforms(gl: &glow::Context, program: glow::Program, scene: &Scene, aspect: f32) {
    let phong = PhongUniforms::new(scene);
    let ctm = scene.ctm(aspect).to_cols_array();
    let model = scene.model.matrix().to_cols_array();
    let normal_matrix = scene.normal_matrix().to_cols_array();
    // SAFETY: context current; `program` is a linked program of this context.
    unsafe {
        gl.use_program(Some(program));
        let at = |name: &str| gl.get_uniform_location(program, name);
        gl.uniform_matrix_4_f32_slice(at("CTM").as_ref(), false, &ctm);
        gl.uniform_matrix_4_f32_slice(at("Model").as_ref(), false, &model);
        gl.uniform_matrix_3_f32_slice(at("NormalMatrix").as_ref(), false, &normal_matrix);
        for (name, [x, y, z]) in [
            ("AmbientLightColor", phong.ambient_light_color),
            ("LightPosition", phong.light_position),
            ("LightColor", phong.light_color),
            ("EyePosition", phong.eye_position),
            ("AmbientColor", phong.ambient_color),
            ("DiffuseColor", phong.diffuse_color),
            ("SpecularColor", phong.specular_color),
        ] {
            gl.uniform_3_f32(at(name).as_ref(), x, y, z);
        }
        gl.uniform_1_f32(at("Shininess").as_ref(), phong.shininess);
        gl.uniform_1_u32(at("TermMask").as_ref(), phong.term_mask);
    }
}

/// The fixed-function state of every bench frame: vkphong's pipeline state in GL terms.
pub fn set_pipeline_state(gl: &glow::Context, scene: &Scene) {
    let [r, g, b] = scene.background.to_array();
    // SAFETY: context current.
    unsafe {
        gl.enable(glow::CULL_FACE);
        gl.cull_face(glow::BACK);
        gl.front_face(glow::CCW);
        gl.enable(glow::DEPTH_TEST);
        gl.depth_func(glow::LESS);
        gl.clear_color(r, g, b, 1.0);
        gl.clear_depth_f64(1.0);
    }
}
