#version 330 core
// farol's lighting shader, vertex stage. The uniform names and types are those
// of farol-core's uniform layout (crates/core/src/uniforms.rs); tests check them.
// Eye space: the camera at the origin looking down -Z.

uniform mat4 mvp;
uniform mat4 modelView;
uniform mat3 normalMatrix;

in vec3 vpos;
in vec2 vtex;
in vec3 vnormal;

out vec3 fpos;    // eye-space position P
out vec3 fnormal; // eye-space normal, normalized here and again per fragment
out vec2 ftex;

void main() {
    fpos = (modelView * vec4(vpos, 1.0)).xyz;
    fnormal = normalize(normalMatrix * vnormal);
    ftex = vtex;
    gl_Position = mvp * vec4(vpos, 1.0);
}
