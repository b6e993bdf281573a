//! Practice 8's shadow map on every device (GL, wgpu-Vulkan, wgpu-GL and
//! the CPU reference):
//!
//! - **the shadow oracle**: for every pixel of the p8 scene (the sun at two
//!   angles) and of the point light's scene, the CPU casts a ray from the
//!   surface point toward the light against the scene's triangles; each device's shadowed/lit classification (its image with
//!   shadows against the same frame without) agrees on at least 99 % of the
//!   pixels that face the light, a 2-pixel band at shadow edges excluded;
//! - **no acne**: a ground plane alone, lit at the course's elevation (30°)
//!   from several sides, shows no shadowed pixel at the course's bias; at a
//!   grazing sun (4°) the constant bias leaves acne and the slope-scaled
//!   bias removes it;
//! - **the depth map**: `World::set_show_depth_map` shows the map the shadow
//!   pass drew, at its size: on every device every texel is within 1/255 of
//!   the map the oracle rasterizes but at most one in [`MAP_OUTLIERS`], each
//!   on an edge of the oracle's map; the reference's equals its golden;
//! - **bad input**: shadows with no directional light draw without shadows
//!   (one warning), degenerate boxes and out-of-range settings are refused.
//!
//! The per-pixel formula (the map looked up, one light dropped) is checked
//! on the p8 scene by `scenes.rs`, with the options' own scenes
//! (`tests/scenes/shadow-*.toml`).

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};
use std::sync::Arc;

use farol_conformance::probe::ShadowMap;
use farol_conformance::{bless, compare, record, render_everywhere};
use farol_core::glam::{Mat4, Vec2, Vec3, Vec4};
use farol_core::{
    Buffer, Camera, Entity, Light, Material, Mesh, Transform, Vertex, Viewport, World,
};

const W: u32 = 320;
const H: u32 = 240;

fn p8_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../practices/p8/p8.toml")
}

/// The p8 scene at `time`, `width × height`, with shadows on or off.
fn p8(time: f32, width: u32, height: u32, shadows: bool) -> World {
    let file = p8_file();
    let mut f = farol_scene::SceneFile::load(&file).unwrap();
    f.render.size = [width, height];
    f.world.shadows = shadows;
    f.build(&file, time).unwrap().world
}

/// The world's model triangles in world space.
fn triangles(world: &World) -> Vec<[Vec3; 3]> {
    let mut out = Vec::new();
    for (_, e) in world.entities() {
        let Some(model) = e.as_model() else { continue };
        let m = e.transform.matrix();
        for part in &model.mesh.parts {
            let v = part.buffer.vertices();
            for t in part.buffer.indices().chunks_exact(3) {
                out.push([0, 1, 2].map(|k| m.transform_point3(v[t[k] as usize].position)));
            }
        }
    }
    out
}

/// Möller–Trumbore: the distance along `dir` to the triangle, if hit.
fn hit(origin: Vec3, dir: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = origin - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    let t = e2.dot(q) / det;
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
}

/// What the ray-cast oracle says of one pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ray {
    /// Nothing there, or a surface turned from the light (or nearly: the
    /// light adds too little to tell shadow from light in 8 bits).
    Unlit,
    /// A surface facing the light, with nothing between it and the light.
    Lit,
    /// A surface facing the light, behind another toward it.
    Shadowed,
}

