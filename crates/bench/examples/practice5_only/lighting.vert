#version 330 core
// (A probe's copy: the lighting shader as it was before Practice 7, kept
// to measure what Practice 7's branches cost a Practice-5 frame.)
// farol's lighting shader, vertex stage. The uniform names and types are those
// of farol-core's uniform layout (crates/core/src/uniforms.rs); tests check them.
// Eye space: the camera at the origin looking down -Z.

uniform mat4 mvp;
uniform mat4 modelView;
uniform mat3 normalMatrix;

in vec3 vpos;
in vec2 vtex;
in vec3 vnormal;
in vec4 vcolor;   // white where the buffer has no colours

out vec3 fpos;    // eye-space position P
out vec3 fnormal; // eye-space normal, normalized here and again per fragment
out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three

void main() {
    fpos = (modelView * vec4(vpos, 1.0)).xyz;
    fnormal = normalize(normalMatrix * vnormal);
    ftex = vtex;
    fcolor = vcolor;
    gl_Position = mvp * vec4(vpos, 1.0);
}
