// flat.frag — a constant colour, with the same interface as phong.frag: the same inputs,
// and the same PhongUniforms block, included from lighting.glsl rather than declared again,
// so the two cannot drift apart (the std140 test in src/uniforms.rs checks every shader's
// block against the Rust struct).
//
// Not part of the course program: the benchmark uses it to separate the cost of the Phong
// equation from the cost of everything else (vertex work, rasterisation, memory traffic).
// lighting() is included but never called: glslang leaves it out of the SPIR-V.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lighting.glsl"

layout(location = 0) in vec3 WorldPosition;
layout(location = 1) in vec3 WorldNormal;
// Declared, unused, so that every output of vertextransform.vert is consumed (Gouraud's
// per-vertex colour); the validation layer warns about an unconsumed output otherwise.
layout(location = 2) in vec3 GouraudColor;

layout(location = 0) out vec4 FragColor;

void main() {
    FragColor = vec4(DiffuseColor, 1.0);
}
