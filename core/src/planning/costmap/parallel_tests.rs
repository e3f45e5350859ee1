//! The costmap's parallel stages equal their serial runs bit for bit: the
//! split ray clearing against the serial one, and whole updates in a
//! 1-thread rayon pool against a 3-thread one (random scans with rays leaving
//! the window, returns beyond the max range, NaN, a sensor off the window).

#![allow(clippy::unwrap_used)] // tests fail loudly by design

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A 30 m hall with walls, pillars and an unknown patch; rotated when `yaw_rad` ≠ 0.
fn hall_map(yaw_rad: f64) -> OccupancyGrid {
    let mut map = OccupancyGrid::filled(600, 600, 0.05, Pose2::new(-15.0, -15.0, yaw_rad), 0);
    for y in 0..600u32 {
        for x in 0..600u32 {
            let value = if x % 97 < 3 || y % 131 < 2 {
                100
            } else if (200..240).contains(&x) && (300..330).contains(&y) {
                -1
            } else if (x + y) % 53 == 0 {
                50 // the band between the thresholds
            } else {
                continue;
            };
            map.set(x, y, value);
        }
    }
    map
}

/// `count` returns around `sensor`: ranges out to 9 m (many beyond the 5 m
/// max range and off the 10 m window), a few NaN.
fn scan(rng: &mut ChaCha8Rng, sensor: Vec2, count: usize) -> Vec<Vec2> {
    (0..count)
        .map(|i| {
            if i % 97 == 0 {
                return Vec2::new(f64::NAN, 1.0);
            }
            let a = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let r = rng.random_range(0.0..9.0);
            sensor + Vec2::new(a.cos(), a.sin()) * r
        })
        .collect()
}

fn same_state(a: &Costmap, b: &Costmap, what: &str) {
    assert_eq!(a.origin_cells, b.origin_cells, "{what}: origin");
    assert_eq!(a.static_layer, b.static_layer, "{what}: static layer");
    assert_eq!(a.obstacle_layer, b.obstacle_layer, "{what}: obstacle layer");
    assert_eq!(a.ray_end_pass, b.ray_end_pass, "{what}: end stamps");
    assert_eq!(a.costs, b.costs, "{what}: costs");
    let bits = |c: &Costmap| {
        c.dist2_cells
            .iter()
            .map(|d| d.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(a), bits(b), "{what}: distances");
}

#[test]
fn split_ray_clearing_equals_the_serial_one() {
    // Sensor cells over the whole window, its edge rows included; rays up,
    // down, along the start row and off the window. Exact equality of the
    // layer and of the end-cell stamps, from a layer full of marks.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let map = hall_map(0.0);
    let mut base = Costmap::new(CostmapParams::default()).unwrap();
    base.update(Pose2::new(0.3, -0.2, 0.0), &map, &[], Vec2::new(0.3, -0.2));
    base.obstacle_layer.fill(LETHAL_OBSTACLE);
    let mut rows_seen = std::collections::BTreeSet::new();
    for case in 0..60 {
        // The window spans x ∈ [−4.7, 5.3), y ∈ [−5.2, 4.8): rows 0, 199 and 104.
        let sensor = Vec2::new(
            0.3 + rng.random_range(-4.99..4.99),
            -0.2 + [-4.98, 4.98, 0.0][case % 3] + rng.random_range(-0.01..0.01),
        );
        let sensor = if case % 5 == 4 {
            Vec2::new(
                0.3 + rng.random_range(-4.9..4.9),
                -0.2 + rng.random_range(-4.9..4.9),
            )
        } else {
            sensor
        };
        let free = scan(&mut rng, sensor, 700);
        let mut obstacles = scan(&mut rng, sensor, 1500);
        // Rays along the start row, both ways.
        obstacles.extend((1..40).map(|k| sensor + Vec2::new(0.1 * k as f64 - 2.0, 0.0)));
        let (mut serial, mut split) = (base.clone(), base.clone());
        serial.next_pass();
        split.next_pass();
        let window = rays::window_for(&serial, sensor);
        let start = window.start();
        assert!(
            window.index_inside(start).is_some(),
            "case {case}: sensor in the window"
        );
        rows_seen.insert(start.1);
        serial.clear_rays_serial([&free, &obstacles], window, start);
        split.clear_rays_split([&free, &obstacles], window, start, None);
        assert!(
            serial.obstacle_layer.contains(&FREE_SPACE),
            "case {case}: rays cleared"
        );
        same_state(&serial, &split, &format!("case {case}"));
    }
    assert!(
        rows_seen.contains(&0) && rows_seen.contains(&199),
        "{rows_seen:?}"
    );
}

#[test]
fn updates_in_one_and_three_threads_are_identical() {
    // A walk of 40 updates (rolling the window) over a plain and a rotated
    // map; the sensor leaves the window twice and is NaN once.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    for yaw_rad in [0.0, 0.3] {
        let map = hall_map(yaw_rad);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut serial, mut parallel) = (
            Costmap::new(CostmapParams::default()).unwrap(),
            Costmap::new(CostmapParams::default()).unwrap(),
        );
        for step in 0..40 {
            let robot = Pose2::new(-3.0 + 0.17 * step as f64, 1.0 - 0.09 * step as f64, 0.2);
            let sensor = match step {
                13 | 27 => robot.position() + Vec2::new(6.0, -7.0), // off the window
                21 => Vec2::new(f64::NAN, 0.0),
                _ => robot.position() + Vec2::new(0.3, 0.05),
            };
            let centre = robot.position();
            let obstacles = scan(&mut rng, centre, 2400);
            let free = scan(&mut rng, centre, 1200);
            one.install(|| serial.update_clearing(robot, &map, &obstacles, &free, sensor));
            three.install(|| parallel.update_clearing(robot, &map, &obstacles, &free, sensor));
            same_state(&serial, &parallel, &format!("yaw {yaw_rad}, step {step}"));
        }
        assert!(serial.obstacle_layer.contains(&LETHAL_OBSTACLE));
    }
}
