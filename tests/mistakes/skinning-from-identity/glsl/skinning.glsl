// farol's skinning, the one copy the skinned programs share (`#include
// "skinning.glsl"`, resolved by farol-gl at load): linear blend skinning
// from zero, each vertex by up to four bones' matrices
// (farol_core::animation::skin). The course's students start from the
// identity, which with weights summing to 1 shows the midpoint of the bind
// pose and the animated one. A vertex naming no bone keeps the identity.
// Only the skinned variants (FAROL_SKINNING 1) declare the bones.
#if FAROL_SKINNING
mat4 skinMatrix() {
    mat4 skin = mat4(1.0);
    bool bound = false;
    for (int k = 0; k < 4; ++k) {
        if (vboneIndices[k] >= 0) {
            skin += vboneWeights[k] * animMatrices[vboneIndices[k]];
            bound = true;
        }
    }
    if (!bound) {
        skin = mat4(1.0);
    }
    return skin;
}
#endif
