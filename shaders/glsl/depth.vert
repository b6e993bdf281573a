#version 330 core
// farol's depth-only program, vertex stage: positions through mvp and nothing
// else (farol_core::program::DEPTH_ONLY): a shadow map's pass, an invisible
// occluder.

uniform mat4 mvp;

in vec3 vpos;

void main() {
    gl_Position = mvp * vec4(vpos, 1.0);
}
