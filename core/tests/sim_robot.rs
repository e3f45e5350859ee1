//! The simulated robot and its sensors (docs/design.md §5, §4.1): speed against the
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
    let mut pitch_spread: f64 = 0.0;
    for k in 0..30 {
        let inputs = sim.sense();
        if let Some(scan) = &inputs.scan {
            scan.validate().unwrap();
            assert_eq!(scan.ranges_m.len(), 16 * 1800);
            assert_eq!(scan.sensor_height_m, 1.0);
            let hi = scan.col_pitch_rad.iter().cloned().fold(f64::MIN, f64::max);
            let lo = scan.col_pitch_rad.iter().cloned().fold(f64::MAX, f64::min);
            pitch_spread = pitch_spread.max(hi - lo);
            scans += 1;
        }
        let v = if k < 10 { 0.0 } else { 0.6 };
        sim.command(v, 0.0, normal(5.0));
        sim.step(0.1);
    }
    assert_eq!(scans, 30);
    // While the robot accelerates the per-column pitch varies within a sweep.
    assert!(pitch_spread > 1e-4, "pitch spread {pitch_spread}");
    let truth = sim.truth();
    assert!(truth.robot.x_m > 45.0, "robot moved: {:?}", truth.robot);
    assert!(!truth.robot_collision);
    assert!(!truth.pedestrians.is_empty(), "the nominal crowd is there");
    let _ = CrowdLevel::Nominal;
}

#[test]
fn speed_follows_the_switching_plant() {
    // Same v_ref sequence into the bare plant (step_v_ref per 0.1 s): speeds
    // agree to 1e-9 m/s (the robot splits each tick into 10 ms a_ref holds).
    let r = robot();
    let world = open_world();
    let mut sim = RobotSim::new(
        &r,
        Pose2::new(0.0, 0.0, 0.0),
        RobotDynamicsParams::default(),
    )
    .unwrap();
    let mut plant = SwitchingPlant::new(&r.longitudinal_model()).unwrap();
    let mut max_err: f64 = 0.0;
    for k in 0..200 {
        let v_ref = match k {
            0..50 => 1.0,
            50..100 => 1.4,
            100..150 => 0.2,
            _ => 0.0,
        };
        sim.step(k as f64 * 0.1, v_ref, 0.0, 0.1, &world, &[]);
        plant.step_v_ref(v_ref, 0.1);
        max_err = max_err.max((sim.speed_mps() - plant.speed_mps()).abs());
    }
    assert!(max_err < 1e-9, "max speed error {max_err}");
    // And the distance travelled matches the plant's position (midpoint rule, 1 mm).
    assert!((sim.pose().x_m - plant.position_m()).abs() < 1e-3);
    // v_ref above the limit is clamped to 1.5 m/s.
    for k in 0..300 {
        sim.step(20.0 + k as f64 * 0.1, 5.0, 0.0, 0.1, &world, &[]);
    }
    assert!((sim.speed_mps() - 1.5).abs() < 0.01, "{}", sim.speed_mps());
}

#[test]
fn yaw_rate_is_a_first_order_lag() {
    // ω_ref = 0.2 rad/s: 0.2/τ = 1.33 rad/s² stays under the 2 rad/s² limit, so
    // ω = 0.2 (1 − e^{−t/0.15}); Euler at 10 ms is within 0.006 rad/s of it.
    let world = open_world();
    let mut sim = RobotSim::new(
        &robot(),
        Pose2::new(0.0, 0.0, 0.0),
        RobotDynamicsParams::default(),
    )
    .unwrap();
    for k in 0..10 {
        sim.step(k as f64 * 0.1, 0.0, 0.2, 0.1, &world, &[]);
        let t = (k + 1) as f64 * 0.1;
        let expected = 0.2 * (1.0 - (-t / 0.15_f64).exp());
        assert!(
            (sim.yaw_rate_rps() - expected).abs() < 0.006,
            "t {t}: {} vs {expected}",
            sim.yaw_rate_rps()
        );
    }
    // Large step: the 2 rad/s² limit holds, then the 1 rad/s cap.
    let mut sim = RobotSim::new(
        &robot(),
        Pose2::new(0.0, 0.0, 0.0),
        RobotDynamicsParams::default(),
    )
    .unwrap();
    sim.step(0.0, 0.0, 5.0, 0.1, &world, &[]);
    assert!(
        (sim.yaw_rate_rps() - 0.2).abs() < 1e-9,
        "{}",
        sim.yaw_rate_rps()
    );
    for k in 1..30 {
        sim.step(k as f64 * 0.1, 0.0, 5.0, 0.1, &world, &[]);
        assert!(sim.yaw_rate_rps() <= 1.0);
    }
    assert!(
        (sim.yaw_rate_rps() - 1.0).abs() < 1e-6,
        "{}",
        sim.yaw_rate_rps()
    );
}

