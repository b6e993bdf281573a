//! The wgpu backend against the formula, headless, on both of this machine's
//! adapters: Vulkan (lavapipe) and GL over EGL (llvmpipe). Every interior pixel
//! within 2/255 of `farol_core::lighting::shade`; and wgpu's WGSL checked
//! against core's uniform layout by naga.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};

use farol_conformance::compare::assert_matches_formula;
use farol_conformance::scenes::{self, Scene};
use farol_wgpu::{
    BackendChoice, Gpu, OffscreenTarget, WgpuError, WgpuRenderer, check_uniform_layout,
};

const BACKENDS: [(BackendChoice, &str); 2] = [
    (BackendChoice::Vulkan, "wgpu-vulkan"),
    (BackendChoice::Gl, "wgpu-gl"),
];

fn texture_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("wgpu-textures")
}

fn render(gpu: &Gpu, scene: &mut Scene) -> image::RgbaImage {
    let mut renderer = WgpuRenderer::new(gpu).unwrap();
    let target = OffscreenTarget::new(gpu, scene.width, scene.height);
    renderer.render(&mut scene.world, &target).unwrap();
    let img = target.read(gpu).unwrap();
    assert_eq!(
        gpu.take_errors(),
        Vec::<String>::new(),
        "wgpu validation errors"
    );
    img
}

/// Renders `make()` on every adapter and checks each against the formula.
fn check(make: impl Fn() -> Scene) {
    for (backend, name) in BACKENDS {
        let gpu = Gpu::headless(backend).unwrap();
        println!("{name}: {}", gpu.describe());
        let mut scene = make();
        let img = render(&gpu, &mut scene);
        assert_matches_formula(name, &mut scene, &img);
    }
}

#[test]
fn lit_sphere_matches_the_formula() {
    check(scenes::lit_sphere);
}

#[test]
fn non_uniformly_scaled_model_matches_the_formula() {
    check(scenes::scaled_sphere);
}

#[test]
fn max_lights_match_the_formula() {
    check(scenes::max_lights);
}

#[test]
fn textured_quad_lit_and_unlit_match_the_formula() {
    let texture = scenes::checker_texture(&texture_dir());
    check(|| scenes::textured_quad(&texture, true));
    check(|| scenes::textured_quad(&texture, false));
}

#[test]
fn zero_lights_give_the_material_color() {
    check(scenes::zero_lights);
}

#[test]
fn two_renders_are_bit_identical() {
    for (backend, _) in BACKENDS {
        let gpu = Gpu::headless(backend).unwrap();
        let a = render(&gpu, &mut scenes::lit_sphere());
        let b = render(&gpu, &mut scenes::lit_sphere());
        assert!(a.as_raw() == b.as_raw(), "{backend:?}: renders differ");
    }
}

#[test]
fn the_wgsl_declares_exactly_cores_uniform_layout() {
    // The shipped source as the plain lighting program compiles it.
    let (_, lighting) = farol_wgpu::builtin_source(farol_core::Builtin::Lighting).unwrap();
    check_uniform_layout(farol_wgpu::LIGHTING_WGSL_FILE, &lighting).unwrap();
    // A shader that swaps two members is refused, naming the member.
    let swapped = lighting.replace(
        "    shininess: f32,\n    useTexture: i32,",
        "    useTexture: i32,\n    shininess: f32,",
    );
    assert_ne!(swapped, lighting);
    match check_uniform_layout("swapped.wgsl", &swapped) {
        Err(WgpuError::Layout { file, member, .. }) => {
            assert_eq!(file, "swapped.wgsl");
            assert_eq!(member, "useTexture");
        }
        other => panic!("expected a layout error, got {other:?}"),
    }
    // A light field of the wrong type.
    let wrong = lighting.replace(
        "    color: vec3<f32>,\n    linearAtt: f32,",
        "    color: vec4<f32>,\n    linearAtt: f32,",
    );
    assert!(
        matches!(check_uniform_layout("wrong.wgsl", &wrong), Err(WgpuError::Layout { member, .. }) if member == "lights[].color")
    );
    // A WGSL syntax error is a shader error naming the file.
    let broken = lighting.replace("fn fs_main", "fn fs_main(");
    assert!(
        matches!(check_uniform_layout("broken.wgsl", &broken), Err(WgpuError::Shader { file, .. }) if file == "broken.wgsl")
    );
}

#[test]
fn missing_texture_is_a_typed_error_naming_the_path() {
    let gpu = Gpu::headless(BackendChoice::Vulkan).unwrap();
    let mut renderer = WgpuRenderer::new(&gpu).unwrap();
    let missing = texture_dir().join("no-such-texture.png");
    let mesh = scenes::quad_mesh(Some(missing.clone()), farol_core::glam::Vec4::ONE);
    match renderer.upload(&mesh) {
        Err(e @ WgpuError::Texture { .. }) => {
            assert!(e.to_string().contains("no-such-texture.png"))
        }
        other => panic!("expected a texture error, got {other:?}"),
    }
}
