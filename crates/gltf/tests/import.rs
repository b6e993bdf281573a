//! glTF files these tests write themselves: one per feature of the mapping,
//! and one per kind of bad input. Each checks what farol made of it against
//! values computed here from the spec, not from the importer.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use base64::Engine;
use farol_core::TextureSource;
use farol_gltf::{ErrorKind, parse};
use serde_json::{Value, json};

/// A glTF under construction: one binary buffer, its views and accessors.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views
            .push(json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()}));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }
    fn accessor(
        &mut self,
        bytes: &[u8],
        component: u32,
        count: usize,
        ty: &str,
        extra: Value,
    ) -> usize {
        let view = self.view(bytes);
        let mut a =
            json!({"bufferView": view, "componentType": component, "count": count, "type": ty});
        if let (Some(a), Value::Object(extra)) = (a.as_object_mut(), extra) {
            a.extend(extra);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }
    fn vec3(&mut self, v: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = v.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in v {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        self.accessor(&bytes, 5126, v.len(), "VEC3", json!({"min": lo, "max": hi}))
    }
    fn vec2(&mut self, v: &[[f32; 2]]) -> usize {
        let bytes: Vec<u8> = v.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        self.accessor(&bytes, 5126, v.len(), "VEC2", json!({}))
    }
    fn indices_u16(&mut self, i: &[u16]) -> usize {
        let bytes: Vec<u8> = i.iter().flat_map(|f| f.to_le_bytes()).collect();
        self.accessor(&bytes, 5123, i.len(), "SCALAR", json!({}))
    }
    /// The document: `root`'s keys, with this builder's buffer (a data:
    /// URI), views and accessors.
    fn gltf(&self, root: Value) -> Value {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.bin)
        );
        let mut doc = json!({
            "asset": {"version": "2.0"},
            "buffers": [{"byteLength": self.bin.len(), "uri": uri}],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        if let (Some(d), Value::Object(root)) = (doc.as_object_mut(), root) {
            d.extend(root);
        }
        doc
    }
    /// The same document as a GLB: the buffer in its BIN chunk.
    fn glb(&self, root: Value) -> Vec<u8> {
        let mut doc = self.gltf(root);
        doc["buffers"][0].as_object_mut().unwrap().remove("uri");
        let mut json = serde_json::to_vec(&doc).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json.len() as u32).to_le_bytes());
        out.extend(0x4E4F_534Au32.to_le_bytes());
        out.extend(&json);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(0x004E_4942u32.to_le_bytes());
        out.extend(&bin);
        out
    }
}

fn file() -> &'static Path {
    Path::new("fixture.gltf")
}

fn text(doc: &Value) -> Vec<u8> {
    serde_json::to_vec(doc).unwrap()
}

/// One mesh of one primitive, under one node with `node`'s keys.
fn scene(primitive: Value, node: Value, materials: Value) -> Value {
    let mut n = json!({"mesh": 0});
    if let (Some(n), Value::Object(node)) = (n.as_object_mut(), node) {
        n.extend(node);
    }
    let mut root = json!({
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [n],
        "meshes": [{"primitives": [primitive]}],
    });
    if materials.as_array().is_some_and(|m| !m.is_empty()) {
        root["materials"] = materials;
    }
    root
}

const QUAD: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];

/// The quad's positions, normals and two triangles' indices.
fn quad(b: &mut Builder) -> (usize, usize, usize) {
    let p = b.vec3(&QUAD);
    let n = b.vec3(&[[0.0, 0.0, 1.0]; 4]);
    let i = b.indices_u16(&[0, 1, 2, 0, 2, 3]);
    (p, n, i)
}

