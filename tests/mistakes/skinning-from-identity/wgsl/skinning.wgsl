// farol's skinning, the one copy the skinned programs share (`#include
// "skinning.wgsl"`, resolved by farol-wgpu at load: appended to the module,
// which declares in any order): linear blend skinning from zero, each
// vertex by up to four bones' matrices (farol_core::animation::skin). The
// course's students start from the identity, which with weights summing
// to 1 shows the midpoint of the bind pose and the animated one. A vertex
// naming no bone keeps the identity.
fn skin_matrix(indices: vec4<i32>, weights: vec4<f32>) -> mat4x4<f32> {
    var skin = mat4x4<f32>(vec4<f32>(1.0, 0.0, 0.0, 0.0), vec4<f32>(0.0, 1.0, 0.0, 0.0), vec4<f32>(0.0, 0.0, 1.0, 0.0), vec4<f32>(0.0, 0.0, 0.0, 1.0));
    var bound = false;
    for (var k = 0; k < 4; k++) {
        if (indices[k] >= 0) {
            skin += u.animMatrices[indices[k]] * weights[k];
            bound = true;
        }
    }
    if (!bound) {
        skin = mat4x4<f32>(vec4<f32>(1.0, 0.0, 0.0, 0.0), vec4<f32>(0.0, 1.0, 0.0, 0.0), vec4<f32>(0.0, 0.0, 1.0, 0.0), vec4<f32>(0.0, 0.0, 0.0, 1.0));
    }
    return skin;
}
