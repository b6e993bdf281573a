//! glTF's nodes, primitives and materials as farol's mesh parts.

use std::collections::HashMap;
use std::sync::Arc;

use farol_core::glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use farol_core::{
    Buffer, Filter, Light, Material, Mesh, Pixels, Projection, Sampler, TextureSource, Transform,
    Vertex, VertexSkin, Wrap,
};
use gltf::accessor::DataType;

use crate::accessor::{floats, integers};
use crate::error::{ErrorKind, GltfError};
use crate::source::Source;

/// Extensions farol reads. Any other that a file requires is an error;
/// one it only uses is a warning.
pub const SUPPORTED_EXTENSIONS: [&str; 3] = [
    "KHR_texture_transform",
    "KHR_materials_unlit",
    "KHR_lights_punctual",
];

/// Extensions that change how geometry is stored: refused even when a file
/// only uses them, since what it stores would be read wrong.
pub const REFUSED_EXTENSIONS: [&str; 3] = [
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_mesh_quantization",
];

/// The Blinn-Phong shininess farol gives a metallic-roughness material:
/// with `α = roughness²` (the microfacet width), the exponent whose lobe
/// is as wide, `2/α² − 2` (Walter et al. 2007), rounded and clamped to the
/// course's 0..255. Roughness 1 (glTF's default) gives 0: no highlight.
pub fn shininess_from_roughness(roughness: f32) -> u8 {
    let alpha = roughness.clamp(0.0, 1.0).powi(2);
    if alpha <= 0.0 {
        return 255;
    }
    (2.0 / (alpha * alpha) - 2.0).round().clamp(0.0, 255.0) as u8
}

/// `m` as a translation, rotation and positive scale, where it is one
/// (within 1e-5 of each entry, recomposed).
fn trs(m: &Mat4) -> Option<Transform> {
    if m.determinant() <= 0.0 || m.row(3) != farol_core::glam::Vec4::W {
        return None;
    }
    let (scale, rotation, position) = m.to_scale_rotation_translation();
    let back = Mat4::from_scale_rotation_translation(scale, rotation, position);
    let size = m.to_cols_array().iter().fold(1.0f32, |a, v| a.max(v.abs()));
    back.abs_diff_eq(*m, 1e-5 * size).then_some(Transform {
        position,
        rotation,
        scale,
    })
}

/// The nearest bone at or above a node, and the static transforms from it
/// down to the node (`None`: under no bone).
type Under = Option<(usize, Mat4)>;

/// Where a mesh's vertices go.
pub(crate) enum Placed {
    /// Baked by its node's global transform.
    Static(Mat4),
    /// Skinned: the bone of each of its skin's joints.
    Skinned(Vec<usize>),
    /// On an animated node: to its bone, through `pre` (the bone's bind
    /// pose) first.
    Rigid { bone: usize, pre: Mat4 },
}

/// What importing found: the mesh, the warnings (each once) and the
/// mapping, one line per glTF object, as `farol info` shows it.
pub(crate) struct Import<'s> {
    src: &'s Source,
    pub mesh: Mesh,
    pub warnings: Vec<String>,
    pub mapping: Vec<String>,
    pub lights: Vec<crate::PlacedLight>,
    pub cameras: Vec<crate::PlacedCamera>,
    /// The nodes as entities hold them (`Options::nodes`, where the file
    /// allows), parents first.
    pub node_table: Vec<crate::Node>,
    materials: HashMap<Option<usize>, Material>,
    images: HashMap<(usize, bool), Option<Arc<Pixels>>>,
}

impl<'s> Import<'s> {
    pub fn new(src: &'s Source) -> Result<Self, GltfError> {
        let mut import = Self {
            src,
            mesh: Mesh::new(),
            warnings: Vec::new(),
            mapping: Vec::new(),
            lights: Vec::new(),
            cameras: Vec::new(),
            node_table: Vec::new(),
            materials: HashMap::new(),
            images: HashMap::new(),
        };
        let doc = &src.document;
        for (i, e) in doc.extensions_required().enumerate() {
            if !SUPPORTED_EXTENSIONS.contains(&e) {
                return Err(src.error(
                    format!("extensionsRequired[{i}]"),
                    ErrorKind::Extension(e.into()),
                ));
            }
        }
        for (i, e) in doc.extensions_used().enumerate() {
            if REFUSED_EXTENSIONS.contains(&e) {
                return Err(src.error(
                    format!("extensionsUsed[{i}]"),
                    ErrorKind::Extension(e.into()),
                ));
            }
            if !SUPPORTED_EXTENSIONS.contains(&e) {
                import.warn(format!(
                    "extensionsUsed[{i}]: {e} is not read; drawn without it"
                ));
            }
        }
        Ok(import)
    }