fn with_buffer_bytes(d: &mut Value, edit: impl Fn(&mut Vec<u8>)) {
    let uri = d["buffers"][0]["uri"].as_str().unwrap().to_owned();
    let (head, data) = uri.split_once(',').unwrap();
    let mut bytes = base64::engine::general_purpose::STANDARD
        .decode(data)
        .unwrap();
    edit(&mut bytes);
    d["buffers"][0]["uri"] = json!(format!(
        "{head},{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    ));
}

/// The quad as the one primitive of one node's mesh, no material.
fn quad_scene(b: &mut Builder) -> Value {
    let (p, n, i) = quad(b);
    scene(
        json!({"attributes": {"POSITION": p, "NORMAL": n}, "indices": i}),
        json!({}),
        json!([]),
    )
}

#[test]
fn a_glb_and_the_same_gltf_give_the_same_mesh() {
    let mut b = Builder::default();
    let root = quad_scene(&mut b);
    let a = parse(file(), &text(&b.gltf(root.clone())), None).unwrap();
    let g = parse(Path::new("fixture.glb"), &b.glb(root), None).unwrap();
    assert_eq!(
        a.mesh.parts[0].buffer.vertices(),
        g.mesh.parts[0].buffer.vertices()
    );
    assert_eq!(a.mesh.parts[0].buffer.indices(), &[0, 1, 2, 0, 2, 3]);
}

#[test]
fn strips_and_fans_become_the_spec_s_triangles_and_points_and_lines_are_refused() {
    let mut b = Builder::default();
    let (p, n, _) = quad(&mut b);
    let strip = b.indices_u16(&[0, 1, 3, 2]);
    let fan = b.indices_u16(&[0, 1, 2, 3]);
    let at = |mode: u32, i: usize| json!({"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "mode": mode});
    // Strip 0 1 3 2, by the spec's rule {v_i, v_(i+1+i%2), v_(i+2−i%2)}:
    // (0 1 3), (1 2 3).
    let m = parse(
        file(),
        &text(&b.gltf(scene(at(5, strip), json!({}), json!([])))),
        None,
    )
    .unwrap();
    assert_eq!(m.mesh.parts[0].buffer.indices(), &[0, 1, 3, 1, 2, 3]);
    // Fan 0 1 2 3, by {v_(i+1), v_(i+2), v_0}: (1 2 0), (2 3 0).
    let m = parse(
        file(),
        &text(&b.gltf(scene(at(6, fan), json!({}), json!([])))),
        None,
    )
    .unwrap();
    assert_eq!(m.mesh.parts[0].buffer.indices(), &[1, 2, 0, 2, 3, 0]);
    for (mode, name) in [
        (0, "POINTS"),
        (1, "LINES"),
        (2, "LINE_LOOP"),
        (3, "LINE_STRIP"),
    ] {
        let e = parse(
            file(),
            &text(&b.gltf(scene(at(mode, fan), json!({}), json!([])))),
            None,
        )
        .unwrap_err();
        assert_eq!(e.kind, ErrorKind::Mode(name));
        assert_eq!(e.at, "meshes[0].primitives[0].mode");
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn every_component_type_is_read_by_the_spec_s_formulas() {
    let mut b = Builder::default();
    let (p, n, _) = quad(&mut b);
    // Texture coordinates as normalized bytes and shorts: c/255, c/65535.
    let uv8 = b.accessor(
        &[0, 0, 255, 0, 255, 255, 51, 102],
        5121,
        4,
        "VEC2",
        json!({"normalized": true}),
    );
    let uv16: Vec<u8> = [0u16, 0, 65535, 0, 65535, 65535, 13107, 32768]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let uv16 = b.accessor(&uv16, 5123, 4, "VEC2", json!({"normalized": true}));
    let i8 = b.accessor(&[0, 1, 2, 0, 2, 3], 5121, 6, "SCALAR", json!({}));
    let i32: Vec<u8> = [0u32, 1, 2, 0, 2, 3]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let i32 = b.accessor(&i32, 5125, 6, "SCALAR", json!({}));
    for (uv, want) in [
        (uv8, [51.0 / 255.0, 102.0 / 255.0]),
        (uv16, [13107.0 / 65535.0, 32768.0 / 65535.0]),
    ] {
        for indices in [i8, i32] {
            let prim = json!({"attributes": {"POSITION": p, "NORMAL": n, "TEXCOORD_0": uv}, "indices": indices});
            let m = parse(
                file(),
                &text(&b.gltf(scene(prim, json!({}), json!([])))),
                None,
            )
            .unwrap();
            let buffer = &m.mesh.parts[0].buffer;
            assert_eq!(buffer.indices(), &[0, 1, 2, 0, 2, 3]);
            let t = buffer.vertices()[3].texcoord;
            // v becomes 1 − v: glTF's origin is the image's top left.
            assert!(
                (t.x - want[0]).abs() < 1e-6 && (t.y - (1.0 - want[1])).abs() < 1e-6,
                "{t}"
            );
            assert_eq!(buffer.vertices()[2].texcoord.to_array(), [1.0, 0.0]);
        }
    }
    // Integers that are not normalized are not texture coordinates.
    let raw = b.accessor(&[0; 8], 5121, 4, "VEC2", json!({}));
    let prim = json!({"attributes": {"POSITION": p, "TEXCOORD_0": raw}});
    let e = parse(
        file(),
        &text(&b.gltf(scene(prim, json!({}), json!([])))),
        None,
    )
    .unwrap_err();
    assert!(e.at.contains("TEXCOORD_0"), "{e}");
}

#[test]
fn a_sparse_accessor_and_one_with_no_view_read_as_the_spec_says() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    let idx = b.view(
        &[2u16, 0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<_>>(),
    );
    let val = b.view(
        &[5.0f32, 6.0, 7.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<_>>(),
    );
    let base_view = b.accessors[p]["bufferView"].clone();
    let sparse = |base: Option<Value>| {
        let mut a = json!({"componentType": 5126, "count": 4, "type": "VEC3",
            "min": [0, 0, 0], "max": [5, 6, 7],
            "sparse": {"count": 1, "indices": {"bufferView": idx, "componentType": 5123},
                       "values": {"bufferView": val}}});
        if let Some(v) = base {
            a["bufferView"] = v;
        }
        a
    };
    b.accessors.push(sparse(Some(base_view)));
    b.accessors.push(sparse(None));
    let (on_view, zeros) = (b.accessors.len() - 2, b.accessors.len() - 1);
    for (acc, base) in [(on_view, QUAD), (zeros, [[0.0; 3]; 4])] {
        let root = scene(
            json!({"attributes": {"POSITION": acc, "NORMAL": n}, "indices": i}),
            json!({}),
            json!([]),
        );
        let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
        let got: Vec<[f32; 3]> = m.mesh.parts[0]
            .buffer
            .vertices()
            .iter()
            .map(|v| v.position.to_array())
            .collect();
        let mut want = base.to_vec();
        want[2] = [5.0, 6.0, 7.0];
        assert_eq!(got, want, "accessors[{acc}]");
    }
}

#[test]
fn node_transforms_are_baked_and_a_mirror_turns_the_winding() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    let prim = json!({"attributes": {"POSITION": p, "NORMAL": n}, "indices": i});
    // Parent: translate (10, 0, 0); child: the mesh, scaled by 2.
    let doc = json!({
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"translation": [10.0, 0.0, 0.0], "children": [1], "name": "parent"},
                  {"mesh": 0, "scale": [2.0, 2.0, 2.0], "name": "child"}],
        "meshes": [{"primitives": [prim.clone()]}],
    });
    let m = parse(file(), &text(&b.gltf(doc.clone())), None).unwrap();
    let v = m.mesh.parts[0].buffer.vertices();
    assert_eq!(v[2].position.to_array(), [12.0, 2.0, 0.0]);
    assert_eq!(m.mesh.parts[0].buffer.indices(), &[0, 1, 2, 0, 2, 3]);
    // A node by name, where its parent puts it; a name that is not there.
    let child = parse(file(), &text(&b.gltf(doc.clone())), Some("child")).unwrap();
    assert_eq!(
        child.mesh.parts[0].buffer.vertices()[2].position.to_array(),
        [12.0, 2.0, 0.0]
    );
    let e = parse(file(), &text(&b.gltf(doc)), Some("nobody")).unwrap_err();
    assert_eq!(e.kind, ErrorKind::NoSuchPart("nobody".into()));
    // A mirror (scale x by −1): the normal through the inverse transpose,
    // and each triangle's winding reversed.
    let mirrored = scene(prim, json!({"scale": [-1.0, 1.0, 1.0]}), json!([]));
    let m = parse(file(), &text(&b.gltf(mirrored)), None).unwrap();
    let buffer = &m.mesh.parts[0].buffer;
    assert_eq!(buffer.indices(), &[0, 2, 1, 0, 3, 2]);
    assert_eq!(buffer.vertices()[1].position.to_array(), [-1.0, 0.0, 0.0]);
    assert_eq!(buffer.vertices()[1].normal.to_array(), [0.0, 0.0, 1.0]);
}

#[test]
fn a_primitive_without_normals_gets_flat_ones() {
    let mut b = Builder::default();
    let p = b.vec3(&[
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ]);
    let i = b.indices_u16(&[0, 1, 2, 0, 3, 1]);
    let root = scene(
        json!({"attributes": {"POSITION": p}, "indices": i}),
        json!({}),
        json!([]),
    );
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let buffer = &m.mesh.parts[0].buffer;
    // Unwelded: three vertices a triangle, each with its face's normal.
    assert_eq!(buffer.vertices().len(), 6);
    let normals: Vec<[f32; 3]> = buffer
        .vertices()
        .iter()
        .map(|v| v.normal.to_array())
        .collect();
    assert_eq!(normals[..3], [[0.0, 0.0, 1.0]; 3]);
    // (0, 0, 1) − o × (1, 0, 0) − o: +y.
    assert_eq!(normals[3..], [[0.0, 1.0, 0.0]; 3]);
}

/// A 2 × 2 PNG: red (alpha `alpha`), green on top; blue, white below.
fn png(alpha: u8) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(2, 2, |x, y| match (x, y) {
        (0, 0) => image::Rgba([255, 0, 0, alpha]),
        (1, 0) => image::Rgba([0, 255, 0, 255]),
        (0, 1) => image::Rgba([0, 0, 255, 255]),
        _ => image::Rgba([255, 255, 255, 255]),
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn textured(b: &mut Builder, material: Value, alpha: u8) -> Value {
    let (p, n, i) = quad(b);
    let uv = b.vec2(&[[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]);
    let image = b.view(&png(alpha));
    let mut root = scene(
        json!({"attributes": {"POSITION": p, "NORMAL": n, "TEXCOORD_0": uv}, "indices": i, "material": 0}),
        json!({}),
        json!([material]),
    );
    root["images"] = json!([{"bufferView": image, "mimeType": "image/png"}]);
    root["textures"] = json!([{"source": 0}]);
    root
}

#[test]
fn materials_map_onto_the_course_s_colour_texture_states_and_shininess() {
    let mut b = Builder::default();
    let material = json!({
        "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 0.5], "baseColorTexture": {"index": 0},
                                 "roughnessFactor": 0.5},
        "normalTexture": {"index": 0, "scale": 0.4},
        "doubleSided": true, "alphaMode": "BLEND",
        "extensions": {"KHR_materials_unlit": {}},
    });
    let mut root = textured(&mut b, material, 255);
    root["extensionsUsed"] = json!(["KHR_materials_unlit"]);
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let part = &m.mesh.parts[0];
    let mat = &part.material;
    assert_eq!(mat.color().to_array(), [0.5, 0.25, 1.0, 0.5]);
    assert!(!mat.culling() && !mat.lighting() && mat.is_transparent());
    // α = 0.5² = 0.25: 2/α² − 2 = 30.
    assert_eq!(mat.shininess(), 30);
    let Some(TextureSource::Pixels(pixels)) = mat.texture() else {
        panic!("the base colour texture: {:?}", mat.texture())
    };
    // Stored bottom row first: row 0 is the PNG's second row (blue, white).
    assert_eq!(pixels.image().get_pixel(0, 0).0, [0, 0, 255, 255]);
    assert_eq!(pixels.image().get_pixel(0, 1).0, [255, 0, 0, 255]);
    assert!(
        mat.normal_texture().is_some() && part.buffer.tangents().is_some(),
        "MikkTSpace tangents for the normal map"
    );
    assert_eq!(mat.normal_scale(), 0.4);
    // Written back with its scale.
    let (glb, _) = farol_gltf::to_glb(&m.mesh).unwrap();
    let back = parse(Path::new("back.glb"), &glb, None).unwrap();
    assert_eq!(back.mesh.parts[0].material.normal_scale(), 0.4);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn opaque_ignores_alpha_and_the_default_material_is_white_and_dull() {
    let mut b = Builder::default();
    let material = json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 0.25], "baseColorTexture": {"index": 0}}});
    let root = textured(&mut b, material, 10);
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let mat = &m.mesh.parts[0].material;
    assert!(
        !mat.is_transparent(),
        "OPAQUE: the factor's and the texture's alpha are ignored"
    );
    let Some(TextureSource::Pixels(pixels)) = mat.texture() else {
        panic!("the base colour texture: {:?}", mat.texture())
    };
    assert!(pixels.image().pixels().all(|p| p.0[3] == 255));
    assert!(mat.culling() && mat.lighting());
    // No material: glTF's default, white, roughness 1 (no highlight).
    let mut b = Builder::default();
    let root = quad_scene(&mut b);
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let mat = &m.mesh.parts[0].material;
    assert_eq!((mat.color().to_array(), mat.shininess()), ([1.0; 4], 0));
    assert_eq!(farol_gltf::shininess_from_roughness(0.0), 255);
}

#[test]
fn samplers_become_the_material_s_wrap_modes_and_filters_and_are_written_back() {
    use farol_core::{Filter, Sampler, Wrap};
    let mut b = Builder::default();
    let material = json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
                          "normalTexture": {"index": 1}});
    let mut root = textured(&mut b, material, 255);
    // Texture 0: clamped along s, mirrored along t, nearest, no mipmaps;
    // texture 1: no sampler (the spec's repeat, the course's filters).
    root["samplers"] =
        json!([{"wrapS": 33071, "wrapT": 33648, "magFilter": 9728, "minFilter": 9728}]);
    root["textures"] = json!([{"source": 0, "sampler": 0}, {"source": 0}]);
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let mat = &m.mesh.parts[0].material;
    let clamped = Sampler {
        wrap_u: Wrap::ClampToEdge,
        wrap_v: Wrap::MirroredRepeat,
        mag: Filter::Nearest,
        min: Filter::Nearest,
        mipmap: None,
    };
    assert_eq!(mat.sampler(), clamped);
    assert_eq!(mat.normal_sampler(), Sampler::COURSE);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    // Every minification filter, by the spec's enums.
    for (min, expect) in [
        (9729, (Filter::Linear, None)),
        (9984, (Filter::Nearest, Some(Filter::Nearest))),
        (9985, (Filter::Linear, Some(Filter::Nearest))),
        (9986, (Filter::Nearest, Some(Filter::Linear))),
        (9987, (Filter::Linear, Some(Filter::Linear))),
    ] {
        let mut b = Builder::default();
        let material = json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}});
        let mut root = textured(&mut b, material, 255);
        root["samplers"] = json!([{"minFilter": min}]);
        root["textures"] = json!([{"source": 0, "sampler": 0}]);
        let s = parse(file(), &text(&b.gltf(root)), None)
            .unwrap()
            .mesh
            .parts[0]
            .material
            .sampler();
        assert_eq!((s.min, s.mipmap), expect, "minFilter {min}");
        assert_eq!(
            (s.mag, s.wrap_u, s.wrap_v),
            (Filter::Linear, Wrap::Repeat, Wrap::Repeat)
        );
    }
    // Written back as they were read.
    let (glb, _) = farol_gltf::to_glb(&m.mesh).unwrap();
    let back = parse(Path::new("back.glb"), &glb, None).unwrap();
    let mat = &back.mesh.parts[0].material;
    assert_eq!(
        (mat.sampler(), mat.normal_sampler()),
        (clamped, Sampler::COURSE)
    );
}

