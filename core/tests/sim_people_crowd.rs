//! Pedestrians and scripted actors (docs/design.md §5): nobody walks through walls or
//! each other, side-by-side walkers keep their offset, the blocker stands in
//! its window then leaves, crossers and touchers come when scheduled; faults
//! fire on time; same seed → bit-identical inputs and truth.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod sim_support;

use budde_core::geom::{Pose2, Vec2};
use budde_core::sim::{
    Blocker, Crosser, CrowdLevel, Fault, FaultKind, SideBySide, SimScenario, SimWorld, Toucher,
};
use sim_support::*;

fn demo(scenario: &SimScenario, start: Pose2) -> SimWorld {
    let mut sim = SimWorld::from_config(
        &niguarda(),
        &robot(),
        &profile("blind"),
        start,
        scenario,
        Some(datum()),
    )
    .unwrap();
    sim.set_lidar_enabled(false);
    sim
}

#[test]
fn dense_crowd_never_enters_walls_or_each_other() {
    // 120 s of the dense crowd in the demo world, robot parked on the sidewalk:
    // every pedestrian keeps ≥ 0 clearance to the solids (is_blocked_2d with a
    // 1 cm shrunk radius is false) and pairs stay ≥ 2r − 5 cm apart.
    let scenario = SimScenario {
        seed: 11,
        crowd: CrowdLevel::Dense,
        ..SimScenario::default()
    };
    let mut sim = demo(&scenario, Pose2::new(45.0, 37.75, 0.0));
    let mut min_pair = f64::INFINITY;
    let mut max_seen = 0;
    let mut ids_seen = std::collections::BTreeSet::new();
    for _ in 0..1200 {
        sim.step(0.1);
        let truth = sim.truth();
        max_seen = max_seen.max(truth.pedestrians.len());
        for (i, a) in truth.pedestrians.iter().enumerate() {
            assert!(a.id >= 1);
            ids_seen.insert(a.id);
            assert!(
                !sim.world().is_blocked_2d(a.position, a.radius_m - 0.01),
                "{a:?} inside a solid at t {}",
                truth.t_s
            );
            for b in &truth.pedestrians[i + 1..] {
                min_pair = min_pair.min((a.position - b.position).norm() - a.radius_m - b.radius_m);
            }
        }
        // Ids are unique within a tick.
        let mut ids: Vec<u64> = truth.pedestrians.iter().map(|p| p.id).collect();
        ids.dedup();
        assert_eq!(ids.len(), truth.pedestrians.len());
    }
    println!(
        "closest pair gap {min_pair:.3} m, at most {max_seen} people, {} ids",
        ids_seen.len()
    );
    assert!(min_pair >= -0.05, "closest pair overlap {min_pair}");
    assert!(
        max_seen >= 28,
        "dense: 2 × 14 wanderers plus flows, saw {max_seen}"
    );
    assert!(
        ids_seen.len() > max_seen,
        "flows spawn and vanish: {} ids",
        ids_seen.len()
    );
}

#[test]
fn side_by_side_walkers_keep_their_offset() {
    // Robot driven straight along the open plane at 1 m/s; two walkers at ±0.8 m:
    // once walking (after 10 s), their lateral offset from the user is 0.8 ± 0.2 m.
    let scenario = SimScenario {
        seed: 4,
        crowd: CrowdLevel::None,
        side_by_side: vec![SideBySide { offset_m: 0.8 }, SideBySide { offset_m: -0.8 }],
        ..SimScenario::default()
    };
    let mut sim = open_sim("blind", &scenario);
    let mut worst: f64 = 0.0;
    for k in 0..400 {
        let t = k as f64 * 0.1;
        let v = if t < 2.0 { 0.0 } else { 1.0 };
        sim.command(v, 0.0, if t < 2.0 { stop(5.0) } else { normal(5.0) });
        sim.step(0.1);
        let truth = sim.truth();
        assert_eq!(truth.pedestrians.len(), 2);
        if t > 10.0 {
            for (p, want) in truth.pedestrians.iter().zip([0.8, -0.8]) {
                let lateral = p.position.y - truth.user.position.y;
                worst = worst.max((lateral - want).abs());
            }
        }
    }
    println!("worst lateral error {worst:.3} m");
    assert!(worst <= 0.2, "worst lateral error {worst}");
}