    fn warn(&mut self, w: String) {
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }

    /// Imports the nodes under `roots` with their global transforms; the
    /// skinned meshes and those on animated nodes through `rig`.
    pub fn nodes(
        &mut self,
        roots: Vec<(gltf::Node<'_>, Mat4)>,
        rig: Option<&crate::rig::Rig>,
        as_entities: bool,
    ) -> Result<(), GltfError> {
        // Entities where asked and the file allows: no skin or animation
        // (their nodes are bones), every node (and a chosen node's
        // ancestors, folded into its root) a translation, rotation and
        // positive scale.
        let entities = as_entities && rig.is_none() && {
            let mut all = Vec::new();
            let mut stack: Vec<gltf::Node<'_>> = roots.iter().map(|(n, _)| n.clone()).collect();
            let mut seen = vec![false; self.src.document.nodes().len()];
            while let Some(n) = stack.pop() {
                if !std::mem::replace(&mut seen[n.index()], true) {
                    all.push(Mat4::from_cols_array_2d(&n.transform().matrix()));
                    stack.extend(n.children());
                }
            }
            all.extend(roots.iter().map(|(_, m)| *m));
            all.iter().all(|m| trs(m).is_some())
        };
        if as_entities && !entities {
            self.mapping.push(
                "nodes → one mesh, baked: the file has skins or an animation (its nodes are bones), or a node no translation, rotation and positive scale can hold".into(),
            );
        }
        // Each node with its parent's global transform and, under a bone,
        // that bone and the (static) transforms from it down to the node;
        // and its parent's place in the node table.
        let mut stack: Vec<(gltf::Node<'_>, Mat4, Under, Option<usize>)> =
            roots.into_iter().map(|(n, m)| (n, m, None, None)).collect();
        stack.reverse();
        let mut seen = vec![false; self.src.document.nodes().len()];
        while let Some((node, parent, under, parent_row)) = stack.pop() {
            let at = format!("nodes[{}]", node.index());
            if std::mem::replace(&mut seen[node.index()], true) {
                return Err(self.src.error(
                    at,
                    ErrorKind::Json(
                        "the node is reached twice: the hierarchy is not a tree".into(),
                    ),
                ));
            }
            let local = Mat4::from_cols_array_2d(&node.transform().matrix());
            let global = parent * local;
            // A root takes its ancestors above the chosen node.
            let row = entities.then(|| {
                let own = if parent_row.is_none() {
                    parent * local
                } else {
                    local
                };
                self.node_table.push(crate::Node {
                    name: node
                        .name()
                        .map_or_else(|| format!("nodes[{}]", node.index()), str::to_owned),
                    parent: parent_row,
                    transform: trs(&own).unwrap_or(Transform::IDENTITY),
                    mesh: None,
                });
                self.node_table.len() - 1
            });
            let bone_of = |n: usize| rig.and_then(|r| r.bone_of.get(&n).copied());
            // The nearest bone at or above this node, and the transforms
            // below it to here.
            let under = match bone_of(node.index()) {
                Some(bone) => Some((bone, Mat4::IDENTITY)),
                None => under.map(|(bone, chain)| (bone, chain * local)),
            };
            if let Some(mesh) = node.mesh() {
                let first = self.mesh.parts.len();
                let placed = match (node.skin(), under) {
                    // A skinned mesh is placed by its joints, not its node
                    // (the spec): its vertices in bind space.
                    (Some(skin), _) => {
                        let joints = skin
                            .joints()
                            .map(|j| bone_of(j.index()).unwrap_or(usize::MAX))
                            .collect();
                        Placed::Skinned(joints)
                    }
                    // On or under an animated node: rigidly to the nearest
                    // bone, through the transforms below it, and the bone's
                    // bind pose undone (where it is a joint too).
                    (None, Some((bone, chain))) => {
                        let pose =
                            rig.map_or(Mat4::IDENTITY, |r| r.skeleton.bones[bone].inverse_pose);
                        Placed::Rigid {
                            bone,
                            pre: pose.inverse() * chain,
                        }
                    }
                    // An entity's mesh in its own space, the rest baked.
                    (None, None) if row.is_some() => Placed::Static(Mat4::IDENTITY),
                    (None, None) => Placed::Static(global),
                };
                // An entity's parts go to its own mesh.
                let baked = row.map(|_| std::mem::take(&mut self.mesh));
                if mesh.weights().is_some()
                    || mesh.primitives().any(|p| p.morph_targets().len() > 0)
                {
                    self.warn(format!(
                        "meshes[{}]: morph targets are not implemented: drawn in the base pose",
                        mesh.index()
                    ));
                }
                for p in mesh.primitives() {
                    self.primitive(&mesh, &p, &placed)?;
                }
                match (row, baked) {
                    (Some(row), Some(baked)) => {
                        let own = std::mem::replace(&mut self.mesh, baked);
                        self.mapping.push(format!(
                            "{at} {:?} → entity {row}, {} part(s) (meshes[{}] {:?}), under {}",
                            node.name().unwrap_or(""),
                            own.parts.len(),
                            mesh.index(),
                            mesh.name().unwrap_or(""),
                            parent_row.map_or("the root".to_owned(), |p| format!("entity {p}"))
                        ));
                        self.node_table[row].mesh = Some(own);
                    }
                    _ => self.mapping.push(format!(
                        "{at} {:?} → parts {first}..{} (meshes[{}] {:?})",
                        node.name().unwrap_or(""),
                        self.mesh.parts.len(),
                        mesh.index(),
                        mesh.name().unwrap_or("")
                    )),
                }
            } else if let Some(row) = row {
                self.mapping.push(format!(
                    "{at} {:?} → entity {row}, empty, under {}",
                    node.name().unwrap_or(""),
                    parent_row.map_or("the root".to_owned(), |p| format!("entity {p}"))
                ));
            }
            if let Some(camera) = node.camera() {
                self.camera(&at, &camera, global);
            }
            if let Some(light) = node.light() {
                self.light(&at, &light, global)?;
            }
            for child in node.children().collect::<Vec<_>>().into_iter().rev() {
                stack.push((child, global, under, row));
            }
        }
        if let Some(rig) = rig {
            self.mesh.skeleton = Some(rig.skeleton.clone());
        }
        let parts = self.mesh.parts.len()
            + self
                .node_table
                .iter()
                .filter_map(|n| n.mesh.as_ref())
                .map(|m| m.parts.len())
                .sum::<usize>();
        if parts == 0 {
            return Err(self.src.error("scene", ErrorKind::Empty));
        }
        Ok(())
    }

    fn primitive(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        p: &gltf::Primitive<'_>,
        placed: &Placed,
    ) -> Result<(), GltfError> {
        use gltf::mesh::Mode;
        let global = match placed {
            Placed::Static(m) => *m,
            Placed::Skinned(_) => Mat4::IDENTITY,
            Placed::Rigid { pre, .. } => *pre,
        };
        let at = format!("meshes[{}].primitives[{}]", mesh.index(), p.index());
        let src = self.src;
        let mode = match p.mode() {
            Mode::Points => Some("POINTS"),
            Mode::Lines => Some("LINES"),
            Mode::LineLoop => Some("LINE_LOOP"),
            Mode::LineStrip => Some("LINE_STRIP"),
            _ => None,
        };
        if let Some(mode) = mode {
            return Err(src.error(format!("{at}.mode"), ErrorKind::Mode(mode)));
        }
        let attribute = |name: &str| format!("{at}.attributes.{name}");
        let positions_acc = p
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| src.error(&at, ErrorKind::NoPositions))?;
        let positions: Vec<[f32; 3]> = floats(
            src,
            &attribute("POSITION"),
            &positions_acc,
            "POSITION",
            "VEC3 of FLOAT",
            &[DataType::F32],
        )?;
        if let Some((i, v)) = positions
            .iter()
            .flatten()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(src.error(
                attribute("POSITION"),
                ErrorKind::NotFinite {
                    index: i / 3,
                    value: *v,
                },
            ));
        }
        let n = positions.len();
        let count = |what: &str, got: usize| -> Result<(), GltfError> {
            if got == n {
                Ok(())
            } else {
                Err(src.error(
                    attribute(what),
                    ErrorKind::Count {
                        what: what.into(),
                        got,
                        want: n,
                    },
                ))
            }
        };
        let normals: Option<Vec<[f32; 3]>> = match p.get(&gltf::Semantic::Normals) {
            Some(a) => Some(floats(
                src,
                &attribute("NORMAL"),
                &a,
                "NORMAL",
                "VEC3 of FLOAT",
                &[DataType::F32],
            )?),
            None => None,
        };
        let tangents: Option<Vec<[f32; 4]>> = match p.get(&gltf::Semantic::Tangents) {
            Some(a) => Some(floats(
                src,
                &attribute("TANGENT"),
                &a,
                "TANGENT",
                "VEC4 of FLOAT",
                &[DataType::F32],
            )?),
            None => None,
        };
        let material = p.material();
        let base = material.pbr_metallic_roughness().base_color_texture();
        let set = base.as_ref().map_or(0, |t| {
            t.texture_transform()
                .and_then(|x| x.tex_coord())
                .unwrap_or(t.tex_coord())
        });
        let uv_types = [DataType::F32, DataType::U8, DataType::U16];
        let texcoords: Option<Vec<[f32; 2]>> = match p.get(&gltf::Semantic::TexCoords(set)) {
            Some(a) => {
                let name = format!("TEXCOORD_{set}");
                let uv = floats(
                    src,
                    &attribute(&name),
                    &a,
                    "TEXCOORD",
                    "VEC2 of FLOAT or normalized UNSIGNED_BYTE or UNSIGNED_SHORT",
                    &uv_types,
                )?;
                if !matches!(a.data_type(), DataType::F32) && !a.normalized() {
                    return Err(src.error(
                        attribute(&name),
                        ErrorKind::Type {
                            what: "TEXCOORD",
                            got: format!("{:?} not normalized", a.data_type()),
                            want: "FLOAT or normalized integers",
                        },
                    ));
                }
                Some(uv)
            }
            None => None,
        };
        for (what, len) in [
            ("NORMAL", normals.as_ref().map(Vec::len)),
            ("TANGENT", tangents.as_ref().map(Vec::len)),
        ] {
            if let Some(len) = len {
                count(what, len)?;
            }
        }
        if let Some(uv) = &texcoords {
            count(&format!("TEXCOORD_{set}"), uv.len())?;
        }
        if p.get(&gltf::Semantic::Colors(0)).is_some() {
            self.warn(format!(
                "{at}: COLOR_0 is not read: farol's materials colour a part as a whole"
            ));
        }
        // Indices, and strips and fans as triangle lists.
        let raw: Vec<u32> = match p.indices() {
            Some(a) => integers::<1>(
                src,
                &format!("{at}.indices"),
                &a,
                "indices",
                "SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT",
                &[DataType::U8, DataType::U16, DataType::U32],
            )?
            .into_iter()
            .map(|[i]| i)
            .collect(),
            None => (0..n as u32).collect(),
        };
        if let Some((k, &i)) = raw.iter().enumerate().find(|(_, i)| **i as usize >= n) {
            return Err(src.error(
                format!("{at}.indices"),
                ErrorKind::Index {
                    index: i,
                    at: k,
                    vertices: n,
                },
            ));
        }
        let mut indices = match p.mode() {
            Mode::TriangleStrip => (0..raw.len().saturating_sub(2))
                .flat_map(|i| {
                    let (a, b) = if i % 2 == 0 { (1, 2) } else { (2, 1) };
                    [raw[i], raw[i + a], raw[i + b]]
                })
                .collect(),
            Mode::TriangleFan => (1..raw.len().saturating_sub(1))
                .flat_map(|i| [raw[i], raw[i + 1], raw[0]])
                .collect(),
            _ => raw,
        };
        if indices.len() % 3 != 0 {
            return Err(src.error(format!("{at}.indices"), ErrorKind::Triangles(indices.len())));
        }
        // The node's transform, baked into the vertices; a mirroring one
        // turns the winding round (the spec), so front faces stay front.
        let normal_matrix = Mat3::from_mat4(global).inverse().transpose();
        if global.determinant() < 0.0 {
            for t in indices.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
        let uv_transform = base.as_ref().and_then(|t| t.texture_transform()).map(|x| {
            let (o, r, s) = (Vec2::from(x.offset()), x.rotation(), Vec2::from(x.scale()));
            let (sin, cos) = r.sin_cos();
            // T · R · S, the extension's order, rotation as it writes it.
            Mat3::from_cols(
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(o.x, o.y, 1.0),
            ) * Mat3::from_cols(Vec3::new(cos, -sin, 0.0), Vec3::new(sin, cos, 0.0), Vec3::Z)
                * Mat3::from_scale(s)
        });
        let mut vertices: Vec<Vertex> = (0..n)
            .map(|i| {
                let mut uv = texcoords.as_ref().map_or(Vec2::ZERO, |t| Vec2::from(t[i]));
                if let Some(m) = uv_transform {
                    uv = (m * uv.extend(1.0)).truncate();
                }
                // glTF's v runs down the image from its top; farol stores
                // images bottom row first, the course's way.
                uv.y = 1.0 - uv.y;
                Vertex::new(
                    global.transform_point3(Vec3::from(positions[i])),
                    uv,
                    normals.as_ref().map_or(Vec3::ZERO, |nm| {
                        (normal_matrix * Vec3::from(nm[i])).normalize_or_zero()
                    }),
                )
            })
            .collect();
        let mut tangent_list: Option<Vec<Vec3>> = tangents.as_ref().map(|t| {
            t.iter()
                .map(|t| Mat3::from_mat4(global) * Vec3::new(t[0], t[1], t[2]))
                .map(|t| t.normalize_or_zero())
                .collect()
        });
        if tangents
            .as_ref()
            .is_some_and(|t| t.iter().any(|t| t[3] < 0.0))
        {
            self.warn(format!(
                "{at}: TANGENT has mirrored (w = −1) tangents; farol's shaders take B = cross(N, T) for all"
            ));
        }
        let mut skin = self.skin(p, &at, n, placed)?;
        if normals.is_none() {
            // The spec: flat normals where a primitive has none.
            let mut flat = Vec::with_capacity(indices.len());
            let mut flat_tangents = tangent_list
                .as_ref()
                .map(|_| Vec::with_capacity(indices.len()));
            let mut flat_skin = skin.as_ref().map(|_| Vec::with_capacity(indices.len()));
            for t in indices.chunks_exact(3) {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| vertices[i as usize]);
                let normal = (b.position - a.position)
                    .cross(c.position - a.position)
                    .normalize_or_zero();
                for &i in t {
                    let mut v = vertices[i as usize];
                    v.normal = normal;
                    flat.push(v);
                    if let (Some(out), Some(list)) = (&mut flat_tangents, &tangent_list) {
                        out.push(list[i as usize]);
                    }
                    if let (Some(out), Some(list)) = (&mut flat_skin, &skin) {
                        out.push(list[i as usize]);
                    }
                }
            }
            indices = (0..flat.len() as u32).collect();
            vertices = flat;
            tangent_list = flat_tangents;
            skin = flat_skin;
        }
        let material = self.material(&material, texcoords.is_some())?;
        let mut buffer = Buffer::new(vertices, indices)
            .map_err(|e| src.error(&at, ErrorKind::Json(e.to_string())))?;
        buffer = match tangent_list {
            Some(t) => buffer
                .with_tangents(t)
                .map_err(|e| src.error(attribute("TANGENT"), ErrorKind::Json(e.to_string())))?,
            // MikkTSpace, as glTF asks, where a normal map needs tangents.
            None if material.normal_texture().is_some() => buffer.with_computed_tangents(),
            None => buffer,
        };
        if let Some(skin) = skin {
            buffer = buffer
                .with_skin(skin)
                .map_err(|e| src.error(attribute("JOINTS_0"), ErrorKind::Json(e.to_string())))?;
        }
        self.mesh.add_buffer(Arc::new(buffer), material);
        Ok(())
    }

