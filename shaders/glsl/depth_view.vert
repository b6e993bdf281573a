#version 330 core
// farol's shadow-map viewer, vertex stage (farol_core::program::DEPTH_VIEW):
// a quad through mvp, its texture coordinates passed on.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, and the vertex attributes.

out vec2 ftex;

void main() {
    ftex = vtex;
    gl_Position = mvp * vec4(vpos, 1.0);
}