#[test]
fn blocker_stands_in_its_window_then_leaves() {
    let at = [10.0, 0.0];
    let scenario = SimScenario {
        seed: 5,
        crowd: CrowdLevel::None,
        blockers: vec![Blocker {
            at,
            from_s: 2.0,
            until_s: 12.0,
        }],
        ..SimScenario::default()
    };
    let mut sim = open_sim("blind", &scenario);
    let mut present_after = None;
    for k in 0..300 {
        sim.step(0.1);
        let truth = sim.truth();
        let t = truth.t_s;
        if t < 2.0 - 1e-9 {
            assert!(truth.pedestrians.is_empty(), "not before its window");
        } else if t > 2.5 && t < 12.0 {
            let p = truth.pedestrians[0];
            assert!(
                (p.position - Vec2::new(at[0], at[1])).norm() < 0.05,
                "stands at its spot: {p:?}"
            );
            assert!(p.velocity.norm() < 0.05);
        } else if t > 12.5 && present_after.is_none() && truth.pedestrians.is_empty() {
            present_after = Some(t);
        }
        let _ = k;
    }
    // Walks 6 m away at 1 m/s and vanishes: gone within ~8 s of until_s.
    let gone = present_after.unwrap();
    assert!(gone > 16.0 && gone < 21.0, "left at {gone}");
}

#[test]
fn crossers_and_touchers_come_when_scheduled() {
    let scenario = SimScenario {
        seed: 6,
        crowd: CrowdLevel::None,
        crossers: vec![Crosser {
            at_s: 10.0,
            ahead_m: 4.0,
            speed_mps: 1.2,
            from_left: true,
        }],
        touchers: vec![Toucher {
            at_s: 20.0,
            duration_s: 4.0,
        }],
        ..SimScenario::default()
    };
    let mut sim = open_sim("blind", &scenario);
    let mut crossed_at = None;
    let mut touching_s: f64 = 0.0;
    for _ in 0..400 {
        sim.step(0.1);
        let truth = sim.truth();
        let t = truth.t_s;
        for p in &truth.pedestrians {
            // The crosser passes the robot's heading line (y = 0) 4 m ahead.
            if p.id == 1 && p.position.y.abs() < 0.1 && crossed_at.is_none() {
                crossed_at = Some(t);
                assert!((p.position.x - 4.0).abs() < 0.3, "{p:?}");
            }
            if p.id == 2 {
                let gap = sim.robot().distance_to_footprint(truth.robot, p.position) - p.radius_m;
                if gap < 0.1 {
                    touching_s += 0.1;
                }
            }
        }
    }
    let c = crossed_at.unwrap();
    assert!((c - 10.0).abs() < 0.5, "crossed at {c}");
    // Touches for its 4 s (± a tick on arrival/leaving).
    assert!(
        (touching_s - 4.0).abs() <= 0.5,
        "touching for {touching_s} s"
    );
}

