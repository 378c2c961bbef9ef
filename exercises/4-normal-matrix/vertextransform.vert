// Exercise 4: the normal matrix.
//
// This vertex shader carries normals to world space with mat3(Model), the model matrix's
// upper 3x3. Under a non-uniform scale that tilts them: fix it. The rest of the file is the
// course's shaders/vertextransform.vert, unchanged.
//
// Check it with `vkphong exercise check 4`.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lighting.glsl"

// The two per-draw mat4s live in push constants: written straight into the command buffer
// with vkCmdPushConstants, no buffer or descriptor needed. Vulkan guarantees only 128 bytes
// of push constants (lavapipe offers exactly that), which two mat4s fill.
layout(push_constant, std430) uniform PerDraw {
    mat4 CTM;   // offset  0: projection * view * model
    mat4 Model; // offset 64: model -> world
};

// The normal matrix does not fit in 128 bytes too, so it comes from a small uniform buffer.
// In std140 a mat3 is three vec3 columns, each padded to 16 bytes: 48 bytes.
layout(set = 0, binding = 1, std140) uniform NormalTransform {
    mat3 NormalMatrix; // offset 0: (M^-1)^T of mat3(Model)
};

layout(location = 0) in vec3 Vertex;
layout(location = 1) in vec3 Normal;

layout(location = 0) out vec3 WorldPosition;
layout(location = 1) out vec3 WorldNormal;
layout(location = 2) out vec3 GouraudColor;

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    // TODO (exercise 4): mat3(Model) turns normals the wrong way under a non-uniform scale.
    WorldNormal = mat3(Model) * Normal;
    if (SHADING_MODEL == GOURAUD) {
        GouraudColor = lighting(unit(WorldNormal), WorldPosition);
    } else {
        GouraudColor = vec3(0.0);
    }
}
