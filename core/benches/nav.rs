//! Hot paths of the local planner (docs/design.md §4.9, §4.10): a costmap update with a
//! crowded scan (5000 returns, ray clearing on), on all cores and on one, and
//! one DWA cycle at the default 20 × 40 sampling in a 2 m corridor with people in it (standing, in
//! the costmap, and walking, predicted by the planner).

#![allow(clippy::unwrap_used)] // benchmark setup fails loudly

use budde_core::geom::{Pose2, Vec2};
use budde_core::map::OccupancyGrid;
use budde_core::planning::costmap::{Costmap, CostmapParams};
use budde_core::planning::dwa::{Dwa, DwaParams, MovingObstacle};
use budde_core::planning::plan::MissionPlan;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn corridor_map() -> OccupancyGrid {
    let res = 0.05;
    let mut map = OccupancyGrid::filled(800, 200, res, Pose2::new(-10.0, -5.0, 0.0), 100);
    for y in 0..200 {
        for x in 0..800 {
            if map.cell_center(x, y).y.abs() < 1.0 {
                map.set(x, y, 0);
            }
        }
    }
    map
}

/// 5000 returns: walls along the corridor and a few people ahead.
fn crowded_scan() -> Vec<Vec2> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..5000)
        .map(|i| match i % 5 {
            0 | 1 => Vec2::new(
                rng.random_range(-4.5..4.5),
                if i % 2 == 0 { 1.0 } else { -1.0 },
            ),
            _ => {
                let (cx, cy) = [(2.5, 0.6), (3.5, -0.6), (-2.0, 0.2)][i % 3];
                Vec2::new(
                    cx + rng.random_range(-0.2..0.2),
                    cy + rng.random_range(-0.2..0.2),
                )
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let map = corridor_map();
    let scan = crowded_scan();
    let mut cm = Costmap::new(CostmapParams::default()).unwrap();
    let mut x = 0.0;
    c.bench_function("costmap_update_5000_points", |b| {
        b.iter(|| {
            // Roll a cell each update so the shift is exercised too.
            x = if x > 1.0 { 0.0 } else { x + 0.05 };
            cm.update(
                Pose2::new(x, 0.0, 0.0),
                &map,
                black_box(&scan),
                Vec2::new(x, 0.0),
            );
        })
    });

    // The same from one of rayon's threads, as the dry run calls it (its loop
    // runs in `rayon::scope`): the parallel stages then start without
    // waking the pool from outside.
    let all_cores = rayon::ThreadPoolBuilder::new().build().unwrap();
    let mut cm2 = Costmap::new(CostmapParams::default()).unwrap();
    let mut x2 = 0.0;
    c.bench_function("costmap_update_5000_points_on_a_worker", |b| {
        all_cores.install(|| {
            b.iter(|| {
                x2 = if x2 > 1.0 { 0.0 } else { x2 + 0.05 };
                cm2.update(
                    Pose2::new(x2, 0.0, 0.0),
                    &map,
                    black_box(&scan),
                    Vec2::new(x2, 0.0),
                );
            });
        });
    });

    // The same on one core (a 1-thread pool): the ray clearing and static
    // rows then run serially, the row passes in place.
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut cm1 = Costmap::new(CostmapParams::default()).unwrap();
    let mut x1 = 0.0;
    c.bench_function("costmap_update_5000_points_one_thread", |b| {
        b.iter(|| {
            x1 = if x1 > 1.0 { 0.0 } else { x1 + 0.05 };
            one_thread.install(|| {
                cm1.update(
                    Pose2::new(x1, 0.0, 0.0),
                    &map,
                    black_box(&scan),
                    Vec2::new(x1, 0.0),
                );
            });
        })
    });

    let plan = MissionPlan {
        legs: vec![],
        polyline: vec![Vec2::new(0.0, 0.0), Vec2::new(30.0, 0.0)],
        stations_m: vec![0.0, 30.0],
        pois: vec![],
        cues: vec![],
    };
    let pose = Pose2::new(0.0, 0.0, 0.0);
    let mut cm = Costmap::new(CostmapParams::default()).unwrap();
    cm.update(pose, &map, &scan, pose.position());
    let mut dwa = Dwa::new(DwaParams::default()).unwrap();
    c.bench_function("dwa_plan_20x40_crowded", |b| {
        b.iter(|| dwa.plan(black_box(pose), 1.0, 0.0, &cm, &plan, 0.0))
    });
    // Eight people walking in the corridor, two of them near enough to cost.
    let people: Vec<MovingObstacle> = [
        (2.0, 0.5, -1.0, 0.0),
        (3.5, -0.6, -0.8, 0.1),
        (6.0, 0.3, -1.2, 0.0),
        (8.0, -0.4, 1.0, 0.0),
        (-2.0, 0.5, 1.0, 0.0),
        (-4.0, -0.5, 0.8, 0.0),
        (12.0, 0.0, -1.0, 0.0),
        (15.0, 0.4, 1.1, -0.1),
    ]
    .iter()
    .map(|&(x, y, vx, vy)| MovingObstacle {
        position: Vec2::new(x, y),
        velocity: Vec2::new(vx, vy),
        radius_m: 0.4,
    })
    .collect();
    c.bench_function("dwa_plan_20x40_walking_people", |b| {
        b.iter(|| {
            dwa.plan_among(
                black_box(pose),
                1.0,
                0.0,
                1.0,
                &cm,
                &plan,
                0.0,
                black_box(&people),
            )
        })
    });
    let mut empty = Costmap::new(CostmapParams::default()).unwrap();
    empty.update(pose, &map, &[], pose.position());
    c.bench_function("dwa_plan_20x40_empty_corridor", |b| {
        b.iter(|| dwa.plan(black_box(pose), 1.0, 0.0, &empty, &plan, 0.0))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
