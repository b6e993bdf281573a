#version 330 core
// farol's lighting shader, fragment stage: per-fragment Blinn-Phong in eye space,
// exactly farol_core::lighting::shade (crates/core/src/lighting.rs), with
// Practice 7's normal map (lighting::normal_mapped) and reflection and
// refraction (lighting::environment), and Practice 8's shadow map
// (lighting::shadow_visibility, lighting::shade_shadowed).
// MAX_LIGHTS is not written here: the backend defines it from farol-core.
// FAROL_MAPS (1 unless the backend says 0): Practice 7's maps compiled in;
// farol compiles both variants (farol_core::Builtin::{Lighting, LightingMaps}).
// Declared by farol at load, from the program's interface (farol_gpu::program,
// ProgramInterface::glsl_declarations): its uniforms and samplers, the Light record and lights[MAX_LIGHTS].
#ifndef FAROL_MAPS
#define FAROL_MAPS 1
#endif
// FAROL_SHADOWS (1 unless the backend says 0): the shadow map compiled in
// (farol_core::Builtin::{LightingShadows, LightingMapsShadows}).
#ifndef FAROL_SHADOWS
#define FAROL_SHADOWS 1
#endif
// FAROL_SHAPED (1 unless the backend says 0): farol's range window and spot
// cone compiled in; 0, the course's loop, for a frame whose lights have
// neither (farol_core::LightUniform::shaped; Builtin::LightingCourse, …).
#ifndef FAROL_SHAPED
#define FAROL_SHAPED 1
#endif
// FAROL_CLUSTERED (0 unless the backend says 1): the lights come from the
// light buffer, each fragment looping over its cluster's list
// (farol_core::clusters; farol_core::Builtin::LightingClustered).
#ifndef FAROL_CLUSTERED
#define FAROL_CLUSTERED 0
#endif

#if FAROL_CLUSTERED
// The clustered variants read the pass's lights from the light buffer:
// lightBuffer, clusterBuffer and lightAt(i) are declared by farol with the
// rest (ProgramInterface's glsl_light_buffers), from the light record.
#define LIGHT(i) lightAt(i)
#else
#define LIGHT(i) lights[i]
#endif

in vec3 fpos;
in vec3 fnormal;
#if FAROL_MAPS
in vec3 ftangent;
in vec3 fobject;
#endif
in vec2 ftex;
flat in vec4 fcolor;

out vec4 fragColor;

#include "shadow.glsl"

// One light's share, lighting::shade_some's loop body: the course's
// formula, then farol's range window and spot cone when the light has them.
void addLight(Light light, float visibility, vec3 N, vec3 V, inout vec3 diffuse, inout float specular) {
    vec3 L = light.vector.xyz;
    float att = 1.0;
    if (light.vector.w == 1.0) {
        L -= fpos;
        float distance = length(L);
        att = 1.0 / (1.0 + light.linearAtt * distance);
#if FAROL_SHAPED
        if (light.range > 0.0) {
            // lighting::range_window: clamp(1 - (d/r)^4, 0, 1)^2
            float q = distance / light.range;
            float q2 = q * q;
            float w = clamp(1.0 - q2 * q2, 0.0, 1.0);
            att *= w * w;
        }
        if (light.cosOuter > -2.0) {
            // lighting::spot_factor
            float cosTheta = dot(-normalize(L), light.spotDirection);
            float t = clamp((cosTheta - light.cosOuter) / max(light.cosInner - light.cosOuter, 1e-4), 0.0, 1.0);
            att *= t * t * (3.0 - 2.0 * t);
        }
#endif
    }
    att *= visibility; // in shadow: this light's diffuse and specular dropped

    float NdotL = max(dot(N, L), 0.0);
    diffuse += NdotL * light.color * att;
    if (shininess > 0.0 && NdotL > 0.0) {
        vec3 H = normalize(L - V);
        specular += pow(max(dot(N, H), 0.0), shininess) * att;
    }
}

// clusterOf(P), the fragment's cluster (the clustered variants call it).
#include "clusters.glsl"

void main() {
    vec4 base = materialColor * fcolor;
    if (useTexture == 1) {
        base *= texture(texSampler, ftex);
    }
    vec3 N = normalize(fnormal);
#if FAROL_MAPS
    if (useTexture == 2) {
        base *= textureLod(cubeSampler, fobject, 0.0);
    }
    if (useNormalTexture == 1) {
        vec3 T = normalize(ftangent);
        vec3 B = cross(N, T);
        vec3 n = (2.0 * texture(normalSampler, ftex).rgb - 1.0) * vec3(normalScale, normalScale, 1.0);
        N = normalize(n.x * T + n.y * B + n.z * N);
    }
#endif
    vec3 V = normalize(fpos); // from the eye toward the fragment
    // glTF's alpha mask: below the cut-off discarded (at the end, after
    // every sample), the rest opaque.
    bool cut = alphaCutoff >= 0.0 && base.a < alphaCutoff;
    if (alphaCutoff >= 0.0) {
        base.a = 1.0;
    }
    vec4 color = base;
#if FAROL_CLUSTERED
    bool lit = clusterLights > 0 || numLights > 0;
#else
    bool lit = numLights > 0;
#endif
    if (lit) {
        vec3 diffuse = ambient;
        float specular = 0.0;
#if FAROL_SHADOWS
        float visibility = shadowLight >= 0 ? shadowVisibility(N) : 1.0;
        float pointVisibility = pointShadowLight >= 0 ? pointShadowVisibility() : 1.0;
#endif
#if FAROL_CLUSTERED
        if (clusterLights > 0) {
            int cell = clusterCellBase + 2 * clusterOf(fpos);
            int first = clusterCellBase + int(texelFetch(clusterBuffer, cell).r);
            int count = int(texelFetch(clusterBuffer, cell + 1).r);
            for (int k = 0; k < count; ++k) {
                int i = int(texelFetch(clusterBuffer, first + k).r);
                // Past its range a light adds exactly 0 (range_window): skip
                // it before the rest of its record is read.
                vec4 at = texelFetch(lightBuffer, 4 * (clusterLightBase + i)); // (position, range)
                vec3 toLight = at.xyz - fpos;
                if (at.w > 0.0 && dot(toLight, toLight) >= at.w * at.w) {
                    continue;
                }
                float v = 1.0;
#if FAROL_SHADOWS
                if (i == shadowLight) { v *= visibility; }
                if (i == pointShadowLight) { v *= pointVisibility; }
#endif
                addLight(lightAt(i), v, N, V, diffuse, specular);
            }
        } else
#endif
        for (int i = 0; i < numLights; ++i) {
            float v = 1.0;
#if FAROL_SHADOWS
            if (i == shadowLight) { v *= visibility; }
            if (i == pointShadowLight) { v *= pointVisibility; }
#endif
            addLight(lights[i], v, N, V, diffuse, specular);
        }
        color = base * vec4(diffuse, 1.0) + vec4(vec3(specular), 0.0);
    }
#if FAROL_MAPS
    if (useReflectTexture == 1) {
        vec4 r = textureLod(reflectSampler, eyeToWorld * reflect(V, N), 0.0);
        color.rgb = mix(color.rgb, r.rgb, r.a);
    }
    if (useRefractTexture == 1) {
        vec3 d = refract(V, N, refractCoef);
        if (d != vec3(0.0)) { // total internal reflection: nothing refracts
            vec4 r = textureLod(refractSampler, eyeToWorld * d, 0.0);
            color.rgb = mix(color.rgb, r.rgb, r.a);
        }
    }
#endif
    if (cut) {
        discard;
    }
    fragColor = color;
}
