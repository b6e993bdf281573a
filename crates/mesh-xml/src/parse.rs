//! The reader: one pass of quick-xml events over the file's text, numbers parsed
//! in place from the borrowed text, counts checked when each buffer closes.

use std::path::Path;

use farol_core::BlendMode;
use quick_xml::Reader;
use quick_xml::events::Event;

use crate::document::{
    BoneElement, BufferElement, IgnoredElement, Layout, MaterialElement, MeshDocument,
    NamedMaterialElement,
};
use crate::error::{ErrorKind, LineColumn, LoadError, LoadErrorDetails};
use crate::numbers::{NumberError, NumberProblem, parse_f32, parse_list, parse_u32};

/// A per-vertex list of a buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum List {
    Indices,
    Coords,
    Texcoords,
    Normals,
    Tangents,
    BoneIndices,
    BoneWeights,
}

impl List {
    const ALL: [List; 7] = [
        List::Indices,
        List::Coords,
        List::Texcoords,
        List::Normals,
        List::Tangents,
        List::BoneIndices,
        List::BoneWeights,
    ];
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == name)
    }
    fn name(self) -> &'static str {
        match self {
            List::Indices => "indices",
            List::Coords => "coords",
            List::Texcoords => "texcoords",
            List::Normals => "normals",
            List::Tangents => "tangents",
            List::BoneIndices => "bone_indices",
            List::BoneWeights => "bone_weights",
        }
    }
    /// Values per vertex (indices: per triangle).
    fn per(self) -> usize {
        match self {
            List::Indices | List::Coords | List::Normals | List::Tangents => 3,
            List::Texcoords => 2,
            List::BoneIndices | List::BoneWeights => 4,
        }
    }
}

/// A text-valued field: a material entry, a submesh's texture, a bone entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TextField {
    Texture,
    /// A named material's `name` (older layout).
    MaterialName,
    Color,
    Shininess,
    NormalTexture,
    ReflectTexture,
    RefractTexture,
    RefractCoef,
    Blend,
    Culling,
    DepthWrite,
    Lighting,
    LastFrame,
    BoneName,
    BoneParent,
    BoneInvPose,
    BonePositions,
    BoneRotations,
    BoneScales,
}

