//! The scenes every backend renders in the conformance tests. Meshes are made
//! here (a UV sphere through the course-format writer and loader, a quad), and
//! the one texture is written by [`checker_texture`]: nothing is read from
//! outside the repository.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use farol_core::glam::{Vec2, Vec3, Vec4};
use farol_core::{
    Buffer, Camera, Entity, Light, Material, Mesh, TextureSource, Transform, Vertex, Viewport,
    World,
};
use farol_mesh_xml::{NumberStyle, parse_document, synthetic, write_document};

/// A world and the size of the image it is rendered to.
pub struct Scene {
    /// Short name, for file names and messages.
    pub name: &'static str,
    /// The world (one camera covering the whole target, but in [`two_cameras`]).
    pub world: World,
    /// Target width.
    pub width: u32,
    /// Target height.
    pub height: u32,
}

/// Side of the square test images.
pub const SIZE: u32 = 96;

/// The course bunny's material colour.
pub const BUNNY_COLOR: Vec4 = Vec4::new(1.0, 0.7, 0.4, 1.0);

/// A UV sphere of radius 0.5, written as course-format text and loaded back.
pub fn sphere_mesh(rings: u32, segments: u32, shininess: u8) -> Mesh {
    let text = write_document(&synthetic::uv_sphere(rings, segments), NumberStyle::Fixed6);
    let mut mesh = parse_document(&text, Path::new("sphere.msh.xml"))
        .expect("the generated sphere loads")
        .to_mesh(Path::new(""));
    mesh.parts[0].material.set_shininess(shininess);
    mesh.parts[0].material.set_color(BUNNY_COLOR);
    mesh
}

/// A quad in the z = `z` plane from `lo` to `hi`, facing +Z (counter-clockwise
/// seen from +Z), uv (0,0) at its `lo` corner and (1,1) at its `hi` one.
pub fn quad(lo: Vec2, hi: Vec2, z: f32) -> Buffer {
    let v =
        |x: f32, y: f32, u: f32, t: f32| Vertex::new(Vec3::new(x, y, z), Vec2::new(u, t), Vec3::Z);
    Buffer::new(
        vec![
            v(lo.x, lo.y, 0.0, 0.0),
            v(hi.x, lo.y, 1.0, 0.0),
            v(hi.x, hi.y, 1.0, 1.0),
            v(lo.x, hi.y, 0.0, 1.0),
        ],
        vec![0, 1, 2, 0, 2, 3],
    )
    .expect("a valid quad")
}

/// An orthographic camera over `[-1, 1]²` (GL depth from 0.1 to 10), its
/// viewport the whole `width × height` target.
pub fn ortho_camera(width: u32, height: u32) -> Camera {
    let mut c = Camera::perspective(60.0, 0.1, 10.0, Viewport::full(width, height));
    c.projection = farol_core::Projection::Matrix(
        farol_core::glam::camera::rh::proj::opengl::orthographic(-1.0, 1.0, -1.0, 1.0, 0.1, 10.0),
    );
    c
}

/// A 2 × 2 quad in the XY plane facing +Z, uv (0,0) at its bottom-left corner.
pub fn quad_mesh(texture: Option<PathBuf>, color: Vec4) -> Mesh {
    let buffer = quad(Vec2::splat(-1.0), Vec2::splat(1.0), 0.0);
    let mut material = Material::with_color(color);
    material.set_texture(texture.map(TextureSource::Image));
    let mut mesh = Mesh::new();
    mesh.add_buffer(Arc::new(buffer), material);
    mesh
}

/// The quadrant colours of [`checker_texture`] as the image stores them:
/// top-left, top-right, bottom-left, bottom-right.
pub const CHECKER: [[u8; 4]; 4] = [
    [230, 40, 40, 255],
    [40, 200, 60, 255],
    [50, 60, 220, 255],
    [240, 220, 30, 255],
];

/// Writes an 8 × 8 PNG of four single-colour quadrants ([`CHECKER`]) into `dir`.
pub fn checker_texture(dir: &Path) -> PathBuf {
    let img = image::RgbaImage::from_fn(8, 8, |x, y| {
        image::Rgba(CHECKER[usize::from(y >= 4) * 2 + usize::from(x >= 4)])
    });
    std::fs::create_dir_all(dir).expect("the texture folder can be made");
    let path = dir.join("checker.png");
    img.save(&path).expect("the texture can be written");
    path
}

fn camera_at(position: Vec3) -> Entity {
    Entity::camera(
        "camera",
        Camera::perspective(60.0, 0.1, 50.0, Viewport::full(SIZE, SIZE)),
    )
    .with_position(position)
}

fn scene(name: &'static str, world: World) -> Scene {
    Scene {
        name,
        world,
        width: SIZE,
        height: SIZE,
    }
}

/// The Practice-5 rig on a sphere: ambient 0.2, white sun toward (1,1,1), a red
/// point light with linear attenuation 0.2, shininess 16.
pub fn lit_sphere() -> Scene {
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.2));
    w.add(camera_at(Vec3::new(0.0, 0.0, 1.8)));
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::ONE, Vec3::ONE),
    ));
    w.add(
        Entity::light("red", Light::point(Vec3::X, 0.2)).with_position(Vec3::new(-1.5, 0.5, 1.5)),
    );
    w.add(Entity::model("sphere", Arc::new(sphere_mesh(32, 48, 16))));
    scene("lit-sphere", w)
}