#[test]
fn faults_fire_when_scheduled() {
    use budde_core::control::TetherFault;
    let scenario = SimScenario {
        seed: 8,
        crowd: CrowdLevel::None,
        faults: vec![
            Fault {
                at_s: 1.0,
                duration_s: 0.5,
                kind: FaultKind::LidarDropout,
            },
            Fault {
                at_s: 2.0,
                duration_s: 0.0,
                kind: FaultKind::Kidnap {
                    dx_m: 2.0,
                    dy_m: -1.0,
                    dyaw_rad: 0.3,
                },
            },
            Fault {
                at_s: 3.0,
                duration_s: 1.0,
                kind: FaultKind::WheelSlip { scale: 1.5 },
            },
            Fault {
                at_s: 5.0,
                duration_s: 2.0,
                kind: FaultKind::LoadCellNan,
            },
        ],
        ..SimScenario::default()
    };
    let mut sim = SimWorld::new(
        open_world(),
        &robot(),
        &profile("blind"),
        Pose2::new(0.0, 0.0, 0.0),
        &scenario,
        Some(datum()),
    )
    .unwrap();
    let mut scans = Vec::new();
    let mut odo = Vec::new();
    let mut faults = Vec::new();
    let mut pose_before_kidnap = None;
    for _ in 0..80 {
        sim.command(0.5, 0.0, normal(5.0));
        sim.step(0.1);
        let t = sim.t_s();
        if (t - 2.0).abs() < 1e-6 {
            pose_before_kidnap = Some(sim.truth().robot);
        }
        if (t - 2.1).abs() < 1e-6 {
            let before = pose_before_kidnap.unwrap();
            let after = sim.truth().robot;
            // Plus ≤ 0.1 s of driving at ≤ 0.3 m/s.
            assert!(
                (after.x_m - before.x_m - 2.0).abs() < 0.05
                    && (after.y_m - before.y_m + 1.0).abs() < 0.02,
                "{before:?} → {after:?}"
            );
            assert!((after.yaw_rad - before.yaw_rad - 0.3).abs() < 1e-6);
        }
        let inputs = sim.sense();
        scans.push((t, inputs.scan.is_some()));
        odo.push((t, inputs.odometry.v_mps, sim.truth().robot_speed_mps));
        faults.push((t, inputs.tether.fault, inputs.tether.force_n));
    }
    for (t, has) in &scans {
        let in_dropout = *t > 1.0 + 1e-6 && *t <= 1.5 + 1e-6;
        assert_eq!(*has, !in_dropout, "scan at t {t}");
    }
    // Wheel slip: odometry over-reads ~1.5 × 1.02 while active, ~1.02 outside.
    let slip: Vec<_> = odo.iter().filter(|o| o.0 > 3.15 && o.0 < 3.95).collect();
    assert!(
        slip.iter().all(|o| (o.1 / o.2 - 1.53).abs() < 0.1),
        "{slip:?}"
    );
    // The NaN load cell is reported and the winch latches the fault.
    let nan = faults.iter().find(|f| f.0 > 5.0 && f.0 < 5.2).unwrap();
    assert!(nan.2.is_nan());
    assert_eq!(faults.last().unwrap().1, Some(TetherFault::NanReading));
    assert!(faults.iter().filter(|f| f.0 < 5.0).all(|f| f.1.is_none()));
}

#[test]
fn stuck_load_cell_is_detected() {
    use budde_core::control::TetherFault;
    let scenario = SimScenario {
        seed: 9,
        crowd: CrowdLevel::None,
        faults: vec![Fault {
            at_s: 6.0,
            duration_s: 5.0,
            kind: FaultKind::LoadCellStuck,
        }],
        ..SimScenario::default()
    };
    let mut sim = open_sim("blind", &scenario);
    let mut first_fault = None;
    for _ in 0..120 {
        let t = sim.t_s();
        sim.command(
            if t < 3.0 { 0.0 } else { 1.0 },
            0.0,
            if t < 3.0 { stop(5.0) } else { normal(5.0) },
        );
        sim.step(0.1);
        let inputs = sim.sense();
        if inputs.tether.fault.is_some() && first_fault.is_none() {
            first_fault = Some((sim.t_s(), inputs.tether.fault));
        }
    }
    let (t, f) = first_fault.unwrap();
    // 50 identical samples at 100 Hz: detected 0.5 s after the freeze (± a tick).
    assert_eq!(f, Some(TetherFault::StuckLoadCell));
    assert!((t - 6.5).abs() <= 0.11, "detected at {t}");
}

fn run(seed: u64, lidar: bool) -> (Vec<String>, Vec<String>) {
    let scenario = SimScenario {
        seed,
        crowd: CrowdLevel::Nominal,
        side_by_side: vec![SideBySide { offset_m: 0.8 }],
        ..SimScenario::default()
    };
    let mut sim = SimWorld::from_config(
        &niguarda(),
        &robot(),
        &profile("low-vision"),
        Pose2::new(45.0, 37.75, 0.0),
        &scenario,
        Some(datum()),
    )
    .unwrap();
    sim.set_lidar_enabled(lidar);
    let (mut inputs, mut truths) = (Vec::new(), Vec::new());
    for k in 0..60 {
        let i = sim.sense();
        inputs.push(format!("{i:?}"));
        sim.command(if k < 10 { 0.0 } else { 0.8 }, 0.02, normal(4.0));
        sim.step(0.1);
        truths.push(format!("{:?}", sim.truth()));
    }
    (inputs, truths)
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_differs() {
    // Debug formatting prints every f64 exactly (shortest round-trip), so equal
    // strings mean bit-identical values.
    let a = run(21, true);
    let b = run(21, true);
    assert!(a == b, "same seed, same inputs and truth");
    let c = run(22, true);
    assert!(a.0 != c.0 && a.1 != c.1, "another seed differs");
}
