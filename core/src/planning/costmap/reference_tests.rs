//! The optimised update (traced-once ray ends, row sweeps in the distance
//! transform, inlined floors) against a straightforward reference written
//! here: obstacle marks kept as world-lattice cells, every ray traced, the
//! static layer read cell by cell with `f64::floor`, and inflation by brute
//! force over every lethal cell with Nav2's formula. Costs must agree exactly.

#![allow(clippy::unwrap_used)] // tests fail loudly by design

use std::collections::BTreeSet;

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct Reference {
    params: CostmapParams,
    /// Marked cells by lattice index (multiples of the resolution).
    marks: BTreeSet<(i64, i64)>,
}

impl Reference {
    fn update(
        &mut self,
        robot: Vec2,
        map: &OccupancyGrid,
        obstacles: &[Vec2],
        free: &[Vec2],
        sensor: Vec2,
    ) -> Vec<u8> {
        let p = &self.params;
        let n = p.cells_per_side() as i64;
        let r = p.resolution_m;
        let lat = |v: f64| (v / r).floor() as i64;
        let origin = (lat(robot.x) - n / 2, lat(robot.y) - n / 2);
        // Rolling drops the marks that left the window.
        let inside = |c: (i64, i64)| {
            (0..n).contains(&(c.0 - origin.0)) && (0..n).contains(&(c.1 - origin.1))
        };
        self.marks.retain(|&c| inside(c));
        // Window cells as the costmap defines them: relative to its origin.
        let window = |q: Vec2| {
            (
                ((q.x - origin.0 as f64 * r) / r).floor() as i64,
                ((q.y - origin.1 as f64 * r) / r).floor() as i64,
            )
        };
        let start = window(sensor);
        for &q in free.iter().chain(obstacles) {
            let d = q - sensor;
            let end_point = if d.norm() > p.obstacle_max_range_m {
                sensor + d * (p.obstacle_max_range_m / d.norm())
            } else {
                q
            };
            let mut cleared = Vec::new();
            raytrace::for_each_cell_before_end(start, window(end_point), n, n, |k| cleared.push(k));
            for k in cleared {
                let k = k as i64;
                self.marks.remove(&(k % n + origin.0, k / n + origin.1));
            }
        }
        for &q in obstacles {
            let (i, j) = window(q);
            if (q - sensor).norm() <= p.obstacle_max_range_m
                && (0..n).contains(&i)
                && (0..n).contains(&j)
            {
                self.marks.insert((origin.0 + i, origin.1 + j));
            }
        }
        let mut lethal = vec![false; (n * n) as usize];
        for j in 0..n {
            for i in 0..n {
                let c = Vec2::new((origin.0 + i) as f64 + 0.5, (origin.1 + j) as f64 + 0.5) * r;
                let local = map.origin.inverse_transform_point(c);
                let (fx, fy) = (
                    (local.x / map.resolution_m).floor(),
                    (local.y / map.resolution_m).floor(),
                );
                let v = (fx >= 0.0 && fy >= 0.0)
                    .then(|| map.get(fx as u32, fy as u32))
                    .flatten();
                let free_cell = v.is_some_and(|v| (0..=crate::map::FREE_CELL_MAX).contains(&v));
                lethal[(j * n + i) as usize] =
                    !free_cell || self.marks.contains(&(origin.0 + i, origin.1 + j));
            }
        }
        let sources: Vec<(i64, i64)> = (0..n * n)
            .filter(|&k| lethal[k as usize])
            .map(|k| (k % n, k / n))
            .collect();
        (0..n * n)
            .map(|k| {
                if lethal[k as usize] {
                    return LETHAL_OBSTACLE;
                }
                let (x, y) = (k % n, k / n);
                let d2 = sources
                    .iter()
                    .map(|&(sx, sy)| (sx - x).pow(2) + (sy - y).pow(2))
                    .min();
                match d2 {
                    Some(d2) if (d2 as f64).sqrt() * r <= p.inflation_radius_m + 1e-9 => {
                        nav2_inflation_cost(
                            (d2 as f64).sqrt() * r,
                            p.inscribed_radius_m,
                            p.cost_scaling_factor,
                        )
                    }
                    _ => FREE_SPACE,
                }
            })
            .collect()
    }
}

#[test]
fn update_matches_the_straightforward_reference() {
    // A rotated map, an aligned one (the static layer's row path) with cell
    // centres at map cell centres, and one with centres a quarter cell off.
    // (Centres on map cell edges round differently in the reference's
    // per-cell transform: see the next test for those.)
    update_matches_the_reference_on(Pose2::new(-7.5, -7.5, 0.2), 31);
    update_matches_the_reference_on(Pose2::new(-7.5, -7.5, 0.0), 32);
    update_matches_the_reference_on(Pose2::new(-7.5125, -7.4875, 0.0), 33);
    // The window hangs off the map's lower-left corner.
    update_matches_the_reference_on(Pose2::new(-1.0, -1.2, 0.0), 34);
}

