//! Between the file's data model and core's: [`MeshDocument`] ⇄ [`Mesh`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use farol_core::glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use farol_core::mesh::smooth_normals;
use farol_core::{
    Bone, Buffer, Keyframe, Material, Mesh, Skeleton, TextureSource, Vertex, VertexSkin,
};

use crate::document::{BoneElement, BufferElement, MaterialElement, MeshDocument};

/// Resolves a texture name as course files write it: backslashes become
/// slashes, and a relative name is relative to the mesh file's folder.
pub fn resolve_texture_path(base_dir: &Path, name: &str) -> PathBuf {
    let name = name.trim().replace('\\', "/");
    let path = Path::new(&name);
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        base_dir.join(path)
    }
}

fn texture_source(base_dir: &Path, names: &[String]) -> Option<TextureSource> {
    match names {
        [one] => Some(TextureSource::Image(resolve_texture_path(base_dir, one))),
        [_, _, _, _, _, _] => Some(TextureSource::CubeMap(Box::new(std::array::from_fn(|i| {
            resolve_texture_path(base_dir, &names[i])
        })))),
        _ => None,
    }
}

impl MaterialElement {
    /// The core material these fields describe (defaults where a field is absent);
    /// texture names are resolved against `base_dir`.
    pub fn to_material(&self, base_dir: &Path) -> Material {
        let mut m = Material::new();
        self.apply_to(&mut m, base_dir);
        m
    }

    /// Sets on `m` the fields this element gives, leaving the others as they
    /// are (a scene's per-model overrides use it too); texture names are
    /// resolved against `base_dir`.
    pub fn apply_to(&self, m: &mut Material, base_dir: &Path) {
        if let Some(c) = self.color {
            m.set_color(Vec4::from_array(c));
        }
        if let Some(s) = self.shininess {
            m.set_shininess(s);
        }
        if let Some(t) = self.texture.as_deref() {
            m.set_texture(texture_source(base_dir, t));
        }
        if let Some(n) = self.normal_texture.as_deref() {
            m.set_normal_texture(Some(resolve_texture_path(base_dir, n).into()));
        }
        if let Some(t) = self.reflect_texture.as_deref() {
            m.set_reflect_texture(texture_source(base_dir, t));
        }
        if let Some(t) = self.refract_texture.as_deref() {
            m.set_refract_texture(texture_source(base_dir, t));
        }
        if let Some(c) = self.refract_coef {
            m.set_refract_coef(c);
        }
        if let Some(b) = self.blend {
            m.set_blend(b);
        }
        if let Some(c) = self.culling {
            m.set_culling(c);
        }
        if let Some(l) = self.lighting {
            m.set_lighting(l);
        }
        if let Some(d) = self.depth_write {
            m.set_depth_write(d);
        }
    }
}

impl BufferElement {
    /// Whether [`BufferElement::to_buffer`] computes the tangents: the
    /// material has a normal map and the file gives no `<tangents>` (the
    /// course reads them only from the file; farol computes MikkTSpace's,
    /// [`farol_core::Buffer::with_computed_tangents`]).
    pub fn computes_tangents(&self) -> bool {
        self.tangents.is_none() && self.material.normal_texture.is_some()
    }

    /// The core buffer: vertices from the flat lists, texcoords zero where the
    /// file has none, smooth normals computed where it has none, tangents
    /// computed where a normal map needs them and the file has none.
    pub fn to_buffer(&self) -> Buffer {
        let n = self.vertex_count();
        let positions: Vec<Vec3> = self.coords.chunks_exact(3).map(Vec3::from_slice).collect();
        let normals: Vec<Vec3> = match &self.normals {
            Some(v) => v.chunks_exact(3).map(Vec3::from_slice).collect(),
            None => smooth_normals(&positions, &self.indices),
        };
        let texcoords = self.texcoords.as_deref();
        let vertices: Vec<Vertex> = (0..n)
            .map(|i| {
                let uv = texcoords.map_or(Vec2::ZERO, |t| Vec2::from_slice(&t[2 * i..]));
                Vertex::new(positions[i], uv, normals[i])
            })
            .collect();
        let mut buffer =
            Buffer::new(vertices, self.indices.clone()).expect("the loader checked the indices");
        if let Some(t) = &self.tangents {
            buffer = buffer
                .with_tangents(t.chunks_exact(3).map(Vec3::from_slice).collect())
                .expect("the loader checked the counts");
        } else if self.computes_tangents() {
            buffer = buffer.with_computed_tangents();
        }
        if self.bone_indices.is_some() || self.bone_weights.is_some() {
            let skin = (0..n)
                .map(|i| VertexSkin {
                    indices: self
                        .bone_indices
                        .as_deref()
                        .map_or([-1; 4], |b| std::array::from_fn(|k| b[4 * i + k])),
                    weights: self
                        .bone_weights
                        .as_deref()
                        .map_or([0.0; 4], |w| std::array::from_fn(|k| w[4 * i + k])),
                })
                .collect();
            buffer = buffer
                .with_skin(skin)
                .expect("the loader checked the counts");
        }
        buffer
    }
}

