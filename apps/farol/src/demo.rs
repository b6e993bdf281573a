//! `farol demo` and `farol view`: the course's practices (Practice 5's lit
//! bunny, Practice 6's column with smoke and flame, Practice 7's sky,
//! reflection, refraction and normal map, Practice 8's shadows, Practice 9's
//! skinned tentacle), and any mesh under a default
//! light rig.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use farol_core::glam::Vec3;
use farol_core::{Camera, Entity, Light, Mesh, Transform, Viewport, World};

/// A practice `farol demo` shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Practice {
    /// Practice 5, lighting: the bunny, a white sun and an orbiting red light.
    P5,
    /// Practice 6, blending, billboards and particles: a column with smoke
    /// (alpha blending) and a flame (additive) on top, the camera orbiting.
    P6,
    /// Practice 7, cube maps: a skybox, a reflective and a refractive model
    /// and a normal-mapped brick cube, the camera orbiting with a light.
    P7,
    /// Practice 8, shadow maps: a textured ground with boxes and columns
    /// under a turning sun, the shadow map on (`m` shows it).
    P8,
    /// Practice 9, skeletal animation: a skinned tentacle in place of the
    /// course's dwarf, playing at 16 fps (`p` pauses it, `.` steps a frame,
    /// `b` shows the bones).
    P9,
    /// Beyond the course, lights at scale: `--count` coloured point lights
    /// with ranges (256 by default) wandering over a floor of bunnies, drawn
    /// in one pass through the light buffer and its cluster grid.
    Lights,
}

impl Practice {
    /// Its scene file, shipped with farol (the demo draws exactly it).
    pub fn scene(self) -> PathBuf {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        match self {
            Self::P5 => root.join("scenes/practice5.toml"),
            Self::P6 => root.join("practices/p6/p6.toml"),
            Self::P7 => root.join("practices/p7/p7.toml"),
            Self::P8 => root.join("practices/p8/p8.toml"),
            Self::P9 => root.join("practices/p9/p9.toml"),
            // Made by farol_scene::many_lights_text; named here so that its
            // meshes resolve from `scenes/`.
            Self::Lights => root.join("scenes/lights.toml"),
        }
    }
    /// The window's title.
    pub fn title(self) -> &'static str {
        match self {
            Self::P5 => "farol — Practice 5",
            Self::P6 => "farol — Practice 6",
            Self::P7 => "farol — Practice 7",
            Self::P8 => "farol — Practice 8",
            Self::P9 => "farol — Practice 9",
            Self::Lights => "farol — many lights",
        }
    }
    /// Where the animation goes without a display.
    pub fn default_out(self) -> &'static str {
        match self {
            Self::P5 => "farol-demo.gif",
            Self::P6 => "farol-demo-p6.gif",
            Self::P7 => "farol-demo-p7.gif",
            Self::P8 => "farol-demo-p8.gif",
            Self::P9 => "farol-demo-p9.gif",
            Self::Lights => "farol-demo-lights.gif",
        }
    }
}

/// What `farol demo` changes in a practice's scene.
#[derive(Debug, Clone, Default)]
pub struct DemoOptions<'a> {
    /// Show this mesh in place of the first model.
    pub mesh: Option<&'a Path>,
    /// Take every mesh and texture the scene names from this folder, by
    /// file name (a course `data/` folder).
    pub course_data: Option<&'a Path>,
    /// The emitters' seed.
    pub seed: Option<u64>,
    /// How many lights the `lights` demo has (0: its default, 256).
    pub count: usize,
}

/// The `lights` demo's light count without `--count`.
pub const DEFAULT_LIGHT_COUNT: usize = 256;

/// The demo's world: `practice`'s scene at `size`, changed as `options` say.
#[cfg(test)]
pub fn demo_world(
    practice: Practice,
    options: &DemoOptions<'_>,
    size: (u32, u32),
) -> Result<World> {
    let (scene, file) = demo_scene(practice, options, size)?;
    Ok(file.build(&scene, 0.0)?.world)
}

/// The practice's scene file and its text as the options change it (what
/// the demo's world is built from, and what the lab's "save scene" writes
/// back).
pub fn demo_scene(
    practice: Practice,
    options: &DemoOptions<'_>,
    size: (u32, u32),
) -> Result<(std::path::PathBuf, farol_scene::SceneFile)> {
    let scene = practice.scene();
    let mut file = if practice == Practice::Lights {
        let count = if options.count == 0 {
            DEFAULT_LIGHT_COUNT
        } else {
            options.count
        };
        let text =
            farol_scene::many_lights_text(count, "../data/bunny.msh.xml", "../data/cube.msh.xml");
        farol_scene::SceneFile::parse(&text, &scene)?
    } else {
        farol_scene::SceneFile::load(&scene)
            .context("the demo's scene file (run farol from its repository)")?
    };
    file.render.size = [size.0, size.1];
    if let Some(dir) = options.course_data {
        use_course_data(&mut file, &scene, dir)?;
    }
    if let Some(m) = options.mesh {
        let Some(first) = file.model.first_mut() else {
            bail!("{}: no model to replace", scene.display());
        };
        first.mesh = std::path::absolute(m).with_context(|| format!("{}", m.display()))?;
    }
    if let Some(seed) = options.seed {
        file.world.seed = seed;
    }
    Ok((scene, file))
}

