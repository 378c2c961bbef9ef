// phong.frag — the course program's fragment shader, in Vulkan GLSL.
//
// The equation itself is in lighting.glsl, shared with the vertex shader (Gouraud shading
// evaluates it per vertex). Here: which normal it gets, or, for Gouraud, the colour the vertex
// shader computed, interpolated.
#version 450
#extension GL_GOOGLE_include_directive : require

#include "lighting.glsl"

layout(location = 0) in vec3 WorldPosition;
layout(location = 1) in vec3 WorldNormal;
layout(location = 2) in vec3 GouraudColor;

layout(location = 0) out vec4 FragColor;

// Flat shading: the plane of the triangle contains every WorldPosition, so the screen-space
// derivatives of WorldPosition (differences across a 2x2 block of fragments) are two vectors
// in that plane, and their cross product is the face normal. Framebuffer y points down, so
// cross(dFdy, dFdx) faces the viewer; flipping it on back faces gives the normal of the
// counter-clockwise side, whichever side is seen.
vec3 face_normal() {
    vec3 towards_viewer = unit(cross(dFdy(WorldPosition), dFdx(WorldPosition)));
    return gl_FrontFacing ? towards_viewer : -towards_viewer;
}

void main() {
    vec3 color;
    if (DEBUG_VIEW == VIEW_DEPTH) {
        // gl_FragCoord.w is 1/w, and w = -z in eye space: the distance along the view axis.
        float w = 1.0 / gl_FragCoord.w;
        color = vec3((w - NearPlane) / (FarPlane - NearPlane));
    } else if (SHADING_MODEL == GOURAUD) {
        color = GouraudColor;
    } else if (SHADING_MODEL == FLAT) {
        color = lighting(face_normal(), WorldPosition);
    } else {
        // Interpolation shortens normals; renormalise per fragment (that is Phong shading).
        color = lighting(unit(WorldNormal), WorldPosition);
    }
    FragColor = vec4(color, 1.0);
}
