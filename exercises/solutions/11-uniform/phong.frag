// phong.frag — exercise 11's fragment shader: Phong shading, its inputs in one uniform block.
#version 450

// std140: a vec3 starts at a multiple of 16 bytes and takes 12; a float may take the 4
// bytes after a vec3. The Rust mirror (`Lighting` in main.rs) must put each member at the
// same offset.
layout(set = 0, binding = 0, std140) uniform Lighting {
    vec3 LightPosition;     // offset  0
    vec3 LightColor;        // offset 16  Ip
    vec3 AmbientLightColor; // offset 32  Ia
    vec3 EyePosition;       // offset 48
    vec3 AmbientColor;      // offset 64  ka
    vec3 DiffuseColor;      // offset 80  kd
    vec3 SpecularColor;     // offset 96  ks
    float Shininess;        // offset 108 n, in SpecularColor's last 4 bytes
};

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
