// farol's cluster lookup (`#include "clusters.wgsl"`, resolved by farol-wgpu),
// the one copy the programs that read the cluster grid share (the lighting
// program's clustered variants, the debug program's light-count view): the
// cluster a fragment at eye-space P reads, clusters::LightGrid::cluster_of
// (farol_gpu::cluster_at), from u.clusterProjection, u.clusterGrid and
// u.clusterDepth.

// The fragment's tile and depth slice, as one index into the cluster buffer.
fn cluster_of(P: vec3<f32>) -> i32 {
    let c = u.clusterProjection * vec4<f32>(P, 1.0);
    let ndc = c.xy / c.w;
    let n = vec2<i32>(u.clusterGrid.xy);
    let t = clamp(vec2<i32>(floor((ndc * 0.5 + 0.5) * u.clusterGrid.xy)), vec2<i32>(0), n - 1);
    var s = 0;
    if (-P.z > 0.0) {
        s = clamp(i32(floor((log(-P.z) - u.clusterDepth.x) * u.clusterDepth.y)), 0, i32(u.clusterGrid.z) - 1);
    }
    return (s * n.y + t.y) * n.x + t.x;
}