impl BoneElement {
    fn to_bone(&self) -> Bone {
        let keys3 = |v: &[f32]| {
            v.chunks_exact(4)
                .map(|k| Keyframe {
                    frame: (k[0] as u32) as f32, // whole frames, as the course reads them
                    value: Vec3::new(k[1], k[2], k[3]),
                })
                .collect()
        };
        Bone {
            name: self.name.clone(),
            parent: self.parent.clone(),
            inverse_pose: if self.inv_pose.len() == 16 {
                Mat4::from_cols_slice(&self.inv_pose)
            } else {
                Mat4::IDENTITY
            },
            positions: keys3(&self.positions),
            rotations: self
                .rotations
                .chunks_exact(5)
                .map(|k| Keyframe {
                    frame: (k[0] as u32) as f32, // whole frames, as the course reads them
                    value: Quat::from_xyzw(k[2], k[3], k[4], k[1]),
                })
                .collect(),
            scales: keys3(&self.scales),
        }
    }
}

impl MeshDocument {
    /// Core's checks of the skeleton ([`farol_core::mesh::Skeleton::check`]:
    /// parents, cycles, frame order, at most 64 bones) and, when the file
    /// has bones, of each buffer's influences on them
    /// ([`farol_core::animation::check_skin`]); the error with the element
    /// at fault (`bones`, `bone_indices`, `bone_weights`).
    pub fn check_skeleton(&self) -> Result<(), (&'static str, farol_core::SkeletonError)> {
        if self.bones.is_empty() {
            return Ok(());
        }
        let skeleton = Skeleton {
            last_frame: self.last_frame.unwrap_or(0),
            fps: None,
            bones: self.bones.iter().map(BoneElement::to_bone).collect(),
        };
        skeleton.check().map_err(|e| ("bones", e))?;
        for (i, b) in self.buffers.iter().enumerate() {
            let (Some(indices), Some(weights)) = (&b.bone_indices, &b.bone_weights) else {
                continue;
            };
            let skin: Vec<VertexSkin> = indices
                .chunks_exact(4)
                .zip(weights.chunks_exact(4))
                .map(|(ix, w)| VertexSkin {
                    indices: [ix[0], ix[1], ix[2], ix[3]],
                    weights: [w[0], w[1], w[2], w[3]],
                })
                .collect();
            farol_core::animation::check_skin(&skin, skeleton.bones.len(), i).map_err(|e| {
                let element = match e {
                    farol_core::SkeletonError::BoneIndex { .. } => "bone_indices",
                    _ => "bone_weights",
                };
                (element, e)
            })?;
        }
        Ok(())
    }

    /// The core mesh, with texture paths resolved against `base_dir` (the mesh
    /// file's folder). Buffers without normals get smooth ones, with a warning.
    pub fn to_mesh(&self, base_dir: &Path) -> Mesh {
        let mut mesh = Mesh::new();
        for (i, b) in self.buffers.iter().enumerate() {
            if b.normals.is_none() {
                log::warn!(
                    "buffer {i} has no <normals>: using smooth normals computed from its triangles"
                );
            }
            mesh.add_buffer(Arc::new(b.to_buffer()), b.material.to_material(base_dir));
        }
        if self.last_frame.is_some() || !self.bones.is_empty() {
            mesh.skeleton = Some(Skeleton {
                last_frame: self.last_frame.unwrap_or(0),
                fps: None,
                bones: self.bones.iter().map(BoneElement::to_bone).collect(),
            });
        }
        mesh
    }