fn update_matches_the_reference_on(map_origin: Pose2, seed: u64) {
    // A small window keeps the brute-force inflation quick.
    let params = CostmapParams {
        size_m: 3.0,
        obstacle_max_range_m: 2.0,
        ..CostmapParams::default()
    };
    let mut map = OccupancyGrid::filled(300, 300, 0.05, map_origin, 0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..400 {
        let (x, y) = (rng.random_range(0..300), rng.random_range(0..300));
        map.set(x, y, if rng.random_bool(0.8) { 100 } else { -1 });
    }
    let mut fast = Costmap::new(params.clone()).unwrap();
    let mut reference = Reference {
        params,
        marks: BTreeSet::new(),
    };
    let mut robot = Vec2::new(0.013, -0.2);
    let mut lethal_seen = 0;
    for step in 0..30 {
        robot += Vec2::new(rng.random_range(-0.12..0.2), rng.random_range(-0.1..0.1));
        let sensor = robot + Vec2::new(0.1, 0.0);
        // Clustered returns (many share a cell, as a wall's column does), far
        // returns past the range, ground returns for clearing.
        let mut obstacles: Vec<Vec2> = (0..150)
            .map(|i| {
                let c = Vec2::new([0.8, -0.6, 1.9][i % 3], [0.4, -0.9, 0.1][i % 3]);
                robot + c + Vec2::new(rng.random_range(-0.15..0.15), rng.random_range(-0.15..0.15))
            })
            .collect();
        obstacles.extend(
            (0..40).map(|_| {
                robot + Vec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0))
            }),
        );
        if step % 7 == 3 {
            obstacles.clear(); // a tick where the people left: only clearing
        }
        let free: Vec<Vec2> = (0..200)
            .map(|_| sensor + Vec2::new(rng.random_range(-1.6..1.6), rng.random_range(-1.6..1.6)))
            .collect();
        fast.update_clearing(
            Pose2::new(robot.x, robot.y, 0.0),
            &map,
            &obstacles,
            &free,
            sensor,
        );
        let want = reference.update(robot, &map, &obstacles, &free, sensor);
        let diff: Vec<_> = (0..want.len())
            .filter(|&k| fast.costs()[k] != want[k])
            .map(|k| (k % 60, k / 60, fast.costs()[k], want[k]))
            .collect();
        assert!(
            diff.is_empty(),
            "map at {map_origin:?}, step {step}: {} cells differ, first {:?}",
            diff.len(),
            &diff[..diff.len().min(8)]
        );
        lethal_seen += want.iter().filter(|&&c| c == LETHAL_OBSTACLE).count();
    }
    assert!(
        lethal_seen > 1000,
        "the scenes hold obstacles: {lethal_seen}"
    );
}

#[test]
fn aligned_map_rows_equal_the_general_cell_walk_even_on_cell_edges() {
    // A yaw of 1e-300 rad rounds away in every product (cos = 1, sin·x ≪ ulp)
    // but sends the static layer down the general per-cell path: with cell
    // centres on the map's cell edges, both paths must still agree exactly.
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for origin in [(-7.525, -7.475), (-7.5, -7.5), (-3.0, -2.0)] {
        let mut aligned =
            OccupancyGrid::filled(300, 300, 0.05, Pose2::new(origin.0, origin.1, 0.0), 0);
        for _ in 0..3000 {
            let (x, y) = (rng.random_range(0..300), rng.random_range(0..300));
            aligned.set(x, y, [100, -1, 50, 10][rng.random_range(0..4)]);
        }
        let mut tilted = aligned.clone();
        tilted.origin.yaw_rad = 1e-300;
        let mut a = Costmap::new(CostmapParams::default()).unwrap();
        let mut b = Costmap::new(CostmapParams::default()).unwrap();
        for step in 0..8 {
            let robot = Pose2::new(0.3 * step as f64 + 0.0125, -0.17 * step as f64, 0.0);
            a.update(robot, &aligned, &[], robot.position());
            b.update(robot, &tilted, &[], robot.position());
            assert_eq!(
                a.static_layer, b.static_layer,
                "origin {origin:?}, step {step}"
            );
            assert_eq!(a.costs(), b.costs());
        }
        let lethal = a
            .static_layer
            .iter()
            .filter(|&&c| c == LETHAL_OBSTACLE)
            .count();
        assert!(
            lethal > 500,
            "the map's walls and unknown cells show: {lethal}"
        );
    }
}