/// For every pixel centre: the camera's ray to the nearest surface, then a
/// ray from there toward the world's first light (a directional light's
/// direction, or a point light's position: then only what lies between).
fn cast(world: &World, width: u32, height: u32) -> Vec<Ray> {
    let tris = triangles(world);
    let camera_entity = world
        .entities()
        .find(|(_, e)| e.as_camera().is_some())
        .unwrap()
        .1;
    let camera = camera_entity.as_camera().unwrap();
    let inverse =
        (camera.projection_matrix() * camera_entity.transform.matrix().inverse()).inverse();
    let (light, at) = world
        .entities()
        .find_map(|(_, e)| e.as_light().map(|l| (*l, e.transform.position)))
        .unwrap();
    let point = light.kind == farol_core::LightKind::Point;
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let ndc = Vec2::new(
                2.0 * (x as f32 + 0.5) / width as f32 - 1.0,
                1.0 - 2.0 * (y as f32 + 0.5) / height as f32,
            );
            let near = inverse.project_point3(ndc.extend(-1.0));
            let far = inverse.project_point3(ndc.extend(1.0));
            let dir = (far - near).normalize();
            let nearest = tris
                .iter()
                .filter_map(|t| hit(near, dir, *t).map(|d| (d, t)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let Some((d, t)) = nearest else {
                out.push(Ray::Unlit);
                continue;
            };
            let mut n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            if n.dot(dir) > 0.0 {
                n = -n;
            }
            let surface = near + dir * d;
            let (to_light, reach) = if point {
                let v = at - surface;
                (v.normalize(), v.length())
            } else {
                (light.direction.normalize(), f32::INFINITY)
            };
            if n.dot(to_light) < 0.2 {
                out.push(Ray::Unlit);
                continue;
            }
            let p = surface + n * 1e-3;
            let blocked = tris
                .iter()
                .any(|t| hit(p, to_light, *t).is_some_and(|t| t < reach));
            out.push(if blocked { Ray::Shadowed } else { Ray::Lit });
        }
    }
    out
}

/// Whether a device shows the light at a pixel: its image with shadows
/// keeps more than 4/255 of what the light adds without.
fn lit(with: &image::RgbaImage, without: &image::RgbaImage, x: u32, y: u32) -> bool {
    let (a, b) = (with.get_pixel(x, y).0, without.get_pixel(x, y).0);
    let sum = |p: [u8; 4]| i32::from(p[0]) + i32::from(p[1]) + i32::from(p[2]);
    // In shadow the light's whole share is gone: the sums differ by it.
    sum(b) - sum(a) <= 12
}

/// The point light's scene of `tests/scenes/`, its shadows on or off.
fn point_scene(shadows: bool) -> World {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/shadow-point.toml");
    let mut f = farol_scene::SceneFile::load(&file).unwrap();
    f.render.size = [W, H];
    f.world.shadows = shadows;
    f.build(&file, 0.0).unwrap().world
}

#[test]
fn the_shadow_map_agrees_with_rays_cast_toward_the_light_on_every_device() {
    type Make = Box<dyn Fn(bool) -> World>;
    let cases: [(&str, Make); 3] = [
        ("the sun at t = 2", Box::new(|s| p8(2.0, W, H, s))),
        ("the sun at t = 5", Box::new(|s| p8(5.0, W, H, s))),
        ("the point light's cube", Box::new(point_scene)),
    ];
    for (time, make) in cases {
        let rays = cast(&make(true), W, H);
        // A 2-pixel band at shadow edges: pixels within 2 of a pixel the
        // rays classify otherwise.
        let at = |x: i64, y: i64| rays[(y * i64::from(W) + x) as usize];
        let band = |x: u32, y: u32| {
            let c = at(i64::from(x), i64::from(y));
            (-2..=2).any(|dy: i64| {
                (-2..=2).any(|dx: i64| {
                    let (nx, ny) = (i64::from(x) + dx, i64::from(y) + dy);
                    nx >= 0 && ny >= 0 && nx < i64::from(W) && ny < i64::from(H) && at(nx, ny) != c
                })
            })
        };
        let shadowed = rays.iter().filter(|r| **r == Ray::Shadowed).count();
        assert!(
            shadowed > 300,
            "{time}: only {shadowed} shadowed pixels: the scene shows no shadow"
        );
        let with = render_everywhere(|| make(true), W, H);
        let without = render_everywhere(|| make(false), W, H);
        for ((name, a), (_, b)) in with.iter().zip(&without) {
            let (mut agree, mut counted) = (0usize, 0usize);
            for y in 0..H {
                for x in 0..W {
                    let r = at(i64::from(x), i64::from(y));
                    if r == Ray::Unlit || band(x, y) {
                        continue;
                    }
                    counted += 1;
                    if lit(a, b, x, y) == (r == Ray::Lit) {
                        agree += 1;
                    }
                }
            }
            let share = agree as f64 / counted as f64;
            println!(
                "{time}: {name}: {agree} of {counted} pixels facing the light agree with the rays ({:.2} %)",
                100.0 * share
            );
            assert!(
                counted > 5_000,
                "{name}: only {counted} pixels face the light"
            );
            assert!(
                share >= 0.99,
                "{name}, {time}: {:.3} % agree",
                100.0 * share
            );
        }
    }
}

