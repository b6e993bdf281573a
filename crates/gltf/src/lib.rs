//! # farol-gltf
//!
//! glTF 2.0, what Blender exports and every engine loads, into farol's
//! [`Mesh`]: `.gltf` with embedded or external buffers and images, and
//! `.glb`. Every length in the file is checked before it is trusted, and
//! anything wrong is a [`GltfError`] naming the file and the JSON path.
//!
//! What maps to what (`farol info FILE.glb` shows it for a file):
//!
//! | glTF | farol |
//! |---|---|
//! | the scene's nodes, with [`Options::nodes`] | an entity per node ([`Imported::nodes`], [`Imported::spawn`]), its own transform and mesh, parented as in the file; where the file has skins or an animation, or a node no translation, rotation and positive scale holds, baked as below |
//! | the scene's nodes | one mesh, each node's global transform baked into its parts' vertices (a mirroring one turns the winding round) |
//! | triangles, strips, fans | triangle lists; points and lines are an error naming the mode |
//! | POSITION, NORMAL, TEXCOORD_n, TANGENT | vertices (every component type, normalized integers, sparse accessors, accessors with no view); no NORMAL: flat normals, as the spec asks |
//! | `baseColorFactor` × `baseColorTexture` | the colour × the texture (`KHR_texture_transform` applied to the UVs) |
//! | `normalTexture` | the normal map (MikkTSpace tangents where the file has none) |
//! | alphaMode OPAQUE / BLEND / MASK | alpha forced to 1 / the course's alpha blend / [`farol_core::Material::alpha_cutoff`], a discard on every renderer |
//! | `doubleSided` | culling off |
//! | `KHR_materials_unlit` | lighting off |
//! | roughness | shininess, by [`shininess_from_roughness`] |
//! | skins, animations (LINEAR, STEP, CUBICSPLINE) | the Practice 9 skeleton, keys at [`FPS`] frames a second |
//! | `KHR_lights_punctual`, cameras | [`Imported::lights`], [`Imported::cameras`] |
//!
//! Not read yet, each with one warning: morph targets (the base pose),
//! samplers other than repeat-trilinear, emission, occlusion, the
//! metallic-roughness texture, vertex colours. Draco, meshopt and quantized
//! geometry are an error naming the extension; another extension is an
//! error when the file requires it, a warning when it only uses it. The
//! whole table, each row with its test: `docs/gltf.md`.
//!
//! glTF's UVs have their origin at the image's top left; farol stores
//! images bottom row first as the course does, so `v` becomes `1 − v`.
//! Colours and textures are drawn as they are, with no sRGB conversion
//! (farol's target is RGBA8 UNORM, the course's).
//!
//! ```
//! // A triangle, its buffer a data: URI.
//! use base64::Engine;
//! let mut bytes = Vec::new();
//! for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
//!     bytes.extend(v.to_le_bytes());
//! }
//! let uri = base64::engine::general_purpose::STANDARD.encode(&bytes);
//! let json = format!(r#"{{"asset": {{"version": "2.0"}}, "scene": 0,
//!     "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0, "translation": [0, 0, -2]}}],
//!     "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
//!     "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
//!         "min": [0, 0, 0], "max": [1, 1, 0]}}],
//!     "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
//!     "buffers": [{{"byteLength": 36, "uri": "data:application/octet-stream;base64,{uri}"}}]}}"#);
//! let file = std::path::Path::new("triangle.gltf");
//! let imported = farol_gltf::parse(file, json.as_bytes(), None)?;
//! assert_eq!(imported.mesh.vertex_count(), 3);
//! assert_eq!(imported.mesh.parts[0].buffer.vertices()[1].position.z, -2.0);
//! // A mistake names the file and the JSON path.
//! let bad = json.replace(r#""count": 3"#, r#""count": 4"#);
//! let e = farol_gltf::parse(file, bad.as_bytes(), None).unwrap_err().to_string();
//! assert!(e.starts_with("triangle.gltf: meshes[0].primitives[0].attributes.POSITION (accessors[0])"), "{e}");
//! # Ok::<(), farol_gltf::GltfError>(())
//! ```

mod accessor;
mod error;
mod export;
mod import;
mod rig;
mod source;

use std::path::Path;

use farol_core::Mesh;
use farol_core::glam::Mat4;

pub use accessor::MAX_ELEMENTS;
pub use error::{ErrorKind, GltfError};
pub use export::{ExportError, roughness_from_shininess, to_glb, write_glb};
pub use import::{REFUSED_EXTENSIONS, SUPPORTED_EXTENSIONS, shininess_from_roughness};
pub use rig::FPS;
pub use source::MAX_FILE_BYTES;

