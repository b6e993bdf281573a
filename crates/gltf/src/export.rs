//! A farol mesh written as a binary glTF (`.glb`): what a student takes
//! from the course's files into Blender.
//!
//! | farol | glTF |
//! |---|---|
//! | each part | a primitive of one mesh, on one node |
//! | positions, normals, texture coordinates, tangents | POSITION, NORMAL, TEXCOORD_0 (`v` → `1 − v`), TANGENT (`w = 1`) |
//! | the colour, the texture | `baseColorFactor`, `baseColorTexture` (the image file's bytes, or pixels as PNG) |
//! | the textures' samplers | `samplers` (wrap modes and filters, every field written) |
//! | the normal map, its scale | `normalTexture`, its `scale` |
//! | shininess | roughness, the inverse of [`crate::shininess_from_roughness`] |
//! | a transparent material, an alpha mask | alphaMode BLEND, MASK with its `alphaCutoff` (else OPAQUE) |
//! | culling off / lighting off | `doubleSided` / `KHR_materials_unlit` |
//! | the skeleton | a node per bone (its first keys as its rest pose), a skin of them all with the inverse poses, one animation of every track with more than one key (frames at the skeleton's rate, the course's 16 a second unless it says) |
//!
//! What glTF cannot say is left out, each with a warning: cube maps and
//! render targets, the add and multiply blends, depth writes off, the
//! refraction coefficient.

use std::path::Path;

use farol_core::glam::{Quat, Vec3};
use farol_core::{BlendMode, Filter, Image2D, Mesh, Sampler, TextureSource, Wrap};
use serde_json::{Value, json};

/// A mesh could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{what}: {reason}")]
pub struct ExportError {
    /// What was being written.
    pub what: String,
    /// Why it failed.
    pub reason: String,
}

/// The roughness whose shininess ([`crate::shininess_from_roughness`]) is
/// `shininess`: `α² = 2/(s + 2)`, roughness `= α^½`.
pub fn roughness_from_shininess(shininess: u8) -> f32 {
    if shininess == 255 {
        return 0.0;
    }
    (2.0 / (f32::from(shininess) + 2.0)).powf(0.25)
}

#[derive(Default)]
struct Writer {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
    /// Each distinct sampler once, in `samplers`' order.
    samplers: Vec<Sampler>,
    warnings: Vec<String>,
}

