// lighting.glsl — the Phong equation and its variants, shared by vertextransform.vert (which
// evaluates it per vertex for Gouraud shading) and phong.frag (per fragment for the others).
// Included with `#include "lighting.glsl"` (GL_GOOGLE_include_directive); never compiled alone.
//
//   I = Ia*ka + Ip*kd*(N.L) + Ip*ks*(R.V)^n,   R = 2N(N.L) - L
//
// A light behind the surface (N.L <= 0) adds neither diffuse nor specular, even where R.V > 0:
// only the ambient term remains. A negative R.V adds no specular. All vectors are in world
// space; docs/phong-vectors.svg draws them.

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
    float NearPlane;        // offset 116  the depth view's range
    float FarPlane;         // offset 120
    // The shader exercises' light models (src/scene/lights.rs); the course program ignores
    // them. In an array every element's stride is rounded up to 16 bytes, so each vec3
    // element takes a vec4's room.
    vec3 Attenuation;       // offset 128  (a, b, c) of Ip / (a + b*d + c*d^2)
    vec3 LightDirection;    // offset 144  the way a directional light travels
    vec3 LightPositions[2]; // offset 160, stride 16
    vec3 LightColors[2];    // offset 192, stride 16
};

const uint AMBIENT = 1u;
const uint DIFFUSE = 2u;
const uint SPECULAR = 4u;

// 1.0 when TermMask switches the term on, else 0.0. Each term is multiplied by it instead of
// being skipped with an `if` on TermMask; multiplying by 1.0 is exact, so the colour is the
// same. An `if` on a uniform is ordinary GLSL: the weights are a speed choice for lavapipe,
// not a Vulkan rule (docs/performance.md, "The course shader on lavapipe").
float term(uint bit) {
    return (TermMask & bit) != 0u ? 1.0 : 0.0;
}

// Specialization constants: fixed when the pipeline is created (VkSpecializationInfo), so the
// driver compiles one shader per combination and folds every `if` on them away. The values
// are `ShadingModel` and `DebugView` in src/scene/modes.rs.
layout(constant_id = 0) const uint SHADING_MODEL = 0u;
const uint PHONG = 0u;
const uint GOURAUD = 1u;
const uint BLINN_PHONG = 2u;
const uint FLAT = 3u;

layout(constant_id = 1) const uint DEBUG_VIEW = 0u;
const uint VIEW_SHADED = 0u;
const uint VIEW_NORMAL = 1u;
const uint VIEW_N_DOT_L = 2u;
const uint VIEW_R_DOT_V = 3u;
const uint VIEW_DEPTH = 4u;

// v scaled to length 1: what GLSL's `normalize(v)` means, written out as one reciprocal
// square root and three multiplies. `normalize` is just as right; this form is a speed choice
// for lavapipe, not a Vulkan rule (docs/performance.md, "The course shader on lavapipe").
vec3 unit(vec3 v) {
    return v * inversesqrt(dot(v, v));
}

// The colour at surface point P with unit normal N, or the quantity DEBUG_VIEW asks for.

vec3 lighting(vec3 N, vec3 P) {
    vec3 L = unit(LightPosition - P);
    vec3 V = unit(EyePosition - P);
    float NdotL = dot(N, L);

    // The cosine the specular term raises to the power n.
    float specular_cosine;
    if (SHADING_MODEL == BLINN_PHONG) {
        vec3 H = unit(L + V);
        specular_cosine = dot(N, H);
    } else {
        // R is unit length already when N and L are: |R|^2 = 4(N.L)^2 - 4(N.L)^2 + |L|^2 = 1.
        // unit() only evens out rounding, as the oracle's normalisation of R does.
        vec3 R = unit(2.0 * NdotL * N - L);
        specular_cosine = dot(R, V);
    }

    if (DEBUG_VIEW == VIEW_NORMAL) {
        return 0.5 * N + 0.5;
    }
    if (DEBUG_VIEW == VIEW_N_DOT_L) {
        return vec3(max(NdotL, 0.0));
    }
    if (DEBUG_VIEW == VIEW_R_DOT_V) {
        return vec3(NdotL > 0.0 ? max(specular_cosine, 0.0) : 0.0);
    }

    vec3 color = term(AMBIENT) * AmbientLightColor * AmbientColor;
    if (NdotL > 0.0) {
        color += term(DIFFUSE) * LightColor * DiffuseColor * NdotL;
        if (specular_cosine > 0.0) {
            color += term(SPECULAR) * LightColor * SpecularColor * pow(specular_cosine, Shininess);
        }
    }
    return color;
}