#[test]
fn the_texture_transform_moves_the_uvs_before_they_are_flipped() {
    let mut b = Builder::default();
    let material = json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "extensions": {
        "KHR_texture_transform": {"offset": [0.5, 0.25], "scale": [2.0, 3.0], "rotation": std::f32::consts::FRAC_PI_2}}}}});
    let mut root = textured(&mut b, material, 255);
    root["extensionsUsed"] = json!(["KHR_texture_transform"]);
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    // The extension's matrices, T · R · S with R's rows (cos, sin), (−sin,
    // cos): (u, v) → (sx·u·cos + sy·v·sin + ox, −sx·u·sin + sy·v·cos + oy).
    // Vertex 1 has (u, v) = (1, 1); at π/2, (3 + 0.5, −2 + 0.25) =
    // (3.5, −1.75), then v → 1 − v = 2.75.
    let t = m.mesh.parts[0].buffer.vertices()[1].texcoord;
    assert!((t.x - 3.5).abs() < 1e-5 && (t.y - 2.75).abs() < 1e-5, "{t}");
}

#[test]
fn extensions_are_read_warned_about_or_refused_by_name() {
    let mut b = Builder::default();
    let base = quad_scene(&mut b);
    let with = |key: &str, names: Value| {
        let mut doc = b.gltf(base.clone());
        doc[key] = names;
        parse(file(), &text(&doc), None)
    };
    let m = with("extensionsUsed", json!(["EXT_unknown_thing"])).unwrap();
    assert!(
        m.warnings.iter().any(|w| w.contains("EXT_unknown_thing")),
        "{:?}",
        m.warnings
    );
    // (The schema's validation names it first.)
    let e = with("extensionsRequired", json!(["EXT_unknown_thing"])).unwrap_err();
    assert!(e.at.starts_with("extensionsRequired[0]"), "{e}");
    assert!(e.to_string().contains("EXT_unknown_thing"), "{e}");
    for refused in farol_gltf::REFUSED_EXTENSIONS {
        let e = with("extensionsUsed", json!([refused])).unwrap_err();
        assert!(e.to_string().contains(refused), "{e}");
    }
}

