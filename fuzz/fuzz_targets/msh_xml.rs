//! The .msh.xml loader on arbitrary bytes: it must never panic, hang or
//! over-allocate; whatever it accepts must convert to a mesh and survive the
//! writer → loader round trip unchanged.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(doc) = farol_mesh_xml::parse_document(text, Path::new("fuzz.msh.xml")) else {
        return;
    };
    let mesh = doc.to_mesh(Path::new(""));
    assert_eq!(mesh.parts.len(), doc.buffers.len());
    let written = farol_mesh_xml::write_document(&doc, farol_mesh_xml::NumberStyle::Exact);
    let back = farol_mesh_xml::parse_document(&written, Path::new("fuzz.msh.xml"))
        .expect("the writer's output loads");
    // The writer writes the current layout, named materials resolved.
    let expected = doc.as_current_layout();
    assert_eq!(format!("{back:?}"), format!("{expected:?}"));
});
