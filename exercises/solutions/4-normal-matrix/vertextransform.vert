// Exercise 4: build the normal matrix yourself (a solution).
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

// (M^-1)^T of m times |det(m)|, a positive factor that the normalisation of N removes:
// the cofactor matrix, whose columns are cross products of m's columns. Each is
// perpendicular to two of m's columns, so a normal stays perpendicular to the surface.
mat3 normal_matrix(mat3 m) {
    return mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])) * sign(determinant(m));
}

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    WorldNormal = normal_matrix(mat3(Model)) * Normal;
    GouraudColor = vec3(0.0);
}