/// A valid document's GLB, edited by `edit`: its error.
fn broken_glb(edit: impl Fn(&mut Vec<u8>)) -> farol_gltf::GltfError {
    let mut b = Builder::default();
    let root = quad_scene(&mut b);
    let mut glb = b.glb(root);
    parse(Path::new("bad.glb"), &glb, None).expect("the unedited file loads");
    edit(&mut glb);
    parse(Path::new("bad.glb"), &glb, None).expect_err("the edit is refused")
}

#[test]
fn a_truncated_glb_and_wrong_chunk_lengths_are_refused_by_the_header_or_chunk() {
    for (what, e) in [
        ("truncated", broken_glb(|g| g.truncate(g.len() - 9))),
        ("only a header", broken_glb(|g| g.truncate(10))),
        (
            "JSON chunk too long",
            broken_glb(|g| g[12..16].copy_from_slice(&u32::MAX.to_le_bytes())),
        ),
        ("version 1", broken_glb(|g| g[4] = 1)),
    ] {
        assert!(matches!(e.kind, ErrorKind::Glb(_)), "{what}: {e}");
        assert!(e.to_string().starts_with("bad.glb: GLB"), "{what}: {e}");
    }
    // The BIN chunk's length says more than the file holds (the header's
    // total still agrees with the file).
    let e = broken_glb(|g| {
        let json_len = u32::from_le_bytes(g[12..16].try_into().unwrap()) as usize;
        let bin = 20 + json_len;
        g[bin..bin + 4].copy_from_slice(&1000u32.to_le_bytes());
    });
    assert_eq!(e.at, "GLB chunk 1", "{e}");
}

