// farol's depth-only program in WGSL: positions through mvp, no colour
// (farol_core::program::DEPTH_ONLY; the backend checks this file against it).
// Its pipelines mask colour writes; the depth test and writes do the work.

struct Uniforms {
    mvp: mat4x4<f32>,
}

@group(0) @binding(0) var<uniform> u: Uniforms;
// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

@vertex
fn vs_main(@location(0) vpos: vec3<f32>) -> @builtin(position) vec4<f32> {
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    return vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