impl TextField {
    fn material(name: &str) -> Option<Self> {
        Some(match name {
            "texture" => Self::Texture,
            // The older layout's named materials say `diffuse` for `color`.
            "color" | "diffuse" => Self::Color,
            "shininess" => Self::Shininess,
            "normal_texture" => Self::NormalTexture,
            "reflect_texture" => Self::ReflectTexture,
            "refract_texture" => Self::RefractTexture,
            "refract_coef" => Self::RefractCoef,
            "blend" => Self::Blend,
            "culling" => Self::Culling,
            "depthwrite" => Self::DepthWrite,
            "lighting" => Self::Lighting,
            _ => return None,
        })
    }
    fn bone(name: &str) -> Option<Self> {
        Some(match name {
            "name" => Self::BoneName,
            "parent" => Self::BoneParent,
            "inv_pose" => Self::BoneInvPose,
            "positions" => Self::BonePositions,
            "rotations" => Self::BoneRotations,
            "scales" => Self::BoneScales,
            _ => return None,
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tag {
    Mesh,
    Buffers,
    Buffer,
    Material,
    List(List),
    Text(TextField),
    Bones,
    Bone,
    /// `mesh/materials` (older layout).
    Materials,
    /// `mesh/materials/material`.
    NamedMaterial,
    /// An element farol does not know: skipped with its subtree.
    Unknown,
}

impl Tag {
    /// The element's name, for the paths of ignored elements.
    fn name(self) -> &'static str {
        match self {
            Tag::Mesh => "mesh",
            Tag::Buffers => "buffers",
            Tag::Buffer => "buffer",
            Tag::Material | Tag::NamedMaterial => "material",
            Tag::List(l) => l.name(),
            Tag::Text(_) => "value",
            Tag::Bones => "bones",
            Tag::Bone => "bone",
            Tag::Materials => "materials",
            Tag::Unknown => "?",
        }
    }
}

/// A named material being read, where it starts, and the fields seen.
struct OpenNamed {
    element: NamedMaterialElement,
    start: usize,
    seen: u32,
}

/// A buffer being read: its data and where each element started.
struct OpenBuffer {
    element: BufferElement,
    start: usize,
    list_starts: [Option<usize>; List::ALL.len()],
    material_seen: u32,
    /// Where a `<material>name</material>` reference starts, and its text.
    reference: Option<(usize, String)>,
}

struct OpenText {
    field: TextField,
    start: usize,
    text: String,
}

struct Parser<'a> {
    text: &'a str,
    file: &'a Path,
    doc: MeshDocument,
    stack: Vec<Tag>,
    buffer: Option<OpenBuffer>,
    bone: Option<(BoneElement, usize)>,
    open_text: Option<OpenText>,
    /// The list being filled and where its text starts.
    open_list: Option<List>,
    named: Option<OpenNamed>,
    /// Submeshes that name a material: (buffer index, where, the name).
    references: Vec<(usize, usize, String)>,
}

/// Parses the text of a .msh.xml file; `file` names it in errors.
pub(crate) fn parse(text: &str, file: &Path) -> Result<MeshDocument, LoadError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut p = Parser {
        text,
        file,
        doc: MeshDocument::default(),
        stack: Vec::with_capacity(8),
        buffer: None,
        bone: None,
        open_text: None,
        open_list: None,
        named: None,
        references: Vec::new(),
    };
    if text.trim().is_empty() {
        return Err(p.error(None, None, None, ErrorKind::Empty));
    }
    let mut reader = Reader::from_str(text);
    let mut seen_root = false;
    loop {
        // Where the event starts: a start tag's `<`, for error positions.
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let at = reader.error_position() as usize;
            p.error(Some(at), None, None, ErrorKind::Xml(e.to_string()))
        })?;
        let at = reader.buffer_position() as usize;
        match event {
            Event::Start(e) => {
                let name = e.name();
                p.open(name.as_ref(), before, &mut seen_root)?;
            }
            Event::Empty(e) => {
                let name = e.name();
                p.open(name.as_ref(), before, &mut seen_root)?;
                p.close(before)?;
            }
            Event::End(_) => p.close(before)?,
            Event::Text(t) => p.text(&t, at)?,
            Event::CData(t) => p.text(&t, at)?,
            Event::GeneralRef(r) => {
                let resolved = match r.resolve_char_ref() {
                    Ok(Some(c)) => Some(c.to_string()),
                    _ => quick_xml::escape::resolve_predefined_entity(&r).map(str::to_owned),
                };
                match (resolved, p.open_text.as_mut()) {
                    (Some(s), Some(open)) => open.text.push_str(&s),
                    (Some(_), None) if p.open_list.is_none() => {}
                    _ => {
                        let msg = format!("unexpected entity reference &{};", &*r);
                        return Err(p.error(Some(at), None, None, ErrorKind::Xml(msg)));
                    }
                }
            }
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(tag) = p.stack.last() {
        let msg = format!("the file ends inside an element ({tag:?})");
        return Err(p.error(Some(text.len()), None, None, ErrorKind::Xml(msg)));
    }
    if !seen_root {
        return Err(p.error(None, None, None, ErrorKind::Xml("no root element".into())));
    }
    let references = std::mem::take(&mut p.references);
    p.resolve_named_materials(references)?;
    // A normal map is sampled at the texture coordinates: it needs them.
    if let Some(index) = p
        .doc
        .buffers
        .iter()
        .position(|b| b.material.normal_texture.is_some() && b.texcoords.is_none())
    {
        let element = Some("material/normal_texture".to_owned());
        return Err(p.error(
            None,
            Some(index),
            element,
            ErrorKind::NormalMapWithoutTexcoords,
        ));
    }
    Ok(p.doc)
}

impl<'a> Parser<'a> {
    fn error(
        &self,
        at: Option<usize>,
        buffer: Option<usize>,
        element: Option<String>,
        kind: ErrorKind,
    ) -> LoadError {
        LoadErrorDetails {
            file: self.file.to_path_buf(),
            position: at.map(|o| LineColumn::of(self.text, o)),
            buffer,
            element,
            kind,
        }
        .into()
    }