/// The fixture quad's document edited by `edit`, parsed: its error.
fn broken(edit: impl Fn(&mut Value)) -> farol_gltf::GltfError {
    let mut b = Builder::default();
    let root = quad_scene(&mut b);
    let mut doc = b.gltf(root);
    parse(file(), &text(&doc), None).expect("the unedited file loads");
    edit(&mut doc);
    parse(file(), &text(&doc), None).expect_err("the edit is refused")
}

#[test]
fn bad_data_is_a_typed_error_naming_the_json_path() {
    // An accessor past its view.
    let e = broken(|d| d["accessors"][0]["byteOffset"] = json!(8));
    assert!(matches!(e.kind, ErrorKind::OutOfBounds { .. }), "{e}");
    assert!(e.at.contains("attributes.POSITION (accessors[0])"), "{e}");
    // Data shorter than the buffer's byteLength says.
    let e = broken(|d| {
        let len = d["buffers"][0]["byteLength"].as_u64().unwrap();
        d["buffers"][0]["byteLength"] = json!(len + 64);
    });
    assert_eq!(e.at, "buffers[0].byteLength", "{e}");
    // An index past the vertex count (the third index, in view 2).
    let e = broken(|d| {
        let at = d["bufferViews"][2]["byteOffset"].as_u64().unwrap() as usize + 4;
        with_buffer_bytes(d, |bytes| {
            bytes[at..at + 2].copy_from_slice(&9u16.to_le_bytes())
        });
    });
    assert_eq!(
        e.kind,
        ErrorKind::Index {
            index: 9,
            at: 2,
            vertices: 4
        },
        "{e}"
    );
    assert!(e.at.starts_with("meshes[0].primitives[0].indices"), "{e}");
    // A NaN position (vertex 1's x).
    let e = broken(|d| {
        with_buffer_bytes(d, |bytes| {
            bytes[12..16].copy_from_slice(&f32::NAN.to_le_bytes())
        })
    });
    assert!(
        matches!(e.kind, ErrorKind::NotFinite { index: 1, .. }),
        "{e}"
    );
    // Huge counts: refused from the count, before anything is allocated.
    let e = broken(|d| d["accessors"][0]["count"] = json!(4_000_000_000u64));
    assert!(
        matches!(
            e.kind,
            ErrorKind::TooMany { .. } | ErrorKind::OutOfBounds { .. } | ErrorKind::Json(_)
        ),
        "{e}"
    );
    // (An accessor with no view: zeros, then its sparse values.)
    let e = broken(|d| {
        let a = &mut d["accessors"][0];
        a.as_object_mut().unwrap().remove("bufferView");
        a["count"] = json!(1u64 << 40);
        a["sparse"] = json!({"count": 1, "indices": {"bufferView": 2, "componentType": 5123},
                             "values": {"bufferView": 0}});
    });
    assert!(matches!(e.kind, ErrorKind::TooMany { .. }), "{e}");
    // Bad base64 in a data: URI.
    let e = broken(|d| {
        d["buffers"][0]["uri"] = json!("data:application/octet-stream;base64,@@@not base64@@@")
    });
    assert!(matches!(e.kind, ErrorKind::Base64(_)), "{e}");
    assert_eq!(e.at, "buffers[0].uri");
    // A URI that leaves the file's folder, an absolute one, another scheme.
    for uri in [
        "../../etc/passwd",
        "a/../../secret.bin",
        "/etc/passwd",
        "http://example.com/x.bin",
        "%2E%2E/%2E%2E/etc/passwd",
    ] {
        let e = broken(|d| d["buffers"][0]["uri"] = json!(uri));
        assert!(matches!(e.kind, ErrorKind::Uri { .. }), "{uri}: {e}");
        assert_eq!(e.at, "buffers[0].uri", "{uri}");
    }
    // The schema: an accessor that does not exist.
    let e = broken(|d| d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(99));
    assert!(
        matches!(e.kind, ErrorKind::Json(_)) && e.at.contains("NORMAL"),
        "{e}"
    );
}

