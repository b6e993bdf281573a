#version 330 core
// farol's unlit program, vertex stage: the course's material with lighting
// off. Its uniforms are those of farol_core::program::UNLIT; tests check them.
// With FAROL_SKINNING (farol_core::program::UNLIT_SKINNED), a posed model's
// skinned buffer drawn unlit, posed: the position blended from zero by its
// bones' matrices, as the lighting program does.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

uniform mat4 mvp;
#if FAROL_SKINNING
uniform mat4 animMatrices[MAX_BONES];
#endif

in vec3 vpos;
in vec2 vtex;
in vec4 vcolor;   // white where the buffer has no colours
#if FAROL_SKINNING
in ivec4 vboneIndices; // -1: an unused slot
in vec4 vboneWeights;
#endif

out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three

void main() {
    ftex = vtex;
    fcolor = vcolor;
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
