//! Costmap tests: inflation against Nav2's closed form, the distance transform
//! against brute force, rolling, ray clearing, range and NaN handling.

#![allow(clippy::unwrap_used)] // tests fail loudly by design

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn free_map() -> OccupancyGrid {
    OccupancyGrid::filled(600, 600, 0.05, Pose2::new(-15.0, -15.0, 0.0), 0)
}

fn costmap() -> Costmap {
    Costmap::new(CostmapParams::default()).unwrap()
}

/// Nav2's formula written out independently of the table the costmap uses.
fn reference_cost(d_m: f64) -> u8 {
    if d_m <= 0.3 + 1e-9 {
        253
    } else if d_m <= 0.5 + 1e-9 {
        (252.0 * (-3.0 * (d_m - 0.3)).exp()).floor() as u8
    } else {
        0
    }
}

#[test]
fn inflation_matches_nav2_closed_form() {
    let mut cm = costmap();
    let robot = Pose2::new(0.01, 0.01, 0.0);
    // One return at the centre of the cell holding (1.0, 1.0).
    cm.update(
        robot,
        &free_map(),
        &[Vec2::new(1.01, 1.01)],
        robot.position(),
    );
    let (ox, oy) = cm.world_to_cell(Vec2::new(1.01, 1.01)).unwrap();
    assert_eq!(cm.cost_cell(ox, oy), LETHAL_OBSTACLE);
    // Offsets in cells: on-axis and off-axis (3-4-5, 6-8-10) distances.
    for (dx, dy) in [
        (1, 0),
        (0, 6),
        (7, 0),
        (0, 8),
        (3, 4),
        (6, 8),
        (9, 0),
        (5, 8),
        (10, 0),
        (11, 0),
        (8, 8),
    ] {
        let d_m = f64::hypot(dx as f64, dy as f64) * 0.05;
        let got = cm.cost_cell(ox + dx, oy + dy);
        assert_eq!(got, reference_cost(d_m), "offset ({dx}, {dy}) = {d_m} m");
    }
    // Spot values by hand: 7 cells = 0.35 m → ⌊252·e^(−0.15)⌋ = 216; 10 cells → ⌊252·e^(−0.6)⌋ = 138.
    assert_eq!(cm.cost_cell(ox + 7, oy), 216);
    assert_eq!(cm.cost_cell(ox + 10, oy), 138);
    assert_eq!(cm.cost_cell(ox + 11, oy), 0, "beyond the inflation radius");
}

#[test]
fn distance_transform_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut edt = edt::Edt::default();
    for (w, h, density) in [(23, 17, 0.02), (40, 40, 0.1), (1, 9, 0.3), (31, 5, 0.0)] {
        let source: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
        let mut got = vec![0.0; w * h];
        edt.transform(w, h, &source, &mut got);
        for y in 0..h {
            for x in 0..w {
                let mut best = edt::FAR_CELLS2;
                for sy in 0..h {
                    for sx in 0..w {
                        if source[sy * w + sx] {
                            let d2 =
                                (x as f64 - sx as f64).powi(2) + (y as f64 - sy as f64).powi(2);
                            best = best.min(d2);
                        }
                    }
                }
                // Both are sums of squared integers: exact equality expected.
                assert_eq!(got[y * w + x], best, "{w}×{h} at ({x}, {y})");
            }
        }
    }
}

#[test]
fn rolling_keeps_obstacles_at_their_world_positions() {
    let mut cm = costmap();
    let map = free_map();
    let obstacle = Vec2::new(2.02, -1.03);
    let robot = Pose2::new(0.0, 0.0, 0.0);
    cm.update(robot, &map, &[obstacle], robot.position());
    let before = cm.world_to_cell(obstacle).unwrap();
    assert!(cm.has_obstacle_mark(before.0, before.1));
    // Move 1.37 m east and 0.61 m north; no new returns, no clearing rays.
    let moved = Pose2::new(1.37, 0.61, 0.5);
    cm.update(moved, &map, &[], moved.position());
    let after = cm.world_to_cell(obstacle).unwrap();
    assert_ne!(before, after, "the window rolled");
    assert!(cm.has_obstacle_mark(after.0, after.1));
    assert_eq!(cm.cost_at(obstacle), LETHAL_OBSTACLE);
    let marks = (0..cm.size_cells())
        .flat_map(|y| (0..cm.size_cells()).map(move |x| (x, y)))
        .filter(|&(x, y)| cm.has_obstacle_mark(x, y))
        .count();
    assert_eq!(marks, 1);
    // Rolling far away drops it; coming back does not resurrect it.
    let far = Pose2::new(30.0, 0.0, 0.0);
    cm.update(far, &map, &[], far.position());
    cm.update(robot, &map, &[], robot.position());
    assert_eq!(cm.cost_at(obstacle), FREE_SPACE);
}

