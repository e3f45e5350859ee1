//! Modified DWA behaviours (docs/design.md §4.10): straight corridor, swerve, blocked
//! corridor, turn sign, goal, hostile input.

#![allow(clippy::unwrap_used)] // tests fail loudly by design

mod nav_common;

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::costmap::{Costmap, CostmapParams};
use budde_core::planning::dwa::{Dwa, DwaOutput, DwaParams};
use nav_common::{footprint_samples, map_where, plan_through};

fn planners() -> (Costmap, Dwa) {
    (
        Costmap::new(CostmapParams::default()).unwrap(),
        Dwa::new(DwaParams::default()).unwrap(),
    )
}

fn cmd(out: &DwaOutput) -> (f64, f64, &[Pose2]) {
    match out {
        DwaOutput::Cmd {
            v_mps,
            omega_rps,
            trajectory,
            ..
        } => (*v_mps, *omega_rps, trajectory),
        other => panic!("expected a command, got {other:?}"),
    }
}

#[test]
fn empty_corridor_goes_straight_at_the_reachable_max() {
    let (mut cm, mut dwa) = planners();
    let map = map_where(-3.0, -3.0, 30.0, 3.0, |p| p.y.abs() < 1.0);
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(25.0, 0.0)]);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    cm.update(pose, &map, &[], pose.position());
    let out = dwa.plan(pose, 1.0, 0.0, &cm, &plan, 0.0);
    let (v, w, traj) = cmd(&out);
    // Reachable max: 1.0 + 0.8 m/s² · 0.1 s.
    assert!((v - 1.08).abs() < 1e-9, "v = {v}");
    // 40 samples over ±0.2 rad/s: the samples nearest 0 are ±0.2/39.
    assert!(w.abs() <= 0.2 / 39.0 + 1e-9, "ω = {w}");
    assert_eq!(traj.len(), 31);
    assert!(traj.iter().all(|p| p.y_m.abs() < 0.05));
}

#[test]
fn obstacle_on_the_plan_makes_it_swerve_with_clearance() {
    let (mut cm, mut dwa) = planners();
    let map = map_where(-3.0, -4.0, 30.0, 4.0, |p| p.y.abs() < 3.0);
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(25.0, 0.0)]);
    // A person-sized blob of returns (0.4 m across) 3 m ahead on the plan.
    let obstacle: Vec<Vec2> = (0..9)
        .flat_map(|i| {
            (0..9).map(move |j| Vec2::new(2.95 + 0.05 * i as f64, -0.2 + 0.05 * j as f64))
        })
        .collect();
    let pose = Pose2::new(0.0, 0.0, 0.0);
    cm.update(pose, &map, &obstacle, Vec2::new(0.0, 0.0));
    let out = dwa.plan(pose, 1.0, 0.0, &cm, &plan, 0.0);
    let (_, w, traj) = cmd(&out);
    assert!(w.abs() > 0.05, "swerves: ω = {w}");
    // Clearance of the whole footprint from every return ≥ the inscribed
    // radius (0.3 m) less one cell diagonal (0.071 m) of rasterisation.
    let clearance = traj
        .iter()
        .flat_map(|p| footprint_samples(*p, 0.6, 0.6))
        .flat_map(|q| obstacle.iter().map(move |o| (q - o).norm()))
        .fold(f64::INFINITY, f64::min);
    assert!(
        clearance >= 0.3 - 0.05 * 2f64.sqrt(),
        "clearance {clearance} m"
    );
}

#[test]
fn fully_blocked_corridor_has_no_viable_trajectory() {
    let (mut cm, mut dwa) = planners();
    // 2 m corridor closed by a wall at x ∈ [2.0, 2.3].
    let map = map_where(-3.0, -3.0, 30.0, 3.0, |p| {
        p.y.abs() < 1.0 && !(2.0..2.3).contains(&p.x)
    });
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(25.0, 0.0)]);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    cm.update(pose, &map, &[], pose.position());
    // Moving at 1 m/s it cannot stop within the horizon short of the wall.
    assert_eq!(
        dwa.plan(pose, 1.0, 0.0, &cm, &plan, 0.0),
        DwaOutput::NoViableTrajectory
    );
    // At rest with the footprint's front 0.06 m from the wall's face: the
    // wall margin (0.05 m, docs/clearance.md) leaves no progress possible.
    let near = Pose2::new(1.64, 0.0, 0.0);
    cm.update(near, &map, &[], near.position());
    assert_eq!(
        dwa.plan(near, 0.0, 0.0, &cm, &plan, 1.64),
        DwaOutput::NoViableTrajectory
    );
    // Control: with the wall gone the same states move.
    let open = map_where(-3.0, -3.0, 30.0, 3.0, |p| p.y.abs() < 1.0);
    cm.update(pose, &open, &[], pose.position());
    assert!(matches!(
        dwa.plan(pose, 1.0, 0.0, &cm, &plan, 0.0),
        DwaOutput::Cmd { .. }
    ));
}

#[test]
fn a_turning_plan_gives_a_yaw_rate_of_the_right_sign() {
    let (mut cm, mut dwa) = planners();
    let map = map_where(-6.0, -6.0, 6.0, 6.0, |_| true);
    for (side, sign) in [(1.0, 1.0), (-1.0, -1.0)] {
        let plan = plan_through(&[
            Vec2::new(-1.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, side * 4.0),
        ]);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        cm.update(pose, &map, &[], pose.position());
        let (_, w, _) = cmd(&dwa.plan(pose, 0.5, 0.0, &cm, &plan, 1.0));
        assert!(w * sign > 0.05, "turn {side}: ω = {w}");
    }
}

