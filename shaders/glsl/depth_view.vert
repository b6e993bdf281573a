#version 330 core
// farol's shadow-map viewer, vertex stage (farol_core::program::DEPTH_VIEW):
// a quad through mvp, its texture coordinates passed on.

uniform mat4 mvp;

in vec3 vpos;
in vec2 vtex;

out vec2 ftex;

void main() {
    ftex = vtex;
    gl_Position = mvp * vec4(vpos, 1.0);
}
