//! Ray casting against each primitive of the 2.5-D world, checked against
//! closed-form intersections (tolerance 1e-9 m unless stated).
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use budde_core::geom::Vec2;
use budde_core::sim::{HitKind, PersonShape, World, WorldConfig};

const TOL_M: f64 = 1e-9;

fn world(toml: &str) -> World {
    World::from_config(&WorldConfig::from_toml_str(toml).unwrap()).unwrap()
}

fn dir(elev_deg: f64, az_deg: f64) -> [f64; 3] {
    let (e, a) = (elev_deg.to_radians(), az_deg.to_radians());
    [e.cos() * a.cos(), e.cos() * a.sin(), e.sin()]
}

const WALL_X5: &str = r#"
name = "t"
[[walls]]
polyline = [[5.0, -10.0], [5.0, 10.0]]
height_m = 2.5
thickness_m = 0.2
"#;

#[test]
fn flat_floor_range_is_height_over_sine() {
    let w = world("name = \"empty\"\n");
    for elev in [-15.0f64, -7.0, -1.0] {
        let hit = w
            .raycast([0.0, 0.0, 1.0], dir(elev, 30.0), 200.0, &[])
            .unwrap();
        let expected = 1.0 / (-elev.to_radians()).sin();
        assert!(
            (hit.range_m - expected).abs() < TOL_M,
            "{elev}: {}",
            hit.range_m
        );
        assert_eq!(hit.kind, HitKind::Ground);
    }
    assert!(
        w.raycast([0.0, 0.0, 1.0], dir(1.0, 0.0), 200.0, &[])
            .is_none()
    );
}

#[test]
fn wall_face_at_known_distance() {
    let w = world(WALL_X5);
    // Face at x = 4.9; ray at elevation e, azimuth a: range = 4.9 / (cos e cos a).
    for (e, a) in [(1.0f64, 0.0f64), (9.0, 20.0), (-3.0, -35.0)] {
        let hit = w.raycast([0.0, 0.0, 1.0], dir(e, a), 100.0, &[]).unwrap();
        let expected = 4.9 / (e.to_radians().cos() * a.to_radians().cos());
        assert!(
            (hit.range_m - expected).abs() < TOL_M,
            "{e},{a}: {}",
            hit.range_m
        );
        assert_eq!(hit.kind, HitKind::Wall);
    }
    // Above the wall top (z = 2.5 at x = 4.9 needs tan e > 1.5 / 4.9): passes.
    assert!(
        w.raycast([0.0, 0.0, 1.0], dir(20.0, 0.0), 100.0, &[])
            .is_none()
    );
    // Max range shorter than the wall: nothing.
    assert!(
        w.raycast([0.0, 0.0, 1.0], dir(1.0, 0.0), 4.0, &[])
            .is_none()
    );
}

#[test]
fn wall_corner_is_closed() {
    // Square caps close the outside corner of an L: a ray aimed at the corner
    // point from outside hits, instead of slipping through a notch.
    let w = world(
        r#"
name = "t"
[[walls]]
polyline = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]
height_m = 2.0
thickness_m = 0.2
"#,
    );
    let hit = w
        .raycast([6.0, -2.0, 1.0], [-1.0, 1.0, 0.0], 20.0, &[])
        .unwrap();
    // Outer corner of the capped boxes is (4.1, -0.1): distance √2 · 1.9.
    assert!(
        (hit.range_m - 2f64.sqrt() * 1.9).abs() < TOL_M,
        "{}",
        hit.range_m
    );
}

