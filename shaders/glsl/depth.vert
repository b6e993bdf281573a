#version 330 core
// farol's depth-only program, vertex stage: positions through mvp and nothing
// else (farol_core::program::DEPTH_ONLY): a shadow map's pass, an invisible
// occluder. With FAROL_SKINNING (farol_core::program::DEPTH_ONLY_SKINNED), a
// posed model's skinned buffer casts its shadow posed: the position blended
// from zero by its bones' matrices, as the lighting program does. With
// FAROL_MASK (farol_core::program::DEPTH_ONLY_MASKED), a part with glTF's
// alpha mask: its texture coordinates and colour go on to the fragment stage,
// which cuts as the lighting program does.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, and the vertex attributes.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif
#ifndef FAROL_MASK
#define FAROL_MASK 0
#endif

#if FAROL_MASK
out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three
#endif

#include "skinning.glsl"

void main() {
#if FAROL_MASK
    ftex = vtex;
    fcolor = vcolor;
#endif
#if FAROL_SKINNING
    mat4 skin = skinMatrix();
    gl_Position = mvp * (skin * vec4(vpos, 1.0));
#else
    gl_Position = mvp * vec4(vpos, 1.0);
#endif
}
