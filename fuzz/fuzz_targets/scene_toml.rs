//! The scene-file loader on arbitrary text: it must never panic; an accepted
//! scene without meshes (no file access) must build into a world.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scene) = farol_scene::SceneFile::parse(text, Path::new("fuzz.toml")) else {
        return;
    };
    if scene.model.is_empty() {
        let built = scene
            .build(Path::new("fuzz.toml"), 1.5)
            .expect("a valid scene without meshes builds");
        assert_eq!(built.world.cameras().len(), 1);
    }
});
