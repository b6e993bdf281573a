#version 330 core
// farol's unlit program, fragment stage: the material's colour times the
// vertex colour, times its texture when it has one (farol_core::program::UNLIT).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers.

in vec2 ftex;
flat in vec4 fcolor;

out vec4 fragColor;

void main() {
    vec4 base = materialColor * fcolor;
    if (useTexture == 1) {
        base *= texture(texSampler, ftex);
    }
    // glTF's alpha mask: below the cut-off discarded, the rest opaque.
    if (alphaCutoff >= 0.0) {
        if (base.a < alphaCutoff) {
            discard;
        }
        base.a = 1.0;
    }
    fragColor = base;
}
