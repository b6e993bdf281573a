#version 330 core
// farol's debug program, vertex stage (farol_core::program::DEBUG): what the
// lighting program's vertex stage computes, for the debug views to show. With
// FAROL_SKINNING (DEBUG_SKINNED), posed as the lighting program poses.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and the vertex attributes.
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

out vec3 fpos;     // eye-space position P
out vec3 fnormal;  // eye-space normal, normalized here and again per fragment
out vec3 ftangent; // eye-space tangent (normal matrix)
out vec2 ftex;
out float fweight; // the weight of bone debugDepth.z (0 unposed)

#include "skinning.glsl"

void main() {
#if FAROL_SKINNING
    mat4 skin = skinMatrix();
    vec3 p = (skin * vec4(vpos, 1.0)).xyz;
    vec3 n = normalize(transpose(inverse(mat3(skin))) * vnormal);
    vec3 t = mat3(skin) * vtangent;
#else
    vec3 p = vpos;
    vec3 n = vnormal;
    vec3 t = vtangent;
#endif
    fpos = (modelView * vec4(p, 1.0)).xyz;
    fnormal = normalize(normalMatrix * n);
    ftangent = normalMatrix * t;
    ftex = vtex;
#if FAROL_SKINNING
    fweight = 0.0;
    for (int k = 0; k < 4; k++) {
        if (vboneIndices[k] == int(debugDepth.z)) {
            fweight += vboneWeights[k];
        }
    }
#else
    fweight = 0.0;
#endif
    gl_Position = mvp * vec4(p, 1.0);
}
