#version 330 core
// farol's depth-only program, fragment stage: no colour output; the depth
// test and depth writes do the work (farol_core::program::DEPTH_ONLY). With
// FAROL_MASK (DEPTH_ONLY_MASKED): the base colour's alpha below the
// material's cut-off is discarded, as the lighting and unlit programs
// discard it, so a masked part casts a masked shadow.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers.
#ifndef FAROL_MASK
#define FAROL_MASK 0
#endif

#if FAROL_MASK
in vec2 ftex;
flat in vec4 fcolor;
#endif

void main() {
#if FAROL_MASK
    float alpha = materialColor.a * fcolor.a;
    if (useTexture == 1) {
        alpha *= texture(texSampler, ftex).a;
    }
    if (alpha < alphaCutoff) {
        discard;
    }
#endif
}