    fn buffer_index(&self) -> Option<usize> {
        self.buffer.as_ref().map(|_| self.doc.buffers.len())
    }

    /// An error inside the current buffer (or bone, or at mesh level).
    fn element_error(&self, at: usize, element: impl Into<String>, kind: ErrorKind) -> LoadError {
        self.error(Some(at), self.buffer_index(), Some(element.into()), kind)
    }

    fn open(&mut self, name: &str, at: usize, seen_root: &mut bool) -> Result<(), LoadError> {
        let parent = self.stack.last().copied();
        let tag = match parent {
            None if *seen_root => {
                let msg = format!("a second root element <{name}>");
                return Err(self.error(Some(at), None, None, ErrorKind::Xml(msg)));
            }
            None if name == "mesh" => {
                *seen_root = true;
                Tag::Mesh
            }
            None => return Err(self.error(Some(at), None, None, ErrorKind::NotAMesh(name.into()))),
            Some(Tag::Mesh) => match name {
                "buffers" => Tag::Buffers,
                "submeshes" => {
                    self.doc.layout = Layout::Submeshes;
                    Tag::Buffers
                }
                "last_frame" => Tag::Text(TextField::LastFrame),
                "bones" => Tag::Bones,
                "materials" => Tag::Materials,
                _ => Tag::Unknown,
            },
            Some(Tag::Materials) if name == "material" => {
                self.named = Some(OpenNamed {
                    element: NamedMaterialElement::default(),
                    start: at,
                    seen: 0,
                });
                Tag::NamedMaterial
            }
            Some(Tag::NamedMaterial) => match (name, TextField::material(name)) {
                ("name", _) => Tag::Text(TextField::MaterialName),
                (_, Some(field)) => {
                    let n = self.named.as_mut().expect("inside a named material");
                    let bit = 1 << field as u32;
                    if n.seen & bit != 0 {
                        let element = format!("materials/material/{name}");
                        return Err(self.error(
                            Some(at),
                            None,
                            Some(element),
                            ErrorKind::Duplicate,
                        ));
                    }
                    n.seen |= bit;
                    Tag::Text(field)
                }
                _ => Tag::Unknown,
            },
            Some(Tag::Buffers) if name == "buffer" || name == "submesh" => {
                self.buffer = Some(OpenBuffer {
                    element: BufferElement::default(),
                    start: at,
                    list_starts: [None; List::ALL.len()],
                    material_seen: 0,
                    reference: None,
                });
                Tag::Buffer
            }
            Some(Tag::Buffer) => match (name, List::from_name(name)) {
                ("material", _) => Tag::Material,
                ("texture", _) => Tag::Text(TextField::Texture),
                (_, Some(list)) => {
                    let b = self.buffer.as_mut().expect("inside a buffer");
                    if b.list_starts[list as usize].replace(at).is_some() {
                        return Err(self.element_error(at, name, ErrorKind::Duplicate));
                    }
                    let e = &mut b.element;
                    match list {
                        List::Indices | List::Coords => {}
                        List::Texcoords => e.texcoords = Some(Vec::new()),
                        List::Normals => e.normals = Some(Vec::new()),
                        List::Tangents => e.tangents = Some(Vec::new()),
                        List::BoneIndices => e.bone_indices = Some(Vec::new()),
                        List::BoneWeights => e.bone_weights = Some(Vec::new()),
                    }
                    self.open_list = Some(list);
                    Tag::List(list)
                }
                _ => Tag::Unknown,
            },
            Some(Tag::Material) => match TextField::material(name) {
                Some(field) => {
                    let b = self.buffer.as_mut().expect("inside a buffer");
                    let bit = 1 << field as u32;
                    if b.material_seen & bit != 0 {
                        return Err(self.element_error(
                            at,
                            format!("material/{name}"),
                            ErrorKind::Duplicate,
                        ));
                    }
                    b.material_seen |= bit;
                    Tag::Text(field)
                }
                None => Tag::Unknown,
            },
            Some(Tag::Bones) if name == "bone" => {
                self.bone = Some((BoneElement::default(), at));
                Tag::Bone
            }
            Some(Tag::Bone) => TextField::bone(name).map_or(Tag::Unknown, Tag::Text),
            _ => Tag::Unknown,
        };
        if tag == Tag::Unknown && parent != Some(Tag::Unknown) {
            let path = format!("{}/{name}", parent.map_or("", Tag::name));
            if !self.doc.ignored.iter().any(|i| i.path == path) {
                let p = LineColumn::of(self.text, at);
                log::warn!(
                    "{}:{}:{}: <{path}> is not an element farol reads: it is ignored, with what it holds",
                    self.file.display(),
                    p.line,
                    p.column
                );
                self.doc.ignored.push(IgnoredElement {
                    path,
                    line: p.line,
                    column: p.column,
                });
            }
        }
        if let Tag::Text(field) = tag {
            self.open_text = Some(OpenText {
                field,
                start: at,
                text: String::new(),
            });
        }
        self.stack.push(tag);
        Ok(())
    }