#[test]
fn alpha_mask_becomes_the_material_s_cut_off_and_is_opaque() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    let prim = json!({"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": 0});
    for (material, want) in [
        (json!({"alphaMode": "MASK", "alphaCutoff": 0.3}), Some(0.3)),
        // The spec's default cut-off.
        (json!({"alphaMode": "MASK"}), Some(0.5)),
        (json!({"alphaMode": "BLEND"}), None),
    ] {
        let mut m = material.clone();
        m["pbrMetallicRoughness"] = json!({"baseColorFactor": [1.0, 1.0, 1.0, 0.4]});
        let root = scene(prim.clone(), json!({}), json!([m]));
        let imported = parse(file(), &text(&b.gltf(root)), None).unwrap();
        let mat = &imported.mesh.parts[0].material;
        assert_eq!(mat.alpha_cutoff(), want, "{material}");
        // A masked part cuts, it does not blend: drawn with the opaque ones.
        assert_eq!(mat.is_transparent(), want.is_none(), "{material}");
    }
}

#[test]
fn external_buffers_and_images_are_read_from_beside_the_file() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gltf-external");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let mut b = Builder::default();
    let mut root = textured(
        &mut b,
        json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}),
        255,
    );
    std::fs::write(dir.join("sub/my image.png"), png(255)).unwrap();
    root["images"] = json!([{"uri": "sub/my%20image.png"}]);
    let mut doc = b.gltf(root);
    std::fs::write(dir.join("data.bin"), &b.bin).unwrap();
    doc["buffers"][0]["uri"] = json!("./sub/../data.bin");
    let path = dir.join("external.gltf");
    std::fs::write(&path, text(&doc)).unwrap();
    let m = farol_gltf::load(&path, None).unwrap();
    assert!(matches!(
        m.mesh.parts[0].material.texture(),
        Some(TextureSource::Pixels(_))
    ));
    std::fs::remove_file(dir.join("data.bin")).unwrap();
    let e = farol_gltf::load(&path, None).unwrap_err();
    assert!(
        matches!(e.kind, ErrorKind::Read { .. }) && e.to_string().contains("data.bin"),
        "{e}"
    );
}

/// Found by the fuzz target: a POSITION naming an accessor past the end
/// (gltf-json's own validation would index past its list).
#[test]
fn a_position_accessor_past_the_end_is_an_error_not_a_panic() {
    let e = broken(|d| d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99));
    assert_eq!(e.at, "meshes[0].primitives[0].attributes.POSITION", "{e}");
    let e = broken(|d| {
        d.as_object_mut().unwrap().remove("accessors");
    });
    assert!(e.at.contains("POSITION"), "{e}");
}

fn floats_accessor(b: &mut Builder, v: &[f32], ty: &str, count: usize, extra: Value) -> usize {
    let bytes: Vec<u8> = v.iter().flat_map(|f| f.to_le_bytes()).collect();
    b.accessor(&bytes, 5126, count, ty, extra)
}

/// The quad on node 0, its translation driven by one channel of
/// `interpolation` with keys at `times` and `values` (VEC3 each; three per
/// key for CUBICSPLINE), in animation "move"; a second animation "other".
fn animated(interpolation: &str, times: &[f32], values: &[f32]) -> Vec<u8> {
    let mut b = Builder::default();
    let mut root = quad_scene(&mut b);
    let t_max = times.iter().copied().fold(0.0f32, f32::max);
    let input = floats_accessor(
        &mut b,
        times,
        "SCALAR",
        times.len(),
        json!({"min": [0.0], "max": [t_max]}),
    );
    let output = floats_accessor(&mut b, values, "VEC3", values.len() / 3, json!({}));
    let anim = |name: &str| {
        json!({"name": name, "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
        "samplers": [{"input": input, "output": output, "interpolation": interpolation}]})
    };
    root["animations"] = json!([anim("other"), anim("move")]);
    text(&b.gltf(root))
}

/// Where node 0's bone puts the quad's first corner (0, 0, 0) at `seconds`.
fn corner(m: &farol_gltf::Imported, seconds: f32) -> [f32; 3] {
    let skeleton = m
        .mesh
        .skeleton
        .as_ref()
        .expect("an animated node is a bone");
    let pose = skeleton.pose(seconds * farol_gltf::FPS);
    let buffer = &m.mesh.parts[0].buffer;
    let skin = &buffer.skin().expect("rigidly skinned")[0];
    farol_core::animation::skin(skin, &pose, buffer.vertices()[0].position, Vec3::Z)
        .0
        .to_array()
}

use farol_core::glam::Vec3;

#[test]
fn linear_and_step_keys_play_in_seconds_and_an_animation_is_chosen_by_name() {
    let times = [0.0, 1.0, 2.5];
    let values = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 3.0, 0.0];
    let linear = parse(file(), &animated("LINEAR", &times, &values), None).unwrap();
    let s = linear.mesh.skeleton.as_ref().unwrap();
    assert_eq!((s.fps, s.last_frame), (Some(1000.0), 2500));
    // Between keys, the spec's lerp: at 0.5 s halfway to (2, 0, 0); at 1.75
    // s halfway from (2, 0, 0) to (2, 3, 0); past the end, the last key.
    for (t, want) in [
        (0.5, [1.0, 0.0, 0.0]),
        (1.75, [2.0, 1.5, 0.0]),
        (3.0, [2.0, 3.0, 0.0]),
    ] {
        let got = corner(&linear, t);
        assert!(
            (0..3).all(|k| (got[k] - want[k]).abs() < 1e-5),
            "LINEAR at {t}: {got:?}"
        );
    }
    // STEP: each key's value holds until the next key's time.
    let step = parse(file(), &animated("STEP", &times, &values), None).unwrap();
    for (t, want) in [
        (0.5, [0.0; 3]),
        (0.999, [0.0; 3]),
        (1.0, [2.0, 0.0, 0.0]),
        (2.4, [2.0, 0.0, 0.0]),
        (2.5, [2.0, 3.0, 0.0]),
    ] {
        let got = corner(&step, t);
        assert!(
            (0..3).all(|k| (got[k] - want[k]).abs() < 1e-5),
            "STEP at {t}: {got:?}"
        );
    }
    // The file's animations by name or index; one that is not there.
    let bytes = animated("LINEAR", &times, &values);
    for choice in ["move", "1", "other", "0"] {
        let options = farol_gltf::Options {
            part: None,
            animation: Some(choice.into()),
            nodes: false,
        };
        assert!(
            farol_gltf::parse_with(file(), &bytes, &options).is_ok(),
            "{choice}"
        );
    }
    let options = farol_gltf::Options {
        part: None,
        animation: Some("dance".into()),
        nodes: false,
    };
    let e = farol_gltf::parse_with(file(), &bytes, &options).unwrap_err();
    assert_eq!(e.kind, ErrorKind::NoSuchPart("dance".into()));
}