#[test]
fn pitch_leans_into_the_acceleration() {
    // A v_ref ramp of 0.4 m/s² for 3 s: the plant's acceleration settles near
    // 0.4 m/s² and the pitch to atan(a/g) (nose down = positive), within
    // 0.003 rad once the 1.5 Hz body mode has decayed.
    let world = open_world();
    let mut sim = RobotSim::new(
        &robot(),
        Pose2::new(0.0, 0.0, 0.0),
        RobotDynamicsParams::default(),
    )
    .unwrap();
    let mut pitches_during_scan = Vec::new();
    for k in 0..30 {
        let v_ref = 0.04 * (k + 1) as f64;
        sim.step(k as f64 * 0.1, v_ref, 0.0, 0.1, &world, &[]);
        if k == 5 {
            pitches_during_scan = sim.samples().iter().map(|s| s.pitch_rad).collect();
        }
    }
    let a = sim.accel_mps2();
    assert!(a > 0.2, "accelerating: {a}");
    let expected = (a / GRAVITY_MPS2).atan();
    assert!(sim.pitch_rad() > 0.0);
    assert!(
        (sim.pitch_rad() - expected).abs() < 0.003,
        "{} vs {expected}",
        sim.pitch_rad()
    );
    // The pitch varies within one 0.1 s sweep (the per-column pitch is not constant).
    let spread = pitches_during_scan.iter().cloned().fold(f64::MIN, f64::max)
        - pitches_during_scan.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 1e-4, "pitch spread in a sweep {spread}");
    // Braking: the pitch goes nose up (negative).
    for k in 30..40 {
        sim.step(k as f64 * 0.1, 0.0, 0.0, 0.1, &world, &[]);
    }
    assert!(
        sim.accel_mps2() < -0.2 && sim.pitch_rad() < 0.0,
        "a {} pitch {}",
        sim.accel_mps2(),
        sim.pitch_rad()
    );
}

#[test]
fn robot_stops_at_a_wall_and_never_tunnels() {
    // Wall at y = 50 (0.1 m half thickness): drive north at 1.5 m/s from y = 45.
    let world = open_world();
    let mut sim = RobotSim::new(
        &robot(),
        Pose2::new(0.0, 45.0, std::f64::consts::FRAC_PI_2),
        RobotDynamicsParams::default(),
    )
    .unwrap();
    let mut collided_at = None;
    for k in 0..200 {
        sim.step(k as f64 * 0.1, 1.5, 0.0, 0.1, &world, &[]);
        if sim.collided() && collided_at.is_none() {
            collided_at = Some(k);
        }
        // Front face (0.3 m ahead) never enters the wall face at y = 49.9.
        assert!(sim.pose().y_m + 0.3 < 49.9, "y {}", sim.pose().y_m);
    }
    assert!(collided_at.is_some());
    assert!(
        sim.pose().y_m > 49.9 - 0.3 - 0.1,
        "stopped near the wall: {}",
        sim.pose().y_m
    );
    assert!(sim.world_clearance_m(&world) >= 0.0);
    // Contact is the body's, grown by at most half the outline's spacing
    // (5 mm), plus one 10 ms sub-step of travel at 1.5 m/s (15 mm).
    assert!(
        sim.pose().y_m + 0.3 > 49.9 - 0.005 - 0.015 - 1e-9,
        "stopped short of the wall: front face at {}",
        sim.pose().y_m + 0.3
    );
}

#[test]
fn a_pass_close_beside_a_wall_is_not_a_collision() {
    // Wall face at y = 49.9; the robot's left side 3 cm from it, driving along it.
    let world = open_world();
    let mut sim = RobotSim::new(
        &robot(),
        Pose2::new(-5.0, 49.9 - 0.3 - 0.03, 0.0),
        RobotDynamicsParams::default(),
    )
    .unwrap();
    for k in 0..60 {
        sim.step(k as f64 * 0.1, 1.0, 0.0, 0.1, &world, &[]);
        assert!(!sim.collided(), "collided at {:?}", sim.pose());
    }
    assert!(sim.pose().x_m > -5.0 + 2.0, "it drove on: {:?}", sim.pose());
    let clearance = sim.world_clearance_m(&world);
    assert!((clearance - 0.03).abs() < 0.002, "clearance {clearance}");
}

