//! glTF's skins and animations as the course's Practice 9 skeleton.
//!
//! Every node a channel animates, every joint of a skin, and each of their
//! ancestors becomes a bone, parents first, with its node's rest
//! translation, rotation and scale as keys where no channel drives them.
//! A skinned mesh keeps its vertices (bind space) and its joints' inverse
//! bind matrices; a mesh on an animated node (BoxAnimated's) is skinned
//! rigidly to its node's bone. Key times are seconds; farol writes them as
//! milliseconds ([`FPS`] frames a second), so that the course's key rule,
//! lerp and short-arc slerp, plays them in real time. STEP keys are held to
//! the next key; CUBICSPLINE is sampled every millisecond by the spec's
//! Hermite formula.

use std::collections::{HashMap, HashSet};

use farol_core::glam::{Mat4, Quat, Vec3};
use farol_core::{Bone, Keyframe, Skeleton};
use gltf::accessor::DataType;
use gltf::animation::{Interpolation, Property};

use crate::accessor::floats;
use crate::error::{ErrorKind, GltfError};
use crate::source::Source;

/// The frames a second farol writes glTF's keys at: milliseconds.
pub const FPS: f32 = 1000.0;

/// The bones of a file's chosen animation and skins.
pub(crate) struct Rig {
    /// Node index → bone index.
    pub bone_of: HashMap<usize, usize>,
    pub skeleton: Skeleton,
}

/// The node index of each node's parent.
pub(crate) fn parents(doc: &gltf::Document) -> Vec<Option<usize>> {
    let mut parent = vec![None; doc.nodes().len()];
    for n in doc.nodes() {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    parent
}

/// The animation `choice` names (a name, or its index as text), the
/// first without one; `None` when the file has none.
pub(crate) fn animation<'a>(
    src: &'a Source,
    choice: Option<&str>,
) -> Result<Option<gltf::Animation<'a>>, GltfError> {
    let doc = &src.document;
    match choice {
        None => Ok(doc.animations().next()),
        Some(c) => doc
            .animations()
            .find(|a| a.name() == Some(c) || c.parse::<usize>().ok() == Some(a.index()))
            .map(Some)
            .ok_or_else(|| src.error("animations", ErrorKind::NoSuchPart(c.into()))),
    }
}

