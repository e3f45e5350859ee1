//! The RS16 simulation against a second method (docs/design.md §5): every ray of a scan
//! cast by brute force over the ground, every solid, every door panel and
//! every person, with no grid, culling or height cut. The fast caster shares
//! the primitive tests, so ranges and what was hit must agree exactly.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use std::path::PathBuf;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geom::Vec2;

use super::lidar::{mat_mul, mat_vec, rotation};
use super::primitives::{Aabb2, Ray, cylinder_first_hit, prism_first_hit};
use super::raycast::{Hit, HitKind, PersonShape};
use super::world::World;
use super::{Rs16Params, Rs16Sim, SensorPose, SimScan, WorldConfig};

fn brute_force(w: &World, ray: &Ray, max_range_m: f64, people: &[PersonShape]) -> Option<Hit> {
    let mut best_t = max_range_m;
    let mut best_kind = None;
    if let Some((t, kind)) = w.ground.first_hit(ray, best_t) {
        (best_t, best_kind) = (t, Some(kind));
    }
    for s in &w.solids.solids {
        if let Some(t) = w.solids.first_hit(s, ray, best_t) {
            (best_t, best_kind) = (t, Some(s.kind));
        }
    }
    for panel in &w.door_panels {
        let bbox = Aabb2::of_points(&panel.corners);
        if let Some(t) = prism_first_hit(&panel.corners, &bbox, panel.top_z_m, ray, best_t) {
            (best_t, best_kind) = (t, Some(HitKind::Door));
        }
    }
    for p in w.prepare_people(people) {
        if let Some(t) = cylinder_first_hit(p.center, p.radius_m, p.top_z_m, ray, best_t) {
            (best_t, best_kind) = (t, Some(HitKind::Person(p.index)));
        }
    }
    best_kind.map(|kind| Hit {
        range_m: best_t,
        kind,
    })
}

fn demo_world() -> World {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../maps/niguarda/world.toml");
    World::from_config(&WorldConfig::load(&path).unwrap()).unwrap()
}

#[test]
fn scan_matches_brute_force_per_ray_on_random_scenes() {
    let world = demo_world();
    assert!(!world.door_panels.is_empty(), "the scene has closed doors");
    // Noise-free, unquantized, so the reported range is the cast range.
    let params = Rs16Params {
        range_noise_sigma_m: 0.0,
        quantization_m: 0.0,
        min_range_m: 0.0,
        max_range_m: 30.0,
        columns: 360,
        ..Rs16Params::default()
    };
    let sim = Rs16Sim::new(params.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut hits, mut doors, mut persons) = (0, 0, 0);
    // Poses anywhere on the site (inside buildings, by the doors, outdoors).
    let anchors = [(45.0, 37.75), (28.0, 63.0), (100.0, 40.0), (106.0, 55.0)];
    for scene in 0..16 {
        let (ax, ay) = anchors[scene % anchors.len()];
        let centre = Vec2::new(
            ax + rng.random_range(-3.0..3.0),
            ay + rng.random_range(-3.0..3.0),
        );
        let people: Vec<PersonShape> = (0..25)
            .map(|_| PersonShape {
                position: centre
                    + Vec2::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0)),
                radius_m: rng.random_range(0.15..0.3),
                height_m: rng.random_range(1.0..3.5),
            })
            .collect();
        let (yaw, pitch, roll) = (
            rng.random_range(-3.2..3.2),
            rng.random_range(-0.15..0.15),
            rng.random_range(-0.05..0.05),
        );
        let pose = |c: usize| SensorPose {
            x_m: centre.x + 1e-3 * c as f64,
            y_m: centre.y,
            yaw_rad: yaw,
            pitch_rad: pitch + 1e-4 * c as f64,
            roll_rad: roll,
            ground_z_m: world.ground_height_at(centre),
        };
        let scan = sim.scan(&world, &people, pose, &mut rng);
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
                let reference = brute_force(&world, &Ray { o, d }, params.max_range_m, &people);
                let k = row * scan.cols + c;
                assert_eq!(
                    scan.truth[k],
                    reference.map(|h| h.kind),
                    "scene {scene}, pixel ({row}, {c})"
                );
                let expected = reference.map_or(0.0, |h| h.range_m as f32);
                assert_eq!(
                    scan.ranges_m[k], expected,
                    "scene {scene}, pixel ({row}, {c})"
                );
                hits += usize::from(reference.is_some());
                doors += usize::from(reference.is_some_and(|h| h.kind == HitKind::Door));
                persons +=
                    usize::from(reference.is_some_and(|h| matches!(h.kind, HitKind::Person(_))));
            }
        }
    }
    // The scenes exercise every kind the culling and the height cut touch.
    assert!(hits > 40_000, "hits: {hits}");
    assert!(
        doors > 0 && persons > 1000,
        "doors {doors}, people {persons}"
    );
}

