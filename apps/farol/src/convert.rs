//! `farol convert`: OBJ to the course's `.msh.xml`.

use std::path::Path;

use anyhow::{Context, Result, bail};
use farol_core::glam::Vec3;
use farol_core::mesh::smooth_normals;
use farol_mesh_xml::{BufferElement, MaterialElement, MeshDocument, NumberStyle, write_document};

/// Reads an OBJ file (with its MTL, if any) into a course-format document: one
/// buffer per OBJ object/material group, smooth normals where the file has none.
pub fn obj_to_document(input: &Path) -> Result<MeshDocument> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ..Default::default()
    };
    let (models, materials) = tobj::load_obj(input, &options)
        .with_context(|| format!("{}: cannot read the OBJ", input.display()))?;
    let materials = materials.unwrap_or_else(|e| {
        log::warn!("{}: materials not loaded: {e}", input.display());
        Vec::new()
    });
    if models.is_empty() {
        bail!("{}: the OBJ has no geometry", input.display());
    }
    let mut doc = MeshDocument::default();
    for model in models {
        let m = model.mesh;
        if m.positions.is_empty() || m.indices.is_empty() {
            continue;
        }
        let count = m.positions.len() / 3;
        let normals = if m.normals.len() == m.positions.len() {
            m.normals.clone()
        } else {
            let positions: Vec<Vec3> = m.positions.chunks_exact(3).map(Vec3::from_slice).collect();
            log::info!(
                "{}: {:?} has no normals: computing smooth ones",
                input.display(),
                model.name
            );
            smooth_normals(&positions, &m.indices)
                .iter()
                .flat_map(|n| n.to_array())
                .collect()
        };
        let texcoords = (m.texcoords.len() == 2 * count).then(|| m.texcoords.clone());
        let mut material = MaterialElement::default();
        if let Some(mtl) = m.material_id.and_then(|i| materials.get(i)) {
            if let Some(d) = mtl.diffuse {
                material.color = Some([d[0], d[1], d[2], mtl.dissolve.unwrap_or(1.0)]);
            }
            if let Some(s) = mtl.shininess {
                material.shininess = Some(s.clamp(0.0, 255.0).round() as u8);
            }
            if let Some(t) = &mtl.diffuse_texture {
                material.texture = Some(vec![t.clone()]);
            }
        }
        doc.buffers.push(BufferElement {
            material,
            indices: m.indices,
            coords: m.positions,
            texcoords,
            normals: Some(normals),
            ..Default::default()
        });
    }
    if doc.buffers.is_empty() {
        bail!("{}: the OBJ has no triangles", input.display());
    }
    Ok(doc)
}

/// Converts `input` to `output` by their extensions: OBJ or glTF (`.gltf`,
/// `.glb`) to the course's `.msh.xml` (`%f` numbers as the course writes;
/// a glTF's images saved as PNGs beside it), or a `.msh.xml` to a `.glb`.
pub fn run(input: &Path, output: &Path) -> Result<()> {
    let ext = |p: &Path| {
        p.extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase()
    };
    if ext(output) == "glb" {
        if ext(input) != "xml" {
            bail!(
                "{}: a .glb is written from a .msh.xml, not a .{} file",
                input.display(),
                ext(input)
            );
        }
        let mesh = farol_mesh_xml::load(input)?;
        let warnings = farol_gltf::write_glb(&mesh, output)?;
        for w in &warnings {
            eprintln!("farol: {}: {w}", output.display());
        }
        println!(
            "{} → {}: {} part(s), {} vertices, {} triangles{}",
            input.display(),
            output.display(),
            mesh.parts.len(),
            mesh.vertex_count(),
            mesh.triangle_count(),
            mesh.skeleton
                .as_ref()
                .map_or(String::new(), |s| format!(", {} bone(s)", s.bones.len()))
        );
        return Ok(());
    }
    if ext(output) == "gltf" {
        bail!(
            "{}: farol writes binary glTF: name it .glb",
            output.display()
        );
    }
    let doc = match ext(input).as_str() {
        "obj" => obj_to_document(input)?,
        "gltf" | "glb" => gltf_to_document(input, output)?,
        other => bail!(
            "{}: cannot convert .{other} files (OBJ, glTF or .msh.xml to .glb)",
            input.display()
        ),
    };
    std::fs::write(output, write_document(&doc, NumberStyle::Fixed6))
        .with_context(|| format!("cannot write {}", output.display()))?;
    let vertices: usize = doc.buffers.iter().map(BufferElement::vertex_count).sum();
    let triangles: usize = doc.buffers.iter().map(|b| b.indices.len() / 3).sum();
    println!(
        "{} → {}: {} buffer(s), {vertices} vertices, {triangles} triangles{}",
        input.display(),
        output.display(),
        doc.buffers.len(),
        if doc.bones.is_empty() {
            String::new()
        } else {
            format!(", {} bone(s)", doc.bones.len())
        }
    );
    Ok(())
}

