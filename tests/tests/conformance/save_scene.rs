//! The lab's save: a world built from a scene file and edited through the
//! panel's model is written back as TOML, read again and rebuilt, and the
//! rebuilt world's frame is the edited world's, pixel for pixel (the CPU
//! reference draws both).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use farol_conformance::fixtures;
use farol_core::glam::{Vec3, Vec4};
use farol_core::{BlendMode, World};
use farol_lab::{Edit, Lab};
use farol_scene::SceneFile;

fn frame(world: &mut World, size: [u32; 2]) -> image::RgbaImage {
    farol_reference::ReferenceRenderer::new(size[0], size[1])
        .render(world)
        .unwrap()
}

#[test]
fn an_edited_world_saved_and_loaded_draws_the_same_frame() {
    for scene in ["spot-lights.toml", "shadow-pcf.toml", "practice5.toml"] {
        let path = fixtures::scenes_dir().join(scene);
        let file = SceneFile::load(&path).unwrap();
        let size = file.render.size;
        let mut world = file.build(&path, 0.0).unwrap().world;
        let before = frame(&mut world, size);

        // Edits through the panel's model: ambient, a light, a material,
        // the camera, the shadows.
        let mut lab = Lab::new();
        let light = world.lights()[0];
        let model = world
            .entities()
            .find(|(_, e)| e.as_model().is_some())
            .map(|(id, _)| id)
            .unwrap();
        for edit in [
            Edit::Ambient(Vec3::new(0.2, 0.1, 0.3)),
            Edit::LightColor(light, Vec3::new(0.2, 1.0, 0.4)),
            Edit::LightAttenuation(light, 0.3),
            Edit::MaterialColor(model, 0, Vec4::new(0.3, 0.6, 0.9, 1.0)),
            Edit::MaterialShininess(model, 0, 90),
            Edit::MaterialBlend(model, 0, BlendMode::Add),
            Edit::CameraFov(50.0),
            Edit::CameraPlanes(0.2, 30.0),
            Edit::ShadowBias(0.002, 0.001),
        ] {
            assert!(lab.apply(&mut world, &edit), "{scene}: {edit:?}");
        }
        // Orbits at half speed (p5's red light orbits).
        let orbiting: Vec<_> = world
            .lights()
            .iter()
            .copied()
            .filter(|&id| world.get(id).unwrap().has_update())
            .collect();
        for &id in &orbiting {
            assert!(lab.apply(&mut world, &Edit::Speed(id, 0.5)), "{scene}");
        }
        let edited = frame(&mut world, size);
        assert_ne!(edited, before, "{scene}: the edits show");

        // Saved, read back, rebuilt: the same frame.
        let text = file.with_world(&world).to_toml(&path).unwrap();
        let again = SceneFile::parse(&text, &path).unwrap();
        let mut rebuilt = again.build(&path, 0.0).unwrap().world;
        assert_eq!(
            frame(&mut rebuilt, size),
            edited,
            "{scene}: the saved scene draws as the edited world"
        );
        // And saving the rebuilt world changes nothing more.
        assert_eq!(again.with_world(&rebuilt), again, "{scene}");
        // A second later the orbits have turned alike: the speed was saved.
        world.update(1.0);
        rebuilt.update(1.0);
        assert_eq!(
            frame(&mut rebuilt, size),
            frame(&mut world, size),
            "{scene}: one second on"
        );
        if scene == "practice5.toml" {
            assert_eq!(orbiting.len(), 1, "p5's red light orbits");
        }
    }
}