#[test]
fn slows_into_the_goal_and_reports_it() {
    let (mut cm, mut dwa) = planners();
    let map = map_where(-3.0, -3.0, 30.0, 3.0, |p| p.y.abs() < 2.0);
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)]);
    // 1.5 m before the end at 0.9 m/s: capped at max(√(2·0.4·1.4), 0.9 − 0.12) = 1.058 → ≤ that.
    let pose = Pose2::new(8.5, 0.0, 0.0);
    cm.update(pose, &map, &[], pose.position());
    let (v, _, _) = cmd(&dwa.plan(pose, 0.9, 0.0, &cm, &plan, 8.5));
    assert!(v <= (2.0f64 * 0.4 * 1.4).sqrt() + 1e-9, "v = {v}");
    // 0.5 m before the end at 0.9 m/s: braking at 1.2 m/s² for one period.
    let pose = Pose2::new(9.5, 0.0, 0.0);
    cm.update(pose, &map, &[], pose.position());
    let (v, _, _) = cmd(&dwa.plan(pose, 0.9, 0.0, &cm, &plan, 9.5));
    assert!((v - 0.78).abs() < 1e-9, "v = {v}");
    let pose = Pose2::new(9.95, 0.0, 0.0);
    assert_eq!(
        dwa.plan(pose, 0.01, 0.0, &cm, &plan, 9.9),
        DwaOutput::GoalReached
    );
}

#[test]
fn hostile_input_stops_safely() {
    let (mut cm, mut dwa) = planners();
    let map = map_where(-3.0, -3.0, 30.0, 3.0, |p| p.y.abs() < 2.0);
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)]);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    cm.update(pose, &map, &[], pose.position());
    let bad = Pose2::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        dwa.plan(bad, 0.0, 0.0, &cm, &plan, 0.0),
        DwaOutput::NoViableTrajectory
    );
    assert_eq!(
        dwa.plan(pose, f64::NAN, 0.0, &cm, &plan, 0.0),
        DwaOutput::NoViableTrajectory
    );
    assert!(
        Dwa::new(DwaParams {
            v_samples: 0,
            ..DwaParams::default()
        })
        .is_err()
    );
    assert!(
        Dwa::new(DwaParams {
            step_s: -0.1,
            ..DwaParams::default()
        })
        .is_err()
    );
    // Off the costmap window: unknown all around, no trajectory.
    let far = Pose2::new(5.2, 0.0, 0.0);
    assert_eq!(
        dwa.plan(far, 0.0, 0.0, &cm, &plan, 5.2),
        DwaOutput::NoViableTrajectory
    );
}

/// A plan along a circle of `radius_m` about the origin from angle 0 to `to_rad`
/// (counter-clockwise), with 2 cm chords.
fn arc_plan(radius_m: f64, to_rad: f64) -> budde_core::planning::plan::MissionPlan {
    let n = (radius_m * to_rad / 0.02).ceil() as usize;
    let points: Vec<Vec2> = (0..=n)
        .map(|k| {
            let a = to_rad * k as f64 / n as f64;
            Vec2::new(radius_m * a.cos(), radius_m * a.sin())
        })
        .collect();
    plan_through(&points)
}

#[test]
fn through_a_turn_the_speed_is_capped_by_the_lateral_acceleration() {
    // On a 2 m circle the cap is min(√(a_lat · r), ω_max · r) = min(√(0.5 · 2), 2) = 1 m/s
    // (closed form; the plan's radius is read from its chords, within 1 %).
    let (mut cm, mut dwa) = planners();
    let map = map_where(-6.0, -6.0, 6.0, 6.0, |_| true);
    let plan = arc_plan(2.0, std::f64::consts::PI);
    let a = 1.0_f64; // 2 m along the arc, both halves of the window on it
    let pose = Pose2::new(
        2.0 * a.cos(),
        2.0 * a.sin(),
        a + std::f64::consts::FRAC_PI_2,
    );
    cm.update(pose, &map, &[], pose.position());
    let (v, _, _) = cmd(&dwa.plan(pose, 1.0, 0.5, &cm, &plan, 2.0));
    assert!(v <= 1.0 * 1.01, "v = {v}");
    assert!(v > 0.9, "the cap, not a stop: v = {v}");
    // On a 6 m circle the cap is √3 = 1.73 m/s, above the 1.5 m/s speed cap:
    // the window's top (1.0 + 0.08) is reachable.
    let plan = arc_plan(6.0, 1.5);
    let pose = Pose2::new(
        6.0 * 0.5_f64.cos(),
        6.0 * 0.5_f64.sin(),
        0.5 + std::f64::consts::FRAC_PI_2,
    );
    let map = map_where(-8.0, -8.0, 8.0, 8.0, |_| true);
    cm.update(pose, &map, &[], pose.position());
    let (v, _, _) = cmd(&dwa.plan(pose, 1.0, 1.0 / 6.0, &cm, &plan, 3.0));
    assert!((v - 1.08).abs() < 1e-9, "v = {v}");
}