    /// The document that writes `mesh` back: every buffer with its normals,
    /// texcoords, tangents and skin; texture paths written relative to
    /// `base_dir` where they lie below it.
    pub fn from_mesh(mesh: &Mesh, base_dir: &Path) -> Self {
        let rel = |p: &PathBuf| {
            p.strip_prefix(base_dir)
                .unwrap_or(p)
                .to_string_lossy()
                .into_owned()
        };
        // A render target is made at run time and has no file to name;
        // pixels in memory have none either (save them first, and name the
        // file: `farol convert` does).
        fn unnamed<T>(what: &str) -> Option<T> {
            log::warn!(
                "{what} is pixels in memory, with no file to name: left out of the .msh.xml"
            );
            None
        }
        let names = |t: Option<&TextureSource>| match t {
            None | Some(TextureSource::Target(_) | TextureSource::TargetDepth(_)) => None,
            Some(TextureSource::Pixels(p)) => unnamed(p.name()),
            Some(TextureSource::Image(p)) => Some(vec![rel(p)]),
            Some(TextureSource::CubeMap(faces)) => Some(faces.iter().map(rel).collect()),
        };
        let buffers = mesh
            .parts
            .iter()
            .enumerate()
            .map(|(i, part)| {
                let b = &part.buffer;
                let m = &part.material;
                let v = b.vertices();
                // States the course's format has no element for.
                if let Some(cutoff) = m.alpha_cutoff() {
                    log::warn!(
                        "buffer {i}: its alpha cut-off ({cutoff}) has no element in a .msh.xml: left out"
                    );
                }
                if m.normal_texture().is_some() && m.normal_scale() != 1.0 {
                    log::warn!(
                        "buffer {i}: its normal map's scale ({}) has no element in a .msh.xml: left out (drawn at 1)",
                        m.normal_scale()
                    );
                }
                for (what, s) in [("texture", m.sampler()), ("normal map", m.normal_sampler())] {
                    if s != farol_core::Sampler::COURSE {
                        log::warn!(
                            "buffer {i}: its {what}'s sampler ({s:?}) has no element in a .msh.xml: \
                             left out (the course's repeat and trilinear filtering)"
                        );
                    }
                }
                BufferElement {
                    material_name: None,
                    material: MaterialElement {
                        texture: names(m.texture()),
                        color: Some(m.color().to_array()),
                        shininess: Some(m.shininess()),
                        normal_texture: match m.normal_texture() {
                            None => None,
                            Some(farol_core::Image2D::File(p)) => Some(rel(p)),
                            Some(farol_core::Image2D::Pixels(p)) => unnamed(p.name()),
                        },
                        reflect_texture: names(m.reflect_texture()),
                        refract_texture: names(m.refract_texture()),
                        refract_coef: (m.refract_texture().is_some()).then(|| m.refract_coef()),
                        blend: Some(m.blend()),
                        culling: Some(m.culling()),
                        depth_write: Some(m.depth_write()),
                        lighting: Some(m.lighting()),
                    },
                    indices: b.indices().to_vec(),
                    coords: v.iter().flat_map(|v| v.position.to_array()).collect(),
                    texcoords: Some(v.iter().flat_map(|v| v.texcoord.to_array()).collect()),
                    normals: Some(v.iter().flat_map(|v| v.normal.to_array()).collect()),
                    tangents: b
                        .tangents()
                        .map(|t| t.iter().flat_map(|t| t.to_array()).collect()),
                    bone_indices: b.skin().map(|s| s.iter().flat_map(|s| s.indices).collect()),
                    bone_weights: b.skin().map(|s| s.iter().flat_map(|s| s.weights).collect()),
                }
            })
            .collect();
        let (last_frame, bones) = match &mesh.skeleton {
            None => (None, Vec::new()),
            Some(s) => (
                Some(s.last_frame),
                s.bones
                    .iter()
                    .map(|b| BoneElement {
                        name: b.name.clone(),
                        parent: b.parent.clone(),
                        inv_pose: b.inverse_pose.to_cols_array().to_vec(),
                        positions: b
                            .positions
                            .iter()
                            .flat_map(|k| [k.frame, k.value.x, k.value.y, k.value.z])
                            .collect(),
                        rotations: b
                            .rotations
                            .iter()
                            .flat_map(|k| [k.frame, k.value.w, k.value.x, k.value.y, k.value.z])
                            .collect(),
                        scales: b
                            .scales
                            .iter()
                            .flat_map(|k| [k.frame, k.value.x, k.value.y, k.value.z])
                            .collect(),
                    })
                    .collect(),
            ),
        };
        Self {
            buffers,
            last_frame,
            bones,
            ..Default::default()
        }
    }
}