    /// A camera at `global`: perspective with glTF's vertical field of view
    /// (its aspect ratio follows the viewport, as farol's cameras do; an
    /// infinite far plane becomes 1000 × near), orthographic by its
    /// half-widths.
    fn camera(&mut self, at: &str, c: &gltf::Camera<'_>, global: Mat4) {
        let projection = match c.projection() {
            gltf::camera::Projection::Perspective(p) => Projection::Perspective {
                fov_y_degrees: p.yfov().to_degrees(),
                near: p.znear(),
                far: p.zfar().unwrap_or(1000.0 * p.znear()),
            },
            gltf::camera::Projection::Orthographic(o) => {
                Projection::Matrix(farol_core::glam::camera::rh::proj::opengl::orthographic(
                    -o.xmag(),
                    o.xmag(),
                    -o.ymag(),
                    o.ymag(),
                    o.znear(),
                    o.zfar(),
                ))
            }
        };
        let (_, rotation, position) = global.to_scale_rotation_translation();
        self.mapping.push(format!(
            "{at}: cameras[{}] {:?} → a camera",
            c.index(),
            c.name().unwrap_or("")
        ));
        self.cameras.push(crate::PlacedCamera {
            name: c
                .name()
                .map_or_else(|| format!("cameras[{}]", c.index()), str::to_owned),
            projection,
            transform: Transform {
                position,
                rotation: rotation.normalize(),
                scale: Vec3::ONE,
            },
        });
    }

