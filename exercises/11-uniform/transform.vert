// transform.vert — exercise 11's vertex shader (you need not edit it): the course's
// vertextransform.vert without Gouraud shading.
#version 450

// CTM and Model as push constants, 128 bytes (exercise 10 is about them).
layout(push_constant, std430) uniform PerDraw {
    mat4 CTM;   // offset  0: projection * view * model
    mat4 Model; // offset 64: model -> world
};

layout(set = 0, binding = 1, std140) uniform NormalTransform {
    mat3 NormalMatrix; // (M^-1)^T of mat3(Model), three columns of 16 bytes
};

layout(location = 0) in vec3 Vertex;
layout(location = 1) in vec3 Normal;

layout(location = 0) out vec3 WorldPosition;
layout(location = 1) out vec3 WorldNormal;

void main() {
    gl_Position = CTM * vec4(Vertex, 1.0);
    WorldPosition = vec3(Model * vec4(Vertex, 1.0));
    WorldNormal = NormalMatrix * Normal;
}
