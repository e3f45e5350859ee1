//! The tether and the guided user together (docs/design.md §4.4, §5): handle force near
//! F_ref while guiding, never above 1 kgf; the blind user follows the pull and
//! stops with the robot; the low-vision user keeps up closer and with less force.
#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

mod sim_support;

use budde_core::sim::{CrowdLevel, LetGo, SimScenario, SimWorld};
use sim_support::*;

/// Open-loop robot profile: 3 s standing, ramp to 1 m/s over 2 s, cruise to
/// 40 s, stop. Tether STOP while the robot stands (before the start, and after
/// the stop once it is below 0.05 m/s: "entered while the robot is stopped"),
/// NORMAL otherwise. Returns (t, F, d, |v_user|) per tick.
fn drive(sim: &mut SimWorld, force_ref_n: f64, seconds: f64) -> Vec<(f64, f64, f64, f64)> {
    let mut out = Vec::new();
    let ticks = (seconds / 0.1).round() as usize;
    for k in 0..ticks {
        let t = k as f64 * 0.1;
        let v = if t < 3.0 {
            0.0
        } else if t < 5.0 {
            (t - 3.0) / 2.0
        } else if t < 40.0 {
            1.0
        } else {
            0.0
        };
        let standing = t < 3.0 || (t >= 40.0 && sim.truth().robot_speed_mps.abs() < 0.05);
        let setpoint = if standing {
            stop(force_ref_n)
        } else {
            normal(force_ref_n)
        };
        let _ = sim.sense();
        sim.command(v, 0.0, setpoint);
        sim.step(0.1);
        let truth = sim.truth();
        let d = (truth.robot.position() - truth.user.position).norm();
        out.push((
            sim.t_s(),
            truth.handle_force_n,
            d,
            truth.user.velocity.norm(),
        ));
        if std::env::var_os("BUDDE_SIM_TRACE").is_some() && k % 5 == 0 {
            println!(
                "t {:.1} F {:.2} d {:.2} v_user {:.2} v_robot {:.2} fault {:?}",
                sim.t_s(),
                truth.handle_force_n,
                d,
                truth.user.velocity.norm(),
                truth.robot_speed_mps,
                sim.tether().report().fault
            );
        }
    }
    out
}

fn quiet(seed: u64) -> SimScenario {
    SimScenario {
        seed,
        crowd: CrowdLevel::None,
        ..SimScenario::default()
    }
}

#[test]
fn blind_user_keeps_the_force_near_its_reference() {
    // While cruising at 1 m/s (t 8–40 s), |F − 5 N| ≤ 2 N in ≥ 95 % of the
    // ticks; F never exceeds 9.81 N over the whole run (the paper's bound).
    for seed in 0..4 {
        let mut sim = open_sim("blind", &quiet(seed));
        let log = drive(&mut sim, 5.0, 50.0);
        let cruise: Vec<_> = log.iter().filter(|r| r.0 > 8.0 && r.0 <= 40.0).collect();
        let near = cruise.iter().filter(|r| (r.1 - 5.0).abs() <= 2.0).count();
        assert!(
            near as f64 >= 0.95 * cruise.len() as f64,
            "seed {seed}: {near}/{}",
            cruise.len()
        );
        let peak = log.iter().map(|r| r.1).fold(0.0, f64::max);
        println!(
            "seed {seed}: {near}/{} cruise ticks within ±2 N, peak {peak:.2} N",
            cruise.len()
        );
        assert!(peak < 9.81, "seed {seed}: peak {peak}");
        // The user kept up: walking at about the robot's speed while cruising.
        let v_mean: f64 = cruise.iter().map(|r| r.3).sum::<f64>() / cruise.len() as f64;
        assert!(
            (v_mean - 1.0).abs() < 0.1,
            "seed {seed}: user speed {v_mean}"
        );
    }
}

#[test]
fn blind_user_follows_the_pull_and_stops_with_the_robot() {
    let mut sim = open_sim("blind", &quiet(1));
    let log = drive(&mut sim, 5.0, 50.0);
    // Before the robot leaves (t < 3 s) the user stands; after the stop at 40 s
    // the user has come to rest by 47 s.
    assert!(
        log.iter().filter(|r| r.0 < 3.0).all(|r| r.3 < 0.05),
        "stood while the robot stood"
    );
    let moving_late: Vec<_> = log.iter().filter(|r| r.0 > 47.0).collect();
    assert!(
        moving_late.iter().all(|r| r.3 < 0.05),
        "stopped after the robot: {:?}",
        moving_late.last()
    );
    let last = log.last().unwrap();
    // Stopped behind the robot, not into it: centre distance > 0.3 + 0.25 m.
    assert!(last.2 > 0.6 && last.2 < 2.5, "distance {}", last.2);
    let cruising: Vec<_> = log.iter().filter(|r| r.0 > 10.0 && r.0 < 40.0).collect();
    assert!(cruising.iter().all(|r| r.3 > 0.7), "followed the pull");
}