/// Points every mesh and texture of `file` at the file of the same name in
/// `dir` (the course's names are the stand-ins' names); a missing one is an
/// error that names it.
pub fn use_course_data(file: &mut farol_scene::SceneFile, scene: &Path, dir: &Path) -> Result<()> {
    if !dir.is_dir() {
        bail!("--course-data {}: not a folder", dir.display());
    }
    let dir = std::path::absolute(dir).with_context(|| dir.display().to_string())?;
    let swap = |path: &mut PathBuf| -> Result<()> {
        let name = path
            .file_name()
            .with_context(|| format!("{}: {} names no file", scene.display(), path.display()))?;
        let course = dir.join(name);
        if !course.is_file() {
            bail!(
                "--course-data {}: {} is missing (the course's file for {})",
                dir.display(),
                name.to_string_lossy(),
                path.display()
            );
        }
        *path = course;
        Ok(())
    };
    for m in &mut file.model {
        swap(&mut m.mesh)?;
    }
    let materials = file
        .billboard
        .iter_mut()
        .map(|b| &mut b.material)
        .chain(file.emitter.iter_mut().map(|e| &mut e.material));
    for m in materials {
        if let Some(t) = &mut m.texture {
            swap(t)?;
        }
    }
    Ok(())
}

/// Loads a `.msh.xml`, a glTF (`.gltf`, `.glb`: its default scene) or an
/// `.obj` file as a mesh.
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    if farol_gltf::is_gltf(path) {
        return Ok(farol_gltf::load(path, None)?.mesh);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let base = path.parent().unwrap_or(Path::new(""));
    if ext == "obj" {
        Ok(crate::convert::obj_to_document(path)?.to_mesh(base))
    } else {
        Ok(farol_mesh_xml::load(path)?)
    }
}

