// farol's lighting shader in WGSL: per-fragment Blinn-Phong in eye space,
// exactly farol_core::lighting::shade (crates/core/src/lighting.rs), with
// Practice 7's normal map (lighting::normal_mapped) and reflection and
// refraction (lighting::environment), and Practice 8's shadow map
// (lighting::shadow_visibility, lighting::shade_shadowed).
//
// Declared by farol at load, appended to this module (WGSL declares in any
// order), from the program's interface (farol_gpu::program,
// ProgramInterface::wgsl_declarations): the Light record, the `Uniforms`
// block `u` (group 0) in the interface's order with its names, and each
// sampler and its texture on group 1 (binding 2·unit and 2·unit + 1), with
// MAX_LIGHTS and MAX_BONES. `#if FAROL_SKINNING` blocks hold the skinned
// variants' parts (farol_core::program::SKINNED_LIGHTING): vs_main's inputs
// and the shared skinning (`#include "skinning.wgsl"`); `#if
// FAROL_CLUSTERED` blocks those of the variants that read the light buffer
// (farol_core::clusters; farol_core::Builtin::LightingClustered), whose
// storage buffers farol declares on group 2.

// -1 when drawing into a render target: wgpu's texture rows run top-down,
// GL's bottom-up; flipped, a target is stored as GL stores it, so that
// `v = 0` samples its bottom row on every device. Set by the backend.
override flip_y: f32 = 1.0;
// The variant's parts are `#if NAME` blocks, resolved by farol-wgpu
// (farol_wgpu::preprocess) from the one variant table that both languages
// read (farol_gpu::Builtin::switches; GLSL takes the same names as
// #defines): FAROL_MAPS, Practice 7's normal map and cube maps;
// FAROL_SHADOWS, Practice 8's shadow maps; FAROL_SHAPED, farol's range
// window and spot cone, off (the course's loop) for a frame whose lights
// have neither (farol_core::LightUniform::shaped).

// The clustered variants' light buffers (group 2) and buffered_light(j),
// record j of the pass's lights, are declared by farol with the rest
// (farol_gpu::program::wgsl_light_buffers), from the light record.

// Light i of the frame: the light buffer's in the clustered variants, else
// the lights[] array's.
fn light_at(i: i32) -> Light {
#if FAROL_CLUSTERED
    if (u.clusterLights > 0) {
        return buffered_light(u.clusterLightBase + i);
    }
#endif
    return u.lights[i];
}

// One light's share, lighting::shade_some's loop body: the course's
// formula, then farol's range window and spot cone when the light has them.
fn add_light(light: Light, visibility: f32, P: vec3<f32>, N: vec3<f32>, V: vec3<f32>, diffuse: ptr<function, vec3<f32>>, specular: ptr<function, f32>) {
    var L = light.vector.xyz;
    var att = 1.0;
    if (light.vector.w == 1.0) {
        L = L - P;
        let distance = length(L);
        att = 1.0 / (1.0 + light.linearAtt * distance);
#if FAROL_SHAPED
        if (light.range > 0.0) {
            // lighting::range_window: clamp(1 - (d/r)^4, 0, 1)^2
            let q = distance / light.range;
            let q2 = q * q;
            let w = clamp(1.0 - q2 * q2, 0.0, 1.0);
            att *= w * w;
        }
        if (light.cosOuter > -2.0) {
            // lighting::spot_factor
            let cosTheta = dot(-normalize(L), light.spotDirection);
            let t = clamp((cosTheta - light.cosOuter) / max(light.cosInner - light.cosOuter, 1e-4), 0.0, 1.0);
            att *= t * t * (3.0 - 2.0 * t);
        }
#endif
    }
    att *= visibility; // in shadow: this light's diffuse and specular dropped

    let NdotL = max(dot(N, L), 0.0);
    *diffuse += NdotL * light.color * att;
    if (u.shininess > 0.0 && NdotL > 0.0) {
        let H = normalize(L - V);
        *specular += pow(max(dot(N, H), 0.0), u.shininess) * att;
    }
}

// cluster_of(P), the fragment's cluster (the clustered variants call it).
#include "clusters.wgsl"

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) fpos: vec3<f32>,     // eye-space position P
    @location(1) fnormal: vec3<f32>,  // eye-space normal, normalized here and again per fragment
    @location(2) ftex: vec2<f32>,
    // Flat: one colour a triangle (which vertex is the device's to choose;
    // farol writes the same colour to all three).
    @location(3) @interpolate(flat, either) fcolor: vec4<f32>,
    @location(4) ftangent: vec3<f32>, // eye-space tangent (normal matrix), normalized per fragment
    @location(5) fobject: vec3<f32>,  // object-space position: a cube-map colour texture's lookup
}

#if FAROL_SKINNING
#include "skinning.wgsl"
#endif