    fn text(&mut self, content: &str, end: usize) -> Result<(), LoadError> {
        // Offset of the content in the file: the content is borrowed from it.
        let base = self.text.as_ptr() as usize;
        let ptr = content.as_ptr() as usize;
        let start = if ptr >= base && ptr + content.len() <= base + self.text.len() {
            ptr - base
        } else {
            end.saturating_sub(content.len())
        };
        if let Some(open) = self.open_text.as_mut() {
            open.text.push_str(content);
            return Ok(());
        }
        let Some(list) = self.open_list else {
            // `<material>default</material>` in a submesh: a reference to a
            // named material (the current layout's `<material>` holds
            // elements, and only whitespace between them).
            if self.stack.last() == Some(&Tag::Material) && !content.trim().is_empty() {
                let b = self.buffer.as_mut().expect("materials are inside buffers");
                b.reference
                    .get_or_insert_with(|| (start, String::new()))
                    .1
                    .push_str(content);
                return Ok(());
            }
            if self.stack.is_empty() && !content.trim().is_empty() {
                let msg = "text outside the root element".to_owned();
                return Err(self.error(Some(start), None, None, ErrorKind::Xml(msg)));
            }
            return Ok(()); // whitespace between elements, or text in an unknown element
        };
        let bytes = content.as_bytes();
        let e = &mut self
            .buffer
            .as_mut()
            .expect("lists are inside buffers")
            .element;
        let result = match list {
            List::Indices => parse_list(bytes, &mut e.indices),
            List::Coords => parse_list(bytes, &mut e.coords),
            List::Texcoords => parse_list(bytes, e.texcoords.get_or_insert_default()),
            List::Normals => parse_list(bytes, e.normals.get_or_insert_default()),
            List::Tangents => parse_list(bytes, e.tangents.get_or_insert_default()),
            List::BoneIndices => parse_list(bytes, e.bone_indices.get_or_insert_default()),
            List::BoneWeights => parse_list(bytes, e.bone_weights.get_or_insert_default()),
        };
        let expected = match list {
            List::Indices => "unsigned integer",
            List::BoneIndices => "integer",
            _ => "number",
        };
        result.map_err(|err| self.number_error(start, list.name(), err, expected))
    }

