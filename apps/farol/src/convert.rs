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

/// Converts `input` (OBJ) to `output` (.msh.xml, `%f` numbers as the course writes).
pub fn run(input: &Path, output: &Path) -> Result<()> {
    let ext = input
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let doc = match ext.as_str() {
        "obj" => obj_to_document(input)?,
        other => bail!(
            "{}: cannot convert .{other} files (OBJ only)",
            input.display()
        ),
    };
    std::fs::write(output, write_document(&doc, NumberStyle::Fixed6))
        .with_context(|| format!("cannot write {}", output.display()))?;
    let vertices: usize = doc.buffers.iter().map(BufferElement::vertex_count).sum();
    let triangles: usize = doc.buffers.iter().map(|b| b.indices.len() / 3).sum();
    println!(
        "{} → {}: {} buffer(s), {vertices} vertices, {triangles} triangles",
        input.display(),
        output.display(),
        doc.buffers.len()
    );
    Ok(())
}