/// A sphere squashed to (1.6, 0.6, 1.0) and turned: the normal matrix matters.
pub fn scaled_sphere() -> Scene {
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.1));
    w.add(camera_at(Vec3::new(0.0, 0.0, 2.0)));
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::new(1.0, 2.0, 1.0), Vec3::new(1.0, 1.0, 0.9)),
    ));
    w.add(
        Entity::light("bulb", Light::point(Vec3::new(0.2, 0.4, 1.0), 0.5))
            .with_position(Vec3::new(1.0, -1.0, 1.0)),
    );
    let t = Transform {
        position: Vec3::ZERO,
        rotation: Transform::rotation_from_euler(Vec3::new(0.0, 0.0, 30.0)),
        scale: Vec3::new(1.6, 0.6, 1.0),
    };
    w.add(Entity::model("squashed", Arc::new(sphere_mesh(32, 48, 8))).with_transform(t));
    scene("scaled-sphere", w)
}

/// `MAX_LIGHTS` coloured point lights in a ring around a sphere.
pub fn max_lights() -> Scene {
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.05));
    w.add(camera_at(Vec3::new(0.0, 0.0, 1.8)));
    let n = farol_core::MAX_LIGHTS;
    for i in 0..n {
        let a = i as f32 / n as f32 * std::f32::consts::TAU;
        let color = Vec3::new(
            0.5 + 0.5 * a.cos(),
            0.5 + 0.5 * (a + 2.1).cos(),
            0.5 + 0.5 * (a + 4.2).cos(),
        ) * 0.35;
        let position = Vec3::new(1.2 * a.cos(), 1.2 * a.sin(), 0.8);
        w.add(
            Entity::light(format!("light {i}"), Light::point(color, 0.5)).with_position(position),
        );
    }
    w.add(Entity::model("sphere", Arc::new(sphere_mesh(32, 48, 32))));
    scene("max-lights", w)
}

/// The checker-textured quad, lit by a sun and a point light, or unlit (then
/// the output is the material colour × the texture).
pub fn textured_quad(texture: &Path, lit: bool) -> Scene {
    let mut w = World::new();
    w.add(camera_at(Vec3::new(0.0, 0.0, 2.5)));
    let color = if lit {
        Vec4::ONE
    } else {
        Vec4::new(1.0, 0.8, 0.6, 1.0)
    };
    if lit {
        w.set_ambient(Vec3::splat(0.2));
        w.add(Entity::light(
            "sun",
            Light::directional(Vec3::new(1.0, 0.6, 0.8), Vec3::splat(0.7)),
        ));
        w.add(
            Entity::light("bulb", Light::point(Vec3::new(0.0, 0.5, 0.5), 0.3))
                .with_position(Vec3::new(0.6, -0.6, 0.8)),
        );
    }
    let mut mesh = quad_mesh(Some(texture.to_path_buf()), color);
    mesh.parts[0]
        .material
        .set_shininess(if lit { 40 } else { 0 });
    w.add(Entity::model("quad", Arc::new(mesh)));
    scene(
        if lit {
            "textured-quad-lit"
        } else {
            "textured-quad-unlit"
        },
        w,
    )
}

/// An untextured sphere and no light at all: flat material colour.
pub fn zero_lights() -> Scene {
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.5)); // ignored without lights
    w.add(camera_at(Vec3::new(0.0, 0.0, 1.8)));
    w.add(Entity::model("sphere", Arc::new(sphere_mesh(16, 24, 64))));
    scene("zero-lights", w)
}

/// Clear colour of [`two_cameras`]' left camera.
pub const LEFT_CLEAR: Vec3 = Vec3::new(0.1, 0.1, 0.4);
/// Clear colour of [`two_cameras`]' right camera.
pub const RIGHT_CLEAR: Vec3 = Vec3::new(0.4, 0.1, 0.1);

/// Two cameras on one target, overlapping: the left one over columns 0..64
/// clears to [`LEFT_CLEAR`], the right one over 48..96 (drawn second, so the
/// overlap is its) to [`RIGHT_CLEAR`]. Each viewport is cleared to its own
/// colour, as GL's scissored clear does.
pub fn two_cameras() -> Scene {
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.2));
    let view = |x, width, clear| {
        let mut c = Camera::perspective(
            50.0,
            0.1,
            50.0,
            Viewport {
                x,
                y: 0,
                width,
                height: SIZE,
            },
        );
        c.clear_color = clear;
        c
    };
    w.add(Entity::camera("left", view(0, 64, LEFT_CLEAR)).with_position(Vec3::new(0.0, 0.0, 1.8)));
    w.add(
        Entity::camera("right", view(48, 48, RIGHT_CLEAR)).with_position(Vec3::new(0.3, 0.2, 2.2)),
    );
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::ONE, Vec3::ONE),
    ));
    w.add(Entity::model("sphere", Arc::new(sphere_mesh(16, 24, 32))));
    scene("two-cameras", w)
}