    fn number_error(
        &self,
        text_start: usize,
        element: &str,
        err: NumberError,
        expected: &'static str,
    ) -> LoadError {
        let kind = match err.problem {
            NumberProblem::Malformed => ErrorKind::BadNumber {
                index: err.index,
                text: err.text,
                expected,
            },
            NumberProblem::NotFinite => ErrorKind::NotFinite {
                index: err.index,
                text: err.text,
            },
        };
        self.element_error(text_start + err.offset, element, kind)
    }

    fn close(&mut self, at: usize) -> Result<(), LoadError> {
        match self.stack.pop() {
            Some(Tag::List(_)) => self.open_list = None,
            Some(Tag::Text(_)) => {
                let open = self.open_text.take().expect("a text field is open");
                self.finish_text(open)?;
            }
            Some(Tag::Buffer) => {
                let mut b = self.buffer.take().expect("a buffer is open");
                let index = self.doc.buffers.len();
                if let Some((at, name)) = b.reference.take() {
                    self.references.push((index, at, name.trim().to_owned()));
                }
                let element = self.finish_buffer(b, index)?;
                self.doc.buffers.push(element);
            }
            Some(Tag::Bone) => {
                let (bone, start) = self.bone.take().expect("a bone is open");
                self.finish_bone(&bone, start)?;
                self.doc.bones.push(bone);
            }
            Some(Tag::NamedMaterial) => {
                let named = self.named.take().expect("a named material is open");
                self.finish_named(named)?;
            }
            Some(_) => {}
            None => {
                let msg = "closing tag without an opening one".to_owned();
                return Err(self.error(Some(at), None, None, ErrorKind::Xml(msg)));
            }
        }
        Ok(())
    }