#[test]
fn odometry_over_reads_by_its_scale_error_and_yaw_bias() {
    // 60 s at 1 m/s: Σ v_odo·dt / true distance = 1.02 ± 0.002 (noise σ 0.01 m/s
    // per tick averages to 0.01/√600 relative); the wheel yaw-rate mean is the
    // 0.003 rad/s bias ± 0.001 (σ 0.005/√600 = 0.0002); the IMU's is 0.001 ± 0.0005.
    let mut sim = open_sim(
        "blind",
        &SimScenario {
            crowd: CrowdLevel::None,
            ..SimScenario::default()
        },
    );
    let (mut odo_m, mut odo_w, mut imu_w, mut n) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..600 {
        sim.command(1.0, 0.0, normal(5.0));
        sim.step(0.1);
        let inputs = sim.sense();
        if k >= 100 {
            odo_m += inputs.odometry.v_mps * 0.1;
            odo_w += inputs.odometry.yaw_rate_rps;
            imu_w += inputs.imu.yaw_rate_rps;
            n += 1.0;
        }
    }
    // True distance over the last 500 ticks: the robot is in steady state at 1 m/s.
    let truth_m = 500.0 * 0.1 * 1.0;
    let ratio = odo_m / truth_m;
    println!(
        "odometry ratio {ratio:.4}, wheel yaw bias {:.5}, imu yaw bias {:.5}",
        odo_w / n,
        imu_w / n
    );
    assert!((ratio - 1.02).abs() < 0.003, "ratio {ratio}");
    assert!(
        (odo_w / n - 0.003).abs() < 0.001,
        "odo yaw bias {}",
        odo_w / n
    );
    assert!(
        (imu_w / n - 0.001).abs() < 0.0005,
        "imu yaw bias {}",
        imu_w / n
    );
}

#[test]
fn nmea_parses_and_maps_back_within_three_sigma() {
    // 5 Hz GGA with σ = 0.3 m per axis: P(r > 0.9 m) = e^{-4.5} = 1.1 %, so ≥ 95 %
    // of the fixes land within 3σ of the truth; the mean error is < 0.1 m (n = 250).
    let d = datum();
    let mut sim = open_sim(
        "blind",
        &SimScenario {
            crowd: CrowdLevel::None,
            ..SimScenario::default()
        },
    );
    let (mut total, mut within, mut sum) = (0usize, 0usize, Vec2::zeros());
    for _ in 0..500 {
        sim.command(0.8, 0.05, normal(5.0));
        sim.step(0.1);
        let inputs = sim.sense();
        let truth = sim.truth().robot.position();
        for s in &inputs.nmea {
            let Ok(NmeaSentence::Gga(gga)) = parse(s) else {
                panic!("bad sentence {s}")
            };
            assert!((gga.hdop.unwrap() - 0.9).abs() < 1e-9);
            let fix = d.fix_from_gga(&gga).unwrap();
            // Fixes within the last tick: the robot moved ≤ 0.1 m since.
            let err = Vec2::new(fix.x_m, fix.y_m) - truth;
            sum += err;
            total += 1;
            if err.norm() < 0.9 + 0.1 {
                within += 1;
            }
        }
    }
    assert!((245..=255).contains(&total), "5 Hz over 50 s: {total}");
    println!(
        "{within}/{total} fixes within 3σ, mean error {:.3} m",
        (sum / total as f64).norm()
    );
    assert!(within as f64 / total as f64 >= 0.95, "{within}/{total}");
    assert!((sum / total as f64).norm() < 0.1);
}

#[test]
fn no_gnss_indoors_and_none_during_a_gnss_loss() {
    use budde_core::sim::{Fault, FaultKind};
    let cfg = niguarda();
    // Inside the building 5..45 × 62..95 of the demo world: no sentences.
    let scenario = SimScenario {
        crowd: CrowdLevel::None,
        ..SimScenario::default()
    };
    let mut sim = SimWorld::from_config(
        &cfg,
        &robot(),
        &profile("blind"),
        Pose2::new(25.0, 80.0, 0.0),
        &scenario,
        Some(datum()),
    )
    .unwrap();
    sim.set_lidar_enabled(false);
    for _ in 0..20 {
        sim.step(0.1);
        assert!(sim.sense().nmea.is_empty());
    }
    // Outdoors on the sidewalk: fixes, except during the scheduled loss.
    let scenario = SimScenario {
        crowd: CrowdLevel::None,
        faults: vec![Fault {
            at_s: 1.0,
            duration_s: 1.0,
            kind: FaultKind::GnssLoss,
        }],
        ..SimScenario::default()
    };
    let mut sim = SimWorld::from_config(
        &cfg,
        &robot(),
        &profile("blind"),
        Pose2::new(45.0, 37.75, 0.0),
        &scenario,
        Some(datum()),
    )
    .unwrap();
    sim.set_lidar_enabled(false);
    let mut counts = Vec::new();
    for _ in 0..30 {
        sim.step(0.1);
        counts.push(sim.sense().nmea.len());
    }
    let during: usize = counts[10..20].iter().sum();
    let after: usize = counts[20..30].iter().sum();
    assert_eq!(during, 0, "{counts:?}");
    assert_eq!(after, 5, "{counts:?}");
}