    /// A `KHR_lights_punctual` light at `global`: its colour × intensity
    /// (the course's lights have no units), its range as farol's range,
    /// cone angles in degrees, shining along the node's −Z.
    fn light(
        &mut self,
        at: &str,
        l: &gltf::khr_lights_punctual::Light<'_>,
        global: Mat4,
    ) -> Result<(), GltfError> {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from(l.color()) * l.intensity();
        let (_, rotation, position) = global.to_scale_rotation_translation();
        let forward = (rotation * Vec3::NEG_Z).normalize();
        let bad = |e: farol_core::LightError| {
            self.src.error(
                format!("extensions.KHR_lights_punctual.lights[{}]", l.index()),
                ErrorKind::Json(e.to_string()),
            )
        };
        let mut light = match l.kind() {
            // farol's direction is the one toward the light.
            Kind::Directional => Light::directional(-forward, color),
            Kind::Point => Light::point(color, 0.0),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => Light::spot(
                forward,
                color,
                0.0,
                inner_cone_angle.to_degrees(),
                outer_cone_angle.to_degrees(),
            )
            .map_err(bad)?,
        };
        if let (Some(r), false) = (l.range(), matches!(l.kind(), Kind::Directional)) {
            light = light.with_range(r).map_err(bad)?;
        }
        if !matches!(l.kind(), Kind::Directional) {
            self.warn(format!(
                "{at}: glTF's inverse-square falloff is not the course's formula: the light is drawn with the course's (linear attenuation 0){}",
                if l.range().is_some() { ", to its range" } else { "" }
            ));
        }
        self.mapping.push(format!(
            "{at}: KHR_lights_punctual lights[{}] {:?} → a {:?} light, colour {:?}",
            l.index(),
            l.name().unwrap_or(""),
            light.kind,
            color.to_array()
        ));
        self.lights.push(crate::PlacedLight {
            name: l
                .name()
                .map_or_else(|| format!("lights[{}]", l.index()), str::to_owned),
            light,
            position,
        });
        Ok(())
    }

