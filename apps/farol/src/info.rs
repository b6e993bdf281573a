//! `farol info`: what a .msh.xml or glTF file holds, as the loader sees it
//! (for glTF, what each node and material became).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use farol_core::{BlendMode, Material, TextureSource};
use farol_mesh_xml::{BufferElement, Layout, MeshDocument, load_document};

/// Describes each file in turn; stops at the first that does not load.
pub fn run(files: &[PathBuf], out: &mut impl Write) -> Result<()> {
    for (i, file) in files.iter().enumerate() {
        if i > 0 {
            writeln!(out)?;
        }
        if farol_gltf::is_gltf(file) {
            describe_gltf(file, out)?;
            continue;
        }
        let doc = load_document(file)?;
        describe(file, &doc, out)?;
    }
    Ok(())
}

/// A glTF file: totals, the mapping (each node and material, and what it
/// became), each part, and what was not read.
fn describe_gltf(file: &Path, out: &mut impl Write) -> Result<()> {
    let imported = farol_gltf::load(file, None)?;
    // What a scene makes of it: its nodes as entities, where it allows.
    let as_entities = farol_gltf::load_with(
        file,
        &farol_gltf::Options {
            nodes: true,
            ..farol_gltf::Options::default()
        },
    )?;
    let mesh = &imported.mesh;
    writeln!(out, "{}", file.display())?;
    writeln!(
        out,
        "  format     glTF 2.0 (the default scene; the parts below with node transforms baked)"
    )?;
    totals(out, mesh, "part(s)")?;
    for line in &as_entities.mapping {
        writeln!(out, "  mapping    {line}")?;
    }
    if let Some(s) = &mesh.skeleton {
        writeln!(
            out,
            "  skeleton   {} bone(s), {:.3} s ({} frames at {} a second)",
            s.bones.len(),
            s.last_frame as f32 / s.fps.unwrap_or(farol_core::DEFAULT_FPS),
            s.last_frame,
            s.fps.unwrap_or(farol_core::DEFAULT_FPS)
        )?;
        bones(out, s, 16)?;
    }
    for (i, part) in mesh.parts.iter().enumerate() {
        let b = &part.buffer;
        writeln!(out, "  part {i}")?;
        writeln!(
            out,
            "    vertices   {}\n    triangles  {}\n    tangents   {}",
            b.vertices().len(),
            b.triangle_count(),
            if b.tangents().is_some() { "yes" } else { "no" }
        )?;
        texture(out, "texture", part.material.texture())?;
        if let Some(farol_core::Image2D::Pixels(p)) = part.material.normal_texture() {
            writeln!(out, "      normal_texture {}", pixels(p))?;
        }
    }
    for w in &imported.warnings {
        writeln!(out, "  not read   {w}")?;
    }
    Ok(())
}

fn describe(file: &Path, doc: &MeshDocument, out: &mut impl Write) -> Result<()> {
    let base = file.parent().unwrap_or(Path::new(""));
    let mesh = doc.to_mesh(base);
    let layout = match doc.layout {
        Layout::Buffers => "mesh/buffers/buffer",
        Layout::Submeshes => "mesh/submeshes/submesh (older layout)",
    };
    writeln!(out, "{}", file.display())?;
    writeln!(out, "  layout     {layout}")?;
    totals(out, &mesh, "buffer(s)")?;
    if let Some(s) = &mesh.skeleton {
        let roots = s.bones.iter().filter(|b| b.parent.is_none()).count();
        writeln!(
            out,
            "  skeleton   {} bone(s) ({roots} root(s)), last frame {}",
            s.bones.len(),
            s.last_frame
        )?;
    }
    for (i, (element, part)) in doc.buffers.iter().zip(&mesh.parts).enumerate() {
        writeln!(out, "  buffer {i}")?;
        writeln!(
            out,
            "    vertices   {}\n    triangles  {}",
            element.vertex_count(),
            part.buffer.triangle_count()
        )?;
        writeln!(out, "    attributes {}", attributes(element))?;
        material(element, &part.material, out)?;
    }
    for i in &doc.ignored {
        writeln!(
            out,
            "  ignored    <{}> at line {}, column {}: farol does not read it",
            i.path, i.line, i.column
        )?;
    }
    if let Some(skeleton) = &mesh.skeleton {
        writeln!(
            out,
            "  skeleton   {} bone(s), last frame {}",
            skeleton.bones.len(),
            skeleton.last_frame
        )?;
        bones(out, skeleton, 12)?;
    }
    Ok(())
}

/// The mesh's `total` line (its parts counted as `parts`) and its bounds.
fn totals(out: &mut impl Write, mesh: &farol_core::Mesh, parts: &str) -> Result<()> {
    writeln!(
        out,
        "  total      {} {parts}, {} vertices, {} triangles",
        mesh.parts.len(),
        mesh.vertex_count(),
        mesh.triangle_count()
    )?;
    if let Some((lo, hi)) = mesh.bounds() {
        writeln!(out, "  bounds     {lo} .. {hi} (size {})", hi - lo)?;
    }
    Ok(())
}