#[test]
fn ray_clearing_removes_stale_obstacles_but_not_static_walls() {
    let mut map = free_map();
    // A static wall cell at x = 1.0..1.05, y = 0.0..0.05.
    let wall = Vec2::new(1.025, 0.025);
    let (wx, wy) = map.world_to_cell(wall).unwrap();
    map.set(wx, wy, 100);
    let mut cm = costmap();
    let robot = Pose2::new(0.0, 0.0, 0.0);
    let sensor = Vec2::new(0.0, 0.025);
    let stale = Vec2::new(2.025, 0.025);
    cm.update(robot, &map, &[stale], sensor);
    assert_eq!(cm.cost_at(stale), LETHAL_OBSTACLE);
    // The person moved away: a return farther along the same ray.
    cm.update(robot, &map, &[Vec2::new(3.025, 0.025)], sensor);
    let (sx, sy) = cm.world_to_cell(stale).unwrap();
    assert!(!cm.has_obstacle_mark(sx, sy), "stale mark cleared");
    assert_ne!(cm.cost_at(stale), LETHAL_OBSTACLE);
    assert_eq!(cm.cost_at(wall), LETHAL_OBSTACLE, "static wall kept");
    assert_eq!(cm.cost_at(Vec2::new(3.025, 0.025)), LETHAL_OBSTACLE);
    // Without clearing the stale mark persists.
    let mut keep = Costmap::new(CostmapParams {
        clear_along_rays: false,
        ..CostmapParams::default()
    })
    .unwrap();
    keep.update(robot, &map, &[stale], sensor);
    keep.update(robot, &map, &[Vec2::new(3.025, 0.025)], sensor);
    assert_eq!(keep.cost_at(stale), LETHAL_OBSTACLE);
}

#[test]
fn far_and_nan_points_are_ignored() {
    let mut cm = costmap();
    let robot = Pose2::new(0.0, 0.0, 0.0);
    let far = Vec2::new(4.0, 3.1); // 5.08 m > 5 m max range, inside the window
    let near = Vec2::new(3.0, 3.0); // 4.24 m
    let nan = Vec2::new(f64::NAN, 1.0);
    let inf = Vec2::new(1.0, f64::INFINITY);
    cm.update(robot, &free_map(), &[far, nan, near, inf], robot.position());
    assert_ne!(cm.cost_at(far), LETHAL_OBSTACLE);
    assert_eq!(cm.cost_at(near), LETHAL_OBSTACLE);
    let lethal = cm.costs().iter().filter(|&&c| c == LETHAL_OBSTACLE).count();
    assert_eq!(lethal, 1, "only the near return is marked");
    // A NaN sensor origin skips the scan; a NaN pose degrades to all unknown.
    let mut cm = costmap();
    cm.update(robot, &free_map(), &[near], Vec2::new(f64::NAN, 0.0));
    assert_eq!(cm.cost_at(near), FREE_SPACE);
    cm.update(
        Pose2::new(f64::NAN, 0.0, 0.0),
        &free_map(),
        &[near],
        robot.position(),
    );
    assert!(cm.costs().iter().all(|&c| c == NO_INFORMATION));
}

#[test]
fn static_layer_agrees_with_the_map_for_a_rotated_map() {
    // Second method: the map's own world_to_cell at each window cell centre.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut map = OccupancyGrid::filled(150, 120, 0.07, Pose2::new(-4.0, -6.0, 0.6), 0);
    for v in &mut map.cells {
        *v = [0, 100, -1, 40][rng.random_range(0..4)];
    }
    for unknown_is_lethal in [true, false] {
        let mut cm = Costmap::new(CostmapParams {
            unknown_is_lethal,
            inflation_radius_m: 0.0,
            inscribed_radius_m: 0.0,
            ..CostmapParams::default()
        })
        .unwrap();
        let robot = Pose2::new(0.3, 1.2, 0.0);
        cm.update(robot, &map, &[], robot.position());
        let unknown = if unknown_is_lethal {
            LETHAL_OBSTACLE
        } else {
            NO_INFORMATION
        };
        for iy in 0..cm.size_cells() {
            for ix in 0..cm.size_cells() {
                let v = map
                    .world_to_cell(cm.cell_center(ix, iy))
                    .and_then(|(x, y)| map.get(x, y));
                let expected = match v {
                    Some(0) => FREE_SPACE,
                    Some(100) => LETHAL_OBSTACLE,
                    _ => unknown,
                };
                assert_eq!(cm.cost_cell(ix, iy), expected, "cell ({ix}, {iy})");
            }
        }
    }
}

#[test]
fn outside_the_window_is_unknown_and_bad_params_are_rejected() {
    let mut cm = costmap();
    let robot = Pose2::new(0.0, 0.0, 0.0);
    cm.update(robot, &free_map(), &[], robot.position());
    assert_eq!(cm.cost_at(Vec2::new(0.0, 0.0)), FREE_SPACE);
    assert_eq!(cm.cost_at(Vec2::new(5.1, 0.0)), NO_INFORMATION);
    assert_eq!(cm.cost_cell(200, 0), NO_INFORMATION);
    assert_eq!(cm.size_cells(), 200);
    assert!((cm.origin() - Vec2::new(-5.0, -5.0)).norm() < 1e-9);
    for bad in [
        CostmapParams {
            resolution_m: 0.0,
            ..CostmapParams::default()
        },
        CostmapParams {
            size_m: f64::NAN,
            ..CostmapParams::default()
        },
        CostmapParams {
            inflation_radius_m: -1.0,
            ..CostmapParams::default()
        },
        CostmapParams {
            size_m: 1e6,
            ..CostmapParams::default()
        },
    ] {
        assert!(matches!(
            Costmap::new(bad),
            Err(CostmapError::InvalidParameter { .. })
        ));
    }
}
