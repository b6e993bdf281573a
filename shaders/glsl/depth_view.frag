#version 330 core
// farol's shadow-map viewer, fragment stage: the depth on unit 0 (nearest)
// as grey (farol_core::program::DEPTH_VIEW).

uniform sampler2D depthSampler;

in vec2 ftex;

out vec4 fragColor;

void main() {
    float d = texture(depthSampler, ftex).r;
    fragColor = vec4(d, d, d, 1.0);
}
