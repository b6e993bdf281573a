#version 330 core
// farol's skybox (farol_core::program::SKYBOX), vertex stage: the cube is
// drawn at the far plane, so it never hides or clips the scene whatever the
// camera's far plane (z = w, less a hair: z/w stays inside the clip volume).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, and the vertex attributes.

out vec3 fobject; // object-space position: the cube map's lookup direction

void main() {
    fobject = vpos;
    vec4 clip = mvp * vec4(vpos, 1.0);
    gl_Position = vec4(clip.xy, clip.w * 0.9999, clip.w); // farol_core::program::SKY_DEPTH
}
