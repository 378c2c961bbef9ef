// phong.frag — the course program's fragment shader, in Vulkan GLSL.
//
//   I = Ia*ka + Ip*kd*(N.L) + Ip*ks*(R.V)^n,   R = 2N(N.L) - L
//
// A negative dot product contributes nothing. All vectors are in world space and normalised.
#version 450

// Light, eye and material: one uniform buffer, std140 layout. Every vec3 starts on a 16-byte
// boundary, so each is followed by 4 bytes of padding, except SpecularColor, whose padding
// slot holds Shininess. The Rust mirror is `PhongUniforms` in src/uniforms.rs, with const
// asserts on every offset below.
layout(set = 0, binding = 0, std140) uniform PhongUniforms {
    vec3 AmbientLightColor; // offset   0  Ia
    vec3 LightPosition;     // offset  16
    vec3 LightColor;        // offset  32  Ip
    vec3 EyePosition;       // offset  48
    vec3 AmbientColor;      // offset  64  ka
    vec3 DiffuseColor;      // offset  80  kd
    vec3 SpecularColor;     // offset  96  ks
    float Shininess;        // offset 108  n
    uint TermMask;          // offset 112  1 = ambient, 2 = diffuse, 4 = specular
};

layout(location = 0) in vec3 WorldPosition;
layout(location = 1) in vec3 WorldNormal;

layout(location = 0) out vec4 FragColor;

const uint AMBIENT = 1u;
const uint DIFFUSE = 2u;
const uint SPECULAR = 4u;

void main() {
    // Interpolation shortens normals; renormalise per fragment (that is Phong shading).
    vec3 N = normalize(WorldNormal);
    vec3 L = normalize(LightPosition - WorldPosition);
    vec3 V = normalize(EyePosition - WorldPosition);
    float NdotL = dot(N, L);
    vec3 R = normalize(2.0 * NdotL * N - L);

    vec3 color = vec3(0.0);
    if ((TermMask & AMBIENT) != 0u) {
        color += AmbientLightColor * AmbientColor;
    }
    if (NdotL > 0.0) {
        if ((TermMask & DIFFUSE) != 0u) {
            color += LightColor * DiffuseColor * NdotL;
        }
        float RdotV = dot(R, V);
        if ((TermMask & SPECULAR) != 0u && RdotV > 0.0) {
            color += LightColor * SpecularColor * pow(RdotV, Shininess);
        }
    }
    FragColor = vec4(color, 1.0);
}
