// flat.frag — a constant colour with the same interface as phong.frag.
//
// Not part of the course program: the benchmark uses it to separate the cost of the Phong
// equation from the cost of everything else (vertex work, rasterisation, memory traffic).
#version 450

layout(set = 0, binding = 0, std140) uniform PhongUniforms {
    vec3 AmbientLightColor;
    vec3 LightPosition;
    vec3 LightColor;
    vec3 EyePosition;
    vec3 AmbientColor;
    vec3 DiffuseColor;
    vec3 SpecularColor;
    float Shininess;
    uint TermMask;
};

layout(location = 0) in vec3 WorldPosition;
layout(location = 1) in vec3 WorldNormal;
// Declared, unused, so that every output of vertextransform.vert is consumed (Gouraud's
// per-vertex colour); the validation layer warns about an unconsumed output otherwise.
layout(location = 2) in vec3 GouraudColor;

layout(location = 0) out vec4 FragColor;

void main() {
    FragColor = vec4(DiffuseColor, 1.0);
}
