//! The simulated robot and its sensors (SPEC §5, §4.1): speed against the
//! switching plant, yaw-rate lag, pitch under acceleration, collisions,
//! odometry drift, IMU, NMEA GNSS outdoors only, the LiDAR's moving scan.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod sim_support;

use budde_core::geom::{Pose2, Vec2};
use budde_core::localization::nmea::{NmeaSentence, parse};
use budde_core::model::SwitchingPlant;
use budde_core::sim::robot::{GRAVITY_MPS2, RobotDynamicsParams, RobotSim};
use budde_core::sim::{CrowdLevel, SimScenario, SimWorld};
use sim_support::*;

#[test]
fn demo_world_runs_end_to_end_with_lidar() {
    let scenario = SimScenario {
        seed: 3,
        ..SimScenario::default()
    };
    let mut sim = SimWorld::from_config(
        &niguarda(),
        &robot(),
        &profile("blind"),
        Pose2::new(45.0, 37.75, 0.0),
        &scenario,
        Some(datum()),
    )
    .unwrap();
    let mut scans = 0;
    for k in 0..30 {
        let inputs = sim.sense();
        if let Some(scan) = &inputs.scan {
            scan.validate().unwrap();
            assert_eq!(scan.ranges_m.len(), 16 * 1800);
            scans += 1;
        }
        let v = if k < 10 { 0.0 } else { 0.6 };
        sim.command(v, 0.0, normal(5.0));
        sim.step(0.1);
    }
    assert_eq!(scans, 30);
    let truth = sim.truth();
    assert!(truth.robot.x_m > 45.0, "robot moved: {:?}", truth.robot);
    assert!(!truth.robot_collision);
    assert!(!truth.pedestrians.is_empty(), "the nominal crowd is there");
    let _ = CrowdLevel::Nominal;
}
