#version 330 core
// farol's unlit program, fragment stage: the material's colour, times its
// texture when it has one (farol_core::program::UNLIT).

uniform vec4 materialColor;
uniform int useTexture;
uniform sampler2D texSampler;

in vec2 ftex;

out vec4 fragColor;

void main() {
    vec4 base = materialColor;
    if (useTexture == 1) {
        base *= texture(texSampler, ftex);
    }
    fragColor = base;
}
