//! The glTF importer on arbitrary bytes (a `.glb` container or `.gltf`
//! JSON): it must never panic, hang or over-allocate; whatever it accepts
//! must be whole triangles over vertices that exist.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // A folder with nothing beside: external URIs fail to read, as they must.
    let Ok(imported) = farol_gltf::parse(Path::new("/nonexistent/fuzz.glb"), data, None) else {
        return;
    };
    for part in &imported.mesh.parts {
        let b = &part.buffer;
        assert_eq!(b.indices().len() % 3, 0);
        assert!(
            b.indices()
                .iter()
                .all(|&i| (i as usize) < b.vertices().len())
        );
        assert!(b.vertices().iter().all(|v| v.position.is_finite()));
    }
});