    fn finish_text(&mut self, open: OpenText) -> Result<(), LoadError> {
        let value = open.text.trim();
        let name = |n: &str| format!("material/{n}");
        // Offset of the trimmed value in the file (best effort: the text may
        // have come in pieces around entity references).
        let at = open.start;
        match open.field {
            TextField::MaterialName => {
                if let Some(n) = self.named.as_mut() {
                    n.element.name = value.to_owned();
                }
            }
            TextField::Texture | TextField::ReflectTexture | TextField::RefractTexture => {
                let names: Vec<String> = value
                    .split(',')
                    .map(|s| s.trim().to_owned())
                    .filter(|s| !s.is_empty())
                    .collect();
                let (element, slot) = match open.field {
                    TextField::Texture if self.stack.last() == Some(&Tag::Buffer) => (
                        "texture".to_owned(),
                        self.material().map(|m| &mut m.texture),
                    ),
                    TextField::Texture => {
                        (name("texture"), self.material().map(|m| &mut m.texture))
                    }
                    TextField::ReflectTexture => (
                        name("reflect_texture"),
                        self.material().map(|m| &mut m.reflect_texture),
                    ),
                    _ => (
                        name("refract_texture"),
                        self.material().map(|m| &mut m.refract_texture),
                    ),
                };
                match names.len() {
                    0 => {}
                    1 | 6 => {
                        if let Some(slot) = slot {
                            *slot = Some(names);
                        }
                    }
                    count => {
                        let kind = ErrorKind::ValueCount {
                            count,
                            expected: "1 name, or 6 for a cube map",
                        };
                        return Err(self.element_error(at, element, kind));
                    }
                }
            }
            TextField::NormalTexture => {
                let v = (!value.is_empty()).then(|| value.to_owned());
                if let Some(m) = self.material() {
                    m.normal_texture = v;
                }
            }
            TextField::Color => {
                let mut v = Vec::with_capacity(4);
                parse_list::<f32>(value.as_bytes(), &mut v)
                    .map_err(|e| self.number_error(at, &name("color"), e, "number"))?;
                let color = match v[..] {
                    [r, g, b] => [r, g, b, 1.0],
                    [r, g, b, a] => [r, g, b, a],
                    _ => {
                        let kind = ErrorKind::ValueCount {
                            count: v.len(),
                            expected: "4 (r,g,b,a) or 3 (r,g,b)",
                        };
                        return Err(self.element_error(at, name("color"), kind));
                    }
                };
                if let Some(m) = self.material() {
                    m.color = Some(color);
                }
            }
            TextField::Shininess => {
                let s = parse_shininess(value)
                    .map_err(|kind| self.element_error(at, name("shininess"), kind))?;
                if let Some(m) = self.material() {
                    m.shininess = Some(s);
                }
            }
            TextField::RefractCoef => {
                let v = parse_f32(value.as_bytes()).map_err(|p| {
                    let err = NumberError {
                        offset: 0,
                        index: 0,
                        text: value.chars().take(40).collect(),
                        problem: p,
                    };
                    self.number_error(at, &name("refract_coef"), err, "number")
                })?;
                if v <= 0.0 {
                    let kind = ErrorKind::NotPositive(value.to_owned());
                    return Err(self.element_error(at, name("refract_coef"), kind));
                }
                if let Some(m) = self.material() {
                    m.refract_coef = Some(v);
                }
            }
            TextField::Blend => {
                let blend = match value.to_ascii_lowercase().as_str() {
                    "alpha" => BlendMode::Alpha,
                    "add" => BlendMode::Add,
                    "mul" => BlendMode::Mul,
                    _ => {
                        let kind = ErrorKind::BadWord {
                            text: value.to_owned(),
                            allowed: "alpha, add, mul",
                        };
                        return Err(self.element_error(at, name("blend"), kind));
                    }
                };
                if let Some(m) = self.material() {
                    m.blend = Some(blend);
                }
            }
            TextField::Culling | TextField::DepthWrite | TextField::Lighting => {
                let element = match open.field {
                    TextField::Culling => name("culling"),
                    TextField::DepthWrite => name("depthwrite"),
                    _ => name("lighting"),
                };
                let flag = match value.to_ascii_lowercase().as_str() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => {
                        let kind = ErrorKind::BadWord {
                            text: value.to_owned(),
                            allowed: "true, false",
                        };
                        return Err(self.element_error(at, element, kind));
                    }
                };
                let field = open.field;
                if let Some(m) = self.material() {
                    match field {
                        TextField::Culling => m.culling = Some(flag),
                        TextField::DepthWrite => m.depth_write = Some(flag),
                        _ => m.lighting = Some(flag),
                    }
                }
            }
            TextField::LastFrame => {
                let v = parse_u32(value.as_bytes()).map_err(|p| {
                    let err = NumberError {
                        offset: 0,
                        index: 0,
                        text: value.chars().take(40).collect(),
                        problem: p,
                    };
                    self.number_error(at, "last_frame", err, "unsigned integer")
                })?;
                self.doc.last_frame = Some(v);
            }
            TextField::BoneName | TextField::BoneParent => {
                if let Some((bone, _)) = self.bone.as_mut() {
                    if open.field == TextField::BoneName {
                        bone.name = value.to_owned();
                    } else {
                        bone.parent = (!value.is_empty()).then(|| value.to_owned());
                    }
                }
            }
            TextField::BoneInvPose
            | TextField::BonePositions
            | TextField::BoneRotations
            | TextField::BoneScales => {
                let element = match open.field {
                    TextField::BoneInvPose => "bone/inv_pose",
                    TextField::BonePositions => "bone/positions",
                    TextField::BoneRotations => "bone/rotations",
                    _ => "bone/scales",
                };
                let mut v = Vec::new();
                // Offsets inside the list are relative to the untrimmed text.
                let lead = open.text.len() - open.text.trim_start().len();
                parse_list::<f32>(value.as_bytes(), &mut v)
                    .map_err(|e| self.number_error(at + lead, element, e, "number"))?;
                if let Some((bone, _)) = self.bone.as_mut() {
                    *match open.field {
                        TextField::BoneInvPose => &mut bone.inv_pose,
                        TextField::BonePositions => &mut bone.positions,
                        TextField::BoneRotations => &mut bone.rotations,
                        _ => &mut bone.scales,
                    } = v;
                }
            }
        }
        Ok(())
    }

