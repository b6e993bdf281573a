// farol's debug program in WGSL (farol_core::program::DEBUG): what the
// lighting program's vertex stage computes, shown by debugView
// (farol_core::DebugView): 1 the eye-space normal N·½ + ½, 2 the world-space
// normal (eyeToWorld · N)·½ + ½, 3 the eye-space tangent T·½ + ½ (grey where
// a part has none), 4 the texture coordinates (u, v, 0), 5 the linear depth
// (−P.z − near)/(far − near) as grey (debugDepth = near, far), 6 one tenth of
// white (overdraw: drawn added, with no depth test), 7 the weight of bone
// debugDepth.z as grey (0 where a part is not posed), 8 the shadow map's
// texel the pixel reads (shadowMatrix · P; the map debugDepth.w texels a side)
// as a checker, dark red outside the map or without one, 9 the number of
// lights the pixel's cluster lists as a heat map (`#if FAROL_CLUSTERED`,
// Builtin::DebugClustered: the cluster grid's buffers, which farol declares on
// group 2; without it, the views' grey). `#if FAROL_SKINNING`:
// the skinned variant (DEBUG_SKINNED), posed as the lighting program poses.
// Its block `u` is declared by farol at load, from its interface
// (farol_gpu::program::DEBUG, ProgramInterface::wgsl_declarations).

// -1 when drawing into a render target (see lighting.wgsl).
override flip_y: f32 = 1.0;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) fpos: vec3<f32>,
    @location(1) fnormal: vec3<f32>,
    @location(2) ftex: vec2<f32>,
    @location(3) ftangent: vec3<f32>,
    // The weight of bone debugDepth.z (0 unposed).
    @location(4) fweight: f32,
}

#if FAROL_SKINNING
#include "skinning.wgsl"
#endif

@vertex
#if FAROL_SKINNING
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(2) vnormal: vec3<f32>, @location(3) vtangent: vec3<f32>, @location(4) vboneIndices: vec4<i32>, @location(5) vboneWeights: vec4<f32>) -> VertexOut {
    let skin = skin_matrix(vboneIndices, vboneWeights);
    let s3 = mat3x3<f32>(skin[0].xyz, skin[1].xyz, skin[2].xyz);
    let p = (skin * vec4<f32>(vpos, 1.0)).xyz;
    let n = normalize(transpose(inverse3(s3)) * vnormal);
    let t = s3 * vtangent;
#else
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(2) vnormal: vec3<f32>, @location(3) vtangent: vec3<f32>) -> VertexOut {
    let p = vpos;
    let n = vnormal;
    let t = vtangent;
#endif
    var out: VertexOut;
    out.fpos = (u.modelView * vec4<f32>(p, 1.0)).xyz;
    out.fnormal = normalize(u.normalMatrix * n);
    out.ftangent = u.normalMatrix * t;
    out.ftex = vtex;
    out.fweight = 0.0;
#if FAROL_SKINNING
    for (var k = 0; k < 4; k++) {
        if (vboneIndices[k] == i32(u.debugDepth.z)) {
            out.fweight += vboneWeights[k];
        }
    }
#endif
    let clip = u.mvp * vec4<f32>(p, 1.0);
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

// A unit vector's components from [-1, 1] to [0, 1]; a zero one grey.
fn shown(v: vec3<f32>) -> vec3<f32> {
    let len = length(v);
    if (len > 0.0) {
        return (v / len) * 0.5 + 0.5;
    }
    return vec3<f32>(0.5);
}

// cluster_of(P), the fragment's cluster.
#include "clusters.wgsl"

#if FAROL_CLUSTERED

// farol_gpu::program::light_count_heat: black for none, then from blue
// through green, yellow and red to dark red at 64 (LIGHT_COUNT_RED) lights or
// more, on a log scale.
fn heat(count: i32) -> vec3<f32> {
    if (count == 0) {
        return vec3<f32>(0.0);
    }
    let t = clamp(log2(1.0 + f32(count)) / log2(1.0 + 64.0), 0.0, 1.0);
    return clamp(vec3<f32>(1.5) - abs(vec3<f32>(4.0 * t) - vec3<f32>(3.0, 2.0, 1.0)), vec3<f32>(0.0), vec3<f32>(1.0));
}
#endif

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let N = normalize(in.fnormal);
    var c = vec3<f32>(0.1);
    if (u.debugView == 1) {
        c = shown(N);
    } else if (u.debugView == 2) {
        c = shown(u.eyeToWorld * N);
    } else if (u.debugView == 3) {
        c = shown(in.ftangent);
    } else if (u.debugView == 4) {
        c = vec3<f32>(in.ftex, 0.0);
    } else if (u.debugView == 7) {
        c = vec3<f32>(in.fweight);
    } else if (u.debugView == 8) {
        let m = u.shadowMatrix * vec4<f32>(in.fpos, 1.0);
        let st = m.xy / m.w;
        c = vec3<f32>(0.4, 0.05, 0.05);
        if (u.shadowLight >= 0 && all(st >= vec2<f32>(0.0)) && all(st < vec2<f32>(1.0))) {
            let t = vec2<i32>(floor(st * u.debugDepth.w));
            if ((t.x + t.y) % 2 == 0) {
                c = vec3<f32>(0.85);
            } else {
                c = vec3<f32>(0.35);
            }
        }
#if FAROL_CLUSTERED
    } else if (u.debugView == 9) {
        var count = 0;
        if (u.clusterLights > 0) {
            count = i32(clusterBuffer[u.clusterCellBase + 2 * cluster_of(in.fpos) + 1]);
        }
        c = heat(count);
#endif
    } else if (u.debugView == 5) {
        c = vec3<f32>(clamp((-in.fpos.z - u.debugDepth.x) / (u.debugDepth.y - u.debugDepth.x), 0.0, 1.0));
    }
    return vec4<f32>(c, 1.0);
}