/// A 10 × 10 ground plane at y = 0 under a white sun `elevation` degrees
/// up, from azimuth `azimuth`, seen from above at an angle.
fn ground(elevation: f32, azimuth: f32, slope_bias: f32) -> World {
    let mut w = World::new();
    w.set_ambient(Vec3::splat(0.2));
    let v = |x: f32, z: f32| Vertex::new(Vec3::new(x, 0.0, z), Vec2::ZERO, Vec3::Y);
    let buffer = Buffer::new(
        vec![v(-5.0, -5.0), v(-5.0, 5.0), v(5.0, 5.0), v(5.0, -5.0)],
        vec![0, 1, 2, 0, 2, 3],
    )
    .unwrap();
    let mut mesh = Mesh::new();
    mesh.add_buffer(
        Arc::new(buffer),
        Material::with_color(Vec4::new(0.8, 0.8, 0.8, 1.0)),
    );
    w.add(Entity::model("ground", Arc::new(mesh)));
    let (e, a) = (elevation.to_radians(), azimuth.to_radians());
    let d = Vec3::new(e.cos() * a.sin(), e.sin(), e.cos() * a.cos());
    w.add(Entity::light("sun", Light::directional(d, Vec3::ONE)));
    let camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(160, 120));
    w.add(Entity::camera("camera", camera).with_transform(Transform {
        position: Vec3::new(0.0, 8.0, -12.0),
        rotation: Transform::rotation_from_euler(Vec3::new(-30.0, 180.0, 0.0)),
        scale: Vec3::ONE,
    }));
    w.set_shadows(true);
    let mut settings = w.shadow_settings();
    settings.slope_bias = slope_bias;
    w.set_shadow_settings(settings).unwrap();
    w
}

/// Pixels whose image with shadows is darker than without.
fn shadowed_pixels(with: &image::RgbaImage, without: &image::RgbaImage) -> usize {
    with.pixels()
        .zip(without.pixels())
        .filter(|(a, b)| (0..3).any(|i| b.0[i] > a.0[i].saturating_add(1)))
        .count()
}

#[test]
fn a_lone_ground_shows_no_acne_at_the_courses_bias_and_slope_bias_cures_a_grazing_sun() {
    let render = |elevation, azimuth, slope, shadows: bool| {
        render_everywhere(
            || {
                let mut w = ground(elevation, azimuth, slope);
                w.set_shadows(shadows);
                w
            },
            160,
            120,
        )
    };
    // The course's elevation, 30° (direction y = 0.5), from four sides.
    for azimuth in [0.0, 64.0, 160.0, 250.0] {
        let with = render(30.0, azimuth, 0.0, true);
        let without = render(30.0, azimuth, 0.0, false);
        for ((name, a), (_, b)) in with.iter().zip(&without) {
            assert_eq!(
                shadowed_pixels(a, b),
                0,
                "{name}: acne on a lone ground lit from azimuth {azimuth}° at 30°"
            );
        }
    }
    // A sun 4° above the horizon: the ground's depth changes by more than
    // the constant bias across a texel.
    let without = render(4.0, 30.0, 0.0, false);
    let constant = render(4.0, 30.0, 0.0, true);
    let sloped = render(4.0, 30.0, 0.000_2, true);
    for i in 0..4 {
        let name = constant[i].0;
        let acne = shadowed_pixels(&constant[i].1, &without[i].1);
        let cured = shadowed_pixels(&sloped[i].1, &without[i].1);
        println!(
            "{name}: a 4° sun: {acne} acne pixels at the constant bias, {cured} with slope bias"
        );
        assert!(
            acne > 500,
            "{name}: the constant bias should show acne at 4° ({acne})"
        );
        assert_eq!(
            cured, 0,
            "{name}: slope-scaled bias leaves {cured} acne pixels"
        );
    }
}

/// The map's side in the depth-map test: the map's, a pixel a texel.
const VIEW: u32 = 1024;

/// In the depth-map test, at most one texel in this many may differ from
/// the oracle's map by more than 1/255 (measured: at most 3 of 1,048,576,
/// on the GPUs; none on the reference).
const MAP_OUTLIERS: usize = 100_000;

