#version 330 core
// farol's lighting shader, vertex stage. The uniform names and types are those
// of farol-core's uniform layout (crates/core/src/uniforms.rs); tests check them.
// Eye space: the camera at the origin looking down -Z.
// FAROL_MAPS (1 unless the backend says 0): Practice 7's normal map and cube
// maps compiled in; farol compiles both variants (farol_core::Builtin).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, the Light record and lights[MAX_LIGHTS], and the vertex attributes.
#ifndef FAROL_MAPS
#define FAROL_MAPS 1
#endif
// FAROL_SKINNING (0 unless the backend says 1): Practice 9's skinning, the
// position and normal blended from zero by the bones' matrices
// (farol_core::animation::skin; the course starts from the identity).
#ifndef FAROL_SKINNING
#define FAROL_SKINNING 0
#endif

out vec3 fpos;     // eye-space position P
out vec3 fnormal;  // eye-space normal, normalized here and again per fragment
#if FAROL_MAPS
out vec3 ftangent; // eye-space tangent (normal matrix), normalized per fragment
out vec3 fobject;  // object-space position: a cube-map colour texture's lookup
#endif
out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three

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
    fnormal = normalize(mat3(modelView) * n);
#if FAROL_MAPS
    ftangent = normalMatrix * t;
    fobject = p;
#endif
    ftex = vtex;
    fcolor = vcolor;
    gl_Position = mvp * vec4(p, 1.0);
}
