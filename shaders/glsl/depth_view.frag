#version 330 core
// farol's shadow-map viewer, fragment stage: the depth on unit 0 (nearest)
// as grey (farol_core::program::DEPTH_VIEW).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers.

in vec2 ftex;

out vec4 fragColor;

void main() {
    float d = texture(depthSampler, ftex).r;
    fragColor = vec4(d, d, d, 1.0);
}
