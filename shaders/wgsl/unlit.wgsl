// farol's unlit program in WGSL: the course's material with lighting off,
// the material's colour times the vertex colour, times its texture (farol_core::program::UNLIT; the
// backend checks this file against it). `#if FAROL_SKINNING` (resolved by
// farol-wgpu): the skinned variant (farol_core::program::UNLIT_SKINNED), a
// posed model drawn unlit, posed.
// Its block `u` and its samplers are declared by farol at load, from its
// interface (farol_gpu::program::UNLIT, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ftex: vec2<f32>,
    // Flat: one colour a triangle (farol writes the same to all three).
    @location(1) @interpolate(flat, either) fcolor: vec4<f32>,
}

#if FAROL_SKINNING
#include "skinning.wgsl"
#endif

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

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var base = u.materialColor * in.fcolor;
    // Sampled unconditionally (uniform control flow); used only with a texture.
    let texel = textureSample(texImage, texSampler, in.ftex);
    if (u.useTexture == 1) {
        base = base * texel;
    }
    // glTF's alpha mask: below the cut-off discarded, the rest opaque.
    if (u.alphaCutoff >= 0.0) {
        if (base.a < u.alphaCutoff) {
            discard;
        }
        base.a = 1.0;
    }
    return base;
}
