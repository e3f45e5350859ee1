//! Closed loop (docs/design.md §4.9 + §4.10): a unicycle integrated with the DWA's
//! commands follows a 30 m L-shaped plan in a 2 m corridor of the map, never
//! touching an occupied map cell, and stops at the end.

#![allow(clippy::unwrap_used)] // tests fail loudly by design

mod nav_common;

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::costmap::{Costmap, CostmapParams};
use budde_core::planning::dwa::{Dwa, DwaOutput, DwaParams};
use nav_common::{footprint_samples, map_where, plan_through};

/// Exact unicycle motion at constant (v, ω) for `dt_s`.
fn integrate(p: Pose2, v: f64, w: f64, dt_s: f64) -> Pose2 {
    if w.abs() < 1e-9 {
        Pose2::new(
            p.x_m + v * dt_s * p.yaw_rad.cos(),
            p.y_m + v * dt_s * p.yaw_rad.sin(),
            p.yaw_rad,
        )
    } else {
        let yaw = p.yaw_rad + w * dt_s;
        let r = v / w;
        Pose2::new(
            p.x_m + r * (yaw.sin() - p.yaw_rad.sin()),
            p.y_m - r * (yaw.cos() - p.yaw_rad.cos()),
            yaw,
        )
    }
}

#[test]
fn follows_an_l_shaped_corridor_to_the_end() {
    // Legs (0,0)→(15,0)→(15,15); corridor 2 m wide, closed 1 m past each end.
    let map = map_where(-3.0, -3.0, 19.0, 19.0, |p| {
        (p.y.abs() < 1.0 && p.x > -1.0 && p.x < 16.0)
            || ((p.x - 15.0).abs() < 1.0 && p.y > -1.0 && p.y < 16.0)
    });
    let end = Vec2::new(15.0, 15.0);
    let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(15.0, 0.0), end]);
    let mut cm = Costmap::new(CostmapParams::default()).unwrap();
    let params = DwaParams::default();
    let ts = params.control_period_s;
    let mut dwa = Dwa::new(params).unwrap();
    let (mut pose, mut v, mut w, mut station) = (Pose2::new(0.0, 0.0, 0.0), 0.0, 0.0, 0.0);
    let mut reached = false;
    let mut max_v: f64 = 0.0;
    let mut ticks = 0;
    for tick in 0..1200 {
        ticks = tick;
        cm.update(pose, &map, &[], pose.position());
        match dwa.plan(pose, v, w, &cm, &plan, station) {
            DwaOutput::Cmd {
                v_mps, omega_rps, ..
            } => {
                (v, w) = (v_mps, omega_rps);
                pose = integrate(pose, v, w, ts);
            }
            DwaOutput::GoalReached => {
                reached = true;
                break;
            }
            DwaOutput::NoViableTrajectory => panic!("stuck at tick {tick}, pose {pose:?}"),
        }
        max_v = max_v.max(v);
        station = plan
            .project(pose.position(), Some(station))
            .unwrap()
            .station_m;
        for q in footprint_samples(pose, 0.6, 0.6) {
            let cell = map.world_to_cell(q).unwrap();
            assert_eq!(
                map.get(cell.0, cell.1),
                Some(0),
                "tick {tick}: footprint on a wall at {q}"
            );
        }
    }
    eprintln!(
        "closed loop: {:.1} s, max speed {max_v:.3} m/s, final {pose:?}",
        f64::from(ticks) * ts
    );
    assert!(
        reached,
        "did not reach the goal; ended at {pose:?}, station {station}"
    );
    // Goal tolerance 0.1 m along the plan, plus lateral slack of one cell.
    assert!((pose.position() - end).norm() < 0.15, "stopped at {pose:?}");
    assert!(max_v > 1.0, "cruised: max speed {max_v} m/s");
}
