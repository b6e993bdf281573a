//! Shader hot reload, on GL and on wgpu (Vulkan and GL): a broken shader is
//! refused with its file and line and the last good programs keep drawing
//! the same pixels; a fixed one is used on the next frame (a colour change
//! shows, exactly the change made); one that compiles but does not match
//! its interface is refused with the member named.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use farol_conformance::compare::swap_red_blue;
use farol_conformance::scenes;
use farol_gl::{GlError, GlRenderer, HeadlessGl, OffscreenTarget, ShaderSource};
use farol_wgpu::{BackendChoice, OffscreenRenderer, WgpuError};

/// The 1-based line of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn gl_reloads_a_fixed_shader_and_keeps_the_last_good_one() {
    let ctx = HeadlessGl::new().unwrap();
    let mut scene = scenes::lit_sphere();
    let mut renderer = GlRenderer::new(ctx.gl.clone()).unwrap();
    let target = OffscreenTarget::new(ctx.gl.clone(), scene.width, scene.height).unwrap();
    let mut frame = |r: &mut GlRenderer| {
        r.render(&mut scene.world, &target).unwrap();
        target.read()
    };
    let before = frame(&mut renderer);
    let frag = farol_gl::LIGHTING_FRAG.text.to_string();
    let edit = |from: &'static str, to: &'static str| {
        move |s: &ShaderSource| -> Result<ShaderSource, GlError> {
            Ok(if s.file.ends_with("lighting.frag") {
                assert!(s.text.contains(from), "{from:?} is in lighting.frag");
                ShaderSource::owned(s.file.to_string(), s.text.replace(from, to))
            } else {
                s.clone()
            })
        }
    };

    // Broken: refused with the file and the line; the frame is unchanged.
    let err = renderer
        .reload_builtins(&mut edit("fragColor = color;", "fragColor = color +;"))
        .unwrap_err()
        .to_string();
    let line = line_of(&frag, "fragColor = color;");
    assert!(err.contains("shaders/glsl/lighting.frag"), "{err}");
    assert!(
        err.contains(&format!("shaders/glsl/lighting.frag:{line}:")),
        "line {line} in: {err}"
    );
    assert_eq!(
        frame(&mut renderer),
        before,
        "the last good program draws on"
    );

    // Broken in a file a shader includes (the skinning every skinned
    // program shares): refused with the included file and its line.
    let skinning = farol_gl::SKINNING_GLSL.text.to_string();
    let err = renderer
        .reload_builtins(&mut |s: &ShaderSource| {
            Ok(if s.file.ends_with("skinning.glsl") {
                ShaderSource::owned(
                    s.file.to_string(),
                    s.text.replace("bound = true;", "bound = true"),
                )
            } else {
                s.clone()
            })
        })
        .unwrap_err()
        .to_string();
    // The driver reports the statement after the missing `;`.
    let line = line_of(&skinning, "bound = true;");
    assert!(
        (line..=line + 1).any(|l| err.contains(&format!("shaders/glsl/skinning.glsl:{l}:"))),
        "line {line} of skinning.glsl in: {err}"
    );
    assert_eq!(frame(&mut renderer), before);

    // Fixed: the next frame draws with it, red and blue swapped exactly.
    let created = renderer.programs_created();
    let n = renderer
        .reload_builtins(&mut edit("fragColor = color;", "fragColor = color.bgra;"))
        .unwrap();
    assert_eq!(n, farol_core::Builtin::ALL.len());
    // The count of creations sees every program built again.
    assert_eq!(renderer.programs_created(), created + n as u64);
    let after = frame(&mut renderer);
    assert_ne!(after, before);
    assert_eq!(after, swap_red_blue(&before));

    // Compiles, but a uniform that is no member of the interface: refused,
    // the member named, and the last good (swapped) program draws on.
    let err = renderer
        .reload_builtins(&mut |s: &ShaderSource| {
            Ok(if s.file.ends_with("lighting.frag") {
                let text = s
                    .text
                    .replace(
                        "out vec4 fragColor;",
                        "out vec4 fragColor;\nuniform float farolTint;",
                    )
                    .replace("fragColor = color;", "fragColor = color * farolTint;");
                ShaderSource::owned(s.file.to_string(), text)
            } else {
                s.clone()
            })
        })
        .unwrap_err();
    match &err {
        GlError::Interface { member, .. } => assert_eq!(member, "farolTint", "{err}"),
        other => panic!("not an interface error: {other}"),
    }
    assert_eq!(frame(&mut renderer), swap_red_blue(&before));
}

