#version 330 core
// farol's unlit program, vertex stage: the course's material with lighting
// off. Its uniforms are those of farol_core::program::UNLIT; tests check them.

uniform mat4 mvp;

in vec3 vpos;
in vec2 vtex;
in vec4 vcolor;   // white where the buffer has no colours

out vec2 ftex;
flat out vec4 fcolor; // one colour a triangle: farol writes the same to all three

void main() {
    ftex = vtex;
    fcolor = vcolor;
    gl_Position = mvp * vec4(vpos, 1.0);
}