/// `farol view`'s world: the mesh, ambient 0.2, a white headlight (a directional
/// light that follows the camera), the camera framing the mesh from its bounds.
/// A glTF file brings its own: its first camera and its lights, where it has
/// them, and it plays its first animation.
pub fn view_world(path: &Path, size: (u32, u32)) -> Result<World> {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let mut world = World::new();
    // A glTF file's nodes as entities (where it allows: else one mesh).
    let (mesh, lights, cameras) = if farol_gltf::is_gltf(path) {
        let options = farol_gltf::Options {
            nodes: true,
            ..farol_gltf::Options::default()
        };
        let imported = farol_gltf::load_with(path, &options)?;
        if imported.nodes.is_empty() {
            (Some(imported.mesh), imported.lights, imported.cameras)
        } else {
            imported.spawn(&mut world, &name, Transform::IDENTITY);
            (None, imported.lights, imported.cameras)
        }
    } else {
        (Some(load_mesh(path)?), Vec::new(), Vec::new())
    };
    let bounds = match &mesh {
        Some(mesh) => mesh.bounds(),
        None => world.model_bounds(),
    }
    .with_context(|| format!("{}: the mesh has no vertices", path.display()))?;
    world.set_ambient(Vec3::splat(0.2));
    let mut camera = Camera::perspective(60.0, 0.01, 1000.0, Viewport::full(size.0, size.1));
    let transform = if let Some(c) = cameras.first() {
        camera.projection = c.projection;
        c.transform
    } else {
        let rotation = Transform::rotation_from_euler(Vec3::new(-20.0, 30.0, 0.0));
        let radius = 0.5 * (bounds.1 - bounds.0).length();
        if let farol_core::Projection::Perspective { near, far, .. } = &mut camera.projection {
            *near = (radius * 0.01).max(1e-4);
            *far = radius * 100.0;
        }
        Transform {
            position: camera.framing_position(rotation, bounds),
            rotation,
            scale: Vec3::ONE,
        }
    };
    world.add(Entity::camera("camera", camera).with_transform(transform));
    if lights.is_empty() {
        world.add(Entity::light(
            "headlight",
            Light::directional(transform.rotation * Vec3::Z, Vec3::ONE),
        ));
    }
    for l in lights {
        world.add(Entity::light(l.name, l.light).with_position(l.position));
    }
    if let Some(mesh) = mesh {
        // A glTF file plays its first animation.
        let plays = farol_gltf::is_gltf(path) && mesh.skeleton.is_some();
        let mut model = Entity::model(name, Arc::new(mesh));
        if let Some(m) = model.as_model_mut() {
            m.animate = plays;
        }
        world.add(model);
    }
    Ok(world)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn course_data_takes_the_courses_files_by_name_and_names_a_missing_one() {
        let dir = std::env::temp_dir().join(format!("farol-course-data-{}", std::process::id()));
        // The course's names: farol's stand-ins carry them.
        let written = crate::standins::write_all(&dir).unwrap();
        let options = DemoOptions {
            course_data: Some(&dir),
            ..DemoOptions::default()
        };
        // Practice 7's four meshes by the course's names, their images
        // named inside them.
        let p7 = demo_world(Practice::P7, &options, (64, 48)).unwrap();
        let skies = p7
            .entities()
            .filter(|(_, e)| e.as_skybox().is_some())
            .count();
        assert_eq!(skies, 1);
        for (_, e) in p7.entities() {
            if let Some(m) = e.as_model().or(e.as_skybox()) {
                let t = m.mesh.parts[0].material.textures();
                assert!(t.iter().any(|b| *b != farol_core::TextureBinding::None));
            }
        }
        // Practice 8's scene.msh.xml, its texture.png named inside it,
        // shadows on.
        let p8 = demo_world(Practice::P8, &options, (64, 48)).unwrap();
        assert!(p8.shadows());
        let model = p8.entities().find_map(|(_, e)| e.as_model()).unwrap();
        match model.mesh.parts[0].material.texture() {
            Some(farol_core::TextureSource::Image(p)) => {
                assert!(
                    p.starts_with(&dir) && p.ends_with("texture.png"),
                    "{}",
                    p.display()
                );
            }
            other => panic!("{other:?}"),
        }
        // Practice 9's dwarf.msh.xml, its skeleton playing.
        let p9 = demo_world(Practice::P9, &options, (64, 48)).unwrap();
        let model = p9.entities().find_map(|(_, e)| e.as_model()).unwrap();
        assert!(model.animate);
        assert_eq!(model.mesh.skeleton.as_ref().map(|s| s.bones.len()), Some(5));
        let world = demo_world(Practice::P6, &options, (64, 48)).unwrap();
        let emitters = world.entities().filter_map(|(_, e)| e.as_emitter()).count();
        assert_eq!(emitters, 2);
        // Every texture the emitters read is in the folder.
        for (_, e) in world.entities() {
            if let Some(em) = e.as_emitter() {
                assert!(
                    em.material
                        .image()
                        .and_then(farol_core::ImageRef::path)
                        .unwrap()
                        .starts_with(&dir)
                );
            }
        }
        // Without smoke.png the error names it.
        std::fs::remove_file(dir.join("smoke.png")).unwrap();
        let err = demo_world(Practice::P6, &options, (64, 48))
            .unwrap_err()
            .to_string();
        assert!(err.contains("smoke.png is missing"), "{err}");
        for f in written {
            let _ = std::fs::remove_file(f);
        }
        std::fs::remove_dir_all(&dir).unwrap();
        // Not a folder at all.
        let err = demo_world(Practice::P6, &options, (64, 48))
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a folder"), "{err}");
    }

    #[test]
    fn every_practice_scene_loads() {
        for p in [
            Practice::P5,
            Practice::P6,
            Practice::P7,
            Practice::P8,
            Practice::P9,
            Practice::Lights,
        ] {
            let w = demo_world(p, &DemoOptions::default(), (64, 48)).unwrap();
            assert_eq!(w.cameras().len(), 1);
        }
    }

    #[test]
    fn the_lights_demo_has_the_count_asked_for_all_ranged() {
        for count in [1, 17, 300] {
            let options = DemoOptions {
                count,
                ..DemoOptions::default()
            };
            let w = demo_world(Practice::Lights, &options, (64, 48)).unwrap();
            let ranged = w
                .lights()
                .iter()
                .filter_map(|&id| w.get(id)?.as_light())
                .filter(|l| l.range.is_some())
                .count();
            // And the sun, unranged.
            assert_eq!((ranged, w.lights().len()), (count, count + 1));
            let bunnies = w.entities().filter(|(_, e)| e.as_model().is_some()).count();
            assert_eq!(bunnies, 26, "the floor and 25 bunnies");
        }
        let default = demo_world(Practice::Lights, &DemoOptions::default(), (64, 48)).unwrap();
        assert_eq!(default.lights().len(), DEFAULT_LIGHT_COUNT + 1);
    }
}
