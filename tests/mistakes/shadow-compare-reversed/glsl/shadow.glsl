// farol's shadow lookups (`#include "shadow.glsl"`, resolved by farol-gl at
// load), in the lighting program's fragment stage where FAROL_SHADOWS is 1:
// the directional light's map with the course's bias, a slope bias and PCF,
// and the point light's six faces. They read what the including stage has
// declared: fpos, LIGHT(i) and the shadow uniforms and samplers.
#if FAROL_SHADOWS
// lighting::shadow_visibility: the share of the map's taps that see the light.
float shadowVisibility(vec3 N) {
    vec4 m = shadowMatrix * vec4(fpos, 1.0);
    vec3 c = m.xyz / m.w;
    if (!(c.x >= 0.0 && c.x <= 1.0 && c.y >= 0.0 && c.y <= 1.0 && c.z <= 1.0)) {
        return 1.0; // outside the map: lit
    }
    float NdotL = max(dot(N, normalize(LIGHT(shadowLight).vector.xyz)), 0.0);
    float b = shadowBias + shadowSlopeBias * (sqrt(max(1.0 - NdotL * NdotL, 0.0)) / max(NdotL, 0.1));
    ivec2 size = textureSize(shadowSampler, 0);
    ivec2 t = ivec2(floor(c.xy * vec2(size)));
    int r = max(shadowPcf, 0);
    float lit = 0.0;
    for (int j = -r; j <= r; ++j) {
        for (int i = -r; i <= r; ++i) {
            ivec2 tap = clamp(t + ivec2(i, j), ivec2(0), size - 1);
            if (texelFetch(shadowSampler, tap, 0).r < c.z - b) {
                lit += 1.0;
            }
        }
    }
    float n = float(2 * r + 1);
    return lit / (n * n);
}

// lighting::point_shadow_visibility: the cube face of the direction from the
// light (lighting::cube_face, OpenGL's table), its depth back to a distance.
float pointShadowVisibility() {
    vec3 d = eyeToWorld * (fpos - LIGHT(pointShadowLight).vector.xyz);
    vec3 a = abs(d);
    int face;
    float sc;
    float tc;
    float ma;
    if (a.x >= a.y && a.x >= a.z) {
        if (d.x >= 0.0) { face = 0; sc = -d.z; tc = -d.y; } else { face = 1; sc = d.z; tc = -d.y; }
        ma = a.x;
    } else if (a.y >= a.z) {
        if (d.y >= 0.0) { face = 2; sc = d.x; tc = d.z; } else { face = 3; sc = d.x; tc = -d.z; }
        ma = a.y;
    } else {
        if (d.z >= 0.0) { face = 4; sc = d.x; tc = -d.y; } else { face = 5; sc = -d.x; tc = -d.y; }
        ma = a.z;
    }
    if (!(ma > pointShadowNear && ma < pointShadowFar)) {
        return 1.0; // outside the cube's range: lit
    }
    float near = pointShadowNear;
    float far = pointShadowFar;
    int n = textureSize(pointShadowSampler, 0).y;
    int x = int(floor(((sc / ma + 1.0) * 0.5) * float(n)));
    int y = int(floor(((tc / ma + 1.0) * 0.5) * float(n)));
    int r = max(shadowPcf, 0);
    float lit = 0.0;
    for (int j = -r; j <= r; ++j) {
        for (int i = -r; i <= r; ++i) {
            ivec2 tap = ivec2(clamp(x + i, 0, n - 1) + face * n, clamp(y + j, 0, n - 1));
            float z = 2.0 * texelFetch(pointShadowSampler, tap, 0).r - 1.0;
            float stored = 2.0 * far * near / (far + near - z * (far - near));
            if (stored >= ma - pointShadowBias) {
                lit += 1.0;
            }
        }
    }
    float k = float(2 * r + 1);
    return lit / (k * k);
}
#endif
