#version 330 core
// farol's depth-only program, vertex stage: positions through mvp and nothing
// else (farol_core::program::DEPTH_ONLY): a shadow map's pass, an invisible
// occluder. With FAROL_SKINNING (farol_core::program::DEPTH_ONLY_SKINNED), a
// posed model's skinned buffer casts its shadow posed: the position blended
// from zero by its bones' matrices, as the lighting program does.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

uniform mat4 mvp;
#if FAROL_SKINNING
uniform mat4 animMatrices[MAX_BONES];
#endif

in vec3 vpos;
#if FAROL_SKINNING
in ivec4 vboneIndices; // -1: an unused slot
in vec4 vboneWeights;
#endif

void main() {
#if FAROL_SKINNING
    mat4 skin = mat4(0.0);
    bool bound = false;
    for (int k = 0; k < 4; ++k) {
        if (vboneIndices[k] >= 0) {
            skin += vboneWeights[k] * animMatrices[vboneIndices[k]];
            bound = true;
        }
    }
    if (!bound) {
        skin = mat4(1.0);
    }
    gl_Position = mvp * (skin * vec4(vpos, 1.0));
#else
    gl_Position = mvp * vec4(vpos, 1.0);
#endif
}