    /// Each vertex's bones: from JOINTS_0 and WEIGHTS_0 (joints mapped to
    /// their bones) for a skinned mesh, its node's bone alone for a rigid
    /// one, none for a static one.
    fn skin(
        &mut self,
        p: &gltf::Primitive<'_>,
        at: &str,
        n: usize,
        placed: &Placed,
    ) -> Result<Option<Vec<VertexSkin>>, GltfError> {
        let src = self.src;
        match placed {
            Placed::Static(_) => Ok(None),
            Placed::Rigid { bone, .. } => Ok(Some(vec![
                VertexSkin {
                    indices: [*bone as i32, -1, -1, -1],
                    weights: [1.0, 0.0, 0.0, 0.0]
                };
                n
            ])),
            Placed::Skinned(joints) => {
                let (Some(j), Some(w)) = (
                    p.get(&gltf::Semantic::Joints(0)),
                    p.get(&gltf::Semantic::Weights(0)),
                ) else {
                    self.warn(format!("{at}: on a skinned node with no JOINTS_0 and WEIGHTS_0: drawn in its bind pose"));
                    return Ok(None);
                };
                if p.get(&gltf::Semantic::Joints(1)).is_some() {
                    self.warn(format!(
                        "{at}: JOINTS_1 is not read: farol skins by four bones a vertex"
                    ));
                }
                let ja = format!("{at}.attributes.JOINTS_0");
                let jv: Vec<[u32; 4]> = integers(
                    src,
                    &ja,
                    &j,
                    "JOINTS_0",
                    "VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT",
                    &[DataType::U8, DataType::U16],
                )?;
                let wa = format!("{at}.attributes.WEIGHTS_0");
                let wv: Vec<[f32; 4]> = floats(
                    src,
                    &wa,
                    &w,
                    "WEIGHTS_0",
                    "VEC4 of FLOAT or normalized UNSIGNED_BYTE or UNSIGNED_SHORT",
                    &[DataType::F32, DataType::U8, DataType::U16],
                )?;
                for (what, len) in [("JOINTS_0", jv.len()), ("WEIGHTS_0", wv.len())] {
                    if len != n {
                        return Err(src.error(
                            format!("{at}.attributes.{what}"),
                            ErrorKind::Count {
                                what: what.into(),
                                got: len,
                                want: n,
                            },
                        ));
                    }
                }
                let mut out = Vec::with_capacity(n);
                for (v, (j, w)) in jv.iter().zip(&wv).enumerate() {
                    let mut indices = [-1i32; 4];
                    for k in 0..4 {
                        if w[k] == 0.0 {
                            continue;
                        }
                        let Some(&bone) = joints.get(j[k] as usize) else {
                            return Err(src.error(
                                &ja,
                                ErrorKind::Index {
                                    index: j[k],
                                    at: v,
                                    vertices: joints.len(),
                                },
                            ));
                        };
                        indices[k] = bone as i32;
                    }
                    out.push(VertexSkin {
                        indices,
                        weights: *w,
                    });
                }
                Ok(Some(out))
            }
        }
    }

