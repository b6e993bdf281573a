// farol's cluster lookup (`#include "clusters.glsl"`), the one copy the
// programs that read the cluster grid share (the lighting program's clustered
// variants, the debug program's light-count view): the cluster a fragment at
// eye-space P reads, clusters::LightGrid::cluster_of (farol_gpu::cluster_at),
// from the uniforms clusterProjection, clusterGrid and clusterDepth.

// The fragment's tile and depth slice, as one index into the cluster buffer.
int clusterOf(vec3 P) {
    vec4 c = clusterProjection * vec4(P, 1.0);
    vec2 ndc = c.xy / c.w;
    ivec2 n = ivec2(clusterGrid.xy);
    ivec2 t = clamp(ivec2(floor((ndc * 0.5 + 0.5) * clusterGrid.xy)), ivec2(0), n - 1);
    int s = 0;
    if (-P.z > 0.0) {
        s = clamp(int(floor((log(-P.z) - clusterDepth.x) * clusterDepth.y)), 0, int(clusterGrid.z) - 1);
    }
    return (s * n.y + t.y) * n.x + t.x;
}
