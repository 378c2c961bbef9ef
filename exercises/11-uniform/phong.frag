// phong.frag — exercise 11's fragment shader: Phong shading, its inputs in one uniform block.
// The light is white here: LightColor is not a uniform yet (the task: README.md).
#version 450

// std140: a vec3 starts at a multiple of 16 bytes and takes 12; a float may take the 4
// bytes after a vec3. The Rust mirror (`Lighting` in main.rs) must put each member at the
// same offset.
layout(set = 0, binding = 0, std140) uniform Lighting {
    vec3 LightPosition;     // offset  0
    vec3 AmbientLightColor; // offset 16  Ia
    vec3 EyePosition;       // offset 32
    vec3 AmbientColor;      // offset 48  ka
    vec3 DiffuseColor;      // offset 64  kd
    vec3 SpecularColor;     // offset 80  ks
    float Shininess;        // offset 92  n, in SpecularColor's last 4 bytes
};

// TODO (exercise 11): the light's colour Ip, from the block instead of this constant.
const vec3 LightColor = vec3(1.0);

layout(location = 0) in vec3 WorldPosition;
layout(location = 1) in vec3 WorldNormal;

layout(location = 0) out vec4 FragColor;

vec3 unit(vec3 v) {
    return v * inversesqrt(dot(v, v));
}

void main() {
    vec3 N = unit(WorldNormal);
    vec3 L = unit(LightPosition - WorldPosition);
    vec3 V = unit(EyePosition - WorldPosition);
    float NdotL = dot(N, L);
    vec3 color = AmbientLightColor * AmbientColor;
    if (NdotL > 0.0) {
        color += LightColor * DiffuseColor * NdotL;
        vec3 R = unit(2.0 * NdotL * N - L);
        float RdotV = dot(R, V);
        if (RdotV > 0.0) {
            color += LightColor * SpecularColor * pow(RdotV, Shininess);
        }
    }
    FragColor = vec4(color, 1.0);
}
