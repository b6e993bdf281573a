#version 330 core
// farol's unlit program, vertex stage: the course's material with lighting
// off. Its uniforms are those of farol_core::program::UNLIT; tests check them.

uniform mat4 mvp;

in vec3 vpos;
in vec2 vtex;

out vec2 ftex;

void main() {
    ftex = vtex;
    gl_Position = mvp * vec4(vpos, 1.0);
}
