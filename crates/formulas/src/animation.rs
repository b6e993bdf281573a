//! The animation maths of Practice 9: a track's keys sampled at a frame
//! (lerp, the short-arc slerp), the frame advanced with wrap-around, and
//! linear blend skinning from zero (the course's students start from the
//! identity, which shows the midpoint of the bind and the animated pose;
//! `farol_core::animation` keeps that formula in its tests to show it).

use farol_gpu::VertexSkin;
use glam::{Mat4, Quat, Vec3};

/// One keyframe of a bone track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Keyframe<T> {
    /// Frame number (the course's files write whole frames; glTF's keys,
    /// in milliseconds, need not be).
    pub frame: f32,
    /// The value at that frame.
    pub value: T,
}

/// A bone's value at `frame` on one track, by the course's rule (see the
/// module's docs); `mix` interpolates from the key before to the key after.
pub fn sample<T: Copy>(
    keys: &[Keyframe<T>],
    frame: f32,
    none: T,
    mix: impl Fn(T, T, f32) -> T,
) -> T {
    // The first key at or past `frame` (keys are in order of frame).
    let at = keys.partition_point(|k| k.frame < frame);
    let Some(b) = keys.get(at) else {
        // Past the last key, the last (no keys: the default).
        return keys.last().map_or(none, |k| k.value);
    };
    if b.frame == frame || at == 0 {
        return b.value;
    }
    let a = &keys[at - 1];
    let t = (frame - a.frame) / (b.frame - a.frame);
    mix(a.value, b.value, t)
}

/// The short-arc spherical interpolation from `a` to `b` (glam's `slerp`
/// takes the short arc: it flips `b` when `a · b < 0`).
pub fn slerp(a: Quat, b: Quat, t: f32) -> Quat {
    a.slerp(b, t)
}

/// Where the frame goes after `dt` seconds at `fps`: `frame + fps·dt`,
/// wrapped past `last_frame` by subtracting it (the motion stays
/// continuous; resetting to 0, as some students do, jumps). A `last_frame`
/// of 0 holds frame 0.
pub fn advance(frame: f32, fps: f32, dt: f32, last_frame: u32) -> f32 {
    let last = last_frame as f32;
    if last <= 0.0 {
        return 0.0;
    }
    let f = frame + fps * dt;
    if f.is_finite() {
        f.rem_euclid(last)
    } else {
        0.0
    }
}

/// The skinning matrix of one vertex, linear blend skinning as farol's
/// shaders do it: `Σ wᵢ · matrices[idxᵢ]` over the slots whose index is not
/// −1, **from zero** (the course's students start from the identity: see
/// the module's docs). A vertex naming no bone keeps the identity.
pub fn skin_matrix(skin: &VertexSkin, matrices: &[Mat4]) -> Mat4 {
    skin_matrix_by(skin, |i| matrices.get(i).copied())
}

/// [`skin_matrix`] with each bone's matrix from `bone` (`None`: no such
/// bone), for a caller that reads only the four a vertex names (the
/// reference, from a uniform block).
pub fn skin_matrix_by(skin: &VertexSkin, bone: impl Fn(usize) -> Option<Mat4>) -> Mat4 {
    let mut m = Mat4::ZERO;
    let mut any = false;
    for k in 0..4 {
        if let Some(matrix) = usize::try_from(skin.indices[k]).ok().and_then(&bone) {
            m += matrix * skin.weights[k];
            any = true;
        }
    }
    if any { m } else { Mat4::IDENTITY }
}

/// A vertex's object-space position and normal after skinning: the
/// position through [`skin_matrix`], the normal through its inverse
/// transpose, normalized (the course leaves normals unskinned).
pub fn skin(skin: &VertexSkin, matrices: &[Mat4], position: Vec3, normal: Vec3) -> (Vec3, Vec3) {
    skin_by(&skin_matrix(skin, matrices), position, normal)
}

/// [`skin`] by a vertex's skinning matrix `m`, already blended.
pub fn skin_by(m: &Mat4, position: Vec3, normal: Vec3) -> (Vec3, Vec3) {
    let p = *m * position.extend(1.0);
    let n = glam::Mat3::from_mat4(*m).inverse().transpose() * normal;
    (p.truncate(), n.normalize_or_zero())
}
