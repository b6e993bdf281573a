//! Lighting is a property of the world, not of the camera: a loaded mesh under
//! a non-uniform scale, lit by a directional and a point light, must shade the
//! same whichever camera looks at it. Each vertex is shaded from the uniforms
//! core writes (eye space, as a shader sees them) and compared with the same
//! formula evaluated independently in world space.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;
use std::sync::Arc;

use farol_conformance::RecordingRenderer;
use farol_core::glam::{Mat3, Quat, Vec3, Vec4};
use farol_core::lighting::{Fragment, LightUniform, shade};
use farol_core::uniforms::UniformId;
use farol_core::{Camera, Entity, Light, Transform, Viewport, World};
use farol_mesh_xml::{NumberStyle, parse_document, synthetic, write_document};

const AMBIENT: Vec3 = Vec3::splat(0.2);

fn model_transform() -> Transform {
    Transform {
        position: Vec3::new(0.5, -0.25, 1.0),
        rotation: Transform::rotation_from_euler(Vec3::new(20.0, -35.0, 10.0)),
        scale: Vec3::new(2.0, 1.0, 0.5),
    }
}

fn point_light_position() -> Vec3 {
    Vec3::new(0.0, 0.0, 5.0)
}

/// The demo's rig around a course-format sphere, seen from `camera`.
fn world(camera: Transform, shininess: u8) -> World {
    // Through the writer and the loader, as a user's file would come.
    let text = write_document(&synthetic::uv_sphere(12, 16), NumberStyle::Fixed6);
    let mut mesh = parse_document(&text, Path::new("sphere.msh.xml"))
        .unwrap()
        .to_mesh(Path::new(""));
    mesh.parts[0].material.set_shininess(shininess);
    let mut w = World::new();
    w.set_ambient(AMBIENT);
    w.add(
        Entity::camera(
            "cam",
            Camera::perspective(60.0, 0.1, 100.0, Viewport::full(80, 60)),
        )
        .with_transform(camera),
    );
    w.add(Entity::light(
        "sun",
        Light::directional(Vec3::ONE, Vec3::ONE),
    ));
    w.add(Entity::light("red", Light::point(Vec3::X, 0.2)).with_position(point_light_position()));
    w.add(Entity::model("sphere", Arc::new(mesh)).with_transform(model_transform()));
    w
}

/// Shades every vertex from the recorded uniforms (eye space).
fn shade_from_uniforms(camera: Transform, shininess: u8) -> Vec<Vec4> {
    let mut w = world(camera, shininess);
    let mut r = RecordingRenderer::default();
    w.draw(&mut r).unwrap();
    assert_eq!(r.draws.len(), 1);
    let d = &r.draws[0];
    let u = &d.uniforms;
    let mv = u.mat4(UniformId::MODEL_VIEW);
    let nm = u.mat3(UniformId::NORMAL_MATRIX);
    let lights: Vec<LightUniform> = u.lights().collect();
    assert_eq!(lights.len(), 2);
    d.part
        .buffer
        .vertices()
        .iter()
        .map(|v| {
            let f = Fragment {
                position: mv.transform_point3(v.position),
                normal: nm * v.normal,
                base_color: u.vec4(UniformId::MATERIAL_COLOR),
            };
            shade(
                &f,
                u.float(UniformId::SHININESS),
                u.vec3(UniformId::AMBIENT),
                &lights,
            )
        })
        .collect()
}

/// The same formula in world space, translated so the camera sits at the origin
/// (the viewer position is all specular needs) but not rotated.
fn shade_in_world(camera_position: Vec3, shininess: u8) -> Vec<Vec4> {
    let w = world(Transform::from_position(camera_position), shininess);
    let (_, model) = w.entities().find(|(_, e)| e.as_model().is_some()).unwrap();
    let part = &model.as_model().unwrap().mesh.parts[0];
    let m = model_transform().matrix();
    let normal_world = Mat3::from_mat4(m).inverse().transpose();
    let lights = [
        LightUniform {
            vector: Vec4::new(1.0, 1.0, 1.0, 0.0),
            color: Vec3::ONE,
            linear_attenuation: 0.0,
            ..LightUniform::default()
        },
        LightUniform {
            vector: (point_light_position() - camera_position).extend(1.0),
            color: Vec3::X,
            linear_attenuation: 0.2,
            ..LightUniform::default()
        },
    ];
    part.buffer
        .vertices()
        .iter()
        .map(|v| {
            let f = Fragment {
                position: m.transform_point3(v.position) - camera_position,
                normal: normal_world * v.normal,
                base_color: part.material.color(),
            };
            shade(&f, f32::from(shininess), AMBIENT, &lights)
        })
        .collect()
}

fn assert_close(a: &[Vec4], b: &[Vec4], what: &str) {
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max);
    assert!(worst < 2e-4, "{what}: worst difference {worst}");
}

#[test]
fn diffuse_does_not_depend_on_the_camera() {
    let plain = Transform::from_position(Vec3::new(0.0, 0.0, 10.0));
    let turned = Transform {
        position: Vec3::new(-4.0, 3.0, 6.0),
        rotation: Quat::from_rotation_y(-0.6) * Quat::from_rotation_x(-0.4),
        scale: Vec3::ONE,
    };
    let a = shade_from_uniforms(plain, 0);
    let b = shade_from_uniforms(turned, 0);
    assert_close(&a, &b, "two cameras");
    assert_close(
        &a,
        &shade_in_world(plain.position, 0),
        "eye space vs world space",
    );
    // The lights really reach the surface: some vertex is lit red by the point light
    // (red above green), some is lit beyond ambient by the sun.
    assert!(a.iter().any(|c| c.x > c.y + 0.05));
    assert!(a.iter().any(|c| c.y > 0.2 * 0.7 + 0.1));
}

#[test]
fn specular_follows_the_viewer_position_only() {
    let position = Vec3::new(3.0, 2.0, 7.0);
    let camera = Transform {
        position,
        rotation: Quat::from_rotation_y(0.4) * Quat::from_rotation_x(-0.25),
        scale: Vec3::ONE,
    };
    let eye = shade_from_uniforms(camera, 64);
    assert_close(
        &eye,
        &shade_in_world(position, 64),
        "specular, eye space vs world space",
    );
    // Highlights exist: some channel of some vertex exceeds what diffuse alone gives.
    let diffuse_only = shade_from_uniforms(camera, 0);
    assert!(eye.iter().zip(&diffuse_only).any(|(s, d)| s.z > d.z + 0.05));
}
