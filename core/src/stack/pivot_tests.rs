//! Pivots against scenes whose answer is known by construction.

use super::*;
use crate::planning::costmap::CostmapParams;
use crate::planning::dwa::{DwaOutput, DwaParams};

const RES: f64 = 0.05;

/// A 12 × 12 m free map from (−6, −2), with `walls` (x0, y0, x1, y1) filled.
fn map_with(walls: &[(f64, f64, f64, f64)]) -> OccupancyGrid {
    let mut m = OccupancyGrid::filled(240, 240, RES, Pose2::new(-6.0, -2.0, 0.0), 0);
    for &(x0, y0, x1, y1) in walls {
        for iy in 0..240u32 {
            for ix in 0..240u32 {
                let x = -6.0 + (f64::from(ix) + 0.5) * RES;
                let y = -2.0 + (f64::from(iy) + 0.5) * RES;
                if (x0..=x1).contains(&x) && (y0..=y1).contains(&y) {
                    m.set(ix, iy, 100);
                }
            }
        }
    }
    m
}

/// A corridor along +y (x in [−0.9, 0.9]) with a room to the east behind a
/// wall at x ∈ [0.9, 1.05] with a doorway of 0.95 m clear at y ∈ [4.55, 5.5].
fn corridor_and_door() -> OccupancyGrid {
    map_with(&[
        (-1.1, -2.0, -0.9, 10.0),
        (0.9, -2.0, 1.05, 4.55),
        (0.9, 5.5, 1.05, 10.0),
    ])
}

fn plan_through(points: &[Vec2]) -> MissionPlan {
    let mut stations_m = vec![0.0];
    for w in points.windows(2) {
        let s = stations_m[stations_m.len() - 1] + (w[1] - w[0]).norm();
        stations_m.push(s);
    }
    let length = *stations_m.last().unwrap();
    MissionPlan {
        legs: vec![],
        polyline: points.to_vec(),
        stations_m,
        pois: vec![("a".into(), 0.0), ("b".into(), length)],
        cues: vec![],
    }
}

/// North along x = 0 to y = 4.5, a right quarter circle of 0.5 m (as a
/// recording rounds the corner) to (0.5, 5.0), then east to (4, 5), through
/// the doorway. 2 cm chords.
fn rounded_turn_into_door() -> MissionPlan {
    let mut points = vec![Vec2::new(0.0, 0.0)];
    let n = 40;
    points.extend((0..=n).map(|k| {
        let a = std::f64::consts::FRAC_PI_2 * f64::from(k) / f64::from(n);
        Vec2::new(0.5 - 0.5 * a.cos(), 4.5 + 0.5 * a.sin())
    }));
    points.push(Vec2::new(4.0, 5.0));
    plan_through(&points)
}

fn tools() -> (Costmap, Dwa, f64) {
    let p = DwaParams::default();
    let reach = 0.5 * p.footprint_width_m + p.narrow_gap_m;
    (
        Costmap::new(CostmapParams::default()).unwrap(),
        Dwa::new(p).unwrap(),
        reach,
    )
}

#[test]
fn a_rounded_turn_into_a_doorway_becomes_a_pivot_at_the_corner() {
    let (mut cm, mut dwa, reach) = tools();
    let leg = rounded_turn_into_door();
    let (sharp, pivots) = sharpen(&leg, &corridor_and_door(), &mut cm, &mut dwa, reach);
    assert_eq!(pivots.len(), 1, "{pivots:?}");
    let p = pivots[0];
    // The corner of the two runs x = 0 and y = 5 (the arc's tangents).
    assert!(
        (p.corner - Vec2::new(0.0, 5.0)).norm() < 0.02,
        "{:?}",
        p.corner
    );
    assert!(
        (p.turn_rad + std::f64::consts::FRAC_PI_2).abs() < 0.02,
        "{}",
        p.turn_rad
    );
    assert!(p.heading_out_rad.abs() < 0.02);
    // The sharpened leg: 5 m north, then 4 m east; the corner at station 5.
    assert!(
        (sharp.length_m() - 9.0).abs() < 0.02,
        "{}",
        sharp.length_m()
    );
    assert!((p.station_m - 5.0).abs() < 0.02, "{}", p.station_m);
    assert!((sharp.point_at(p.station_m) - p.corner).norm() < 1e-9);
    // The last stop stays at the leg's end.
    assert_eq!(sharp.pois.last().map(|(_, s)| *s), Some(sharp.length_m()));
}

