// farol's depth-only program in WGSL: positions through mvp, no colour
// (farol_core::program::DEPTH_ONLY; the backend checks this file against it).
// Its pipelines mask colour writes; the depth test and writes do the work.
// `#if FAROL_SKINNING` (resolved by farol-wgpu): the skinned variant
// (farol_core::program::DEPTH_ONLY_SKINNED), a posed model's shadow posed;
// `#if FAROL_MASK`: the masked variant (DEPTH_ONLY_MASKED), below.
// Its block `u` and its samplers are declared by farol at load, from its
// interface (farol_gpu::program::DEPTH_ONLY, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

#if FAROL_SKINNING
#include "skinning.wgsl"
#endif

#if FAROL_MASK
// `#if FAROL_MASK` (farol_core::program::DEPTH_ONLY_MASKED): a part with
// glTF's alpha mask, cut as the lighting program cuts it.
struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ftex: vec2<f32>,
    // Flat: one colour a triangle (farol writes the same to all three).
    @location(1) @interpolate(flat, either) fcolor: vec4<f32>,
}

@vertex
#if FAROL_SKINNING
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(4) vboneIndices: vec4<i32>, @location(5) vboneWeights: vec4<f32>, @location(6) vcolor: vec4<f32>) -> VertexOut {
    let skin = skin_matrix(vboneIndices, vboneWeights);
    let clip = u.mvp * (skin * vec4<f32>(vpos, 1.0));
#else
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(6) vcolor: vec4<f32>) -> VertexOut {
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
#endif
    var out: VertexOut;
    out.ftex = vtex;
    out.fcolor = vcolor;
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

// No colour output: its pipelines have none, or mask it.
@fragment
fn fs_main(in: VertexOut) {
    // Sampled unconditionally (uniform control flow); used only with a texture.
    let texel = textureSample(texImage, texSampler, in.ftex);
    var alpha = u.materialColor.a * in.fcolor.a;
    if (u.useTexture == 1) {
        alpha = alpha * texel.a;
    }
    if (alpha < u.alphaCutoff) {
        discard;
    }
}
#else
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
#endif
