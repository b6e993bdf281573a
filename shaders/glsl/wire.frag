#version 330 core
// farol's wire program, fragment stage (farol_gpu::program::WIRE): each
// weight over its change across a pixel (fwidth: |d/dx| + |d/dy|) is how
// many pixels the fragment is from the edge opposite that corner; within one
// pixel of an edge, the material's colour, elsewhere nothing.
// Declared by farol at load, from the program's interface: its uniforms.

noperspective in vec3 fbary;

out vec4 fragColor;

void main() {
    vec3 d = fbary / fwidth(fbary);
    if (min(d.x, min(d.y, d.z)) >= 1.0) {
        discard;
    }
    fragColor = materialColor;
}
