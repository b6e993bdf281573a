//! `farol demo` and `farol view`: the course's Practice-5 program, and any mesh
//! under a default light rig.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use farol_core::glam::Vec3;
use farol_core::{Camera, Entity, Light, Mesh, Transform, Viewport, World};

/// The Practice-5 scene file shipped with farol (the demo draws exactly it).
pub fn practice5_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/practice5.toml")
}

/// The demo's world: `scenes/practice5.toml` at `size`, with `mesh` in place of
/// the bunny if given.
pub fn demo_world(mesh: Option<&Path>, size: (u32, u32)) -> Result<World> {
    let scene = practice5_scene();
    let mut file = farol_scene::SceneFile::load(&scene)
        .context("the demo's scene file (run farol from its repository)")?;
    file.render.size = [size.0, size.1];
    if let Some(m) = mesh {
        let Some(first) = file.model.first_mut() else {
            bail!("{}: no model to replace", scene.display());
        };
        first.mesh = std::path::absolute(m).with_context(|| format!("{}", m.display()))?;
    }
    Ok(file.build(&scene, 0.0)?.world)
}

/// Loads a `.msh.xml` or an `.obj` file as a mesh.
pub fn load_mesh(path: &Path) -> Result<Mesh> {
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
pub fn view_world(path: &Path, size: (u32, u32)) -> Result<World> {
    let mesh = load_mesh(path)?;
    let bounds = mesh
        .bounds()
        .with_context(|| format!("{}: the mesh has no vertices", path.display()))?;
    let mut world = World::new();
    world.set_ambient(Vec3::splat(0.2));
    let camera = Camera::perspective(60.0, 0.01, 1000.0, Viewport::full(size.0, size.1));
    let rotation = Transform::rotation_from_euler(Vec3::new(-20.0, 30.0, 0.0));
    let radius = 0.5 * (bounds.1 - bounds.0).length();
    let mut camera = camera;
    if let farol_core::Projection::Perspective { near, far, .. } = &mut camera.projection {
        *near = (radius * 0.01).max(1e-4);
        *far = radius * 100.0;
    }
    let position = camera.framing_position(rotation, bounds);
    world.add(Entity::camera("camera", camera).with_transform(Transform {
        position,
        rotation,
        scale: Vec3::ONE,
    }));
    world.add(Entity::light(
        "headlight",
        Light::directional(rotation * Vec3::Z, Vec3::ONE),
    ));
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    world.add(Entity::model(name, Arc::new(mesh)));
    Ok(world)
}
