//! The light buffer and its cluster grid: `farol_formulas::clusters`,
//! tested here with the scene's lights.

pub use farol_formulas::clusters::*;

#[cfg(test)]
mod tests {
    use glam::{Mat4, Vec3, Vec4};

    use super::*;
    use crate::light::ActiveLight;
    use crate::lighting::LightUniform;

    /// The pass's light records: each light in eye space of `view`.
    fn eye<'a>(
        lights: &'a [ActiveLight],
        view: &'a Mat4,
    ) -> impl Iterator<Item = LightUniform> + 'a {
        lights.iter().map(|a| a.light.eye_space(a.position, view))
    }
    use crate::lighting::{Fragment, shade, shade_some};
    use crate::{light::Light, random::Rng};

    fn camera() -> (Mat4, Mat4) {
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 3.0, 8.0), Vec3::ZERO, Vec3::Y);
        let projection =
            glam::camera::rh::proj::opengl::perspective(60f32.to_radians(), 4.0 / 3.0, 0.5, 40.0);
        (view, projection)
    }

    /// `n` point lights over a floor, ranged (2 to 5) unless `unranged`.
    fn lights(n: usize, rng: &mut Rng, unranged: usize) -> Vec<ActiveLight> {
        (0..n)
            .map(|i| {
                let mut light = Light::point(Vec3::new(rng.range(0.0, 1.0), 1.0, 0.5), 0.1);
                if i >= unranged {
                    light.range = Some(rng.range(2.0, 5.0));
                }
                ActiveLight {
                    light,
                    position: Vec3::new(
                        rng.range(-12.0, 12.0),
                        rng.range(0.2, 3.0),
                        rng.range(-30.0, 6.0),
                    ),
                }
            })
            .collect()
    }

    /// A point the camera sees: a random pixel's ray at a random depth.
    fn visible_point(rng: &mut Rng, projection: &Mat4) -> Vec3 {
        let ndc = Vec4::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            1.0,
        );
        let p = projection.inverse() * ndc;
        p.truncate() / p.w
    }

    #[test]
    fn every_light_that_reaches_a_point_is_in_its_cluster() {
        let mut rng = Rng::new(7);
        let (view, projection) = camera();
        let lights = lights(300, &mut rng, 3);
        let mut grid = LightGrid::default();
        grid.build(eye(&lights, &view), &projection, ClusterSettings::default());
        assert_eq!(grid.lights().len(), 300);
        let mut listed = 0;
        for _ in 0..20_000 {
            let p = visible_point(&mut rng, &projection);
            let cluster: Vec<usize> = grid.lights_at(p).map(|(i, _)| i).collect();
            assert!(cluster.windows(2).all(|w| w[0] < w[1]), "ascending");
            for (i, l) in grid.lights().iter().enumerate() {
                let reaches = l.range <= 0.0 || (l.vector.truncate() - p).length() < l.range;
                if reaches {
                    assert!(
                        cluster.contains(&i),
                        "light {i} reaches {p} but is not listed"
                    );
                }
            }
            listed += cluster.len();
        }
        // The grid culls: a cluster lists a small part of the 300.
        assert!(listed < 20_000 * 60, "{} lights a cluster", listed / 20_000);
        // The three unranged lights are everywhere.
        for c in 0..ClusterSettings::default().clusters() {
            let list: Vec<usize> = grid.cluster_lights(c).map(|(i, _)| i).collect();
            assert_eq!(&list[..3], &[0, 1, 2]);
        }
    }

    #[test]
    fn within_drawn_boxes_every_reaching_light_is_listed_and_outside_none() {
        let mut rng = Rng::new(5);
        let (view, projection) = camera();
        let lights = lights(300, &mut rng, 3);
        // Three eye-space boxes, one reaching behind the eye plane.
        let boxes = [
            [Vec3::new(-2.0, -1.0, -9.0), Vec3::new(1.0, 0.5, -6.0)],
            [Vec3::new(3.0, 0.0, -25.0), Vec3::new(6.0, 4.0, -18.0)],
            [Vec3::new(-1.0, -1.0, -2.0), Vec3::new(1.0, 1.0, 3.0)],
        ];
        let mut all = LightGrid::default();
        all.build(eye(&lights, &view), &projection, ClusterSettings::default());
        let mut grid = LightGrid::default();
        let settings = ClusterSettings::default();
        grid.build_within(eye(&lights, &view), &projection, settings, Some(&boxes));
        for _ in 0..20_000 {
            let [lo, hi] = boxes[rng.next_u32() as usize % 3];
            let p = lo
                + (hi - lo)
                    * Vec3::new(
                        rng.range(0.0, 1.0),
                        rng.range(0.0, 1.0),
                        rng.range(0.0, 1.0),
                    );
            if -p.z < 0.5 {
                continue; // before the near plane: never a fragment
            }
            let listed: Vec<usize> = grid.lights_at(p).map(|(i, _)| i).collect();
            let everything: Vec<usize> = all.lights_at(p).map(|(i, _)| i).collect();
            assert_eq!(listed, everything, "at {p}: the same list as without boxes");
        }
        // Far from every box, nothing is listed; the lists are shorter.
        let away = Vec3::new(-10.0, 5.0, -35.0);
        assert_eq!(grid.lights_at(away).count(), 0);
        assert!(all.lights_at(away).count() >= 3);
        assert!(
            grid.cells().len() < all.cells().len() / 2,
            "{} against {}",
            grid.cells().len(),
            all.cells().len()
        );
        // No boxes at all: nothing lit is drawn, nothing listed.
        grid.build_within(eye(&lights, &view), &projection, settings, Some(&[]));
        assert_eq!(grid.cells().len(), 2 * settings.clusters());
    }

    #[test]
    fn lights_that_move_a_little_keep_the_slices() {
        let mut rng = Rng::new(9);
        let (view, projection) = camera();
        let mut lights = lights(100, &mut rng, 0);
        let mut grid = LightGrid::default();
        grid.build(eye(&lights, &view), &projection, ClusterSettings::default());
        let before = grid.depth_uniform();
        for l in &mut lights {
            l.position.z += 0.001;
        }
        grid.build(eye(&lights, &view), &projection, ClusterSettings::default());
        assert_eq!(grid.depth_uniform(), before);
        // Far enough, they move them.
        for l in &mut lights {
            l.position.z -= 3.0;
        }
        grid.build(eye(&lights, &view), &projection, ClusterSettings::default());
        assert_ne!(grid.depth_uniform(), before);
    }

    #[test]
    fn the_clustered_sum_is_the_brute_force_sum() {
        let mut rng = Rng::new(11);
        let (view, projection) = camera();
        let lights = lights(200, &mut rng, 2);
        let mut grid = LightGrid::default();
        grid.build(eye(&lights, &view), &projection, ClusterSettings::default());
        for _ in 0..5_000 {
            let fragment = Fragment {
                position: visible_point(&mut rng, &projection),
                normal: Vec3::new(rng.range(-1.0, 1.0), 1.0, rng.range(-1.0, 1.0)),
                base_color: Vec4::new(0.8, 0.7, 0.6, 1.0),
            };
            let brute = shade(&fragment, 32.0, Vec3::splat(0.1), grid.lights());
            let clustered = shade_some(
                &fragment,
                32.0,
                Vec3::splat(0.1),
                grid.lights_at(fragment.position),
                &[],
            );
            assert_eq!(brute, clustered, "at {}", fragment.position);
        }
    }

    #[test]
    fn one_cluster_lists_every_light_and_an_orthographic_camera_works() {
        let mut rng = Rng::new(3);
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.0, 10.0, 0.1), Vec3::ZERO, Vec3::Y);
        let ortho =
            glam::camera::rh::proj::opengl::orthographic(-15.0, 15.0, -15.0, 15.0, 1.0, 30.0);
        let lights = lights(50, &mut rng, 0);
        let mut grid = LightGrid::default();
        grid.build(eye(&lights, &view), &ortho, ClusterSettings::BRUTE_FORCE);
        assert_eq!(grid.cluster_lights(0).count(), 50);
        grid.build(eye(&lights, &view), &ortho, ClusterSettings::default());
        for _ in 0..5_000 {
            let p = visible_point(&mut rng, &ortho);
            let cluster: Vec<usize> = grid.lights_at(p).map(|(i, _)| i).collect();
            for (i, l) in grid.lights().iter().enumerate() {
                if (l.vector.truncate() - p).length() < l.range {
                    assert!(cluster.contains(&i), "light {i} reaches {p}");
                }
            }
        }
        assert_eq!(
            near_far(&ortho).map(|(n, f)| (n.round(), f.round())),
            Some((1.0, 30.0))
        );
    }

    #[test]
    fn a_light_behind_the_camera_or_off_screen_is_in_no_cluster() {
        let (view, projection) = camera();
        let at = |position: Vec3| ActiveLight {
            light: Light::point(Vec3::ONE, 0.0).with_range(1.0).unwrap(),
            position,
        };
        let mut grid = LightGrid::default();
        grid.build(
            eye(
                &[
                    at(Vec3::new(0.0, 3.0, 20.0)),
                    at(Vec3::new(200.0, 0.0, 0.0)),
                    at(Vec3::ZERO),
                ],
                &view,
            ),
            &projection,
            ClusterSettings::default(),
        );
        let listed = |i: usize| {
            (0..ClusterSettings::default().clusters())
                .filter(|&c| grid.cluster_lights(c).any(|(j, _)| j == i))
                .count()
        };
        assert_eq!(listed(0), 0, "behind the camera");
        assert_eq!(listed(1), 0, "far off to the side");
        // A small share of the grid: the clusters its sphere can touch.
        let all = ClusterSettings::default().clusters();
        assert!(
            listed(2) > 0 && listed(2) < all / 50,
            "{} of {all}",
            listed(2)
        );
    }
}
