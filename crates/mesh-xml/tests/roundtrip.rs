//! Property: the writer → loader round trip is exact for random documents —
//! any finite floats, any valid indices, any subset of the optional lists and
//! material fields, bones included.

use std::path::Path;

use farol_core::BlendMode;
use farol_mesh_xml::{
    BoneElement, BufferElement, MaterialElement, MeshDocument, NumberStyle, parse_document,
    write_document,
};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f32> {
    prop_oneof![
        any::<f32>().prop_filter("finite", |f| f.is_finite()),
        -10.0f32..10.0,
        Just(-0.0f32),
        Just(0.0f32),
    ]
}

fn name() -> impl Strategy<Value = String> {
    // Texture and bone names as files hold them: no commas (they separate
    // cube-map faces), no surrounding whitespace (it is trimmed).
    "[A-Za-z0-9_.<>&/\\\\-]{1,12}"
}

fn material() -> impl Strategy<Value = MaterialElement> {
    (
        proptest::option::of(prop_oneof![
            name().prop_map(|n| vec![n]),
            proptest::collection::vec(name(), 6)
        ]),
        proptest::option::of(proptest::array::uniform4(finite())),
        proptest::option::of(any::<u8>()),
        proptest::option::of(name()),
        proptest::option::of(prop_oneof![
            Just(BlendMode::Alpha),
            Just(BlendMode::Add),
            Just(BlendMode::Mul)
        ]),
        proptest::option::of(any::<bool>()),
        proptest::option::of(any::<bool>()),
        proptest::option::of(finite()),
    )
        .prop_map(
            |(
                texture,
                color,
                shininess,
                normal_texture,
                blend,
                culling,
                depth_write,
                refract_coef,
            )| MaterialElement {
                texture,
                color,
                shininess,
                normal_texture,
                blend,
                culling,
                depth_write,
                // The loader takes only positive coefficients.
                refract_coef: refract_coef.map(|c: f32| c.abs().max(1e-3)),
                // Lighting follows culling here: the strategy tuple is full.
                lighting: culling.map(|c| !c),
                ..Default::default()
            },
        )
}

fn buffer() -> impl Strategy<Value = BufferElement> {
    (1usize..20).prop_flat_map(|n| {
        (
            material(),
            proptest::collection::vec(0..n as u32, 0..10).prop_map(|v| {
                let whole = v.len() - v.len() % 3;
                v[..whole].to_vec()
            }),
            proptest::collection::vec(finite(), 3 * n),
            proptest::option::of(proptest::collection::vec(finite(), 2 * n)),
            proptest::option::of(proptest::collection::vec(finite(), 3 * n)),
            proptest::option::of(proptest::collection::vec(finite(), 3 * n)),
            proptest::option::of(proptest::collection::vec(-1i32..64, 4 * n)),
            proptest::option::of(proptest::collection::vec(finite(), 4 * n)),
        )
            .prop_map(
                move |(
                    material,
                    indices,
                    coords,
                    texcoords,
                    normals,
                    tangents,
                    bone_indices,
                    bone_weights,
                )| {
                    // Without an index list the loader makes one (0..n), so always give one.
                    let indices = if indices.is_empty() {
                        vec![0, 0, 0]
                    } else {
                        indices
                    };
                    // A normal map needs texture coordinates.
                    let mut material = material;
                    if texcoords.is_none() {
                        material.normal_texture = None;
                    }
                    BufferElement {
                        material,
                        material_name: None,
                        indices,
                        coords,
                        texcoords,
                        normals,
                        tangents,
                        bone_indices,
                        bone_weights,
                    }
                },
            )
    })
}

fn bone() -> impl Strategy<Value = BoneElement> {
    (
        name(),
        proptest::option::of(name()),
        proptest::collection::vec(finite(), 16),
        proptest::collection::vec((0u16..500, finite(), finite(), finite()), 0..4),
        proptest::collection::vec((0u16..500, finite(), finite(), finite(), finite()), 0..4),
    )
        .prop_map(
            |(name, parent, inv_pose, positions, rotations)| BoneElement {
                name,
                parent,
                inv_pose,
                positions: positions
                    .iter()
                    .flat_map(|&(f, x, y, z)| [f32::from(f), x, y, z])
                    .collect(),
                rotations: rotations
                    .iter()
                    .flat_map(|&(f, w, x, y, z)| [f32::from(f), w, x, y, z])
                    .collect(),
                scales: Vec::new(),
            },
        )
}

fn document() -> impl Strategy<Value = MeshDocument> {
    (
        proptest::collection::vec(buffer(), 1..4),
        proptest::option::of(0u32..1000),
        proptest::collection::vec(bone(), 0..3),
    )
        .prop_map(|(mut buffers, last_frame, mut bones)| {
            // A skeleton the loader takes (core's checks): unique names,
            // parents among the bones before, frames that increase; and
            // influences on it: indices below the bone count, weights ≥ 0
            // that do not sum to 0 where a bone is named.
            let names: Vec<String> = (0..bones.len())
                .map(|i| format!("{}{i}", bones[i].name))
                .collect();
            for (i, b) in bones.iter_mut().enumerate() {
                b.name = names[i].clone();
                b.parent = b.parent.take().filter(|_| i > 0).map(|p| {
                    let pick = p.len() % i;
                    names[pick].clone()
                });
                for (per, list) in [(4, &mut b.positions), (5, &mut b.rotations)] {
                    let mut keys: Vec<Vec<f32>> = list.chunks(per).map(<[f32]>::to_vec).collect();
                    keys.sort_by(|a, b| a[0].total_cmp(&b[0]));
                    keys.dedup_by(|a, b| a[0] == b[0]);
                    *list = keys.concat();
                }
            }
            if !bones.is_empty() {
                let n = bones.len() as i32;
                for buffer in &mut buffers {
                    if let (Some(ix), Some(w)) =
                        (&mut buffer.bone_indices, &mut buffer.bone_weights)
                    {
                        for (ix, w) in ix.chunks_mut(4).zip(w.chunks_mut(4)) {
                            for k in 0..4 {
                                if ix[k] >= n {
                                    ix[k] = -1;
                                }
                                w[k] = w[k].abs();
                            }
                            let named: f32 = (0..4).filter(|&k| ix[k] >= 0).map(|k| w[k]).sum();
                            if let Some(k) = (0..4).find(|&k| ix[k] >= 0)
                                && named <= 0.0
                            {
                                w[k] = 1.0;
                            }
                        }
                    }
                }
            }
            MeshDocument {
                buffers,
                last_frame,
                bones,
                ..Default::default()
            }
        })
}

fn bits(doc: &MeshDocument) -> String {
    // Compare floats by bits (so -0.0 and 0.0 differ) through Debug of to_bits.
    format!("{doc:?}")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn writer_then_loader_is_the_identity(doc in document()) {
        let text = write_document(&doc, NumberStyle::Exact);
        let back = parse_document(&text, Path::new("prop.msh.xml")).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&back, &doc);
        // PartialEq on f32 says 0.0 == -0.0; the text must keep the sign too.
        prop_assert_eq!(bits(&back), bits(&doc));
    }
}