#[test]
fn noise_goes_to_the_returns_in_column_order_whatever_the_thread_count() {
    // Unquantized, no range gates: a pixel's noisy range less its noise-free
    // range is its draw (to f32 rounding at ≤ 30 m, < 1e-5 m).
    let world = demo_world();
    let exact = Rs16Params {
        range_noise_sigma_m: 0.0,
        quantization_m: 0.0,
        min_range_m: 0.0,
        max_range_m: 30.0,
        ..Rs16Params::default()
    };
    let noisy = Rs16Params {
        range_noise_sigma_m: 0.02,
        ..exact.clone()
    };
    let centre = Vec2::new(45.0, 37.75);
    let people = [PersonShape {
        position: centre + Vec2::new(1.5, 0.3),
        radius_m: 0.25,
        height_m: 1.7,
    }];
    // A scan from 100 m up (nothing in range), then two on the floor: the
    // second has far more returns than the first, so most of its noise is
    // drawn after the cast.
    let pose_with = |(at, lift_m): (Vec2, f64)| {
        let ground_z_m = world.ground_height_at(at) + lift_m;
        move |c: usize| SensorPose {
            x_m: at.x + 1e-4 * c as f64,
            y_m: at.y,
            yaw_rad: 0.3,
            pitch_rad: 0.02,
            roll_rad: 0.0,
            ground_z_m,
        }
    };
    let poses = [(centre, 100.0), (centre, 0.0), (centre, 0.0)];
    let exact_sim = Rs16Sim::new(exact);
    let references: Vec<_> = poses
        .iter()
        .map(|&p| {
            exact_sim.scan(
                &world,
                &people,
                pose_with(p),
                &mut ChaCha8Rng::seed_from_u64(1),
            )
        })
        .collect();
    let scan_in = |threads: usize| {
        // A fresh simulator: its first scan draws ahead for a full image.
        let sim = Rs16Sim::new(noisy.clone());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let scans: Vec<_> = poses
            .iter()
            .map(|&p| pool.install(|| sim.scan(&world, &people, pose_with(p), &mut rng)))
            .collect();
        (scans, rng.random::<u64>())
    };
    let one = scan_in(1);
    assert_eq!(one, scan_in(3), "1 thread against 3");

    // The serial rule: one draw per return, column by column, top row first;
    // each scan continues the stream where the one before left it.
    let normal = rand_distr::Normal::new(0.0, noisy.range_noise_sigma_m).unwrap();
    let mut serial = ChaCha8Rng::seed_from_u64(5);
    let mut returns = 0;
    let mut per_scan = Vec::new();
    for (scan, reference) in one.0.iter().zip(&references) {
        let before = returns;
        for c in 0..scan.cols {
            for r in 0..scan.rows {
                let k = r * scan.cols + c;
                if scan.truth[k].is_none() {
                    assert_eq!(scan.ranges_m[k], 0.0);
                    continue;
                }
                let draw = rand_distr::Distribution::sample(&normal, &mut serial);
                returns += 1;
                if scan.ranges_m[k] == 0.0 {
                    // Gated: the draw took it past the maximum range.
                    assert!(
                        f64::from(reference.ranges_m[k]) + draw > 30.0,
                        "pixel ({r}, {c})"
                    );
                    continue;
                }
                let got = f64::from(scan.ranges_m[k]) - f64::from(reference.ranges_m[k]);
                assert!(
                    (got - draw).abs() < 1e-5,
                    "pixel ({r}, {c}): {got} against {draw}"
                );
            }
        }
        per_scan.push(returns - before);
    }
    assert!(per_scan[1] > 2 * per_scan[0] + 1000, "{per_scan:?}");
    assert!(returns > 25_000, "{returns}");
    assert_eq!(one.1, serial.random::<u64>(), "the stream after the scans");
}

#[test]
fn scan_ranges_equals_scan_and_a_reused_buffer_keeps_no_stale_hits() {
    let world = demo_world();
    let sim = Rs16Sim::new(Rs16Params {
        max_range_m: 30.0,
        ..Rs16Params::default()
    });
    let centre = Vec2::new(45.0, 37.75);
    let ground_z_m = world.ground_height_at(centre);
    let pose = move |c: usize| SensorPose {
        x_m: centre.x + 1e-4 * c as f64,
        y_m: centre.y,
        yaw_rad: 0.3,
        pitch_rad: 0.02,
        roll_rad: 0.0,
        ground_z_m,
    };
    let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(3), ChaCha8Rng::seed_from_u64(3));
    let full = sim.scan(&world, &[], pose, &mut a);
    let ranges = sim.scan_ranges(&world, &[], pose, &mut b);
    assert!(ranges.truth.is_empty());
    assert_eq!(
        SimScan {
            truth: full.truth.clone(),
            ..ranges
        },
        full
    );
    assert_eq!(a.random::<u64>(), b.random::<u64>(), "the same draws");

    // Columns from 900 on have no pose: no returns there, though the
    // thread's buffer still holds the full scan's hits.
    let half = move |c: usize| SensorPose {
        x_m: if c >= 900 { f64::NAN } else { pose(c).x_m },
        ..pose(c)
    };
    let cut = sim.scan(&world, &[], half, &mut a);
    let cols = cut.cols;
    for r in 0..cut.rows {
        for c in 0..cols {
            let k = r * cols + c;
            if c >= 900 {
                assert_eq!((cut.ranges_m[k], cut.truth[k]), (0.0, None), "({r}, {c})");
            }
        }
    }
    let returns = |s: &SimScan| s.truth.iter().filter(|t| t.is_some()).count();
    assert!(
        returns(&cut) > returns(&full) / 3,
        "the first half still sees"
    );
}