@vertex
#if FAROL_SKINNING
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(2) vnormal: vec3<f32>, @location(3) vtangent: vec3<f32>, @location(4) vboneIndices: vec4<i32>, @location(5) vboneWeights: vec4<f32>, @location(6) vcolor: vec4<f32>) -> VertexOut {
    let skin = skin_matrix(vboneIndices, vboneWeights);
    let s3 = mat3x3<f32>(skin[0].xyz, skin[1].xyz, skin[2].xyz);
    let p = (skin * vec4<f32>(vpos, 1.0)).xyz;
    let n = normalize(transpose(inverse3(s3)) * vnormal);
    let t = s3 * vtangent;
#else
fn vs_main(@location(0) vpos: vec3<f32>, @location(1) vtex: vec2<f32>, @location(2) vnormal: vec3<f32>, @location(3) vtangent: vec3<f32>, @location(6) vcolor: vec4<f32>) -> VertexOut {
    let p = vpos;
    let n = vnormal;
    let t = vtangent;
#endif
    var out: VertexOut;
    out.fpos = (u.modelView * vec4<f32>(p, 1.0)).xyz;
    out.fnormal = normalize(u.normalMatrix * n);
    out.ftangent = u.normalMatrix * t;
    out.fobject = p;
    out.ftex = vtex;
    out.fcolor = vcolor;
    let clip = u.mvp * vec4<f32>(p, 1.0);
    // farol's projections use OpenGL's clip depth [-w, w]; wgpu's is [0, w].
    out.clip = vec4<f32>(clip.x, clip.y * flip_y, 0.5 * (clip.z + clip.w), clip.w);
    return out;
}

#include "shadow.wgsl"

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    var base = u.materialColor * in.fcolor;
    // Branches on uniforms are uniform control flow: samples may sit in them.
    if (u.useTexture == 1) {
        base = base * textureSample(texImage, texSampler, in.ftex);
    }
#if FAROL_MAPS
    else if (u.useTexture == 2) {
        base = base * textureSampleLevel(cubeImage, cubeSampler, in.fobject, 0.0);
    }
#endif
    var N = normalize(in.fnormal);
#if FAROL_MAPS
    if (u.useNormalTexture == 1) {
        let T = normalize(in.ftangent);
        let B = cross(N, T);
        let n = (2.0 * textureSample(normalImage, normalSampler, in.ftex).rgb - 1.0) * vec3<f32>(u.normalScale, u.normalScale, 1.0);
        N = normalize(n.x * T + n.y * B + n.z * N);
    }
#endif
    let V = normalize(in.fpos); // from the eye toward the fragment
    // glTF's alpha mask: below the cut-off discarded (at the end, after
    // every sample), the rest opaque.
    let cut = u.alphaCutoff >= 0.0 && base.a < u.alphaCutoff;
    if (u.alphaCutoff >= 0.0) {
        base.a = 1.0;
    }
    var color = base;
    if (u.numLights > 0 || u.clusterLights > 0) {
        var diffuse = u.ambient;
        var specular = 0.0;
        var visibility = 1.0;
        var point_visibility = 1.0;
#if FAROL_SHADOWS
        if (u.shadowLight >= 0) {
            visibility = shadow_visibility(in.fpos, N);
        }
        if (u.pointShadowLight >= 0) {
            point_visibility = point_shadow_visibility(in.fpos);
        }
#endif
#if FAROL_CLUSTERED
        if (u.clusterLights > 0) {
            let cell = u.clusterCellBase + 2 * cluster_of(in.fpos);
            let first = u.clusterCellBase + i32(clusterBuffer[cell]);
            let count = i32(clusterBuffer[cell + 1]);
            for (var k = 0; k < count; k++) {
                let i = i32(clusterBuffer[first + k]);
                // Past its range a light adds exactly 0 (range_window): skip
                // it before the rest of its record is read.
                let j = u.clusterLightBase + i;
                let at = lightBuffer[4 * j]; // (position, range)
                let toLight = at.xyz - in.fpos;
                if (at.w > 0.0 && dot(toLight, toLight) >= at.w * at.w) {
                    continue;
                }
                var v = 1.0;
#if FAROL_SHADOWS
                if (i == u.shadowLight) { v *= visibility; }
                if (i == u.pointShadowLight) { v *= point_visibility; }
#endif
                add_light(buffered_light(j), v, in.fpos, N, V, &diffuse, &specular);
            }
        } else {
#endif
        for (var i = 0; i < u.numLights; i++) {
            var v = 1.0;
#if FAROL_SHADOWS
            if (i == u.shadowLight) { v *= visibility; }
            if (i == u.pointShadowLight) { v *= point_visibility; }
#endif
            add_light(u.lights[i], v, in.fpos, N, V, &diffuse, &specular);
        }
#if FAROL_CLUSTERED
        }
#endif
        color = base * vec4<f32>(diffuse, 1.0) + vec4<f32>(vec3<f32>(specular), 0.0);
    }
#if FAROL_MAPS
    if (u.useReflectTexture == 1) {
        let r = textureSampleLevel(reflectImage, reflectSampler, u.eyeToWorld * reflect(V, N), 0.0);
        color = vec4<f32>(mix(color.rgb, r.rgb, r.a), color.a);
    }
    if (u.useRefractTexture == 1) {
        let d = refract(V, N, u.refractCoef);
        if (any(d != vec3<f32>(0.0))) { // total internal reflection: nothing refracts
            let r = textureSampleLevel(refractImage, refractSampler, u.eyeToWorld * d, 0.0);
            color = vec4<f32>(mix(color.rgb, r.rgb, r.a), color.a);
        }
    }
#endif
    if (cut) {
        discard;
    }
    return color;
}
