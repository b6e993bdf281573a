//! The writer: a [`MeshDocument`] as course-style XML — one comma-separated list
//! per element, no attributes, no declaration, tab-indented like the course's files.

use std::fmt::{self, Write};

use farol_core::BlendMode;

use crate::document::{MaterialElement, MeshDocument};

/// How floats are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NumberStyle {
    /// The shortest decimal that reads back to the same `f32` (no exponent):
    /// writer → loader round-trips exactly. The default.
    #[default]
    Exact,
    /// C's `%f`: six decimals, as the course's exporters write (rounds).
    Fixed6,
}

/// Writes `doc` as .msh.xml text (always the `buffers` layout).
pub fn write_document(doc: &MeshDocument, style: NumberStyle) -> String {
    let floats: usize = doc.buffers.iter().map(|b| b.coords.len() * 3).sum();
    let mut w = Writer {
        out: String::with_capacity(64 + floats * 10),
        style,
    };
    w.document(doc).expect("writing to a String cannot fail");
    w.out
}

struct Writer {
    out: String,
    style: NumberStyle,
}

fn escape(s: &str) -> std::borrow::Cow<'_, str> {
    quick_xml::escape::escape(s)
}

impl Writer {
    fn floats(&mut self, indent: &str, tag: &str, values: &[f32]) -> fmt::Result {
        write!(self.out, "{indent}<{tag}>")?;
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                self.out.push(',');
            }
            // Rust's shortest round-trip form never uses an exponent for f32.
            match self.style {
                NumberStyle::Exact => write!(self.out, "{v}")?,
                NumberStyle::Fixed6 => write!(self.out, "{v:.6}")?,
            }
        }
        writeln!(self.out, "</{tag}>")
    }

    fn ints<T: fmt::Display>(&mut self, indent: &str, tag: &str, values: &[T]) -> fmt::Result {
        write!(self.out, "{indent}<{tag}>")?;
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                self.out.push(',');
            }
            write!(self.out, "{v}")?;
        }
        writeln!(self.out, "</{tag}>")
    }

    fn text(&mut self, indent: &str, tag: &str, value: &str) -> fmt::Result {
        writeln!(self.out, "{indent}<{tag}>{}</{tag}>", escape(value))
    }

    fn material(&mut self, m: &MaterialElement) -> fmt::Result {
        let i = "\t\t\t\t";
        writeln!(self.out, "\t\t\t<material>")?;
        if let Some(b) = m.blend {
            let word = match b {
                BlendMode::Alpha => "alpha",
                BlendMode::Add => "add",
                BlendMode::Mul => "mul",
            };
            self.text(i, "blend", word)?;
        }
        if let Some(c) = m.color {
            self.floats(i, "color", &c)?;
        }
        if let Some(t) = &m.texture {
            self.text(i, "texture", &t.join(","))?;
        }
        if let Some(t) = &m.normal_texture {
            self.text(i, "normal_texture", t)?;
        }
        if let Some(t) = &m.reflect_texture {
            self.text(i, "reflect_texture", &t.join(","))?;
        }
        if let Some(t) = &m.refract_texture {
            self.text(i, "refract_texture", &t.join(","))?;
        }
        if let Some(c) = m.refract_coef {
            self.floats(i, "refract_coef", &[c])?;
        }
        if let Some(s) = m.shininess {
            self.ints(i, "shininess", &[s])?;
        }
        if let Some(c) = m.culling {
            self.text(i, "culling", if c { "true" } else { "false" })?;
        }
        if let Some(d) = m.depth_write {
            self.text(i, "depthwrite", if d { "true" } else { "false" })?;
        }
        if let Some(l) = m.lighting {
            self.text(i, "lighting", if l { "true" } else { "false" })?;
        }
        writeln!(self.out, "\t\t\t</material>")
    }

    fn document(&mut self, doc: &MeshDocument) -> fmt::Result {
        writeln!(self.out, "<mesh>\n\t<buffers>")?;
        let i = "\t\t\t";
        for b in &doc.buffers {
            writeln!(self.out, "\t\t<buffer>")?;
            self.material(&b.material)?;
            self.ints(i, "indices", &b.indices)?;
            self.floats(i, "coords", &b.coords)?;
            if let Some(v) = &b.normals {
                self.floats(i, "normals", v)?;
            }
            if let Some(v) = &b.tangents {
                self.floats(i, "tangents", v)?;
            }
            if let Some(v) = &b.texcoords {
                self.floats(i, "texcoords", v)?;
            }
            if let Some(v) = &b.bone_indices {
                self.ints(i, "bone_indices", v)?;
            }
            if let Some(v) = &b.bone_weights {
                self.floats(i, "bone_weights", v)?;
            }
            writeln!(self.out, "\t\t</buffer>")?;
        }
        writeln!(self.out, "\t</buffers>")?;
        if let Some(f) = doc.last_frame {
            writeln!(self.out, "\t<last_frame>{f}</last_frame>")?;
        }
        if !doc.bones.is_empty() {
            writeln!(self.out, "\t<bones>")?;
            for bone in &doc.bones {
                let i = "\t\t\t";
                writeln!(self.out, "\t\t<bone>")?;
                self.text(i, "name", &bone.name)?;
                if let Some(p) = &bone.parent {
                    self.text(i, "parent", p)?;
                }
                self.floats(i, "inv_pose", &bone.inv_pose)?;
                self.floats(i, "positions", &bone.positions)?;
                self.floats(i, "rotations", &bone.rotations)?;
                self.floats(i, "scales", &bone.scales)?;
                writeln!(self.out, "\t\t</bone>")?;
            }
            writeln!(self.out, "\t</bones>")?;
        }
        writeln!(self.out, "</mesh>")
    }
}
