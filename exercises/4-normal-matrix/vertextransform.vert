// Exercise 4: build the normal matrix yourself.
//
// This vertex shader carries normals to world space with mat3(Model), the model
// matrix's upper 3x3, which tilts them under a non-uniform scale. Build the normal
// matrix (M^-1)^T yourself, from the columns of mat3(Model).
//
// Check it with `vkphong exercise check 4`; `vkphong exercise hint 4` shows a hint.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lighting.glsl"

// The per-draw matrices, in push constants (vkCmdPushConstants).
layout(push_constant, std430) uniform PerDraw {
    mat4 CTM;   // offset  0: projection * view * model
    mat4 Model; // offset 64: model -> world
};

layout(location = 0) in vec3 Vertex;
layout(location = 1) in vec3 Normal;

layout(location = 0) out vec3 WorldPosition;
layout(location = 1) out vec3 WorldNormal;
layout(location = 2) out vec3 GouraudColor;

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    // TODO (exercise 4): the normal matrix (M^-1)^T, built from the columns of mat3(Model).
    WorldNormal = mat3(Model) * Normal;
    GouraudColor = vec3(0.0);
}