    /// The material the fields being read belong to: a named one (older
    /// layout), else the open buffer's.
    fn material(&mut self) -> Option<&mut MaterialElement> {
        if let Some(n) = self.named.as_mut() {
            return Some(&mut n.element.material);
        }
        self.buffer.as_mut().map(|b| &mut b.element.material)
    }

    /// Closes a named material: its name must be given, and given once.
    fn finish_named(&mut self, named: OpenNamed) -> Result<(), LoadError> {
        let name = &named.element.name;
        let element = Some("materials/material/name".to_owned());
        if name.is_empty() {
            return Err(self.error(Some(named.start), None, element, ErrorKind::Missing));
        }
        if self.doc.materials.iter().any(|m| &m.name == name) {
            return Err(self.error(Some(named.start), None, element, ErrorKind::Duplicate));
        }
        self.doc.materials.push(named.element);
        Ok(())
    }

    /// Gives every submesh that names a material that material, its own
    /// fields (a `<texture>`) over it. Materials may come after the submeshes
    /// that name them, so this runs once the whole file is read.
    fn resolve_named_materials(
        &mut self,
        references: Vec<(usize, usize, String)>,
    ) -> Result<(), LoadError> {
        for (index, at, name) in references {
            let Some(named) = self.doc.materials.iter().find(|m| m.name == name) else {
                let defined: Vec<&str> =
                    self.doc.materials.iter().map(|m| m.name.as_str()).collect();
                let kind = ErrorKind::UnknownMaterial {
                    name,
                    defined: if defined.is_empty() {
                        "no named material".to_owned()
                    } else {
                        let quoted: Vec<String> =
                            defined.iter().map(|d| format!("{d:?}")).collect();
                        format!("only {}", quoted.join(", "))
                    },
                };
                return Err(self.error(Some(at), Some(index), Some("material".into()), kind));
            };
            let base = named.material.clone();
            let own = &mut self.doc.buffers[index].material;
            *own = MaterialElement {
                texture: own.texture.take().or(base.texture),
                color: own.color.or(base.color),
                shininess: own.shininess.or(base.shininess),
                normal_texture: own.normal_texture.take().or(base.normal_texture),
                reflect_texture: own.reflect_texture.take().or(base.reflect_texture),
                refract_texture: own.refract_texture.take().or(base.refract_texture),
                refract_coef: own.refract_coef.or(base.refract_coef),
                blend: own.blend.or(base.blend),
                culling: own.culling.or(base.culling),
                depth_write: own.depth_write.or(base.depth_write),
                lighting: own.lighting.or(base.lighting),
            };
            self.doc.buffers[index].material_name = Some(name);
        }
        Ok(())
    }