/// A `KHR_lights_punctual` light where its node puts it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedLight {
    /// The light's name (or `lights[i]`).
    pub name: String,
    /// The light, in farol's terms.
    pub light: farol_core::Light,
    /// Its node's world position.
    pub position: farol_core::glam::Vec3,
}

/// A camera where its node puts it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedCamera {
    /// The camera's name (or `cameras[i]`).
    pub name: String,
    /// Its projection (a perspective's aspect follows the viewport).
    pub projection: farol_core::Projection,
    /// Its node's world position and orientation (looking along −Z).
    pub transform: farol_core::Transform,
}

/// A node of the scene as an entity holds it ([`Options::nodes`]).
#[derive(Debug, Clone)]
pub struct Node {
    /// Its name, or `nodes[i]`.
    pub name: String,
    /// Its parent's place in [`Imported::nodes`] (`None`: a root of the
    /// scene or node chosen).
    pub parent: Option<usize>,
    /// Its translation, rotation and scale, in its parent's space (a root's
    /// with its ancestors' above the chosen node).
    pub transform: farol_core::Transform,
    /// Its primitives, in its own space (`None`: a node without a mesh).
    pub mesh: Option<farol_core::Mesh>,
}

/// A glTF file as farol draws it.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The scene's meshes as one mesh, in node order, each node's global
    /// transform baked in; empty when the nodes came as [`Imported::nodes`].
    pub mesh: Mesh,
    /// With [`Options::nodes`], for a file without skins or animation
    /// whose every node is a translation, rotation and positive scale: its
    /// nodes, parents first, each with its own transform and mesh (the
    /// hierarchy kept: [`Imported::spawn`] makes them entities). Else
    /// empty, and the nodes are baked into [`Imported::mesh`] (the mapping
    /// says why).
    pub nodes: Vec<Node>,
    /// The scene's lights (`KHR_lights_punctual`), in node order.
    pub lights: Vec<PlacedLight>,
    /// The scene's cameras, in node order.
    pub cameras: Vec<PlacedCamera>,
    /// What was not read or was changed, each once (also logged).
    pub warnings: Vec<String>,
    /// One line per node and material: what it became.
    pub mapping: Vec<String>,
}

/// Whether `path` names a glTF file (`.gltf` or `.glb`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// What to take from a file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Options {
    /// The scene or node: a name, or `scenes[i]` / `nodes[i]` (default: the
    /// file's default scene, else its first).
    pub part: Option<String>,
    /// The animation: a name, or its index (default: the first).
    pub animation: Option<String>,
    /// The nodes as entities ([`Imported::nodes`]) where the file allows,
    /// instead of one baked mesh.
    pub nodes: bool,
}

impl Imported {
    /// Adds the file to `world` under a new root entity named `name`,
    /// placed by `transform`: one entity per node ([`Imported::nodes`]), a
    /// model where it has a mesh and an empty entity where not, each
    /// parented as in the file ([`farol_core::World::set_parent`]); or, for
    /// a baked file, one model of [`Imported::mesh`]. Returns the root, and
    /// the model entities in node order.
    pub fn spawn(
        &self,
        world: &mut farol_core::World,
        name: &str,
        transform: farol_core::Transform,
    ) -> (farol_core::EntityId, Vec<farol_core::EntityId>) {
        use farol_core::{Entity, EntityKind};
        let root = world.add(Entity::new(name, EntityKind::Empty).with_transform(transform));
        let mut models = Vec::new();
        if self.nodes.is_empty() {
            let id = world.add(Entity::model(name, std::sync::Arc::new(self.mesh.clone())));
            // Both ids were just added: this cannot be refused.
            let _ = world.set_parent(id, Some(root));
            models.push(id);
            return (root, models);
        }
        let mut ids: Vec<farol_core::EntityId> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let entity = match &node.mesh {
                Some(mesh) => Entity::model(&node.name, std::sync::Arc::new(mesh.clone())),
                None => Entity::new(&node.name, EntityKind::Empty),
            };
            let id = world.add(entity.with_transform(node.transform));
            // Parents come first, so every parent's id is made.
            let parent = node
                .parent
                .and_then(|p| ids.get(p).copied())
                .unwrap_or(root);
            let _ = world.set_parent(id, Some(parent));
            if node.mesh.is_some() {
                models.push(id);
            }
            ids.push(id);
        }
        (root, models)
    }
}

/// Loads `path` (`.gltf` or `.glb`): its default scene (or its first), or
/// the scene or node named `part` (a name, or `scenes[i]` / `nodes[i]`),
/// with its first animation.
pub fn load(path: &Path, part: Option<&str>) -> Result<Imported, GltfError> {
    load_with(
        path,
        &Options {
            part: part.map(str::to_owned),
            ..Options::default()
        },
    )
}