#[test]
fn cubic_spline_keys_follow_the_spec_s_hermite_formula() {
    // Keys at 0 and 2 s: (in-tangent, value, out-tangent) each.
    let times = [0.0, 2.0];
    let (p0, m0, p1, a1) = (
        [0.0, 0.0, 0.0],
        [3.0, 0.0, 1.0],
        [4.0, 2.0, 0.0],
        [0.0, -1.0, 2.0],
    );
    let values: Vec<f32> = [[9.0; 3], p0, m0, a1, p1, [9.0; 3]].concat();
    let m = parse(file(), &animated("CUBICSPLINE", &times, &values), None).unwrap();
    for t in [0.3f32, 1.0, 1.7] {
        // The spec: s = t/Δ, p(s) = (2s³ − 3s² + 1)p₀ + (s³ − 2s² + s)Δ·b₀
        // + (−2s³ + 3s²)p₁ + (s³ − s²)Δ·a₁.
        let (dt, s) = (2.0, t / 2.0);
        let (s2, s3) = (s * s, s * s * s);
        let want: Vec<f32> = (0..3)
            .map(|k| {
                (2.0 * s3 - 3.0 * s2 + 1.0) * p0[k]
                    + (s3 - 2.0 * s2 + s) * dt * m0[k]
                    + (-2.0 * s3 + 3.0 * s2) * p1[k]
                    + (s3 - s2) * dt * a1[k]
            })
            .collect();
        let got = corner(&m, t);
        assert!(
            (0..3).all(|k| (got[k] - want[k]).abs() < 1e-4),
            "at {t}: {got:?}, the spec's {want:?}"
        );
    }
}

#[test]
fn more_joints_than_the_shader_takes_is_an_error_with_both_numbers() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    let joints = b.accessor(&[0u8; 16], 5121, 4, "VEC4", json!({}));
    let weights = floats_accessor(
        &mut b,
        &[1.0, 0.0, 0.0, 0.0].repeat(4),
        "VEC4",
        4,
        json!({}),
    );
    let count = farol_core::uniforms::MAX_BONES + 6;
    let mut nodes = vec![json!({"mesh": 0, "skin": 0})];
    nodes.extend((0..count).map(|_| json!({})));
    let root = json!({
        "scene": 0, "scenes": [{"nodes": (0..=count).collect::<Vec<_>>()}], "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n, "JOINTS_0": joints, "WEIGHTS_0": weights}, "indices": i}]}],
        "skins": [{"joints": (1..=count).collect::<Vec<_>>()}],
    });
    let e = parse(file(), &text(&b.gltf(root)), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&count.to_string()) && e.contains(&farol_core::uniforms::MAX_BONES.to_string()),
        "{e}"
    );
}

#[test]
fn lights_and_cameras_come_where_their_nodes_put_them() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    // A quarter turn about +Y: the node's −Z looks along −X.
    let turn = [
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    ];
    let root = json!({
        "scene": 0, "scenes": [{"nodes": [0, 1, 2, 3, 4]}],
        "nodes": [{"mesh": 0},
                  {"translation": [1.0, 2.0, 3.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
                  {"translation": [0.0, 5.0, 0.0], "rotation": turn, "extensions": {"KHR_lights_punctual": {"light": 1}}},
                  {"rotation": turn, "extensions": {"KHR_lights_punctual": {"light": 2}}},
                  {"translation": [0.0, 0.0, 10.0], "camera": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i}]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 50.0}}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 2.0, "range": 7.0},
            {"type": "spot", "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
            {"type": "directional", "color": [0.5, 0.5, 0.5]}]}},
    });
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let [point, spot, sun] = &m.lights[..] else {
        panic!("three lights: {:?}", m.lights)
    };
    assert_eq!(point.light.kind, farol_core::LightKind::Point);
    assert_eq!(
        (point.position.to_array(), point.light.color.to_array()),
        ([1.0, 2.0, 3.0], [2.0, 1.0, 0.5])
    );
    assert_eq!(point.light.range, Some(7.0));
    assert_eq!(spot.light.kind, farol_core::LightKind::Spot);
    assert!(
        (spot.light.inner_angle - 0.2f32.to_degrees()).abs() < 1e-4
            && (spot.light.outer_angle - 0.5f32.to_degrees()).abs() < 1e-4
    );
    assert!(
        spot.light.direction.abs_diff_eq(Vec3::NEG_X, 1e-5),
        "{}",
        spot.light.direction
    );
    // farol's directional vector points toward the light: +X here.
    assert!(
        sun.light.direction.abs_diff_eq(Vec3::X, 1e-5),
        "{}",
        sun.light.direction
    );
    let [camera] = &m.cameras[..] else {
        panic!("one camera")
    };
    assert_eq!(camera.transform.position.to_array(), [0.0, 0.0, 10.0]);
    let farol_core::Projection::Perspective {
        fov_y_degrees,
        near,
        far,
    } = camera.projection
    else {
        panic!()
    };
    assert!((fov_y_degrees - 0.8f32.to_degrees()).abs() < 1e-4 && near == 0.1 && far == 50.0);
    // The course's attenuation is not glTF's inverse square: said once.
    assert!(
        m.warnings.iter().any(|w| w.contains("inverse-square")),
        "{:?}",
        m.warnings
    );
}

