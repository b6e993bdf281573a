#version 330 core
// farol's lighting shader, fragment stage: per-fragment Blinn-Phong in eye space,
// exactly farol_core::lighting::shade (crates/core/src/lighting.rs).
// MAX_LIGHTS is not written here: the backend defines it from farol-core.

struct Light {
    vec4 vector;     // eye space: (direction toward the light, 0) or (position, 1)
    vec3 color;
    float linearAtt; // attenuation 1 / (1 + linearAtt * distance)
};

uniform vec3 ambient;
uniform int numLights;
uniform vec4 materialColor;
uniform float shininess;
uniform int useTexture;
uniform sampler2D texSampler;
uniform Light lights[MAX_LIGHTS];

in vec3 fpos;
in vec3 fnormal;
in vec2 ftex;

out vec4 fragColor;

void main() {
    vec4 base = materialColor;
    if (useTexture == 1) {
        base *= texture(texSampler, ftex);
    }
    if (numLights <= 0) {
        fragColor = base;
        return;
    }
    vec3 N = normalize(fnormal);
    vec3 V = normalize(fpos); // from the eye toward the fragment
    vec3 diffuse = ambient;
    float specular = 0.0;
    for (int i = 0; i < numLights; ++i) {
        vec3 L = lights[i].vector.xyz;
        float att = 1.0;
        if (lights[i].vector.w == 1.0) {
            L -= fpos;
            att = 1.0 / (1.0 + lights[i].linearAtt * length(L));
        }
        L = normalize(L);
        float NdotL = max(dot(N, L), 0.0);
        diffuse += NdotL * lights[i].color * att;
        if (shininess > 0.0 && NdotL > 0.0) {
            vec3 H = normalize(L - V);
            specular += pow(max(dot(N, H), 0.0), shininess) * att;
        }
    }
    fragColor = base * vec4(diffuse, 1.0) + vec4(vec3(specular), 0.0);
}
