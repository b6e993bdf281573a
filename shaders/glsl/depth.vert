#version 330 core
// farol's depth-only program, vertex stage: positions through mvp and nothing
// else (farol_core::program::DEPTH_ONLY): a shadow map's pass, an invisible
// occluder. With FAROL_SKINNING (farol_core::program::DEPTH_ONLY_SKINNED), a
// posed model's skinned buffer casts its shadow posed: the position blended
// from zero by its bones' matrices, as the lighting program does.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, and the vertex attributes.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

#include "skinning.glsl"

void main() {
#if FAROL_SKINNING
    mat4 skin = skinMatrix();
    gl_Position = mvp * (skin * vec4(vpos, 1.0));
#else
    gl_Position = mvp * vec4(vpos, 1.0);
#endif
}
