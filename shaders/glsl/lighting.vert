#version 330 core
// farol's lighting shader, vertex stage. The uniform names and types are those
// of farol-core's uniform layout (crates/core/src/uniforms.rs); tests check them.
// Eye space: the camera at the origin looking down -Z.
// FAROL_MAPS (1 unless the backend says 0): Practice 7's normal map and cube
// maps compiled in; farol compiles both variants (farol_core::Builtin).
#ifndef FAROL_MAPS
#define FAROL_MAPS 1
#endif

uniform mat4 mvp;
uniform mat4 modelView;
uniform mat3 normalMatrix;

in vec3 vpos;
in vec2 vtex;
in vec3 vnormal;
in vec3 vtangent; // zero where the buffer has no tangents (then unused)
in vec4 vcolor;   // white where the buffer has no colours

out vec3 fpos;     // eye-space position P
out vec3 fnormal;  // eye-space normal, normalized here and again per fragment
#if FAROL_MAPS
out vec3 ftangent; // eye-space tangent (normal matrix), normalized per fragment
out vec3 fobject;  // object-space position: a cube-map colour texture's lookup
#endif
out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three

void main() {
    fpos = (modelView * vec4(vpos, 1.0)).xyz;
    fnormal = normalize(normalMatrix * vnormal);
#if FAROL_MAPS
    ftangent = normalMatrix * vtangent;
    fobject = vpos;
#endif
    ftex = vtex;
    fcolor = vcolor;
    gl_Position = mvp * vec4(vpos, 1.0);
}