    /// farol's material for glTF material `m` (`None`: the default one).
    fn material(&mut self, m: &gltf::Material<'_>, has_uv: bool) -> Result<Material, GltfError> {
        if let Some(done) = self.materials.get(&m.index()) {
            return Ok(done.clone());
        }
        let at = m.index().map_or_else(
            || "the default material".to_owned(),
            |i| format!("materials[{i}]"),
        );
        let pbr = m.pbr_metallic_roughness();
        let mut factor = Vec4::from(pbr.base_color_factor());
        // OPAQUE ignores alpha (the factor's and the texture's); MASK cuts
        // by it (the texture's alpha kept for the test); BLEND blends.
        let (opaque, cutoff) = match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => (true, None),
            gltf::material::AlphaMode::Blend => (false, None),
            gltf::material::AlphaMode::Mask => (false, Some(m.alpha_cutoff().unwrap_or(0.5))),
        };
        if opaque {
            // OPAQUE: alpha is ignored (the spec), the texture's too.
            factor.w = 1.0;
        }
        let mut out = Material::with_color(factor);
        out.set_alpha_cutoff(cutoff);
        out.set_culling(!m.double_sided());
        out.set_lighting(!m.unlit());
        out.set_shininess(shininess_from_roughness(pbr.roughness_factor()));
        if let Some(t) = pbr.base_color_texture() {
            if has_uv {
                let pixels = self.pixels(
                    &t.texture(),
                    opaque,
                    &format!("{at}.pbrMetallicRoughness.baseColorTexture"),
                )?;
                out.set_texture(pixels.map(TextureSource::Pixels));
                out.set_sampler(sampler_of(&t.texture()));
            } else {
                self.warn(format!(
                    "{at}: the base colour texture has no TEXCOORD to read it by: not drawn"
                ));
            }
        }
        if let Some(n) = m.normal_texture() {
            let base_set = pbr
                .base_color_texture()
                .map_or(n.tex_coord(), |t| t.tex_coord());
            if !has_uv || n.tex_coord() != base_set {
                self.warn(format!(
                    "{at}: the normal texture reads TEXCOORD_{}, not the base colour's: not drawn",
                    n.tex_coord()
                ));
            } else {
                out.set_normal_scale(n.scale());
                let pixels = self.pixels(&n.texture(), true, &format!("{at}.normalTexture"))?;
                out.set_normal_texture(pixels.map(Into::into));
                out.set_normal_sampler(sampler_of(&n.texture()));
            }
        }
        if pbr.metallic_roughness_texture().is_some() {
            self.warn(format!(
                "{at}: the metallic-roughness texture is not read: its factors give the shininess"
            ));
        }
        if m.emissive_texture().is_some() || m.emissive_factor() != [0.0; 3] {
            self.warn(format!("{at}: emission is not drawn"));
        }
        if m.occlusion_texture().is_some() {
            self.warn(format!("{at}: the occlusion texture is not drawn"));
        }
        self.mapping.push(format!(
            "{at} {:?} → colour {:?}, shininess {} (roughness {}), {}, culling {}, lighting {}",
            m.name().unwrap_or(""),
            factor.to_array(),
            out.shininess(),
            pbr.roughness_factor(),
            match cutoff {
                Some(c) => format!("MASK (cut-off {c})"),
                None if opaque => "OPAQUE".to_owned(),
                None => "BLEND (alpha)".to_owned(),
            },
            out.culling(),
            out.lighting()
        ));
        self.materials.insert(m.index(), out.clone());
        Ok(out)
    }

    /// The decoded image of texture `t` (alpha forced to 1 when `opaque`;
    /// its sampler is [`sampler_of`]'s);
    /// `None`, with a warning, when it does not decode.
    fn pixels(
        &mut self,
        t: &gltf::Texture<'_>,
        opaque: bool,
        at: &str,
    ) -> Result<Option<Arc<Pixels>>, GltfError> {
        let image = t.source();
        let key = (image.index(), opaque);
        if let Some(done) = self.images.get(&key) {
            return Ok(done.clone());
        }
        let bytes = self.src.image_bytes(&image)?;
        let name = format!("{}: images[{}]", self.src.file.display(), image.index());
        let pixels = match Pixels::decode(name, &bytes, opaque) {
            Ok(p) => Some(Arc::new(p)),
            Err(e) => {
                self.warn(format!("{at}: {e}; drawn untextured"));
                None
            }
        };
        self.images.insert(key, pixels.clone());
        Ok(pixels)
    }
}