/// Each bone: its name and parent in columns `width` wide, and its keys.
fn bones(out: &mut impl Write, skeleton: &farol_core::Skeleton, width: usize) -> Result<()> {
    for bone in &skeleton.bones {
        writeln!(
            out,
            "    {:<width$} parent {:<width$} keys: {} position, {} rotation, {} scale",
            bone.name,
            bone.parent.as_deref().unwrap_or("-"),
            bone.positions.len(),
            bone.rotations.len(),
            bone.scales.len()
        )?;
    }
    Ok(())
}

fn attributes(b: &BufferElement) -> String {
    let mut list = vec!["coords".to_owned()];
    list.push(if b.normals.is_some() {
        "normals".to_owned()
    } else {
        "normals (computed: the file has none)".to_owned()
    });
    list.push(if b.texcoords.is_some() {
        "texcoords".to_owned()
    } else {
        "texcoords (zero: the file has none)".to_owned()
    });
    if b.tangents.is_some() {
        list.push("tangents".to_owned());
    } else if b.computes_tangents() {
        list.push("tangents (computed: MikkTSpace, for the normal map)".to_owned());
    }
    if b.bone_indices.is_some() || b.bone_weights.is_some() {
        list.push("bone_indices/bone_weights".to_owned());
    }
    list.join(", ")
}

fn material(e: &BufferElement, m: &Material, out: &mut impl Write) -> Result<()> {
    let given = &e.material;
    let mark = |present: bool| if present { "" } else { " (default)" };
    let c = m.color();
    match &e.material_name {
        Some(name) => writeln!(out, "    material   {name:?} (from <materials>, resolved)")?,
        None => writeln!(out, "    material")?,
    }
    writeln!(
        out,
        "      color          {}, {}, {}, {}{}",
        c.x,
        c.y,
        c.z,
        c.w,
        mark(given.color.is_some())
    )?;
    writeln!(
        out,
        "      shininess      {}{}",
        m.shininess(),
        mark(given.shininess.is_some())
    )?;
    let blend = match m.blend() {
        BlendMode::Alpha => "alpha",
        BlendMode::Add => "add",
        BlendMode::Mul => "mul",
    };
    writeln!(
        out,
        "      blend          {blend}{}",
        mark(given.blend.is_some())
    )?;
    writeln!(
        out,
        "      culling        {}{}",
        m.culling(),
        mark(given.culling.is_some())
    )?;
    writeln!(
        out,
        "      depthwrite     {}{}",
        m.depth_write(),
        mark(given.depth_write.is_some())
    )?;
    writeln!(
        out,
        "      lighting       {}{}",
        m.lighting(),
        mark(given.lighting.is_some())
    )?;
    texture(out, "texture", m.texture())?;
    match m.normal_texture() {
        None => {}
        Some(farol_core::Image2D::File(p)) => writeln!(out, "      normal_texture {}", shown(p))?,
        Some(farol_core::Image2D::Pixels(p)) => {
            writeln!(out, "      normal_texture {}", pixels(p))?
        }
    }
    texture(out, "reflect", m.reflect_texture())?;
    texture(out, "refract", m.refract_texture())?;
    if given.refract_coef.is_some() {
        writeln!(out, "      refract_coef   {}", m.refract_coef())?;
    }
    Ok(())
}

/// An image in memory: where it came from and its size.
fn pixels(p: &farol_core::Pixels) -> String {
    let (w, h) = p.image().dimensions();
    format!("{} ({w}×{h}, in the file)", p.name())
}

fn texture(out: &mut impl Write, label: &str, t: Option<&TextureSource>) -> Result<()> {
    match t {
        None if label == "texture" => writeln!(out, "      texture        none")?,
        None => {}
        Some(TextureSource::Image(p)) => writeln!(out, "      {label:<14} {}", shown(p))?,
        Some(TextureSource::Pixels(p)) => writeln!(out, "      {label:<14} {}", pixels(p))?,
        Some(TextureSource::Target(t)) => writeln!(
            out,
            "      {label:<14} render target {}×{}",
            t.width, t.height
        )?,
        Some(TextureSource::TargetDepth(t)) => writeln!(
            out,
            "      {label:<14} render target depth {}×{}",
            t.width, t.height
        )?,
        Some(TextureSource::CubeMap(faces)) => {
            writeln!(out, "      {label:<14} cube map")?;
            for (face, p) in ["left", "right", "front", "back", "top", "bottom"]
                .iter()
                .zip(faces.iter())
            {
                writeln!(out, "        {face:<12} {}", shown(p))?;
            }
        }
    }
    Ok(())
}

/// A resolved texture path, flagged when the file is not there.
fn shown(p: &Path) -> String {
    if p.is_file() {
        p.display().to_string()
    } else {
        format!("{} (missing)", p.display())
    }
}
