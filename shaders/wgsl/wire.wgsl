// farol's wire program in WGSL (farol_gpu::program::WIRE): the wireframe
// debug view draws each part's triangles again over the shaded frame, from a
// copy of its buffer with a vertex per corner whose colour is the corner's
// barycentric weights, (1,0,0), (0,1,0) or (0,0,1). Each weight over its
// change across a pixel (fwidth) is how many pixels the fragment is from the
// edge opposite that corner; within one pixel of an edge, the material's
// colour, elsewhere nothing. `#if FAROL_SKINNING`: the skinned variant
// (WIRE_SKINNED), posed as the lighting program poses.
// Its block `u` is declared by farol at load, from its interface
// (farol_gpu::program::WIRE, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // The weights, linear on the screen: their change over a pixel is the
    // same all over the triangle.
    @location(0) @interpolate(linear) fbary: vec3<f32>,
}

#if FAROL_SKINNING
#include "skinning.wgsl"
#endif

@vertex
#if FAROL_SKINNING
fn vs_main(@location(0) vpos: vec3<f32>, @location(4) vboneIndices: vec4<i32>, @location(5) vboneWeights: vec4<f32>, @location(6) vcolor: vec4<f32>) -> VertexOut {
    var clip = u.mvp * (skin_matrix(vboneIndices, vboneWeights) * vec4<f32>(vpos, 1.0));
#else
fn vs_main(@location(0) vpos: vec3<f32>, @location(6) vcolor: vec4<f32>) -> VertexOut {
    var clip = u.mvp * vec4<f32>(vpos, 1.0);
#endif
    // Toward the eye by WIRE_DEPTH_BIAS · w: the edges pass the depth test
    // over their own triangles, not behind others.
    clip.z -= 2e-5 * clip.w;
    var out: VertexOut;
    out.fbary = vcolor.xyz;
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = in.fbary / fwidth(in.fbary);
    if (min(d.x, min(d.y, d.z)) >= 1.0) {
        discard;
    }
    return u.materialColor;
}