    fn finish_buffer(&self, b: OpenBuffer, index: usize) -> Result<BufferElement, LoadError> {
        let OpenBuffer {
            mut element,
            start,
            list_starts,
            ..
        } = b;
        let err = |list: List, kind| -> LoadError {
            LoadErrorDetails {
                file: self.file.to_path_buf(),
                position: Some(LineColumn::of(
                    self.text,
                    list_starts[list as usize].unwrap_or(start),
                )),
                buffer: Some(index),
                element: Some(list.name().to_owned()),
                kind,
            }
            .into()
        };
        if list_starts[List::Coords as usize].is_none() {
            return Err(err(List::Coords, ErrorKind::Missing));
        }
        let coords = element.coords.len();
        if coords % 3 != 0 {
            return Err(err(
                List::Coords,
                ErrorKind::NotMultiple {
                    count: coords,
                    per: 3,
                },
            ));
        }
        let vertices = coords / 3;
        // Optional per-vertex lists: an empty one counts as absent.
        fn check<T>(
            list: &mut Option<Vec<T>>,
            per: usize,
            vertices: usize,
        ) -> Result<(), ErrorKind> {
            match list {
                Some(v) if v.is_empty() && vertices > 0 => *list = None,
                Some(v) if v.len() != per * vertices => {
                    return Err(ErrorKind::CountMismatch {
                        count: v.len(),
                        vertices,
                        expected: per * vertices,
                    });
                }
                _ => {}
            }
            Ok(())
        }
        let e = &mut element;
        check(&mut e.texcoords, 2, vertices).map_err(|k| err(List::Texcoords, k))?;
        check(&mut e.normals, 3, vertices).map_err(|k| err(List::Normals, k))?;
        check(&mut e.tangents, 3, vertices).map_err(|k| err(List::Tangents, k))?;
        check(&mut e.bone_indices, 4, vertices).map_err(|k| err(List::BoneIndices, k))?;
        check(&mut e.bone_weights, 4, vertices).map_err(|k| err(List::BoneWeights, k))?;

        if list_starts[List::Indices as usize].is_none() {
            // No index list: the vertices are the triangle list.
            if vertices % 3 != 0 {
                return Err(err(List::Indices, ErrorKind::Missing));
            }
            e.indices = (0..vertices as u32).collect();
        }
        let count = e.indices.len();
        if count % List::Indices.per() != 0 {
            return Err(err(List::Indices, ErrorKind::NotMultiple { count, per: 3 }));
        }
        if let Some((position, &value)) = e
            .indices
            .iter()
            .enumerate()
            .find(|&(_, &i)| i as usize >= vertices)
        {
            return Err(err(
                List::Indices,
                ErrorKind::IndexOutOfRange {
                    position,
                    value,
                    vertices,
                },
            ));
        }
        Ok(element)
    }

    fn finish_bone(&self, bone: &BoneElement, start: usize) -> Result<(), LoadError> {
        let lists = [
            ("bone/inv_pose", &bone.inv_pose, 16),
            ("bone/positions", &bone.positions, 4),
            ("bone/rotations", &bone.rotations, 5),
            ("bone/scales", &bone.scales, 4),
        ];
        for (element, values, per) in lists {
            let bad = if per == 16 {
                values.len() != 16
            } else {
                values.len() % per != 0
            };
            if bad {
                let kind = if per == 16 {
                    ErrorKind::ValueCount {
                        count: values.len(),
                        expected: "16 (a column-major 4×4 matrix)",
                    }
                } else {
                    ErrorKind::NotMultiple {
                        count: values.len(),
                        per,
                    }
                };
                return Err(self.error(
                    Some(start),
                    None,
                    Some(format!("{element} of {:?}", bone.name)),
                    kind,
                ));
            }
            for key in values.chunks_exact(per).filter(|_| per != 16) {
                let frame = key[0];
                if frame < 0.0 || frame.fract() != 0.0 || frame > u32::MAX as f32 {
                    return Err(self.error(
                        Some(start),
                        None,
                        Some(element.to_owned()),
                        ErrorKind::BadFrame(frame),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn parse_shininess(value: &str) -> Result<u8, ErrorKind> {
    let bad_number = || ErrorKind::BadNumber {
        index: 0,
        text: value.chars().take(40).collect(),
        expected: "integer",
    };
    let v: f64 = if let Ok(i) = value.parse::<i64>() {
        i as f64
    } else {
        // Tolerate "16.0"; reject fractions.
        let f = parse_f32(value.as_bytes()).map_err(|_| bad_number())?;
        if f.fract() != 0.0 {
            return Err(bad_number());
        }
        f64::from(f)
    };
    if (0.0..=255.0).contains(&v) {
        Ok(v as u8)
    } else {
        Err(ErrorKind::ShininessOutOfRange(value.to_owned()))
    }
}