/// Whether texel `(x, y)` of a depth map's image lies on an edge: a
/// neighbour more than 1/255 deeper or shallower.
fn on_an_edge(map: &image::RgbaImage, x: u32, y: u32) -> bool {
    let c = map.get_pixel(x, y).0[0];
    (x.saturating_sub(1)..=(x + 1).min(map.width() - 1)).any(|i| {
        (y.saturating_sub(1)..=(y + 1).min(map.height() - 1))
            .any(|j| map.get_pixel(i, j).0[0].abs_diff(c) > 1)
    })
}

#[test]
fn the_depth_map_shows_what_the_shadow_pass_drew_on_every_device() {
    for time in [2.0f32, 5.0] {
        let make = || {
            let mut w = p8(time, VIEW, VIEW, true);
            w.set_show_depth_map(true);
            w
        };
        // The oracle's map, from the recorded shadow pass.
        let recorded = record(&mut make());
        let map = recorded.draws.iter().find_map(|d| d.shadow_map).unwrap();
        let into: Vec<_> = recorded
            .draws
            .iter()
            .filter(|d| d.target == farol_core::Target::Texture(map))
            .collect();
        let oracle = ShadowMap::rasterize(&into, map.width, map.height, 0.0);
        let scale = map.width / VIEW;
        let expected = image::RgbaImage::from_fn(VIEW, VIEW, |x, y| {
            // Row 0 of the image is the map's top row.
            let d = oracle.texel(
                scale * x + scale / 2,
                map.height - 1 - (scale * y + scale / 2),
            );
            image::Rgba(farol_core::lighting::to_rgba8(Vec4::new(d, d, d, 1.0)))
        });
        let renders = render_everywhere(make, VIEW, VIEW);
        let reference = &renders[3].1;
        // The golden pins the reference's map from one commit to the next.
        let golden_path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../practices/p8/golden/p8-depth-t{time}.png"));
        if bless() {
            reference.save(&golden_path).unwrap();
        }
        let golden = image::open(&golden_path)
            .unwrap_or_else(|e| panic!("{}: {e} (FAROL_BLESS=1 writes it)", golden_path.display()))
            .to_rgba8();
        let d = compare::images(reference, &golden, 0);
        assert_eq!(
            d.beyond, 0,
            "the reference's map at t = {time} against its golden: {d}"
        );
        for (name, img) in &renders {
            let d = compare::images(img, &expected, 1);
            println!("{name} at t = {time}, every texel against the oracle's map: {d}");
            if d.beyond > 0 {
                compare::save_evidence(&format!("p8-depth-t{time}-{name}"), img, &expected);
            }
            // A texel an edge grazes may be covered by one rasterizer and
            // not the other: at most one in MAP_OUTLIERS, each on an edge
            // of the oracle's map.
            assert!(
                d.beyond * MAP_OUTLIERS <= d.compared,
                "{name} at t = {time} against the oracle's map: {d}"
            );
            for (x, y, p) in img.enumerate_pixels() {
                let e = expected.get_pixel(x, y).0[0];
                if p.0[0].abs_diff(e) > 1 {
                    assert!(
                        on_an_edge(&expected, x, y),
                        "{name} at t = {time}: texel ({x}, {y}) is {} where the oracle's map, away from any edge, is {e}",
                        p.0[0]
                    );
                }
            }
        }
        // The map is not blank: the scene's objects stand out of the ground.
        let greys: std::collections::BTreeSet<u8> = reference.pixels().map(|p| p.0[0]).collect();
        assert!(greys.len() > 20, "{} greys", greys.len());
    }
}

#[test]
fn shadows_without_a_directional_light_draw_without_shadows() {
    let make = |shadows: bool| {
        move || {
            let mut w = ground(30.0, 0.0, 0.0);
            let sun = w.lights()[0];
            w.remove(sun);
            w.add(
                Entity::light("bulb", Light::point(Vec3::ONE, 0.1))
                    .with_position(Vec3::new(0.0, 3.0, 0.0)),
            );
            w.set_shadows(shadows);
            w
        }
    };
    let with = render_everywhere(make(true), 160, 120);
    let without = render_everywhere(make(false), 160, 120);
    for ((name, a), (_, b)) in with.iter().zip(&without) {
        assert_eq!(a, b, "{name}: no directional light, no shadow");
    }
    let mut w = make(true)();
    let recorded = record(&mut w);
    assert_eq!(recorded.passes.len(), 1, "no shadow pass");
    assert!(w.shadow_map().is_none());
}