#[test]
fn low_vision_user_walks_closer_with_less_force() {
    // Same robot motion, same profile numbers (the blind profile), only the
    // vision differs; the paper: lower force and shorter distance for low vision.
    let mut lv_profile = profile("blind");
    lv_profile.vision = budde_core::config::Vision::LowVision;
    let mut forces = [0.0; 2];
    let mut dists = [0.0; 2];
    let mut cruise = [0.0_f64; 2];
    for seed in 0..4 {
        for (i, p) in [profile("blind"), lv_profile.clone()].iter().enumerate() {
            let mut sim = SimWorld::new(
                open_world(),
                &robot(),
                p,
                budde_core::geom::Pose2::new(0.0, 0.0, 0.0),
                &quiet(seed),
                Some(datum()),
            )
            .unwrap();
            sim.set_lidar_enabled(false);
            if std::env::var_os("BUDDE_SIM_TRACE").is_some() {
                println!("seed {seed} vision {i}");
            }
            let log = drive(&mut sim, 5.0, 50.0);
            let all: Vec<_> = log.iter().filter(|r| r.0 > 3.0).collect();
            forces[i] += all.iter().map(|r| r.1).sum::<f64>() / all.len() as f64;
            let moving: Vec<_> = log.iter().filter(|r| r.0 > 15.0 && r.0 < 40.0).collect();
            cruise[i] += moving.iter().map(|r| r.1).sum::<f64>() / moving.len() as f64;
            dists[i] += all.iter().map(|r| r.2).sum::<f64>() / all.len() as f64;
        }
    }
    println!(
        "mean force blind {:.2} N low-vision {:.2} N; distance {:.2} m vs {:.2} m",
        forces[0] / 4.0,
        forces[1] / 4.0,
        dists[0] / 4.0,
        dists[1] / 4.0
    );
    assert!(forces[1] < forces[0], "force {forces:?}");
    // In motion (NORMAL, 15–40 s) the winch holds F_ref for both: within 0.5 N
    // of each other (the paper: normal-state forces did not differ).
    assert!(
        (cruise[0] - cruise[1]).abs() / 4.0 < 0.5,
        "cruise force {cruise:?}"
    );
    assert!(dists[1] < dists[0], "distance {dists:?}");
}

#[test]
fn letting_go_slackens_the_handle() {
    let scenario = SimScenario {
        user_lets_go: Some(LetGo {
            at_s: 15.0,
            duration_s: 5.0,
        }),
        ..quiet(2)
    };
    let mut sim = open_sim("blind", &scenario);
    let mut slack_seen = false;
    for k in 0..200 {
        let t = k as f64 * 0.1;
        let v = if t < 3.0 { 0.0 } else { 1.0 };
        let inputs = sim.sense();
        sim.command(v, 0.0, normal(5.0));
        sim.step(0.1);
        let truth = sim.truth();
        if (15.2..20.0).contains(&t) {
            assert!(!truth.user_holds_handle);
            assert_eq!(truth.handle_force_n, 0.0);
        }
        if inputs.tether.fault == Some(budde_core::control::TetherFault::Slack) {
            slack_seen = true;
        }
    }
    assert!(
        slack_seen,
        "the winch reports slack after 1 s without force"
    );
}

#[test]
fn scripted_user_stop_halts_the_user_and_hostile_commands_stop_the_robot() {
    use budde_core::sim::UserStop;
    let scenario = SimScenario {
        user_stops: vec![UserStop {
            at_s: 20.0,
            duration_s: 4.0,
        }],
        ..quiet(3)
    };
    let mut sim = open_sim("low-vision", &scenario);
    for k in 0..260 {
        let t = k as f64 * 0.1;
        sim.command(
            if t < 3.0 { 0.0 } else { 0.8 },
            0.0,
            if t < 3.0 { stop(4.0) } else { normal(4.0) },
        );
        sim.step(0.1);
        if (21.5..24.0).contains(&sim.t_s()) {
            // Relaxation τ = 0.5 s: after 1.5 s below 5 % of 0.8 m/s.
            assert!(
                sim.truth().user.velocity.norm() < 0.05,
                "t {}: {:?}",
                sim.t_s(),
                sim.truth().user
            );
        }
    }
    // NaN / infinite references: the robot brakes to a stop, nothing panics.
    for _ in 0..60 {
        sim.command(f64::NAN, f64::INFINITY, normal(f64::NAN));
        sim.step(0.1);
        let i = sim.sense();
        assert!(i.odometry.v_mps.is_finite() && i.imu.pitch_rad.is_finite());
    }
    assert!(
        sim.truth().robot_speed_mps.abs() < 0.05,
        "{}",
        sim.truth().robot_speed_mps
    );
    sim.step(f64::NAN); // ignored
    assert!(sim.truth().t_s.is_finite());
}
