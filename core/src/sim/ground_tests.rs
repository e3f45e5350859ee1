//! The level-ground shortcut of `Ground::first_hit_among` against the region
//! walk it replaces: random overlapping regions of several surfaces, all at
//! the base level, random rays from above the ground, rising and descending. Range and surface must agree
//! exactly (the shortcut meets the plane with the walk's own formula).

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geom::Vec2;

use super::ground::{Ground, GroundRegion, GroundView};
use super::primitives::{Aabb2, Ray};
use super::world::Surface;

fn level_ground(rng: &mut ChaCha8Rng, base_height_m: f64) -> Ground {
    let regions = (0..rng.random_range(1..16))
        .map(|k| {
            let (x, y) = (rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0));
            let (w, h) = (rng.random_range(0.5..15.0), rng.random_range(0.5..8.0));
            // A triangle now and then: not every region is its box.
            let polygon = if k % 4 == 3 {
                vec![Vec2::new(x, y), Vec2::new(x + w, y), Vec2::new(x, y + h)]
            } else {
                vec![
                    Vec2::new(x, y),
                    Vec2::new(x + w, y),
                    Vec2::new(x + w, y + h),
                    Vec2::new(x, y + h),
                ]
            };
            GroundRegion {
                surface: [Surface::Grass, Surface::Floor, Surface::StepDown][k % 3],
                bbox: Aabb2::of_points(&polygon),
                polygon,
                height_m: base_height_m,
            }
        })
        .collect();
    Ground::new(base_height_m, regions)
}

#[test]
fn level_shortcut_matches_the_region_walk() {
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    let (mut hits, mut grass, mut floor) = (0usize, 0usize, 0usize);
    for _ in 0..200 {
        let base = [0.0, 0.25, -1.5][rng.random_range(0..3)];
        let ground = level_ground(&mut rng, base);
        let level = ground.all();
        assert!(level.is_level, "every region at the base level");
        let walk = GroundView {
            is_level: false,
            ..level
        };
        for _ in 0..500 {
            let o = [
                rng.random_range(-25.0..25.0),
                rng.random_range(-25.0..25.0),
                base + rng.random_range(0.05..2.0),
            ];
            let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let el: f64 = rng.random_range(-1.2..0.6);
            let d = [el.cos() * th.cos(), el.cos() * th.sin(), el.sin()];
            let ray = Ray { o, d };
            let t_max = rng.random_range(1.0..80.0);
            let fast = ground.first_hit_among(&ray, t_max, level);
            let reference = ground.first_hit_among(&ray, t_max, walk);
            assert_eq!(fast, reference, "ray {ray:?}, t_max {t_max}");
            if let Some((_, kind)) = fast {
                hits += 1;
                grass += usize::from(kind == super::raycast::HitKind::GroundGrass);
                floor += usize::from(kind == super::raycast::HitKind::Ground);
            }
        }
    }
    // Both surfaces and misses beyond t_max occur many times.
    assert!(hits > 20_000 && hits < 100_000, "hits: {hits}");
    assert!(
        grass > 1_000 && floor > 10_000,
        "grass {grass}, floor {floor}"
    );
}