#[test]
fn cylinder_object_and_its_top() {
    let w = world(
        r#"
name = "t"
[[objects]]
shape = "circle"
center = [6.0, 0.0]
radius_m = 0.5
height_m = 0.9
label = "bollard"
"#,
    );
    // Descending 3°: side at x = 5.5, z = 1 − 5.5 tan 3° ≈ 0.712 ≤ 0.9 → side hit.
    let hit = w
        .raycast([0.0, 0.0, 1.0], dir(-3.0, 0.0), 100.0, &[])
        .unwrap();
    assert!((hit.range_m - 5.5 / 3f64.to_radians().cos()).abs() < TOL_M);
    assert_eq!(hit.kind, HitKind::Object);
    // Off-axis chord: y offset 0.3 → entry x = 6 − √(0.25 − 0.09) = 5.6.
    let hit = w
        .raycast([0.0, 0.3, 0.5], [1.0, 0.0, 0.0], 100.0, &[])
        .unwrap();
    assert!((hit.range_m - 5.6).abs() < TOL_M);
    // Horizontal at z = 1 passes over the 0.9 m bollard.
    assert!(
        w.raycast([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 100.0, &[])
            .is_none()
    );
}

#[test]
fn polygon_prism_top_cap() {
    let w = world(
        r#"
name = "t"
[[objects]]
shape = "polygon"
polygon = [[2.0, -1.0], [4.0, -1.0], [4.0, 1.0], [2.0, 1.0]]
height_m = 0.8
"#,
    );
    // From (3, 0, 2) straight down: the top at z = 0.8, range 1.2.
    let hit = w
        .raycast([3.0, 0.0, 2.0], [0.0, 0.0, -1.0], 10.0, &[])
        .unwrap();
    assert!((hit.range_m - 1.2).abs() < TOL_M);
    assert_eq!(hit.kind, HitKind::Object);
}

#[test]
fn person_cylinder_with_height_and_index() {
    let w = world("name = \"empty\"\n");
    let people = [
        PersonShape {
            position: Vec2::new(-3.0, 0.0),
            radius_m: 0.25,
            height_m: 1.7,
        },
        PersonShape {
            position: Vec2::new(4.0, 0.0),
            radius_m: 0.25,
            height_m: 1.7,
        },
    ];
    let hit = w
        .raycast([0.0, 0.0, 1.0], dir(5.0, 0.0), 100.0, &people)
        .unwrap();
    assert_eq!(hit.kind, HitKind::Person(1));
    assert!((hit.range_m - 3.75 / 5f64.to_radians().cos()).abs() < TOL_M);
    // Over the head: z at x = 3.75 is 1 + 3.75 tan 15° ≈ 2.0 > 1.7.
    assert!(
        w.raycast([0.0, 0.0, 1.0], dir(15.0, 0.0), 100.0, &people)
            .is_none()
    );
}

#[test]
fn step_down_region_and_riser() {
    let w = world(
        r#"
name = "t"
[[ground.regions]]
kind = "step_down"
polygon = [[3.0, -10.0], [50.0, -10.0], [50.0, 10.0], [3.0, 10.0]]
height_m = -0.17
[[ground.regions]]
kind = "floor"
polygon = [[-10.0, 5.0], [10.0, 5.0], [10.0, 8.0], [-10.0, 8.0]]
height_m = 0.15
"#,
    );
    // −15° from 1 m lands at x = 3.73 > 3 on the step: range 1.17 / sin 15°.
    let e = 15f64.to_radians();
    let hit = w
        .raycast([0.0, 0.0, 1.0], dir(-15.0, 0.0), 100.0, &[])
        .unwrap();
    assert!((hit.range_m - 1.17 / e.sin()).abs() < TOL_M);
    assert_eq!(hit.kind, HitKind::StepDown);
    // Steeper ray lands before the edge on the floor at 0.
    let hit = w
        .raycast([0.0, 0.0, 1.0], dir(-30.0, 0.0), 100.0, &[])
        .unwrap();
    assert!((hit.range_m - 2.0).abs() < TOL_M);
    assert_eq!(hit.kind, HitKind::Ground);
    // Low horizontal ray towards the raised floor region hits its riser at y = 5.
    let hit = w
        .raycast([0.0, 0.0, 0.1], [0.0, 1.0, 0.0], 100.0, &[])
        .unwrap();
    assert!((hit.range_m - 5.0).abs() < TOL_M);
    assert_eq!(hit.kind, HitKind::StepDown);
    // A ray from the step looking back at the floor edge hits the riser x = 3.
    let hit = w
        .raycast([4.0, 0.0, -0.1], [-1.0, 0.0, 0.0], 100.0, &[])
        .unwrap();
    assert!((hit.range_m - 1.0).abs() < TOL_M);
    assert_eq!(hit.kind, HitKind::StepDown);
}

#[test]
fn grass_is_reported() {
    let w = world(
        r#"
name = "t"
[[ground.regions]]
kind = "grass"
polygon = [[2.0, -1.0], [8.0, -1.0], [8.0, 1.0], [2.0, 1.0]]
"#,
    );
    let hit = w
        .raycast([0.0, 0.0, 1.0], dir(-10.0, 0.0), 100.0, &[])
        .unwrap();
    assert_eq!(hit.kind, HitKind::GroundGrass);
    assert!((hit.range_m - 1.0 / 10f64.to_radians().sin()).abs() < TOL_M);
}

#[test]
fn hostile_rays_return_none() {
    let w = world(WALL_X5);
    assert!(
        w.raycast([f64::NAN, 0.0, 1.0], [1.0, 0.0, 0.0], 10.0, &[])
            .is_none()
    );
    assert!(
        w.raycast([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], 10.0, &[])
            .is_none()
    );
    assert!(
        w.raycast([0.0, 0.0, 1.0], [f64::INFINITY, 0.0, 0.0], 10.0, &[])
            .is_none()
    );
    assert!(
        w.raycast([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], f64::NAN, &[])
            .is_none()
    );
    let nan_person = [PersonShape {
        position: Vec2::new(f64::NAN, 0.0),
        radius_m: 0.3,
        height_m: 1.7,
    }];
    let hit = w
        .raycast([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 10.0, &nan_person)
        .unwrap();
    assert_eq!(hit.kind, HitKind::Wall);
}
