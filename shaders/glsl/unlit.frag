#version 330 core
// farol's unlit program, fragment stage: the material's colour times the
// vertex colour, times its texture when it has one (farol_core::program::UNLIT).

uniform vec4 materialColor;
uniform int useTexture;
uniform sampler2D texSampler;

in vec2 ftex;
flat in vec4 fcolor;

out vec4 fragColor;

void main() {
    vec4 base = materialColor * fcolor;
    if (useTexture == 1) {
        base *= texture(texSampler, ftex);
    }
    fragColor = base;
}
