// farol's shadow lookups (`#include "shadow.wgsl"`, resolved by farol-wgpu
// at load: appended to the module), for the lighting program: the
// directional light's map with the course's bias, a slope bias and PCF,
// and the point light's six faces. They read the module's block `u`,
// light_at and the shadow textures.
// lighting::shadow_visibility: the share of the map's taps that see the light.
fn shadow_visibility(P: vec3<f32>, N: vec3<f32>) -> f32 {
    let m = u.shadowMatrix * vec4<f32>(P, 1.0);
    let c = m.xyz / m.w;
    if (!(c.x >= 0.0 && c.x <= 1.0 && c.y >= 0.0 && c.y <= 1.0 && c.z <= 1.0)) {
        return 1.0; // outside the map: lit
    }
    let NdotL = max(dot(N, normalize(light_at(u.shadowLight).vector.xyz)), 0.0);
    let b = u.shadowBias + u.shadowSlopeBias * (sqrt(max(1.0 - NdotL * NdotL, 0.0)) / max(NdotL, 0.1));
    let size = vec2<i32>(textureDimensions(shadowImage, 0));
    let t = vec2<i32>(floor(c.xy * vec2<f32>(size)));
    let r = max(u.shadowPcf, 0);
    var lit = 0.0;
    for (var j = -r; j <= r; j++) {
        for (var i = -r; i <= r; i++) {
            let tap = clamp(t + vec2<i32>(i, j), vec2<i32>(0), size - 1);
            if (textureLoad(shadowImage, tap, 0).r < c.z - b) {
                lit += 1.0;
            }
        }
    }
    let n = f32(2 * r + 1);
    return lit / (n * n);
}

// lighting::point_shadow_visibility: the cube face of the direction from the
// light (lighting::cube_face, OpenGL's table), its depth back to a distance.
fn point_shadow_visibility(P: vec3<f32>) -> f32 {
    let d = u.eyeToWorld * (P - light_at(u.pointShadowLight).vector.xyz);
    let a = abs(d);
    var face: i32;
    var sc: f32;
    var tc: f32;
    var ma: f32;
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
    if (!(ma > u.pointShadowNear && ma < u.pointShadowFar)) {
        return 1.0; // outside the cube's range: lit
    }
    let near = u.pointShadowNear;
    let far = u.pointShadowFar;
    let n = i32(textureDimensions(pointShadowImage, 0).y);
    let x = i32(floor(((sc / ma + 1.0) * 0.5) * f32(n)));
    let y = i32(floor(((tc / ma + 1.0) * 0.5) * f32(n)));
    let r = max(u.shadowPcf, 0);
    var lit = 0.0;
    for (var j = -r; j <= r; j++) {
        for (var i = -r; i <= r; i++) {
            let tap = vec2<i32>(clamp(x + i, 0, n - 1) + face * n, clamp(y + j, 0, n - 1));
            let z = 2.0 * textureLoad(pointShadowImage, tap, 0).r - 1.0;
            let stored = 2.0 * far * near / (far + near - z * (far - near));
            if (stored >= ma - u.pointShadowBias) {
                lit += 1.0;
            }
        }
    }
    let k = f32(2 * r + 1);
    return lit / (k * k);
}
