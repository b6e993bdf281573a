#version 330 core
// farol's wire program, vertex stage (farol_gpu::program::WIRE): the
// wireframe debug view draws each part's triangles again over the shaded
// frame, from a copy of its buffer with a vertex per corner whose colour is
// the corner's barycentric weights, (1,0,0), (0,1,0) or (0,0,1). With
// FAROL_SKINNING (WIRE_SKINNED), posed as the lighting program poses.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and the vertex attributes.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

// The weights, linear on the screen: their change over a pixel is the same
// all over the triangle.
noperspective out vec3 fbary;

#include "skinning.glsl"

void main() {
    fbary = vcolor.xyz;
#if FAROL_SKINNING
    vec4 clip = mvp * (skinMatrix() * vec4(vpos, 1.0));
#else
    vec4 clip = mvp * vec4(vpos, 1.0);
#endif
    // Toward the eye by WIRE_DEPTH_BIAS · w: the edges pass the depth test
    // over their own triangles, not behind others.
    clip.z -= 2e-5 * clip.w;
    gl_Position = clip;
}
