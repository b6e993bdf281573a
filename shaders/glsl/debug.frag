#version 330 core
// farol's debug program, fragment stage (farol_core::program::DEBUG): by
// debugView (farol_core::DebugView), 1 the eye-space normal N·½ + ½, 2 the
// world-space normal (eyeToWorld · N)·½ + ½, 3 the eye-space tangent T·½ + ½
// (grey where a part has none), 4 the texture coordinates (u, v, 0), 5 the
// linear depth (−P.z − near)/(far − near) as grey (debugDepth = near, far),
// 6 one tenth of white (overdraw: drawn added, with no depth test), 7 the
// weight of bone debugDepth.z as grey (0 where a part is not posed), 8 the
// shadow map's texel the pixel reads (shadowMatrix · P; the map debugDepth.w
// texels a side) as a checker, dark red outside the map or without one.
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms.

in vec3 fpos;
in vec3 fnormal;
in vec3 ftangent;
in vec2 ftex;
in float fweight;

out vec4 fragColor;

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
    } else {
        c = vec3(0.1);
    }
    fragColor = vec4(c, 1.0);
}