/// A texture's sampler as farol's: wrap modes as they are; an absent
/// `magFilter` linear and an absent `minFilter` the course's
/// `LINEAR_MIPMAP_LINEAR` (the spec leaves both to the implementation);
/// `NEAREST` and `LINEAR` minification read level 0 alone.
pub(crate) fn sampler_of(t: &gltf::Texture<'_>) -> Sampler {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let s = t.sampler();
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let (min, mipmap) = match s.min_filter() {
        None | Some(MinFilter::LinearMipmapLinear) => (Filter::Linear, Some(Filter::Linear)),
        Some(MinFilter::Nearest) => (Filter::Nearest, None),
        Some(MinFilter::Linear) => (Filter::Linear, None),
        Some(MinFilter::NearestMipmapNearest) => (Filter::Nearest, Some(Filter::Nearest)),
        Some(MinFilter::LinearMipmapNearest) => (Filter::Linear, Some(Filter::Nearest)),
        Some(MinFilter::NearestMipmapLinear) => (Filter::Nearest, Some(Filter::Linear)),
    };
    Sampler {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        mag: match s.mag_filter() {
            Some(MagFilter::Nearest) => Filter::Nearest,
            None | Some(MagFilter::Linear) => Filter::Linear,
        },
        min,
        mipmap,
    }
}
