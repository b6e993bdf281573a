// farol's shadow-map viewer in WGSL: the depth on unit 0 (nearest) as grey
// over a quad (farol_core::program::DEPTH_VIEW; the backend checks this file
// against it). A depth texture is read as texture_2d<f32> (`.r`): wgpu's GL
// backend cannot sample a texture_depth_2d without a comparison.
// Its block `u` and its samplers are declared by farol at load, from its
// interface (farol_gpu::program::DEPTH_VIEW, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ftex: vec2<f32>,
}

@vertex
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>) -> VertexOut {
    var out: VertexOut;
    out.ftex = vtex;
    let clip = u.mvp * vec4<f32>(vpos, 1.0);
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let d = textureSample(depthImage, depthSampler, in.ftex).r;
    return vec4<f32>(d, d, d, 1.0);
}
