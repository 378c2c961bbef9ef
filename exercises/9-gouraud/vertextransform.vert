// Exercise 9: Gouraud shading by hand.
//
// This exercise's scenes use Gouraud shading (SHADING_MODEL == GOURAUD): the
// fragment shader only interpolates GouraudColor, which this vertex shader must
// compute once per vertex. It writes black.
//
// Check it with `vkphong exercise check 9`; `vkphong exercise hint 9` shows a hint.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lighting.glsl"

// The per-draw matrices, in push constants (vkCmdPushConstants).
layout(push_constant, std430) uniform PerDraw {
    mat4 CTM;   // offset  0: projection * view * model
    mat4 Model; // offset 64: model -> world
};

// The normal matrix, (M^-1)^T of mat3(Model), computed once per draw on the CPU. In std140 a
// mat3 is three vec3 columns, each padded to 16 bytes.
layout(set = 0, binding = 1, std140) uniform NormalTransform {
    mat3 NormalMatrix;
};

layout(location = 0) in vec3 Vertex;
layout(location = 1) in vec3 Normal;

layout(location = 0) out vec3 WorldPosition;
layout(location = 1) out vec3 WorldNormal;
layout(location = 2) out vec3 GouraudColor;

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    WorldNormal = NormalMatrix * Normal;
    // TODO (exercise 9): for Gouraud shading, the lighting equation at this vertex.
    GouraudColor = vec3(0.0);
}
