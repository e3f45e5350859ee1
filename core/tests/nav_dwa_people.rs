//! The DWA among walking people (docs/design.md §4.10 plus our additions in
//! `planning::dwa::moving`): a head-on pedestrian is checked where they will
//! be, and the scoring asks for room, so the planner gives way earlier than
//! the hard check alone would make it.

#![allow(clippy::unwrap_used)] // tests fail loudly by design

mod nav_common;

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::costmap::{Costmap, CostmapParams};
use budde_core::planning::dwa::{Dwa, DwaOutput, DwaParams, MovingObstacle};
use nav_common::{map_where, plan_through};

/// A 6 m wide corridor along +x, the robot at the origin at 1 m/s, and a
/// pedestrian 6 m ahead, 0.8 m left of the plan, walking at −1 m/s: on
/// their line they pass the robot 0.1 m outside the kept radius.
fn scene() -> (
    Costmap,
    budde_core::planning::plan::MissionPlan,
    Pose2,
    MovingObstacle,
) {
    let mut cm = Costmap::new(CostmapParams::default()).unwrap();
    let map = map_where(-3.0, -4.0, 30.0, 4.0, |p| p.y.abs() < 3.0);
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(25.0, 0.0)]);
    let pose = Pose2::new(0.0, 0.0, 0.0);
    cm.update(pose, &map, &[], pose.position());
    let person = MovingObstacle {
        position: Vec2::new(6.0, 0.8),
        velocity: Vec2::new(-1.0, 0.0),
        radius_m: 0.4,
    };
    (cm, plan, pose, person)
}

/// The closest predicted gap between the robot on `trajectory` (poses every
/// 0.1 s) and `person`, metres.
fn closest_gap_m(trajectory: &[Pose2], person: &MovingObstacle) -> f64 {
    trajectory
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (s, c) = p.yaw_rad.sin_cos();
            person.gap_m(k as f64 * 0.1, p.x_m, p.y_m, c, s, 0.3, 0.3)
        })
        .fold(f64::INFINITY, f64::min)
}

fn plan_with(w_people: f64) -> (f64, f64, f64) {
    let (cm, plan, pose, person) = scene();
    let mut dwa = Dwa::new(DwaParams {
        w_people,
        ..DwaParams::default()
    })
    .unwrap();
    match dwa.plan_among(pose, 1.0, 0.0, 1.0, &cm, &plan, 0.0, &[person]) {
        DwaOutput::Cmd {
            v_mps,
            omega_rps,
            trajectory,
            ..
        } => (v_mps, omega_rps, closest_gap_m(&trajectory, &person)),
        other => panic!("expected a command, got {other:?}"),
    }
}

#[test]
fn the_approach_cost_makes_the_planner_give_way_to_a_head_on_pedestrian() {
    let (_, w_hard, gap_hard) = plan_with(0.0);
    let (_, w_soft, gap_soft) = plan_with(DwaParams::default().w_people);
    // Every chosen trajectory passes the hard check (gap ≥ 0 at every step).
    assert!(gap_hard >= 0.0 && gap_soft >= 0.0, "{gap_hard} {gap_soft}");
    // With the cost the robot turns away from the person (to −y, ω < 0) and
    // keeps clearly more room than the hard check alone: at least 0.1 m more.
    assert!(w_soft < 0.0, "ω = {w_soft}");
    assert!(
        gap_soft > gap_hard + 0.1,
        "gap with the cost {gap_soft:.3} m, without {gap_hard:.3} m (ω {w_hard:.3} → {w_soft:.3})"
    );
}

#[test]
fn a_person_walking_away_costs_every_trajectory_alike() {
    // Someone ahead walking away faster than the robot can follow never comes
    // nearer than now, so the plan is the one without them.
    let (cm, plan, pose, _) = scene();
    let away = MovingObstacle {
        position: Vec2::new(3.0, 1.5),
        velocity: Vec2::new(2.5, 0.0),
        radius_m: 0.4,
    };
    let mut dwa = Dwa::new(DwaParams::default()).unwrap();
    let with = dwa.plan_among(pose, 1.0, 0.0, 1.0, &cm, &plan, 0.0, &[away]);
    let without = dwa.plan_among(pose, 1.0, 0.0, 1.0, &cm, &plan, 0.0, &[]);
    let cmd = |o: &DwaOutput| match o {
        DwaOutput::Cmd {
            v_mps, omega_rps, ..
        } => (*v_mps, *omega_rps),
        other => panic!("expected a command, got {other:?}"),
    };
    assert_eq!(cmd(&with), cmd(&without));
}
