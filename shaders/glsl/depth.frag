#version 330 core
// farol's depth-only program, fragment stage: no colour output; the depth
// test and depth writes do the work (farol_core::program::DEPTH_ONLY).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers.

void main() {
}
