//! Practice 9's skeletal animation on the CPU: a [`Skeleton`]'s keys
//! evaluated at a frame, its bones' matrices, the checks a skeleton and its
//! skinned buffers must pass, and linear blend skinning — the contract a
//! skinning shader follows, and its oracle.
//!
//! The course's semantics:
//!
//! ```text
//! keys at frame f:   the first key with frame ≥ f; at f exactly, that key;
//!                    else interpolate from the key before, t = (f − f_a)/(f_b − f_a):
//!                    lerp for positions and scales, slerp (the short arc) for rotations;
//!                    before the first key, the first; past the last, the last;
//!                    no keys: translation 0, scale 1, the identity rotation
//! local_i  = T(position) · R(rotation) · S(scale)
//! global_i = global_parent · local_i          (parents are listed first)
//! final_i  = global_i · inv_pose_i
//! ```
//!
//! Skinning, corrected: the course's students start the blend from the
//! identity, `mat4(1) + Σ wᵢ·final[idxᵢ]`, which with weights summing to 1
//! gives `w = 2` and shows the midpoint of the bind pose and the animated
//! pose. farol starts from zero (`Σ wᵢ·final[idxᵢ]`, linear blend skinning,
//! [`skin`]) and skins normals too, which the course does not; the course's
//! formula is kept in this module's tests to show the midpoint.

use glam::{Mat4, Quat, Vec3};

pub use farol_formulas::animation::{
    Keyframe, advance, sample, skin, skin_by, skin_matrix, skin_matrix_by, slerp,
};

use crate::mesh::{Bone, Skeleton, VertexSkin};
use crate::uniforms::MAX_BONES;

/// What a skeleton or a skinned buffer can get wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonError {
    /// A bone names a parent no bone has.
    #[error("bone {bone:?}: parent {parent:?} names no bone")]
    UnknownParent {
        /// The bone.
        bone: String,
        /// The parent it names.
        parent: String,
    },
    /// A bone's parent is listed after it (parents come first).
    #[error("bone {bone:?}: parent {parent:?} is listed after it; parents come first")]
    ParentAfterChild {
        /// The bone.
        bone: String,
        /// Its parent.
        parent: String,
    },
    /// Following parents from a bone comes back to it.
    #[error("bone {bone:?}: its parents form a cycle ({path})")]
    Cycle {
        /// The bone.
        bone: String,
        /// The cycle, `a → b → a`.
        path: String,
    },
    /// Two bones share a name.
    #[error("bone {0:?} is named twice")]
    DuplicateName(String),
    /// A track's frames do not increase.
    #[error(
        "bone {bone:?}: <{track}>: frame {frame} follows frame {previous}; frames must increase"
    )]
    FramesOutOfOrder {
        /// The bone.
        bone: String,
        /// `positions`, `rotations` or `scales`.
        track: &'static str,
        /// The earlier key's frame.
        previous: f32,
        /// The key that does not follow it.
        frame: f32,
    },
    /// More bones than the shader's `animMatrices` holds.
    #[error("the skeleton has {count} bones, but the skinning shader takes at most {MAX_BONES}")]
    TooManyBones {
        /// Bones in the skeleton.
        count: usize,
    },
    /// A vertex names a bone past the last.
    #[error(
        "buffer {buffer}: vertex {vertex}: bone index {index}, but the skeleton has {bones} bones"
    )]
    BoneIndex {
        /// The buffer, from 0.
        buffer: usize,
        /// The vertex.
        vertex: usize,
        /// The index.
        index: i32,
        /// Bones in the skeleton.
        bones: usize,
    },
    /// A negative weight, or weights that sum to zero with a bone named.
    #[error("buffer {buffer}: vertex {vertex}: bone weights {weights:?} {problem}")]
    BadWeights {
        /// The buffer, from 0.
        buffer: usize,
        /// The vertex.
        vertex: usize,
        /// Its weights.
        weights: [f32; 4],
        /// What is wrong.
        problem: &'static str,
    },
}

