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

// The inverse of a 3 × 3 matrix (WGSL has none): the adjugate over the
// determinant, as glam's Mat3::inverse; a skinned normal's matrix is
// transpose(inverse3(mat3(skin))).
fn inverse3(m: mat3x3<f32>) -> mat3x3<f32> {
    let a = m[0];
    let b = m[1];
    let c = m[2];
    let r0 = cross(b, c);
    let r1 = cross(c, a);
    let r2 = cross(a, b);
    let inv_det = 1.0 / dot(r2, c);
    return transpose(mat3x3<f32>(r0 * inv_det, r1 * inv_det, r2 * inv_det));
}
