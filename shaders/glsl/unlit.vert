#version 330 core
// farol's unlit program, vertex stage: the course's material with lighting
// off. Its uniforms are those of farol_core::program::UNLIT; tests check them.
// With FAROL_SKINNING (farol_core::program::UNLIT_SKINNED), a posed model's
// skinned buffer drawn unlit, posed: the position blended from zero by its
// bones' matrices, as the lighting program does.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, and the vertex attributes.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three

#include "skinning.glsl"

void main() {
    ftex = vtex;
    fcolor = vcolor;
#if FAROL_SKINNING
    mat4 skin = skinMatrix();
    gl_Position = mvp * (skin * vec4(vpos, 1.0));
#else
    gl_Position = mvp * vec4(vpos, 1.0);
#endif
}