/// A bone's local matrix at `frame`: `T(position) · R(rotation) · S(scale)`.
pub fn local_matrix(bone: &Bone, frame: f32) -> Mat4 {
    let p = sample(&bone.positions, frame, Vec3::ZERO, Vec3::lerp);
    let r = sample(&bone.rotations, frame, Quat::IDENTITY, slerp);
    let s = sample(&bone.scales, frame, Vec3::ONE, Vec3::lerp);
    Mat4::from_translation(p) * Mat4::from_quat(r.normalize()) * Mat4::from_scale(s)
}

impl Skeleton {
    /// Checks what the loader cannot see bone by bone: unique names,
    /// parents that exist and come first (no cycle), frames that increase
    /// on every track, and at most [`MAX_BONES`] bones.
    pub fn check(&self) -> Result<(), SkeletonError> {
        if self.bones.len() > MAX_BONES {
            return Err(SkeletonError::TooManyBones {
                count: self.bones.len(),
            });
        }
        let index_of = |name: &str| self.bones.iter().position(|b| b.name == name);
        for (i, bone) in self.bones.iter().enumerate() {
            if index_of(&bone.name) != Some(i) {
                return Err(SkeletonError::DuplicateName(bone.name.clone()));
            }
        }
        for (i, bone) in self.bones.iter().enumerate() {
            let Some(parent) = &bone.parent else { continue };
            let Some(p) = index_of(parent) else {
                return Err(SkeletonError::UnknownParent {
                    bone: bone.name.clone(),
                    parent: parent.clone(),
                });
            };
            if p >= i {
                // A cycle, or only the order wrong?
                let mut path = vec![bone.name.clone()];
                let mut at = Some(p);
                while let Some(j) = at {
                    path.push(self.bones[j].name.clone());
                    if j == i {
                        return Err(SkeletonError::Cycle {
                            bone: bone.name.clone(),
                            path: path.join(" → "),
                        });
                    }
                    if path.len() > self.bones.len() + 1 {
                        break;
                    }
                    at = self.bones[j].parent.as_deref().and_then(index_of);
                }
                return Err(SkeletonError::ParentAfterChild {
                    bone: bone.name.clone(),
                    parent: parent.clone(),
                });
            }
        }
        for bone in &self.bones {
            let frames: [(&'static str, Vec<f32>); 3] = [
                (
                    "positions",
                    bone.positions.iter().map(|k| k.frame).collect(),
                ),
                (
                    "rotations",
                    bone.rotations.iter().map(|k| k.frame).collect(),
                ),
                ("scales", bone.scales.iter().map(|k| k.frame).collect()),
            ];
            for (track, frames) in frames {
                if let Some(w) = frames.windows(2).find(|w| w[1] <= w[0]) {
                    return Err(SkeletonError::FramesOutOfOrder {
                        bone: bone.name.clone(),
                        track,
                        previous: w[0],
                        frame: w[1],
                    });
                }
            }
        }
        Ok(())
    }

    /// Each bone's parent index (`None` for a root), for a checked skeleton.
    pub fn parent_indices(&self) -> Vec<Option<usize>> {
        self.bones
            .iter()
            .map(|b| {
                b.parent
                    .as_deref()
                    .and_then(|p| self.bones.iter().position(|o| o.name == p))
            })
            .collect()
    }

    /// Every bone's final matrix at `frame` into `out` (cleared first; no
    /// allocation once it has room): `global_i · inv_pose_i`, with `global_i =
    /// global_parent · local_i`. `parents` is [`Skeleton::parent_indices`].
    /// A parent listed after its child (refused by [`Skeleton::check`]) is
    /// taken as the identity.
    pub fn pose_into(&self, frame: f32, parents: &[Option<usize>], out: &mut Vec<Mat4>) {
        self.globals_into(frame, parents, out);
        for (m, bone) in out.iter_mut().zip(&self.bones) {
            *m *= bone.inverse_pose;
        }
    }

    /// Every bone's global matrix at `frame` into `out` (cleared first):
    /// `global_i = global_parent · local_i`, the bone's frame in the model's
    /// space (its origin is the joint). See [`Skeleton::pose_into`].
    pub fn globals_into(&self, frame: f32, parents: &[Option<usize>], out: &mut Vec<Mat4>) {
        out.clear();
        for (i, bone) in self.bones.iter().enumerate() {
            let local = local_matrix(bone, frame);
            let global = match parents.get(i).copied().flatten() {
                Some(p) if p < i => out[p] * local,
                _ => local,
            };
            out.push(global);
        }
    }

    /// [`Skeleton::pose_into`] into a new vector.
    pub fn pose(&self, frame: f32) -> Vec<Mat4> {
        let mut out = Vec::with_capacity(self.bones.len());
        self.pose_into(frame, &self.parent_indices(), &mut out);
        out
    }
}

/// Checks a skinned buffer's influences against a skeleton of `bones`:
/// every index −1 or below `bones`, every weight ≥ 0, and the weights of a
/// vertex that names a bone summing to more than 0. `buffer` names it in
/// errors.
pub fn check_skin(skin: &[VertexSkin], bones: usize, buffer: usize) -> Result<(), SkeletonError> {
    for (vertex, s) in skin.iter().enumerate() {
        if let Some(&index) = s.indices.iter().find(|&&i| i < -1 || i >= bones as i32) {
            return Err(SkeletonError::BoneIndex {
                buffer,
                vertex,
                index,
                bones,
            });
        }
        let bad = |problem| SkeletonError::BadWeights {
            buffer,
            vertex,
            weights: s.weights,
            problem,
        };
        if s.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(bad("must each be finite and ≥ 0"));
        }
        let named: f32 = (0..4)
            .filter(|&k| s.indices[k] >= 0)
            .map(|k| s.weights[k])
            .sum();
        if s.indices.iter().any(|&i| i >= 0) && named <= 0.0 {
            return Err(bad("sum to 0 over the bones the vertex names"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use glam::Vec4;

    use super::*;

    /// The course's skinning as its students write it, kept to show what farol
    /// corrects: `mat4(1) + Σ wᵢ·matrices[idxᵢ]`, applied to `position` (the
    /// homogeneous result, not divided: the shader writes it to `gl_Position`
    /// through `mvp`, so the division comes later, by `w = 2` for weights that
    /// sum to 1).
    fn course_skinned_position(skin: &VertexSkin, matrices: &[Mat4], position: Vec3) -> Vec4 {
        let mut m = Mat4::IDENTITY;
        for k in 0..4 {
            if let Some(bone) = usize::try_from(skin.indices[k])
                .ok()
                .and_then(|i| matrices.get(i))
            {
                m += *bone * skin.weights[k];
            }
        }
        m * position.extend(1.0)
    }

    fn keys3(k: &[(u32, Vec3)]) -> Vec<Keyframe<Vec3>> {
        k.iter()
            .map(|&(frame, value)| Keyframe {
                frame: frame as f32,
                value,
            })
            .collect()
    }

    fn bone(name: &str, parent: Option<&str>) -> Bone {
        Bone {
            name: name.into(),
            parent: parent.map(Into::into),
            inverse_pose: Mat4::IDENTITY,
            positions: Vec::new(),
            rotations: Vec::new(),
            scales: Vec::new(),
        }
    }

    #[test]
    fn keys_at_between_before_and_after() {
        let k = keys3(&[(2, Vec3::X), (6, Vec3::Y * 4.0)]);
        let at = |f| sample(&k, f, Vec3::ZERO, Vec3::lerp);
        assert_eq!(at(2.0), Vec3::X, "at a key");
        assert_eq!(at(6.0), Vec3::Y * 4.0, "at the last key");
        assert_eq!(at(0.0), Vec3::X, "before the first key: the first");
        assert_eq!(at(9.5), Vec3::Y * 4.0, "past the last key: the last");
        let mid = at(3.0); // a quarter of the way
        assert!((mid - Vec3::new(0.75, 1.0, 0.0)).length() < 1e-6, "{mid}");
        assert_eq!(
            sample(&[], 3.0, Vec3::ONE, Vec3::lerp),
            Vec3::ONE,
            "no keys"
        );
        let b = bone("b", None);
        assert_eq!(
            local_matrix(&b, 5.0),
            Mat4::IDENTITY,
            "no keys at all: identity"
        );
    }

    #[test]
    fn rotations_slerp_along_the_short_arc() {
        let a = Quat::from_rotation_y(0.2);
        // The same rotation as 0.8 rad, written with the opposite sign: the
        // long way round would pass through 3.5 rad.
        let b = -Quat::from_rotation_y(0.8);
        let k = vec![
            Keyframe {
                frame: 0.0,
                value: a,
            },
            Keyframe {
                frame: 10.0,
                value: b,
            },
        ];
        let half = sample(&k, 5.0, Quat::IDENTITY, slerp);
        let (axis, angle) = half.to_axis_angle();
        let angle = if axis.y < 0.0 { -angle } else { angle };
        let angle = angle.rem_euclid(std::f32::consts::TAU);
        assert!((angle - 0.5).abs() < 1e-5, "{angle}");
    }

    #[test]
    fn frames_wrap_continuously_past_the_last() {
        assert_eq!(advance(50.0, 16.0, 0.5, 55), 3.0, "58 wraps to 3, not 0");
        assert_eq!(advance(0.0, 16.0, 1.0, 55), 16.0);
        assert_eq!(advance(54.0, 16.0, 7.0, 55), (54.0 + 112.0) % 55.0);
        assert_eq!(advance(3.0, 16.0, 1.0, 0), 0.0, "no animation");
        assert_eq!(advance(3.0, 16.0, f32::INFINITY, 55), 0.0);
    }

    #[test]
    fn globals_compose_parents_first_and_inverse_poses_undo_the_bind_pose() {
        // A chain: root at (0, 1, 0), child one more unit up, each turned.
        let mut root = bone("root", None);
        root.positions = keys3(&[(0, Vec3::Y)]);
        let mut child = bone("child", Some("root"));
        child.positions = keys3(&[(0, Vec3::Y)]);
        child.rotations = vec![
            Keyframe {
                frame: 0.0,
                value: Quat::IDENTITY,
            },
            Keyframe {
                frame: 10.0,
                value: Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            },
        ];
        let mut s = Skeleton {
            last_frame: 10,
            fps: None,
            bones: vec![root, child],
        };
        // The bind pose is frame 0: its inverse undoes it.
        let bind = s.pose(0.0);
        for (b, m) in s.bones.iter_mut().zip(&bind) {
            b.inverse_pose = m.inverse();
        }
        s.check().unwrap();
        for m in s.pose(0.0) {
            assert!(m.abs_diff_eq(Mat4::IDENTITY, 1e-6), "{m}");
        }
        // At frame 10 the child turns 90° about Z at its joint (0, 2, 0): a
        // point at (0, 3, 0) goes to (−1, 2, 0).
        let m = s.pose(10.0)[1];
        let p = m.transform_point3(Vec3::new(0.0, 3.0, 0.0));
        assert!((p - Vec3::new(-1.0, 2.0, 0.0)).length() < 1e-5, "{p}");
        // No allocation once the buffer has room.
        let parents = s.parent_indices();
        let mut out = Vec::with_capacity(2);
        let before = out.as_ptr();
        s.pose_into(3.0, &parents, &mut out);
        assert_eq!(out.as_ptr(), before);
    }

    #[test]
    fn bad_skeletons_name_the_bone_and_the_value() {
        let check = |bones: Vec<Bone>| {
            Skeleton {
                last_frame: 1,
                fps: None,
                bones,
            }
            .check()
            .unwrap_err()
            .to_string()
        };
        let e = check(vec![bone("a", None), bone("b", Some("nobody"))]);
        assert!(e.contains("\"b\"") && e.contains("\"nobody\""), "{e}");
        let e = check(vec![bone("b", Some("a")), bone("a", None)]);
        assert!(e.contains("listed after"), "{e}");
        let e = check(vec![bone("a", Some("b")), bone("b", Some("a"))]);
        assert!(e.contains("cycle") && e.contains("a → b → a"), "{e}");
        let e = check(vec![bone("a", None), bone("a", None)]);
        assert!(e.contains("named twice"), "{e}");
        let mut late = bone("a", None);
        late.scales = keys3(&[(4, Vec3::ONE), (4, Vec3::ONE)]);
        let e = check(vec![late]);
        assert!(
            e.contains("<scales>") && e.contains("frame 4 follows frame 4"),
            "{e}"
        );
        let many: Vec<Bone> = (0..MAX_BONES + 1)
            .map(|i| bone(&format!("b{i}"), None))
            .collect();
        let e = check(many);
        assert!(e.contains("65 bones") && e.contains("at most 64"), "{e}");

        let skin = |indices, weights| VertexSkin { indices, weights };
        let ok = [
            skin([0, 1, -1, -1], [0.5, 0.5, 0.0, 0.0]),
            skin([-1; 4], [0.0; 4]),
        ];
        check_skin(&ok, 2, 0).unwrap();
        let e = check_skin(&[skin([0, 2, -1, -1], [0.5, 0.5, 0.0, 0.0])], 2, 3).unwrap_err();
        assert!(
            e.to_string().contains("buffer 3: vertex 0: bone index 2"),
            "{e}"
        );
        let e = check_skin(&[skin([0, -1, -1, -1], [-0.5, 0.0, 0.0, 0.0])], 2, 0).unwrap_err();
        assert!(e.to_string().contains("≥ 0"), "{e}");
        let e = check_skin(&[skin([0, -1, -1, -1], [0.0, 1.0, 0.0, 0.0])], 2, 0).unwrap_err();
        assert!(e.to_string().contains("sum to 0"), "{e}");
    }

    /// The course's students start the blend from the identity; with
    /// weights summing to 1 that gives `w = 2`, and the screen shows the
    /// midpoint of the bind pose and the animated pose (farol starts from
    /// zero: [`skin`]).
    #[test]
    fn farol_blends_from_zero_and_the_courses_identity_start_shows_the_midpoint() {
        // One bone moving everything by (2, 0, 0); a vertex fully bound to it.
        let m = [Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0))];
        let s = VertexSkin {
            indices: [0, -1, -1, -1],
            weights: [1.0, 0.0, 0.0, 0.0],
        };
        let p = Vec3::new(1.0, 1.0, 0.0);
        let (skinned, normal) = skin(&s, &m, p, Vec3::Y);
        assert_eq!(skinned, Vec3::new(3.0, 1.0, 0.0), "the animated pose");
        assert_eq!(normal, Vec3::Y);
        // The course's: w = 2, and after the division the midpoint of the
        // bind pose (1, 1, 0) and the animated pose (3, 1, 0).
        let course = course_skinned_position(&s, &m, p);
        assert_eq!(course.w, 2.0);
        assert_eq!(course.truncate() / course.w, Vec3::new(2.0, 1.0, 0.0));
        // Normals follow the inverse transpose: a bone that stretches X
        // leaves a 45° normal steeper.
        let stretch = [Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0))];
        let (_, n) = skin(&s, &stretch, p, Vec3::new(1.0, 1.0, 0.0).normalize());
        assert!(
            (n - Vec3::new(0.5, 1.0, 0.0).normalize()).length() < 1e-6,
            "{n}"
        );
    }
}
