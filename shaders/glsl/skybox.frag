#version 330 core
// farol's skybox, fragment stage: the material's colour times the sky cube
// map, looked up by the object-space position.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers.

in vec3 fobject;

out vec4 fragColor;

void main() {
    fragColor = materialColor * textureLod(cubeSampler, fobject, 0.0);
}
