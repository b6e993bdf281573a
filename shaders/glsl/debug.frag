#version 330 core
// farol's debug program, fragment stage (farol_core::program::DEBUG): by
// debugView (farol_core::DebugView), 1 the eye-space normal N·½ + ½, 2 the
// world-space normal (eyeToWorld · N)·½ + ½, 3 the eye-space tangent T·½ + ½
// (grey where a part has none), 4 the texture coordinates (u, v, 0), 5 the
// linear depth (−P.z − near)/(far − near) as grey (debugDepth = near, far),
// 6 one tenth of white (overdraw: drawn added, with no depth test), 7 the
// weight of bone debugDepth.z as grey (0 where a part is not posed), 8 the
// shadow map's texel the pixel reads (shadowMatrix · P; the map debugDepth.w
// texels a side) as a checker, dark red outside the map or without one, 9 the
// number of lights the pixel's cluster lists as a heat map (with
// FAROL_CLUSTERED, Builtin::DebugClustered: the cluster grid's buffers; without
// it, the views' grey).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms.

in vec3 fpos;
in vec3 fnormal;
in vec3 ftangent;
in vec2 ftex;
in float fweight;

out vec4 fragColor;

#ifndef FAROL_CLUSTERED
#define FAROL_CLUSTERED 0
#endif
// clusterOf(P), the fragment's cluster (outside the #if: a #line in a block
// the preprocessor skips is skipped too, and errors would name wrong lines).
#include "clusters.glsl"

#if FAROL_CLUSTERED

// farol_gpu::program::light_count_heat: black for none, then from blue
// through green, yellow and red to dark red at 64 (LIGHT_COUNT_RED) lights or
// more, on a log scale.
vec3 heat(int count) {
    if (count == 0) {
        return vec3(0.0);
    }
    float t = clamp(log2(1.0 + float(count)) / log2(1.0 + 64.0), 0.0, 1.0);
    return clamp(vec3(1.5) - abs(vec3(4.0 * t) - vec3(3.0, 2.0, 1.0)), 0.0, 1.0);
}
#endif

// A unit vector's components from [-1, 1] to [0, 1]; a zero one grey.
vec3 shown(vec3 v) {
    float len = length(v);
    return len > 0.0 ? (v / len) * 0.5 + 0.5 : vec3(0.5);
}

void main() {
    vec3 N = normalize(fnormal);
    vec3 c;
    if (debugView == 1) {
        c = shown(N);
    } else if (debugView == 2) {
        c = shown(eyeToWorld * N);
    } else if (debugView == 3) {
        c = shown(ftangent);
    } else if (debugView == 4) {
        c = vec3(ftex, 0.0);
    } else if (debugView == 5) {
        c = vec3(clamp((-fpos.z - debugDepth.x) / (debugDepth.y - debugDepth.x), 0.0, 1.0));
    } else if (debugView == 7) {
        c = vec3(fweight);
    } else if (debugView == 8) {
        vec4 m = shadowMatrix * vec4(fpos, 1.0);
        vec2 st = m.xy / m.w;
        c = vec3(0.4, 0.05, 0.05);
        if (shadowLight >= 0 && all(greaterThanEqual(st, vec2(0.0))) && all(lessThan(st, vec2(1.0)))) {
            ivec2 t = ivec2(floor(st * debugDepth.w));
            c = (t.x + t.y) % 2 == 0 ? vec3(0.85) : vec3(0.35);
        }
#if FAROL_CLUSTERED
    } else if (debugView == 9) {
        int count = 0;
        if (clusterLights > 0) {
            count = int(texelFetch(clusterBuffer, clusterCellBase + 2 * clusterOf(fpos) + 1).r);
        }
        c = heat(count);
#endif
    } else {
        c = vec3(0.1);
    }
    fragColor = vec4(c, 1.0);
}