/// [`load`] with the scene or node and the animation chosen.
pub fn load_with(path: &Path, options: &Options) -> Result<Imported, GltfError> {
    let bytes = source::read_file(path, "file", path)?;
    parse_with(path, &bytes, options)
}

/// [`load`] of a file's contents `bytes`; `file` names it in errors and is
/// where external buffers and images are found beside.
pub fn parse(file: &Path, bytes: &[u8], part: Option<&str>) -> Result<Imported, GltfError> {
    parse_with(
        file,
        bytes,
        &Options {
            part: part.map(str::to_owned),
            ..Options::default()
        },
    )
}

/// [`parse`] with the scene or node and the animation chosen.
pub fn parse_with(file: &Path, bytes: &[u8], options: &Options) -> Result<Imported, GltfError> {
    let part = options.part.as_deref();
    let src = source::parse(file, bytes)?;
    let mut import = import::Import::new(&src)?;
    let doc = &src.document;
    let roots: Vec<(gltf::Node<'_>, Mat4)> = match part {
        None => match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(scene) => scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect(),
            // No scene: every root node (those no node names as a child).
            None => {
                let parent = rig::parents(doc);
                doc.nodes()
                    .filter(|n| parent[n.index()].is_none())
                    .map(|n| (n, Mat4::IDENTITY))
                    .collect()
            }
        },
        Some(name) => {
            let indexed = |prefix: &str| {
                name.strip_prefix(prefix)
                    .and_then(|r| r.strip_suffix(']'))
                    .and_then(|i| i.parse::<usize>().ok())
            };
            if let Some(scene) = doc
                .scenes()
                .find(|s| s.name() == Some(name) || indexed("scenes[") == Some(s.index()))
            {
                scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect()
            } else if let Some(node) = doc
                .nodes()
                .find(|n| n.name() == Some(name) || indexed("nodes[") == Some(n.index()))
            {
                // The node where its parents put it.
                vec![(node.clone(), parent_transform(doc, node.index()))]
            } else {
                return Err(source::error(
                    file,
                    "scenes, nodes",
                    ErrorKind::NoSuchPart(name.into()),
                ));
            }
        }
    };
    // The skins of the meshes drawn, and the animation chosen.
    let mut skins: Vec<gltf::Skin<'_>> = Vec::new();
    let mut stack: Vec<gltf::Node<'_>> = roots.iter().map(|(n, _)| n.clone()).collect();
    let mut seen = vec![false; doc.nodes().len()];
    while let Some(n) = stack.pop() {
        if std::mem::replace(&mut seen[n.index()], true) {
            continue;
        }
        if let Some(s) = n.skin().filter(|_| n.mesh().is_some())
            && !skins.iter().any(|k| k.index() == s.index())
        {
            skins.push(s);
        }
        stack.extend(n.children());
    }
    let animation = rig::animation(&src, options.animation.as_deref())?;
    let rig = rig::build(&src, &skins, animation.as_ref())?;
    if let Some(a) = &animation {
        import.mapping.push(format!(
            "animations[{}] {:?} → the skeleton's keys, {} channel(s), {:.3} s ({} animation(s) in the file)",
            a.index(),
            a.name().unwrap_or(""),
            a.channels().count(),
            rig.as_ref().map_or(0.0, |r| r.skeleton.last_frame as f32 / r.skeleton.fps.unwrap_or(rig::FPS)),
            doc.animations().count()
        ));
    }
    for s in &skins {
        import.mapping.push(format!(
            "skins[{}] {:?} → {} joint(s) as bones",
            s.index(),
            s.name().unwrap_or(""),
            s.joints().count()
        ));
    }
    import.nodes(roots, rig.as_ref(), options.nodes)?;
    for w in &import.warnings {
        log::warn!("{}: {w}", file.display());
    }
    Ok(Imported {
        mesh: import.mesh,
        nodes: import.node_table,
        lights: import.lights,
        cameras: import.cameras,
        warnings: import.warnings,
        mapping: import.mapping,
    })
}

/// The product of node `index`'s ancestors' transforms (identity for a
/// root).
fn parent_transform(doc: &gltf::Document, index: usize) -> Mat4 {
    let parent = rig::parents(doc);
    let nodes: Vec<_> = doc.nodes().collect();
    let mut m = Mat4::IDENTITY;
    let mut at = parent[index];
    let mut steps = 0;
    while let Some(p) = at {
        m = Mat4::from_cols_array_2d(&nodes[p].transform().matrix()) * m;
        at = parent[p];
        steps += 1;
        if steps > nodes.len() {
            break;
        }
    }
    m
}