#[test]
fn the_same_turn_in_an_open_hall_is_left_as_recorded() {
    let (mut cm, mut dwa, reach) = tools();
    let leg = rounded_turn_into_door();
    let (same, pivots) = sharpen(&leg, &map_with(&[]), &mut cm, &mut dwa, reach);
    assert!(pivots.is_empty());
    assert_eq!(same, leg);
}

#[test]
fn a_gentle_bend_beside_a_door_is_no_pivot() {
    let (mut cm, mut dwa, reach) = tools();
    // 30° to the right at (0, 4): below the 60° a pivot needs.
    let a = -30f64.to_radians() + std::f64::consts::FRAC_PI_2;
    let leg = plan_through(&[
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, 4.0),
        Vec2::new(0.0 + 1.0 * a.cos(), 4.0 + 1.0 * a.sin()),
    ]);
    let (_, pivots) = sharpen(&leg, &corridor_and_door(), &mut cm, &mut dwa, reach);
    assert!(pivots.is_empty(), "{pivots:?}");
}

#[test]
fn a_corner_where_the_turn_in_place_would_touch_a_wall_is_no_pivot() {
    let (mut cm, mut dwa, reach) = tools();
    // A post 0.38 m west of the corner: outside the footprint along both
    // runs (half width 0.3) but inside the circle a square of 0.6 m sweeps
    // as it turns (0.42 m).
    let mut walls = vec![
        (-1.1, -2.0, -0.9, 10.0),
        (0.9, -2.0, 1.05, 4.55),
        (0.9, 5.5, 1.05, 10.0),
    ];
    walls.push((-0.40, 4.96, -0.36, 5.04)); // cells centred at x = −0.375, y = 4.975 and 5.025
    let (_, pivots) = sharpen(
        &rounded_turn_into_door(),
        &map_with(&walls),
        &mut cm,
        &mut dwa,
        reach,
    );
    assert!(pivots.is_empty(), "{pivots:?}");
}

#[test]
fn the_planner_stops_at_the_pivot_and_does_not_turn_before_it() {
    let (mut cm, mut dwa, reach) = tools();
    let map = corridor_and_door();
    let (sharp, pivots) = sharpen(&rounded_turn_into_door(), &map, &mut cm, &mut dwa, reach);
    let stop = pivots[0].station_m;
    dwa.set_stop_at(Some(stop));
    // Driving north 1.5 m before the corner: straight on.
    let pose = Pose2::new(0.0, 3.5, std::f64::consts::FRAC_PI_2);
    cm.update(pose, &map, &[], pose.position());
    match dwa.plan_among(pose, 0.3, 0.0, 0.3, &cm, &sharp, 3.5, &[]) {
        DwaOutput::Cmd {
            v_mps, omega_rps, ..
        } => {
            assert!(v_mps > 0.0, "v {v_mps}");
            assert!(
                omega_rps.abs() < 0.1,
                "ω {omega_rps}: turning before the corner"
            );
        }
        other => panic!("{other:?}"),
    }
    // Standing at the corner: the stop is reached (the leg goes on past it).
    let at = Pose2::new(0.0, 4.95, std::f64::consts::FRAC_PI_2);
    cm.update(at, &map, &[], at.position());
    assert_eq!(
        dwa.plan_among(at, 0.0, 0.0, 0.0, &cm, &sharp, 4.95, &[]),
        DwaOutput::GoalReached
    );
    // Without the stop the same pose drives on.
    dwa.set_stop_at(None);
    assert!(matches!(
        dwa.plan_among(at, 0.0, 0.0, 0.0, &cm, &sharp, 4.95, &[]),
        DwaOutput::Cmd { .. } | DwaOutput::NoViableTrajectory
    ));
}

#[test]
fn simplify_keeps_the_ends_and_the_far_point() {
    let pts = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.01),
        Vec2::new(2.0, 0.0),
        Vec2::new(2.0, 2.0),
    ];
    assert_eq!(simplify(&pts, 0.05), vec![0, 2, 3]);
    assert_eq!(simplify(&pts[..2], 0.05), vec![0, 1]);
}