impl Writer {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    fn floats(
        &mut self,
        data: &[f32],
        ty: &str,
        n: usize,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let mut a =
            json!({"bufferView": view, "componentType": 5126, "count": data.len() / n, "type": ty});
        if bounds {
            let (mut lo, mut hi) = (vec![f32::MAX; n], vec![f32::MIN; n]);
            for e in data.chunks_exact(n) {
                for k in 0..n {
                    lo[k] = lo[k].min(e[k]);
                    hi[k] = hi[k].max(e[k]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn warn(&mut self, w: String) {
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }

    /// The texture of an image read through `sampler`: a file's bytes (PNG
    /// and JPEG as they are, another format as PNG) or pixels as PNG.
    fn texture(
        &mut self,
        image: farol_core::ImageRef<'_>,
        sampler: Sampler,
    ) -> Result<usize, ExportError> {
        let err = |reason: String| ExportError {
            what: image.name().into_owned(),
            reason,
        };
        let (bytes, mime) = match image.path() {
            Some(path) => {
                let ext = path
                    .extension()
                    .and_then(|e| e.to_str())
                    .unwrap_or("")
                    .to_ascii_lowercase();
                match ext.as_str() {
                    "png" => (
                        std::fs::read(path).map_err(|e| err(e.to_string()))?,
                        "image/png",
                    ),
                    "jpg" | "jpeg" => (
                        std::fs::read(path).map_err(|e| err(e.to_string()))?,
                        "image/jpeg",
                    ),
                    _ => (
                        png(&image.load().map_err(|e| err(e.to_string()))?)?,
                        "image/png",
                    ),
                }
            }
            None => (
                png(&image.load().map_err(|e| err(e.to_string()))?)?,
                "image/png",
            ),
        };
        let view = self.view(&bytes, None);
        self.images
            .push(json!({"bufferView": view, "mimeType": mime}));
        let at = match self.samplers.iter().position(|&s| s == sampler) {
            Some(at) => at,
            None => {
                self.samplers.push(sampler);
                self.samplers.len() - 1
            }
        };
        self.textures
            .push(json!({"source": self.images.len() - 1, "sampler": at}));
        Ok(self.textures.len() - 1)
    }
}

/// Pixels stored bottom row first as a PNG, top row first.
fn png(bottom_up: &image::RgbaImage) -> Result<Vec<u8>, ExportError> {
    let top_down = image::imageops::flip_vertical(bottom_up);
    let mut out = std::io::Cursor::new(Vec::new());
    top_down
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| ExportError {
            what: "an image".into(),
            reason: e.to_string(),
        })?;
    Ok(out.into_inner())
}

/// `mesh` as a `.glb`'s bytes, and what was left out (warnings).
pub fn to_glb(mesh: &Mesh) -> Result<(Vec<u8>, Vec<String>), ExportError> {
    let mut w = Writer::default();
    // A skinned mesh's vertices all follow its joints: the parts without
    // bone influences go on a mesh and node of their own.
    let (mut skinned, mut fixed) = (Vec::new(), Vec::new());
    let mut materials = Vec::new();
    for (i, part) in mesh.parts.iter().enumerate() {
        let primitives = if mesh.skeleton.is_some() && part.buffer.skin().is_some() {
            &mut skinned
        } else {
            &mut fixed
        };
        let b = &part.buffer;
        let v = b.vertices();
        let positions: Vec<f32> = v.iter().flat_map(|v| v.position.to_array()).collect();
        let normals: Vec<f32> = v
            .iter()
            .flat_map(|v| v.normal.normalize_or_zero().to_array())
            .collect();
        let uvs: Vec<f32> = v
            .iter()
            .flat_map(|v| [v.texcoord.x, 1.0 - v.texcoord.y])
            .collect();
        let mut attributes = json!({
            "POSITION": w.floats(&positions, "VEC3", 3, Some(34962), true),
            "NORMAL": w.floats(&normals, "VEC3", 3, Some(34962), false),
            "TEXCOORD_0": w.floats(&uvs, "VEC2", 2, Some(34962), false),
        });
        if let Some(t) = b.tangents() {
            let t: Vec<f32> = t
                .iter()
                .flat_map(|t| {
                    let t = t.normalize_or_zero();
                    [t.x, t.y, t.z, 1.0]
                })
                .collect();
            attributes["TANGENT"] = json!(w.floats(&t, "VEC4", 4, Some(34962), false));
        }
        if let Some(skin) = b.skin() {
            // A slot of no weight names joint 0 (the validator's rule).
            let joints: Vec<u8> = skin
                .iter()
                .flat_map(|s| {
                    std::array::from_fn::<u16, 4, _>(|k| {
                        if s.weights[k] > 0.0 {
                            u16::try_from(s.indices[k]).unwrap_or(0)
                        } else {
                            0
                        }
                    })
                })
                .flat_map(u16::to_le_bytes)
                .collect();
            let weights: Vec<f32> = skin
                .iter()
                .flat_map(|s| {
                    std::array::from_fn::<f32, 4, _>(|k| {
                        if s.indices[k] < 0 { 0.0 } else { s.weights[k] }
                    })
                })
                .collect();
            let view = w.view(&joints, Some(34962));
            w.accessors.push(json!({"bufferView": view, "componentType": 5123, "count": skin.len(), "type": "VEC4"}));
            attributes["JOINTS_0"] = json!(w.accessors.len() - 1);
            attributes["WEIGHTS_0"] = json!(w.floats(&weights, "VEC4", 4, Some(34962), false));
        }
        let indices: Vec<u8> = b.indices().iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = w.view(&indices, Some(34963));
        w.accessors.push(json!({"bufferView": view, "componentType": 5125, "count": b.indices().len(), "type": "SCALAR"}));
        primitives.push(
            json!({"attributes": attributes, "indices": w.accessors.len() - 1, "material": i}),
        );
        // Its material.
        let m = &part.material;
        let mut pbr = json!({
            "baseColorFactor": m.color().to_array(),
            "metallicFactor": 0.0,
            "roughnessFactor": roughness_from_shininess(m.shininess()),
        });
        match m.texture() {
            None => {}
            Some(TextureSource::Image(_) | TextureSource::Pixels(_)) => {
                if let Some(image) = m.image() {
                    pbr["baseColorTexture"] = json!({"index": w.texture(image, m.sampler())?});
                }
            }
            Some(_) => w.warn(format!(
                "parts[{i}]: a cube map or render target as the colour texture is left out"
            )),
        }
        let mut material = json!({"pbrMetallicRoughness": pbr, "doubleSided": !m.culling(),
            "alphaMode": if m.is_transparent() { "BLEND" } else { "OPAQUE" }});
        if let Some(cutoff) = m.alpha_cutoff() {
            material["alphaMode"] = json!("MASK");
            material["alphaCutoff"] = json!(cutoff);
        }
        if let Some(n) = m.normal_texture() {
            let image = match n {
                Image2D::File(p) => farol_core::ImageRef::File(p),
                Image2D::Pixels(p) => farol_core::ImageRef::Pixels(p),
            };
            material["normalTexture"] = json!({"index": w.texture(image, m.normal_sampler())?,
                                               "scale": m.normal_scale()});
        }
        if !m.lighting() {
            material["extensions"] = json!({"KHR_materials_unlit": {}});
        }
        if m.blend() != BlendMode::Alpha {
            w.warn(format!(
                "parts[{i}]: the {:?} blend has no glTF form: written as alpha",
                m.blend()
            ));
        }
        if !m.depth_write() {
            w.warn(format!(
                "parts[{i}]: depth writes off have no glTF form: left out"
            ));
        }
        if m.reflect_texture().is_some() || m.refract_texture().is_some() {
            w.warn(format!(
                "parts[{i}]: reflection and refraction cube maps have no glTF form: left out"
            ));
        }
        materials.push(material);
    }
    let mut nodes = Vec::new();
    let mut meshes = Vec::new();
    for primitives in [skinned, fixed] {
        if !primitives.is_empty() {
            nodes.push(json!({"mesh": meshes.len(), "name": "mesh"}));
            meshes.push(json!({"primitives": primitives}));
        }
    }
    let skinned_node =
        mesh.skeleton.is_some() && mesh.parts.iter().any(|p| p.buffer.skin().is_some());
    let mut roots: Vec<usize> = (0..nodes.len()).collect();
    let mut skins = Vec::new();
    let mut animations = Vec::new();
    if let Some(s) = &mesh.skeleton {
        let fps = s.fps.unwrap_or(farol_core::DEFAULT_FPS);
        let first = nodes.len();
        let index_of = |name: &str| s.bones.iter().position(|b| b.name == name);
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); s.bones.len()];
        for (i, b) in s.bones.iter().enumerate() {
            match b.parent.as_deref().and_then(index_of) {
                Some(p) => children[p].push(first + i),
                None => roots.push(first + i),
            }
        }
        let mut channels = Vec::new();
        let mut samplers = Vec::new();
        for (i, b) in s.bones.iter().enumerate() {
            let t = b.positions.first().map_or(Vec3::ZERO, |k| k.value);
            let r = b
                .rotations
                .first()
                .map_or(Quat::IDENTITY, |k| k.value)
                .normalize();
            let sc = b.scales.first().map_or(Vec3::ONE, |k| k.value);
            let mut node = json!({"name": b.name, "translation": t.to_array(), "rotation": r.to_array(), "scale": sc.to_array()});
            if !children[i].is_empty() {
                node["children"] = json!(children[i]);
            }
            nodes.push(node);
            let mut track = |path: &str,
                             times: Vec<f32>,
                             values: Vec<f32>,
                             ty: &str,
                             n: usize,
                             w: &mut Writer| {
                if times.len() < 2 {
                    return;
                }
                let input = w.floats(&times, "SCALAR", 1, None, true);
                let output = w.floats(&values, ty, n, None, false);
                samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
                channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": first + i, "path": path}}));
            };
            track(
                "translation",
                b.positions.iter().map(|k| k.frame / fps).collect(),
                b.positions
                    .iter()
                    .flat_map(|k| k.value.to_array())
                    .collect(),
                "VEC3",
                3,
                &mut w,
            );
            track(
                "rotation",
                b.rotations.iter().map(|k| k.frame / fps).collect(),
                b.rotations
                    .iter()
                    .flat_map(|k| k.value.normalize().to_array())
                    .collect(),
                "VEC4",
                4,
                &mut w,
            );
            track(
                "scale",
                b.scales.iter().map(|k| k.frame / fps).collect(),
                b.scales.iter().flat_map(|k| k.value.to_array()).collect(),
                "VEC3",
                3,
                &mut w,
            );
        }
        let ibm: Vec<f32> = s
            .bones
            .iter()
            .flat_map(|b| b.inverse_pose.to_cols_array())
            .collect();
        let ibm = w.floats(&ibm, "MAT4", 16, None, false);
        skins.push(json!({"joints": (first..first + s.bones.len()).collect::<Vec<_>>(), "inverseBindMatrices": ibm}));
        if skinned_node {
            nodes[0]["skin"] = json!(0);
        }
        if !channels.is_empty() {
            // The course's last frame and rate, for the way back to .msh.xml.
            animations.push(
                json!({"name": "animation", "channels": channels, "samplers": samplers,
                "extras": {"farol": {"lastFrame": s.last_frame, "fps": fps}}}),
            );
        }
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "farol"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": w.accessors,
        "bufferViews": w.views,
        "buffers": [{"byteLength": w.bin.len()}],
    });
    if !w.images.is_empty() {
        doc["images"] = json!(w.images);
        doc["textures"] = json!(w.textures);
        doc["samplers"] = json!(
            w.samplers
                .iter()
                .map(|&s| sampler_json(s))
                .collect::<Vec<_>>()
        );
    }
    if !skins.is_empty() {
        doc["skins"] = json!(skins);
    }
    if !animations.is_empty() {
        doc["animations"] = json!(animations);
    }
    if mesh.parts.iter().any(|p| !p.material.lighting()) {
        doc["extensionsUsed"] = json!(["KHR_materials_unlit"]);
    }
    let mut json = serde_json::to_vec(&doc).map_err(|e| ExportError {
        what: "the JSON".into(),
        reason: e.to_string(),
    })?;
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = std::mem::take(&mut w.bin);
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let total = u32::try_from(total).map_err(|_| ExportError {
        what: "the GLB".into(),
        reason: format!("{total} bytes, past GLB's 4 GiB"),
    })?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend(total.to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(&json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(&bin);
    Ok((out, w.warnings))
}

/// Writes `mesh` to `path` as a `.glb`; returns what was left out.
pub fn write_glb(mesh: &Mesh, path: &Path) -> Result<Vec<String>, ExportError> {
    let (bytes, warnings) = to_glb(mesh)?;
    std::fs::write(path, bytes).map_err(|e| ExportError {
        what: path.display().to_string(),
        reason: e.to_string(),
    })?;
    Ok(warnings)
}

/// A sampler as glTF writes one (its GL enums), every field given.
fn sampler_json(s: Sampler) -> Value {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 10497,
        Wrap::MirroredRepeat => 33648,
        Wrap::ClampToEdge => 33071,
    };
    let min = match (s.min, s.mipmap) {
        (Filter::Nearest, None) => 9728,
        (Filter::Linear, None) => 9729,
        (Filter::Nearest, Some(Filter::Nearest)) => 9984,
        (Filter::Linear, Some(Filter::Nearest)) => 9985,
        (Filter::Nearest, Some(Filter::Linear)) => 9986,
        (Filter::Linear, Some(Filter::Linear)) => 9987,
    };
    let mag = match s.mag {
        Filter::Nearest => 9728,
        Filter::Linear => 9729,
    };
    json!({"magFilter": mag, "minFilter": min, "wrapS": wrap(s.wrap_u), "wrapT": wrap(s.wrap_v)})
}
