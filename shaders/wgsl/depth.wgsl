// farol's depth-only program in WGSL: positions through mvp, no colour
// (farol_core::program::DEPTH_ONLY; the backend checks this file against it).
// Its pipelines mask colour writes; the depth test and writes do the work.
// `#if FAROL_SKINNING` (resolved by farol-wgpu): the skinned variant
// (farol_core::program::DEPTH_ONLY_SKINNED), a posed model's shadow posed.
// Its block `u` and its samplers are declared by farol at load, from its
// interface (farol_gpu::program::DEPTH_ONLY, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

#if FAROL_SKINNING
#include "skinning.wgsl"
#endif

@vertex
#if FAROL_SKINNING
fn vs_main(@location(0) vpos: vec3<f32>, @location(4) vboneIndices: vec4<i32>, @location(5) vboneWeights: vec4<f32>) -> @builtin(position) vec4<f32> {
    let skin = skin_matrix(vboneIndices, vboneWeights);
    let clip = u.mvp * (skin * vec4<f32>(vpos, 1.0));
#else
fn vs_main(@location(0) vpos: vec3<f32>) -> @builtin(position) vec4<f32> {
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
#endif
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    return vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
}

@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
