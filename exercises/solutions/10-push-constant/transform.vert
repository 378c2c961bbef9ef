// transform.vert — exercise 10, solved: the course's vertextransform.vert without
// Gouraud shading. The fragment shader is the course's shaders/phong.frag.
#version 450

// CTM and Model as push constants: written straight into the command buffer with
// vkCmdPushConstants, no buffer or descriptor needed. Two mat4s fill the 128 bytes Vulkan
// guarantees (std430, the layout push constants use by default).
layout(push_constant, std430) uniform PerDraw {
    mat4 CTM;   // offset  0: projection * view * model
    mat4 Model; // offset 64: model -> world
};

// The normal matrix stays a uniform: 48 more bytes would not fit in the 128 bytes of push
// constants Vulkan guarantees.
layout(set = 0, binding = 1, std140) uniform NormalTransform {
    mat3 NormalMatrix; // (M^-1)^T of mat3(Model), three columns of 16 bytes
};

layout(location = 0) in vec3 Vertex;
layout(location = 1) in vec3 Normal;

layout(location = 0) out vec3 WorldPosition;
layout(location = 1) out vec3 WorldNormal;
// phong.frag reads it for Gouraud shading only; this program shades with Phong.
layout(location = 2) out vec3 GouraudColor;

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    WorldNormal = NormalMatrix * Normal;
    GouraudColor = vec3(0.0);
}
