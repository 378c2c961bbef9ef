// Exercise 2: add the specular term.
//
// The highlight is missing: build R and R.V, and add Ip*ks*(R.V)^n where the TODO is.
//
// Check it with `vkphong exercise check 2`; `vkphong exercise hint 2` shows a hint.

// Light, eye and material: one uniform buffer in the std140 layout. The renderer fills it
// from `PhongUniforms` in src/uniforms.rs.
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
};

const uint AMBIENT = 1u;
const uint DIFFUSE = 2u;
const uint SPECULAR = 4u;

// 1.0 when TermMask switches the term on (the window's term switches), else 0.0.
float term(uint bit) {
    return (TermMask & bit) != 0u ? 1.0 : 0.0;
}

// Specialization constants, fixed when the pipeline is created: the shading model and the
// debug view (`ShadingModel` and `DebugView` in src/scene/modes.rs).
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

// v scaled to length 1, as GLSL's normalize(v).
vec3 unit(vec3 v) {
    return v * inversesqrt(dot(v, v));
}

// The colour at surface point P with unit normal N.
vec3 lighting(vec3 N, vec3 P) {
    vec3 L = unit(LightPosition - P);
    vec3 V = unit(EyePosition - P);
    float NdotL = dot(N, L);
    if (DEBUG_VIEW == VIEW_NORMAL) {
        return 0.5 * N + 0.5;
    }

    vec3 color = term(AMBIENT) * AmbientLightColor * AmbientColor;
    color += term(DIFFUSE) * LightColor * DiffuseColor * max(NdotL, 0.0);
    // TODO (exercise 2): the specular term Ip·ks·(R·V)^n.
    return color;
}