/// A glTF file as the course's document: its images in memory saved as
/// PNGs beside `output` (`NAME-N.png`), and its keys, where they are not
/// at the course's rate, sampled at every whole frame at 16 a second (the
/// course plays whole frames at the model's rate).
pub fn gltf_to_document(input: &Path, output: &Path) -> Result<MeshDocument> {
    use farol_core::{Image2D, TextureSource};
    let imported = farol_gltf::load(input, None)?;
    for w in &imported.warnings {
        eprintln!("farol: {}: {w}", input.display());
    }
    let mut mesh = imported.mesh;
    let dir = output.parent().unwrap_or(Path::new(""));
    let stem = output
        .file_name()
        .and_then(|n| n.to_str())
        .and_then(|n| {
            n.strip_suffix(".msh.xml")
                .or_else(|| n.strip_suffix(".xml"))
        })
        .unwrap_or("mesh")
        .to_owned();
    // Each image once, by its id.
    let mut saved: std::collections::HashMap<u64, std::path::PathBuf> = Default::default();
    let mut save = |p: &farol_core::Pixels| -> Result<std::path::PathBuf> {
        if let Some(path) = saved.get(&p.id()) {
            return Ok(path.clone());
        }
        let path = dir.join(format!("{stem}-{}.png", saved.len()));
        image::imageops::flip_vertical(p.image())
            .save(&path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        saved.insert(p.id(), path.clone());
        Ok(path)
    };
    for part in &mut mesh.parts {
        let m = &mut part.material;
        if let Some(TextureSource::Pixels(p)) = m.texture() {
            let path = save(&p.clone())?;
            m.set_texture(Some(TextureSource::Image(path)));
        }
        if let Some(Image2D::Pixels(p)) = m.normal_texture() {
            let path = save(&p.clone())?;
            m.set_normal_texture(Some(path.into()));
        }
    }
    if let Some(s) = &mut mesh.skeleton {
        // A track of one key at its default (glTF's rest pose where no
        // channel drives it) is the course's empty track.
        for b in &mut s.bones {
            use farol_core::glam::Quat;
            if let [k] = b.positions[..]
                && k.value == Vec3::ZERO
            {
                b.positions.clear();
            }
            if let [k] = b.rotations[..]
                && k.value.abs_diff_eq(Quat::IDENTITY, 1e-7)
            {
                b.rotations.clear();
            }
            if let [k] = b.scales[..]
                && k.value == Vec3::ONE
            {
                b.scales.clear();
            }
        }
        let rate = s.fps.unwrap_or(farol_core::DEFAULT_FPS);
        if rate != farol_core::DEFAULT_FPS {
            resample(s, rate, farol_core::DEFAULT_FPS);
            eprintln!(
                "farol: {}: keys sampled at every whole frame at {} a second, the course's rate",
                input.display(),
                farol_core::DEFAULT_FPS
            );
        }
    }
    Ok(MeshDocument::from_mesh(&mesh, dir))
}

/// The skeleton's tracks, at `from` frames a second, sampled at every
/// whole frame at `to` a second by the course's key rule.
fn resample(s: &mut farol_core::Skeleton, from: f32, to: f32) {
    use farol_core::Keyframe;
    use farol_core::animation::{sample, slerp};
    use farol_core::glam::Quat;
    let last = (s.last_frame as f32 / from * to).ceil() as u32;
    let at = |f: u32| f as f32 * from / to;
    for b in &mut s.bones {
        let track = |keys: &[Keyframe<Vec3>], none: Vec3| -> Vec<Keyframe<Vec3>> {
            if keys.len() < 2 {
                return keys
                    .iter()
                    .map(|k| Keyframe {
                        frame: 0.0,
                        value: k.value,
                    })
                    .collect();
            }
            (0..=last)
                .map(|f| Keyframe {
                    frame: f as f32,
                    value: sample(keys, at(f), none, Vec3::lerp),
                })
                .collect()
        };
        b.positions = track(&b.positions, Vec3::ZERO);
        b.scales = track(&b.scales, Vec3::ONE);
        b.rotations = if b.rotations.len() < 2 {
            b.rotations
                .iter()
                .map(|k| Keyframe {
                    frame: 0.0,
                    value: k.value,
                })
                .collect()
        } else {
            (0..=last)
                .map(|f| Keyframe {
                    frame: f as f32,
                    value: sample(&b.rotations, at(f), Quat::IDENTITY, slerp),
                })
                .collect()
        };
    }
    s.last_frame = last;
    s.fps = Some(to);
}
