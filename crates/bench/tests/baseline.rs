//! The overhead ratio means something only if the bare programs do the same
//! work as farol: same mesh, shader, uniforms and pipeline state. They must
//! therefore draw the same pixels.

use farol_bench::{FarolFrames, FrameBackend, FrameRunner, bare, practice5};

const SIZE: (u32, u32) = (160, 120);

#[test]
fn bare_programs_draw_farols_frame() {
    for backend in FrameBackend::ALL {
        let mut world = practice5(SIZE.0, SIZE.1).expect("the Practice-5 scene loads");
        let mut farol = FarolFrames::new(backend, SIZE.0, SIZE.1).expect("farol starts");
        farol.frame(&mut world).expect("farol draws");
        let ours = farol.read().expect("farol reads back");
        let mut baseline = bare::for_backend(backend, &world).expect("the bare program starts");
        baseline.frame(&mut world).expect("the bare program draws");
        let theirs = baseline.read().expect("the bare program reads back");

        let lit = ours.pixels().filter(|p| p.0[..3] != [0, 0, 0]).count();
        assert!(
            lit > 1000,
            "{}: only {lit} lit pixels; the scene is not in view",
            backend.name()
        );
        let mut differing = 0;
        let mut worst = 0;
        for (a, b) in ours.pixels().zip(theirs.pixels()) {
            let d =
                a.0.iter()
                    .zip(b.0)
                    .map(|(x, y)| x.abs_diff(y))
                    .max()
                    .unwrap_or(0);
            differing += usize::from(d > 0);
            worst = worst.max(d);
        }
        assert!(
            worst <= 1 && differing * 1000 <= lit,
            "{}: farol and the bare program differ in {differing} of {lit} lit pixels (worst {worst}/255)",
            backend.name()
        );
    }
}
