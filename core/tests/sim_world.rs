//! Plan-view queries of the world (docs/design.md §5): ground and surface lookup,
//! blocking, clearance, line of sight, doors in time, and the world extruded
//! from an occupancy grid.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use budde_core::geom::Vec2;
use budde_core::sim::{HitKind, Surface, World, WorldConfig};

fn world(toml: &str) -> World {
    World::from_config(&WorldConfig::from_toml_str(toml).unwrap()).unwrap()
}

const SITE: &str = r#"
name = "t"
[ground]
height_m = 0.05
[[ground.regions]]
kind = "grass"
polygon = [[0.0, 2.0], [10.0, 2.0], [10.0, 3.0], [0.0, 3.0]]
height_m = 0.05
[[ground.regions]]
kind = "step_down"
polygon = [[0.0, 20.0], [5.0, 20.0], [5.0, 20.3], [0.0, 20.3]]
height_m = -0.17
[[walls]]
polyline = [[0.0, 0.0], [40.0, 0.0]]
height_m = 2.5
thickness_m = 0.2
[[objects]]
shape = "circle"
center = [20.0, 5.0]
radius_m = 0.1
height_m = 0.9
[[doors]]
name = "entrance"
a = [30.0, 10.0]
b = [32.0, 10.0]
height_m = 2.2
trigger_radius_m = 2.0
open_time_s = 1.0
hold_open_s = 2.0
"#;

#[test]
fn ground_and_surface_lookup() {
    let w = world(SITE);
    assert_eq!(w.surface_at(Vec2::new(5.0, 2.5)), Surface::Grass);
    assert_eq!(w.surface_at(Vec2::new(2.0, 20.1)), Surface::StepDown);
    assert_eq!(w.ground_height_at(Vec2::new(2.0, 20.1)), -0.17);
    assert_eq!(w.surface_at(Vec2::new(5.0, 5.0)), Surface::Floor);
    assert_eq!(w.ground_height_at(Vec2::new(5.0, 5.0)), 0.05);
}

#[test]
fn blocking_and_clearance_match_closed_form() {
    let w = world(SITE);
    // Wall face at y = 0.1; bollard surface 0.1 from (20, 5).
    let p = Vec2::new(10.0, 1.0);
    assert!((w.min_clearance(p, 0.3) - (0.9 - 0.3)).abs() < 1e-9);
    assert!(!w.is_blocked_2d(p, 0.3));
    assert!(w.is_blocked_2d(Vec2::new(10.0, 0.35), 0.3));
    let q = Vec2::new(20.0, 5.5);
    assert!((w.min_clearance(q, 0.2) - (0.4 - 0.2)).abs() < 1e-9);
    assert!(w.is_blocked_2d(q, 0.45));
    assert!(
        w.min_clearance(Vec2::new(20.0, 5.0), 0.0) <= 0.0,
        "inside the bollard"
    );
    assert!(
        w.is_blocked_2d(Vec2::new(f64::NAN, 0.0), 0.1),
        "hostile input is blocked"
    );
}

#[test]
fn segment_line_of_sight() {
    let w = world(SITE);
    assert!(
        w.segment_hits_solid(Vec2::new(10.0, -1.0), Vec2::new(10.0, 1.0)),
        "through the wall"
    );
    assert!(!w.segment_hits_solid(Vec2::new(10.0, 1.0), Vec2::new(19.0, 5.0)));
    assert!(
        w.segment_hits_solid(Vec2::new(19.0, 5.0), Vec2::new(21.0, 5.0)),
        "through the bollard"
    );
    assert!(
        w.segment_hits_solid(Vec2::new(31.0, 9.0), Vec2::new(31.0, 11.0)),
        "closed door"
    );
}

#[test]
fn door_opens_for_an_approaching_body_and_closes_after_hold() {
    let mut w = world(SITE);
    let dt = 0.1;
    let through = (Vec2::new(30.6, 9.0), Vec2::new(30.6, 11.0));
    let mut body = Vec2::new(31.0, 0.5);
    // Walk towards the door at 1 m/s; the door starts opening once within 2 m.
    let mut first_open_y = None;
    for _ in 0..100 {
        body.y += 1.0 * dt;
        w.step_doors(dt, &[body]);
        if first_open_y.is_none() && w.doors()[0].open_fraction > 0.0 {
            first_open_y = Some(body.y);
        }
    }
    // Opening starts at the first step within 2 m of (31, 10): y ≥ 8.0.
    let y0 = first_open_y.unwrap();
    assert!((8.0..8.1 + 1e-9).contains(&y0), "opened at y = {y0}");
    assert_eq!(w.doors()[0].open_fraction, 1.0);
    assert!(
        !w.segment_hits_solid(through.0, through.1),
        "open door is passable"
    );
    let ray = w.raycast([30.6, 8.0, 1.0], [0.0, 1.0, 0.0], 10.0, &[]);
    assert!(ray.is_none(), "open door leaves no panel: {ray:?}");
    // Body gone: held open for 2 s, then closed within 1 s more.
    for _ in 0..19 {
        w.step_doors(dt, &[]);
    }
    assert_eq!(w.doors()[0].open_fraction, 1.0);
    for _ in 0..12 {
        w.step_doors(dt, &[]);
    }
    assert_eq!(w.doors()[0].open_fraction, 0.0);
    let hit = w
        .raycast([30.6, 8.0, 1.0], [0.0, 1.0, 0.0], 10.0, &[])
        .unwrap();
    assert_eq!(hit.kind, HitKind::Door);
    // Panel centre line at y = 10, thickness 0.04: face at y = 9.98.
    assert!((hit.range_m - 1.98).abs() < 1e-9);
}