#[test]
fn bad_shadow_settings_are_refused_and_keep_the_last_good_ones() {
    let mut w = World::new();
    let before = w.depth_ortho();
    assert!(w.set_depth_ortho(-1.0, -1.0, -1.0, 1.0, 1.0, 10.0).is_err());
    let e = w
        .set_depth_ortho(-1.0, 1.0, -1.0, 1.0, 5.0, 5.0)
        .unwrap_err();
    assert!(e.to_string().contains("near 5, far 5"), "{e}");
    assert_eq!(w.depth_ortho(), before);
    let mut s = w.shadow_settings();
    s.size = 0;
    assert!(
        w.set_shadow_settings(s)
            .unwrap_err()
            .to_string()
            .contains("0 × 0")
    );
    s.size = 100_000;
    assert!(w.set_shadow_settings(s).is_err());
    assert_eq!(w.shadow_settings(), farol_core::ShadowSettings::default());
    // A scene file names the key.
    let file = Path::new("bad.toml");
    let bad = |text: &str| {
        farol_scene::SceneFile::parse(text, file)
            .unwrap_err()
            .to_string()
    };
    let e = bad("[world]\nshadows = true\ndepth_ortho = [1.0, 1.0, -1.0, 1.0, 1.0, 2.0]\n");
    assert!(
        e.contains("world.depth_ortho") && e.contains("degenerate"),
        "{e}"
    );
    let e = bad("[world]\nshadow_map_size = 0\n");
    assert!(e.contains("world.shadow_map_size"), "{e}");
    let e = bad("[world]\nshadow_bias = -0.1\n");
    assert!(e.contains("world.shadow_bias"), "{e}");
    let e = bad("[world]\nshadow_pcf = 40\n");
    assert!(e.contains("world.shadow_pcf"), "{e}");
    let e = bad("[world]\nshadow_slope_bias = nan\n");
    assert!(e.contains("world.shadow_slope_bias"), "{e}");
    // The course's Framebuffer: an attachment, a size in range.
    use farol_core::RenderTarget;
    let e = RenderTarget::framebuffer(64, 64, false, false).unwrap_err();
    assert!(e.to_string().contains("neither"), "{e}");
    assert!(RenderTarget::framebuffer(0, 64, true, true).is_err());
    let e = RenderTarget::framebuffer(64, 9000, true, false).unwrap_err();
    assert!(e.to_string().contains("64 × 9000"), "{e}");
    let depth = RenderTarget::framebuffer(64, 32, false, true).unwrap();
    assert!(!depth.color && depth.depth);
    let mut camera = Camera::perspective(60.0, 0.1, 10.0, Viewport::full(800, 600));
    camera.set_framebuffer(Some(depth));
    assert_eq!(
        (camera.target, camera.viewport),
        (Some(depth), Viewport::full(64, 32))
    );
    // The depth camera's matrix: the course's depthBias = B · P · V.
    let m = farol_core::shadow::bias_matrix() * Mat4::IDENTITY;
    assert_eq!(m.transform_point3(Vec3::splat(-1.0)), Vec3::ZERO);
}

/// A camera drawing into a framebuffer made without the checks (no
/// attachment, a zero side, one over the limit) is skipped with a warning,
/// the same on every renderer: no panic, no error, the screen camera's
/// image as without it.
#[test]
fn unchecked_framebuffers_are_skipped_on_every_device() {
    use farol_core::RenderTarget;
    let plain = render_everywhere(|| ground(30.0, 0.0, 0.0), 64, 48);
    for (what, target) in [
        (
            "no attachment",
            RenderTarget::with_attachments(32, 32, false, false),
        ),
        (
            "a zero side",
            RenderTarget::with_attachments(0, 32, true, true),
        ),
        (
            "over the limit",
            RenderTarget::with_attachments(9000, 16, true, true),
        ),
    ] {
        assert!(target.check().is_err(), "{what}");
        let make = move || {
            let mut w = ground(30.0, 0.0, 0.0);
            let mut camera = Camera::perspective(60.0, 0.1, 100.0, Viewport::full(32, 32));
            camera.target = Some(target);
            w.add(Entity::camera("into the framebuffer", camera));
            w
        };
        let renders = render_everywhere(make, 64, 48);
        for ((name, img), (_, expected)) in renders.iter().zip(&plain) {
            assert_eq!(img, expected, "{name}: {what}");
        }
    }
}