#[test]
fn wgpu_reloads_a_fixed_shader_and_keeps_the_last_good_one() {
    for backend in [BackendChoice::Vulkan, BackendChoice::Gl] {
        let mut scene = scenes::lit_sphere();
        let mut r = OffscreenRenderer::new(backend, scene.width, scene.height).unwrap();
        let before = r.render(&mut scene.world).unwrap();
        let wgsl = farol_wgpu::LIGHTING_WGSL.to_string();
        let target = "    return color;\n}";
        assert!(wgsl.contains(target));
        let edit = |to: &'static str| {
            move |file: &'static str, text: &'static str| -> Result<(String, String), WgpuError> {
                Ok(if file.ends_with("lighting.wgsl") {
                    (file.into(), text.replace(target, to))
                } else {
                    (file.into(), text.into())
                })
            }
        };

        // Broken: refused with file:line; the frame is unchanged.
        let err = r
            .renderer
            .reload_builtins(&r.gpu, &mut edit("    return color +;\n}"))
            .unwrap_err()
            .to_string();
        let line = line_of(&wgsl, "    return color;");
        assert!(
            err.contains(&format!("shaders/wgsl/lighting.wgsl:{line}:")),
            "{backend:?}: line {line} in: {err}"
        );
        assert_eq!(r.render(&mut scene.world).unwrap(), before, "{backend:?}");

        // Broken in a file a shader includes (appended to the module): the
        // error names the included file and its own line.
        let skinning = farol_wgpu::WGSL_INCLUDES[0].1;
        let err = r
            .renderer
            .reload_builtins(&r.gpu, &mut |file, text| {
                Ok(if file.ends_with("skinning.wgsl") {
                    (
                        file.into(),
                        text.replace("bound = true;", "bound = true +;"),
                    )
                } else {
                    (file.into(), text.into())
                })
            })
            .unwrap_err()
            .to_string();
        let line = line_of(skinning, "bound = true;");
        assert!(
            err.contains(&format!("shaders/wgsl/skinning.wgsl:{line}:")),
            "{backend:?}: line {line} of skinning.wgsl in: {err}"
        );
        assert_eq!(r.render(&mut scene.world).unwrap(), before, "{backend:?}");

        // Fixed: used on the next frame, its pipelines made again (the
        // count of creations sees them).
        let created = r.renderer.pipelines_created();
        r.renderer
            .reload_builtins(&r.gpu, &mut edit("    return color.bgra;\n}"))
            .unwrap();
        let after = r.render(&mut scene.world).unwrap();
        assert!(r.renderer.pipelines_created() > created, "{backend:?}");
        assert_eq!(after, swap_red_blue(&before), "{backend:?}");

        // Compiles, but a uniform that is no member of the interface (the
        // block is farol's, from the interface; this one is the file's):
        // refused, the member named, the last good programs kept.
        let err = r
            .renderer
            .reload_builtins(&r.gpu, &mut |file, text| {
                let text = if file.ends_with("lighting.wgsl") {
                    text.replace(
                        "override flip_y: f32 = 1.0;",
                        "override flip_y: f32 = 1.0;\n@group(0) @binding(1) var<uniform> farolTint: vec4<f32>;",
                    )
                    .replace("    return color;\n}", "    return color * farolTint;\n}")
                } else {
                    text.into()
                };
                Ok((file.into(), text))
            })
            .unwrap_err()
            .to_string();
        assert!(err.contains("farolTint"), "{backend:?}: {err}");
        assert_eq!(r.render(&mut scene.world).unwrap(), swap_red_blue(&before));
    }
}