#[test]
fn half_open_door_leaves_a_central_gap() {
    let mut w = world(SITE);
    // 0.5 s of a 1 s opening: each 1 m panel covers 0.5 m from its end.
    for _ in 0..5 {
        w.step_doors(0.1, &[Vec2::new(31.0, 9.0)]);
    }
    assert!((w.doors()[0].open_fraction - 0.5).abs() < 1e-9);
    let blocked = |x: f64| w.segment_hits_solid(Vec2::new(x, 9.0), Vec2::new(x, 11.0));
    assert!(blocked(30.2) && blocked(31.8), "panels near the ends");
    assert!(
        !blocked(30.7) && !blocked(31.0) && !blocked(31.3),
        "gap in the middle"
    );
}

#[test]
fn extruded_world_blocks_exactly_the_occupied_cells() {
    let (width, height, res) = (40usize, 30usize, 0.25);
    let (ox, oy) = (-3.0, 2.0);
    // An irregular pattern: a border, a diagonal and a block.
    let occ: Vec<bool> = (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            x == 0
                || y == 0
                || x == width - 1
                || y == height - 1
                || x == y
                || (10..15).contains(&x) && (5..9).contains(&y)
        })
        .collect();
    let w = World::extruded_from_grid(width, height, res, ox, oy, &occ, 2.0).unwrap();
    assert!(
        w.solid_count() < occ.iter().filter(|&&o| o).count() / 2,
        "cells merged"
    );
    for y in 0..height {
        for x in 0..width {
            let c = Vec2::new(ox + (x as f64 + 0.5) * res, oy + (y as f64 + 0.5) * res);
            assert_eq!(
                w.is_blocked_2d(c, 0.0),
                occ[y * width + x],
                "cell ({x}, {y})"
            );
        }
    }
    // Ray from inside along +x at row 20 meets the right border's face x = ox + 39·res.
    let o = [ox + 25.5 * res, oy + 20.5 * res, 1.0];
    let hit = w.raycast(o, [1.0, 0.0, 0.0], 50.0, &[]).unwrap();
    assert!((hit.range_m - (39.0 - 25.5) * res).abs() < 1e-9);
    // Rays above the 2 m walls pass.
    assert!(
        w.raycast([o[0], o[1], 2.5], [1.0, 0.0, 0.0], 50.0, &[])
            .is_none()
    );
}

#[test]
fn extruded_large_map_stays_compact() {
    // 2000 × 2000 at 5 cm: 100 m square with an outer wall and 19 interior walls.
    let n = 2000usize;
    let occ: Vec<bool> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            x < 4 || y < 4 || x >= n - 4 || y >= n - 4 || (x % 100 < 4 && y % 300 > 40)
        })
        .collect();
    let w = World::extruded_from_grid(n, n, 0.05, 0.0, 0.0, &occ, 2.0).unwrap();
    assert!(w.solid_count() < 2000, "{} boxes", w.solid_count());
    assert!(w.is_blocked_2d(Vec2::new(0.1, 50.0), 0.0));
    assert!(!w.is_blocked_2d(Vec2::new(2.5, 50.0), 0.5));
}

#[test]
fn extrusion_rejects_inconsistent_grids() {
    assert!(World::extruded_from_grid(3, 3, 0.05, 0.0, 0.0, &[true; 8], 2.0).is_err());
    assert!(World::extruded_from_grid(2, 2, 0.0, 0.0, 0.0, &[true; 4], 2.0).is_err());
    assert!(World::extruded_from_grid(2, 2, 0.05, f64::NAN, 0.0, &[true; 4], 2.0).is_err());
    assert!(World::extruded_from_grid(2, 2, 0.05, 0.0, 0.0, &[true; 4], -2.0).is_err());
    let empty = World::extruded_from_grid(0, 0, 0.05, 0.0, 0.0, &[], 2.0).unwrap();
    assert_eq!(empty.min_clearance(Vec2::zeros(), 0.3), f64::INFINITY);
}
