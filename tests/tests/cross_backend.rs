//! The backends against each other: every scene rendered by GL, by wgpu on
//! Vulkan and by wgpu on GL, compared over the whole image (silhouettes
//! included). Bar: at most 0.1 % of pixels with a channel beyond 2/255.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::path::Path;

use farol_conformance::compare::{images, save_evidence};
use farol_conformance::scenes::{self, Scene};
use farol_wgpu::BackendChoice;

fn gl(scene: &mut Scene) -> image::RgbaImage {
    farol_gl::OffscreenRenderer::new(scene.width, scene.height)
        .unwrap()
        .render(&mut scene.world)
        .unwrap()
}

fn wgpu(backend: BackendChoice, scene: &mut Scene) -> image::RgbaImage {
    farol_wgpu::OffscreenRenderer::new(backend, scene.width, scene.height)
        .unwrap()
        .render(&mut scene.world)
        .unwrap()
}

#[test]
fn gl_and_wgpu_render_matching_images() {
    let texture =
        scenes::checker_texture(&Path::new(env!("CARGO_TARGET_TMPDIR")).join("cross-textures"));
    let makers: Vec<Box<dyn Fn() -> Scene>> = vec![
        Box::new(scenes::lit_sphere),
        Box::new(scenes::scaled_sphere),
        Box::new(scenes::max_lights),
        Box::new(|| scenes::textured_quad(&texture, true)),
        Box::new(|| scenes::textured_quad(&texture, false)),
        Box::new(scenes::zero_lights),
    ];
    for make in makers {
        let name = make().name;
        let renders = [
            ("gl", gl(&mut make())),
            ("wgpu-vulkan", wgpu(BackendChoice::Vulkan, &mut make())),
            ("wgpu-gl", wgpu(BackendChoice::Gl, &mut make())),
        ];
        for i in 0..renders.len() {
            for j in i + 1..renders.len() {
                let ((a_name, a), (b_name, b)) = (&renders[i], &renders[j]);
                let d = images(a, b, 2);
                println!("{name}: {a_name} vs {b_name}: {d}");
                if d.beyond * 1000 > d.compared {
                    let dir = save_evidence(&format!("{name}-{a_name}-vs-{b_name}"), a, b);
                    panic!(
                        "{name}: {a_name} vs {b_name}: {d}; images in {}",
                        dir.display()
                    );
                }
            }
        }
    }
}
