//! The per-column path of the RS16 simulation against the per-ray grid walk
//! (`World::cast`, which tests every door panel and person): random worlds of
//! walls, circles, non-convex prisms and ground regions at several levels,
//! random poses with pitch and roll, crowds. Ranges and what was hit must
//! agree exactly.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geom::Vec2;

use super::ground::{Ground, GroundRegion};
use super::lidar::{mat_mul, mat_vec, rotation};
use super::primitives::{Aabb2, OrientedBox, Ray};
use super::raycast::{HitKind, PersonShape, Solids};
use super::world::{Surface, World};
use super::{Rs16Params, Rs16Sim, SensorPose};

fn random_world(rng: &mut ChaCha8Rng) -> World {
    let mut solids = Solids::default();
    for _ in 0..rng.random_range(20..200) {
        let a = Vec2::new(rng.random_range(0.0..60.0), rng.random_range(0.0..40.0));
        let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let u = Vec2::new(th.cos(), th.sin());
        let len = rng.random_range(0.5..12.0);
        let b = OrientedBox {
            center: a + u * (0.5 * len),
            u,
            half_u_m: 0.5 * len,
            half_n_m: 0.1,
        };
        solids.push_box(b, rng.random_range(0.5..3.0), HitKind::Wall);
    }
    for _ in 0..rng.random_range(5..40) {
        let c = Vec2::new(rng.random_range(0.0..60.0), rng.random_range(0.0..40.0));
        let h = rng.random_range(0.2..2.0);
        if rng.random_bool(0.5) {
            solids.push_circle(c, rng.random_range(0.05..0.6), h, HitKind::Object);
        } else {
            let s = rng.random_range(0.3..1.5);
            let l = [
                c,
                c + Vec2::new(2.0 * s, 0.0),
                c + Vec2::new(2.0 * s, s),
                c + Vec2::new(s, s),
                c + Vec2::new(s, 2.0 * s),
                c + Vec2::new(0.0, 2.0 * s),
            ];
            solids.push_polygon(&l, h, HitKind::Object, false);
        }
    }
    let regions = (0..rng.random_range(0..12))
        .map(|k| {
            let (x, y) = (rng.random_range(0.0..55.0), rng.random_range(0.0..35.0));
            let (w, h) = (rng.random_range(0.5..20.0), rng.random_range(0.5..6.0));
            let polygon = vec![
                Vec2::new(x, y),
                Vec2::new(x + w, y),
                Vec2::new(x + w, y + h),
                Vec2::new(x, y + h),
            ];
            GroundRegion {
                surface: [Surface::Grass, Surface::StepDown, Surface::Floor][k % 3],
                bbox: Aabb2::of_points(&polygon),
                polygon,
                height_m: [0.0, -0.17, 0.3, -0.5][k % 4],
            }
        })
        .collect();
    World::assemble(solids, Ground::new(0.0, regions), Vec::new())
}

#[test]
fn column_path_matches_the_grid_walk_per_ray() {
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let (mut hits, mut kinds) = (0usize, std::collections::BTreeSet::new());
    for scene in 0..24 {
        let world = random_world(&mut rng);
        let params = Rs16Params {
            range_noise_sigma_m: 0.0,
            quantization_m: 0.0,
            min_range_m: 0.0,
            max_range_m: rng.random_range(5.0..80.0),
            columns: 240,
            ..Rs16Params::default()
        };
        let sim = Rs16Sim::new(params.clone());
        let centre = Vec2::new(rng.random_range(-5.0..65.0), rng.random_range(-5.0..45.0));
        let people: Vec<PersonShape> = (0..20)
            .map(|_| PersonShape {
                position: centre
                    + Vec2::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0)),
                radius_m: rng.random_range(0.15..0.3),
                height_m: rng.random_range(1.0..2.0),
            })
            .collect();
        let (yaw, pitch, roll) = (
            rng.random_range(-3.2..3.2),
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.1..0.1),
        );
        let pose = |c: usize| SensorPose {
            x_m: centre.x + 1e-3 * c as f64,
            y_m: centre.y,
            yaw_rad: yaw + 1e-3 * c as f64,
            pitch_rad: pitch,
            roll_rad: roll,
            ground_z_m: world.ground_height_at(centre),
        };
        let scan = sim.scan(&world, &people, pose, &mut rng);
        let prepared = world.prepare_people(&people);
        let m = &params.mount;
        let mount_rot = rotation(m.yaw_rad, m.pitch_rad, 0.0);
        for c in 0..scan.cols {
            let p = pose(c);
            let body = rotation(p.yaw_rad, p.pitch_rad, p.roll_rad);
            let r = mat_mul(&body, &mount_rot);
            let off = mat_vec(&body, [m.x_m, m.y_m, m.z_m]);
            let o = [p.x_m + off[0], p.y_m + off[1], p.ground_z_m + off[2]];
            let (sa, ca) = scan.col_azimuth_rad[c].sin_cos();
            let horiz = mat_vec(&r, [ca, sa, 0.0]);
            let up = [r[0][2], r[1][2], r[2][2]];
            for (row, el) in scan.row_elevation_rad.iter().enumerate() {
                let (se, ce) = el.sin_cos();
                let d = [
                    horiz[0] * ce + up[0] * se,
                    horiz[1] * ce + up[1] * se,
                    horiz[2] * ce + up[2] * se,
                ];
                let reference = world.cast(&Ray { o, d }, params.max_range_m, &prepared);
                let k = row * scan.cols + c;
                assert_eq!(
                    scan.truth[k],
                    reference.map(|h| h.kind),
                    "scene {scene}, pixel ({row}, {c})"
                );
                let expected = reference.map_or(0.0, |h| h.range_m as f32);
                assert_eq!(scan.ranges_m[k], expected, "scene {scene}, ({row}, {c})");
                if let Some(h) = reference {
                    hits += 1;
                    kinds.insert(format!("{:?}", h.kind).chars().take(6).collect::<String>());
                }
            }
        }
    }
    // Every kind of surface was hit, many times.
    assert!(hits > 30_000, "hits: {hits}");
    for k in ["Wall", "Object", "Person", "Ground", "Ground", "StepDo"] {
        assert!(kinds.iter().any(|x| x.starts_with(k)), "{k} in {kinds:?}");
    }
}