/// The rig of the joints of `skins` and the nodes `animation` drives, or
/// `None` when there are neither.
pub(crate) fn build(
    src: &Source,
    skins: &[gltf::Skin<'_>],
    animation: Option<&gltf::Animation<'_>>,
) -> Result<Option<Rig>, GltfError> {
    let doc = &src.document;
    let parent = parents(doc);
    let mut wanted: HashSet<usize> = HashSet::new();
    let mut inverse_pose: HashMap<usize, Mat4> = HashMap::new();
    for skin in skins {
        let at = format!("skins[{}]", skin.index());
        let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
        let matrices: Vec<[f32; 16]> = match skin.inverse_bind_matrices() {
            Some(a) => floats(
                src,
                &format!("{at}.inverseBindMatrices"),
                &a,
                "inverseBindMatrices",
                "MAT4 of FLOAT",
                &[DataType::F32],
            )?,
            None => vec![Mat4::IDENTITY.to_cols_array(); joints.len()],
        };
        if matrices.len() < joints.len() {
            return Err(src.error(
                format!("{at}.inverseBindMatrices"),
                ErrorKind::Count {
                    what: "inverseBindMatrices".into(),
                    got: matrices.len(),
                    want: joints.len(),
                },
            ));
        }
        for (j, m) in joints.iter().zip(&matrices) {
            let m = Mat4::from_cols_array(m);
            if let Some(other) = inverse_pose.insert(*j, m)
                && !other.abs_diff_eq(m, 1e-6)
            {
                return Err(src.error(
                    format!("{at}.joints"),
                    ErrorKind::Json(format!(
                        "nodes[{j}] is a joint of two skins with different inverse bind matrices"
                    )),
                ));
            }
            wanted.insert(*j);
        }
    }
    if let Some(a) = animation {
        for c in a.channels() {
            if c.target().property() != Property::MorphTargetWeights {
                wanted.insert(c.target().node().index());
            }
        }
    }
    if wanted.is_empty() {
        return Ok(None);
    }
    // Each wanted node and its ancestors, in an order parents first.
    let mut is_bone = vec![false; doc.nodes().len()];
    for &n in &wanted {
        let mut at = Some(n);
        while let Some(i) = at {
            if std::mem::replace(&mut is_bone[i], true) {
                break;
            }
            at = parent[i];
        }
    }
    let nodes: Vec<gltf::Node<'_>> = doc.nodes().collect();
    let mut order = Vec::new();
    let mut stack: Vec<usize> = (0..nodes.len())
        .filter(|&i| parent[i].is_none())
        .rev()
        .collect();
    let mut seen = vec![false; nodes.len()];
    while let Some(i) = stack.pop() {
        if std::mem::replace(&mut seen[i], true) {
            continue;
        }
        if is_bone[i] {
            order.push(i);
        }
        stack.extend(
            nodes[i]
                .children()
                .map(|c| c.index())
                .collect::<Vec<_>>()
                .into_iter()
                .rev(),
        );
    }
    // Unique names: the node's, or its index where it has none or shares it.
    let mut count: HashMap<&str, usize> = HashMap::new();
    for &i in &order {
        *count.entry(nodes[i].name().unwrap_or("")).or_default() += 1;
    }
    let name = |i: usize| match nodes[i].name() {
        Some(n) if !n.is_empty() && count[n] == 1 => n.to_owned(),
        Some(n) if !n.is_empty() => format!("{n} (nodes[{i}])"),
        _ => format!("nodes[{i}]"),
    };
    let mut bones: Vec<Bone> = order
        .iter()
        .map(|&i| {
            let (t, r, s) = nodes[i].transform().decomposed();
            Bone {
                name: name(i),
                parent: parent[i].map(name),
                inverse_pose: inverse_pose.get(&i).copied().unwrap_or(Mat4::IDENTITY),
                positions: vec![Keyframe {
                    frame: 0.0,
                    value: Vec3::from(t),
                }],
                rotations: vec![Keyframe {
                    frame: 0.0,
                    value: Quat::from_array(r),
                }],
                scales: vec![Keyframe {
                    frame: 0.0,
                    value: Vec3::from(s),
                }],
            }
        })
        .collect();
    let bone_of: HashMap<usize, usize> = order.iter().enumerate().map(|(b, &n)| (n, b)).collect();
    // A file farol wrote says the course's rate and last frame (the way
    // back to .msh.xml keeps its frames whole); any other plays in
    // milliseconds.
    let course = animation.and_then(|a| a.extras().as_ref()).and_then(|raw| {
        let v: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
        let fps = v["farol"]["fps"].as_f64()? as f32;
        let last = v["farol"]["lastFrame"].as_u64()? as u32;
        (fps.is_finite() && fps > 0.0).then_some((fps, last))
    });
    let rate = course.map_or(FPS, |(fps, _)| fps);
    let mut last = 0.0f32;
    if let Some(a) = animation {
        for c in a.channels() {
            let at = format!("animations[{}].channels[{}]", a.index(), c.index());
            let sampler = c.sampler();
            let times: Vec<[f32; 1]> = floats(
                src,
                &format!("{at}.sampler.input"),
                &sampler.input(),
                "an animation's input",
                "SCALAR of FLOAT",
                &[DataType::F32],
            )?;
            let times: Vec<f32> = times.into_iter().map(|[t]| t).collect();
            if let Some(w) = times
                .windows(2)
                .find(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            {
                return Err(src.error(
                    format!("{at}.sampler.input"),
                    ErrorKind::Json(format!("times {} then {}: they must increase", w[0], w[1])),
                ));
            }
            if let Some(t) = times.iter().find(|t| !t.is_finite() || **t < 0.0) {
                return Err(src.error(
                    format!("{at}.sampler.input"),
                    ErrorKind::Json(format!("time {t}: times are finite and ≥ 0")),
                ));
            }
            last = last.max(times.last().copied().unwrap_or(0.0));
            let Some(&bone) = bone_of.get(&c.target().node().index()) else {
                continue;
            };
            let out = format!("{at}.sampler.output");
            let cubic = sampler.interpolation() == Interpolation::CubicSpline;
            let per_key = if cubic { 3 } else { 1 };
            match c.target().property() {
                Property::Translation | Property::Scale => {
                    let v: Vec<[f32; 3]> = floats(
                        src,
                        &out,
                        &sampler.output(),
                        "a translation or scale output",
                        "VEC3 of FLOAT",
                        &[DataType::F32],
                    )?;
                    let v: Vec<Vec3> = v.into_iter().map(Vec3::from).collect();
                    check_len(src, &out, v.len(), times.len() * per_key)?;
                    let keys = keys(&times, &v, sampler.interpolation(), rate, |p| p);
                    if c.target().property() == Property::Translation {
                        bones[bone].positions = keys;
                    } else {
                        bones[bone].scales = keys;
                    }
                }
                Property::Rotation => {
                    let types = [
                        DataType::F32,
                        DataType::I8,
                        DataType::U8,
                        DataType::I16,
                        DataType::U16,
                    ];
                    let v: Vec<[f32; 4]> = floats(
                        src,
                        &out,
                        &sampler.output(),
                        "a rotation output",
                        "VEC4 of FLOAT or normalized integers",
                        &types,
                    )?;
                    let v: Vec<Quat> = v.into_iter().map(Quat::from_array).collect();
                    check_len(src, &out, v.len(), times.len() * per_key)?;
                    bones[bone].rotations =
                        keys(&times, &v, sampler.interpolation(), rate, Quat::normalize);
                }
                Property::MorphTargetWeights => {}
            }
        }
    }
    let skeleton = Skeleton {
        last_frame: course.map_or((last * FPS).ceil() as u32, |(_, l)| l),
        fps: Some(rate),
        bones,
    };
    skeleton
        .check()
        .map_err(|e| src.error("skins", ErrorKind::Json(e.to_string())))?;
    Ok(Some(Rig { bone_of, skeleton }))
}

fn check_len(src: &Source, at: &str, got: usize, want: usize) -> Result<(), GltfError> {
    if got == want {
        Ok(())
    } else {
        Err(src.error(
            at,
            ErrorKind::Count {
                what: "the output".into(),
                got,
                want,
            },
        ))
    }
}

/// A channel's keys as farol's (frames at `rate` a second: milliseconds,
/// or a farol-written file's course rate; interpolated by the course's
/// rule): LINEAR as they are; STEP each value held to just before
/// the next key; CUBICSPLINE (in-tangent, value, out-tangent per key)
/// sampled every millisecond by the spec's Hermite formula, then `fix`ed
/// (rotations normalized).
fn keys<T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f32, Output = T>>(
    times: &[f32],
    values: &[T],
    interpolation: Interpolation,
    rate: f32,
    fix: impl Fn(T) -> T,
) -> Vec<Keyframe<T>> {
    // Whole frames stay whole (a course file's keys, there and back).
    let frame = |t: f32| {
        let f = t * rate;
        if (f - f.round()).abs() < 1e-3 {
            f.round()
        } else {
            f
        }
    };
    match interpolation {
        Interpolation::Linear => times
            .iter()
            .zip(values)
            .map(|(&t, &v)| Keyframe {
                frame: frame(t),
                value: v,
            })
            .collect(),
        Interpolation::Step => {
            let mut out = Vec::with_capacity(2 * times.len());
            for (i, (&t, &v)) in times.iter().zip(values).enumerate() {
                out.push(Keyframe {
                    frame: frame(t),
                    value: v,
                });
                if let Some(&next) = times.get(i + 1) {
                    // The last frame before the next key's.
                    let before = f32::from_bits(frame(next).to_bits() - 1);
                    if before > frame(t) {
                        out.push(Keyframe {
                            frame: before,
                            value: v,
                        });
                    }
                }
            }
            out
        }
        Interpolation::CubicSpline => {
            let (value, a_in, b_out) = (
                |k: usize| values[3 * k + 1],
                |k: usize| values[3 * k],
                |k: usize| values[3 * k + 2],
            );
            let mut out = Vec::new();
            for k in 0..times.len() {
                out.push(Keyframe {
                    frame: frame(times[k]),
                    value: fix(value(k)),
                });
                let Some(&t1) = times.get(k + 1) else {
                    break;
                };
                let (t0, dt) = (times[k], t1 - times[k]);
                // Every millisecond, whatever the rate.
                let steps = ((dt * FPS).ceil() as usize).max(1);
                for s in 1..steps {
                    let u = s as f32 / steps as f32;
                    let (u2, u3) = (u * u, u * u * u);
                    let p = value(k) * (2.0 * u3 - 3.0 * u2 + 1.0)
                        + b_out(k) * ((u3 - 2.0 * u2 + u) * dt)
                        + value(k + 1) * (-2.0 * u3 + 3.0 * u2)
                        + a_in(k + 1) * ((u3 - u2) * dt);
                    let f = frame(t0 + u * dt);
                    // (Rounding may bring a sample onto a key: left out.)
                    if out.last().is_some_and(|k| k.frame < f) && f < frame(t1) {
                        out.push(Keyframe {
                            frame: f,
                            value: fix(p),
                        });
                    }
                }
            }
            out
        }
    }
}
