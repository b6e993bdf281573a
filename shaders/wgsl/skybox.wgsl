// farol's skybox in WGSL (farol_core::program::SKYBOX): the material's colour
// times the sky cube map, looked up by the object-space position, drawn at
// the far plane so it never hides or clips the scene whatever the camera's
// far plane (z = w, less a hair: farol_core::program::SKY_DEPTH).
// Its block `u` and its samplers are declared by farol at load, from its
// interface (farol_gpu::program::SKYBOX, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) fobject: vec3<f32>,
}

@vertex
fn vs_main(@location(0) vpos: vec3<f32>) -> VertexOut {
    var out: VertexOut;
    out.fobject = vpos;
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    // OpenGL's clip depth z = 0.9999 w, in wgpu's [0, w]: 0.5 (z + w).
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.w * 0.9999 + clip.w), clip.w);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return u.materialColor * textureSampleLevel(cubeImage, cubeSampler, in.fobject, 0.0);
}
