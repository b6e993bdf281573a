//! The wgpu backend against the formula, headless, on both of this machine's
//! adapters: Vulkan (lavapipe) and GL over EGL (llvmpipe). Every interior pixel
//! within 2/255 of `farol_core::lighting::shade`; and wgpu's WGSL checked
//! against core's uniform layout by naga.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::{Path, PathBuf};

use farol_conformance::compare::assert_matches_formula;
use farol_conformance::scenes::{self, Scene};
use farol_wgpu::{
    BackendChoice, GlBlit, Gpu, OffscreenTarget, WgpuError, WgpuRenderer, check_uniform_layout,
    read_texture, wgpu,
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
    let (_, lighting) = farol_wgpu::builtin_source(farol_core::Builtin::Lighting);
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

/// A `w × h` texture of `format` that draws, copies and takes writes,
/// holding `pixel(x, y)` (RGBA bytes) everywhere.
fn filled(
    gpu: &Gpu,
    format: wgpu::TextureFormat,
    (w, h): (u32, u32),
    pixel: impl Fn(u32, u32) -> [u8; 4],
) -> wgpu::Texture {
    let size = wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    };
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("blit test"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let bytes: Vec<u8> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .flat_map(|(x, y)| pixel(x, y))
        .collect();
    gpu.queue.write_texture(
        texture.as_image_copy(),
        &bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * w),
            rows_per_image: Some(h),
        },
        size,
    );
    texture
}

/// wgpu-GL's blit (`GlBlit`: how the lab's panel is copied into a GL
/// surface, which wgpu cannot copy into): a rectangle of one texture
/// copied to the same pixels of another exactly, not flipped, nothing
/// else touched; GL's read the same bytes as wgpu's copy out, top row
/// first; refused: two formats, a rectangle past the edge. No blit on
/// Vulkan.
#[test]
fn the_gl_blit_copies_a_rectangle_exactly_and_reads_as_wgpu_copies() {
    let vulkan = Gpu::headless(BackendChoice::Vulkan).unwrap();
    assert!(GlBlit::new(&vulkan.device).is_none());
    let gpu = Gpu::headless(BackendChoice::Gl).unwrap();
    let blit = GlBlit::new(&gpu.device).expect("a blit on wgpu's GL backend");
    let (w, h) = (37, 23);
    // Every pixel different, and no symmetry a flip would keep.
    let pattern = |x: u32, y: u32| [(x * 7) as u8, (y * 11) as u8, (x ^ y) as u8 + 1, 200];
    let rgba = wgpu::TextureFormat::Rgba8Unorm;
    let from = filled(&gpu, rgba, (w, h), pattern);
    let to = filled(&gpu, rgba, (w, h), |_, _| [9, 8, 7, 6]);
    gpu.queue.submit([]); // the writes, before GL's own calls
    let rect = [5, 3, 20, 12];
    blit.copy(&from, &to, rect).unwrap();
    let got = read_texture(&gpu, &to, w, h).unwrap();
    let [x0, y0, rw, rh] = rect;
    for (x, y, p) in got.enumerate_pixels() {
        let inside = (x0..x0 + rw).contains(&x) && (y0..y0 + rh).contains(&y);
        let want = if inside { pattern(x, y) } else { [9, 8, 7, 6] };
        assert_eq!(p.0, want, "pixel ({x}, {y}), inside the blit: {inside}");
    }
    // GL's read of a texture: wgpu's copy out, byte for byte.
    let read = blit.read(&from).unwrap();
    assert!(read == read_texture(&gpu, &from, w, h).unwrap().into_raw());
    // Refused, each saying why.
    let bgra = filled(&gpu, wgpu::TextureFormat::Bgra8Unorm, (w, h), pattern);
    let e = blit.copy(&from, &bgra, rect).unwrap_err();
    assert!(e.contains("Bgra8Unorm"), "{e}");
    let e = blit.copy(&from, &to, [30, 0, 8, 1]).unwrap_err();
    assert!(e.contains("[30, 0, 8, 1]"), "{e}");
    let e = blit.copy(&from, &to, [1, 0, u32::MAX, 1]).unwrap_err();
    assert!(e.contains("4294967295"), "{e}");
    let r8 = filled(&gpu, wgpu::TextureFormat::R8Unorm, (4, 1), |_, _| [0; 4]);
    assert!(blit.read(&r8).unwrap_err().contains("R8Unorm"));
    assert_eq!(gpu.take_errors(), Vec::<String>::new());
}