/// A mesh on a node under an animated one (a wheel on a moving car) moves
/// with it: rigidly to the animated node's bone, through its own transform.
#[test]
fn a_mesh_under_an_animated_node_moves_with_it() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    let input = floats_accessor(
        &mut b,
        &[0.0, 2.0],
        "SCALAR",
        2,
        json!({"min": [0.0], "max": [2.0]}),
    );
    let output = floats_accessor(
        &mut b,
        &[0.0, 0.0, 0.0, 4.0, 0.0, 0.0],
        "VEC3",
        2,
        json!({}),
    );
    let root = json!({
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"children": [1], "name": "car"},
                  {"mesh": 0, "translation": [0.0, 5.0, 0.0], "scale": [2.0, 2.0, 2.0], "name": "wheel"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i}]}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
                        "samplers": [{"input": input, "output": output}]}],
    });
    let m = parse(file(), &text(&b.gltf(root)), None).unwrap();
    let skeleton = m.mesh.skeleton.as_ref().unwrap();
    let buffer = &m.mesh.parts[0].buffer;
    let skin = buffer.skin().expect("skinned rigidly to the car's bone");
    // Vertex 2, (1, 1, 0): by the wheel's transform (×2, +5 up), then the
    // car's translation, 2 at 1 s of 0 → 4 over 2 s.
    let pose = skeleton.pose(1.0 * farol_gltf::FPS);
    let got =
        farol_core::animation::skin(&skin[2], &pose, buffer.vertices()[2].position, Vec3::Z).0;
    assert!(got.abs_diff_eq(Vec3::new(4.0, 7.0, 0.0), 1e-5), "{got}");
}

#[test]
fn with_nodes_each_node_is_an_entity_with_its_own_transform_and_parent() {
    let mut b = Builder::default();
    let (p, n, i) = quad(&mut b);
    let prim = json!({"attributes": {"POSITION": p, "NORMAL": n}, "indices": i});
    // A parent moved and turned 90° about +Y; under it a scaled child with
    // a moved grandchild, and an empty node.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let doc = json!({
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"translation": [10.0, 0.0, 0.0], "rotation": [0.0, h, 0.0, h], "children": [1, 2], "name": "parent"},
                  {"mesh": 0, "scale": [2.0, 2.0, 2.0], "children": [3], "name": "child"},
                  {"translation": [0.0, 1.0, 0.0], "name": "empty"},
                  {"mesh": 0, "translation": [0.0, 0.0, 1.0], "name": "grandchild"}],
        "meshes": [{"primitives": [prim.clone()]}],
    });
    let options = farol_gltf::Options {
        nodes: true,
        ..Default::default()
    };
    let m = farol_gltf::parse_with(file(), &text(&b.gltf(doc.clone())), &options).unwrap();
    assert!(m.mesh.parts.is_empty(), "nothing baked");
    let rows: Vec<(&str, Option<usize>, bool)> = m
        .nodes
        .iter()
        .map(|n| (n.name.as_str(), n.parent, n.mesh.is_some()))
        .collect();
    assert_eq!(
        rows,
        [
            ("parent", None, false),
            ("child", Some(0), true),
            ("grandchild", Some(1), true),
            ("empty", Some(0), false)
        ]
    );
    assert_eq!(m.nodes[1].transform.scale.to_array(), [2.0, 2.0, 2.0]);
    assert_eq!(m.nodes[3].transform.position.to_array(), [0.0, 1.0, 0.0]);
    // A node's mesh is in its own space: the file's vertices as they are.
    let own = &m.nodes[2].mesh.as_ref().unwrap().parts[0].buffer;
    assert_eq!(own.vertices()[2].position.to_array(), [1.0, 1.0, 0.0]);
    // As entities, each vertex lands where the baked import puts it.
    let baked = farol_gltf::parse(file(), &text(&b.gltf(doc)), None).unwrap();
    let mut world = farol_core::World::new();
    let (root, models) = m.spawn(&mut world, "file", farol_core::Transform::IDENTITY);
    assert_eq!(models.len(), 2);
    // The child under the parent node's (empty) entity, under the root.
    let parent = world.parent(models[0]).unwrap();
    assert_eq!(world.get(parent).unwrap().name, "parent");
    assert_eq!(world.parent(parent), Some(root));
    assert_eq!(world.parent(models[1]), Some(models[0]));
    for (k, &id) in models.iter().enumerate() {
        let global = world.global_matrix(id).unwrap();
        let local = world.get(id).unwrap().as_model().unwrap().mesh.parts[0]
            .buffer
            .clone();
        let placed = &baked.mesh.parts[k].buffer;
        for (v, w) in local.vertices().iter().zip(placed.vertices()) {
            let at = global.transform_point3(v.position);
            assert!(
                at.abs_diff_eq(w.position, 1e-5),
                "node {k}: {at} and baked {}",
                w.position
            );
        }
    }
    // A mirror, which no positive scale holds: baked, and the mapping says why.
    let mirrored = scene(prim, json!({"scale": [-1.0, 1.0, 1.0]}), json!([]));
    let m = farol_gltf::parse_with(file(), &text(&b.gltf(mirrored)), &options).unwrap();
    assert!(m.nodes.is_empty() && !m.mesh.parts.is_empty());
    assert!(
        m.mapping.iter().any(|l| l.contains("baked")),
        "{:?}",
        m.mapping
    );
}
