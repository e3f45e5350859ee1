//! Smart-tether closed loop (docs/design.md §4.4, §4.14): a user whose speed varies between
//! 0.5 and 1.2 m/s walks behind the robot (distance Controller 2 keeps d0 = 1.5 m);
//! the PI force loop at 100 Hz must keep the handle force near F_ref = 5 N and below
//! 1 kgf (9.81 N); slack cable and each sensor fault must raise the fault flag.

#![allow(clippy::unwrap_used)] // a failing unwrap is a failing test

use budde_core::control::{
    ControllerKind, DistanceController, DistanceGains, DistanceInput, TetherController,
    TetherFault, TetherGains, TetherIo, TetherMode,
};
use budde_core::model::{
    LongitudinalModel, SwitchingPlant, TetherParams, TetherPlant, TetherReading,
};

/// Hand held 0.3 m in front of the user's body: cable path = d − 0.3 m.
const ARM_M: f64 = 0.3;
const F_REF_N: f64 = 5.0;

/// The simulated winch with the handle path interpolated across the outer tick.
struct SimIo {
    plant: TetherPlant,
    path_start_m: f64,
    path_end_m: f64,
    inner_index: u32,
    inner_per_outer: u32,
    true_forces_n: Vec<f64>,
}

impl TetherIo for SimIo {
    fn read(&mut self) -> TetherReading {
        self.plant.read()
    }
    fn command(&mut self, omega_ref_radps: f64, dt_s: f64) {
        self.inner_index += 1;
        let frac = f64::from(self.inner_index) / f64::from(self.inner_per_outer);
        let path = self.path_start_m + (self.path_end_m - self.path_start_m) * frac;
        self.plant.step(omega_ref_radps, path, dt_s);
        self.true_forces_n.push(self.plant.handle_force_n());
    }
}

fn user_speed_mps(t_s: f64) -> f64 {
    // 0.5 … 1.2 m/s, period 40 s (peak acceleration 0.055 m/s², a gentle walk).
    0.85 - 0.35 * (std::f64::consts::TAU * t_s / 40.0).cos()
}

/// Runs the guiding scenario for `duration_s`; returns the true handle forces (100 Hz)
/// and the controller's fault flag.
fn guide(duration_s: f64, seed: u64) -> (Vec<f64>, Option<TetherFault>) {
    let ts = 0.1;
    let params = TetherParams::default();
    let mut robot = SwitchingPlant::new(&LongitudinalModel::paper()).unwrap();
    let v0 = user_speed_mps(0.0);
    robot.set_state(nalgebra::Vector4::new(v0, 1.5, v0, 0.0));
    let mut distance =
        DistanceController::new(DistanceGains::DEFAULT, ControllerKind::Two, ts, 1.5).unwrap();
    let mut tether = TetherController::new(params, TetherGains::default());
    // Start with the cable at the length that gives F_ref.
    let cable0 = 1.5 - ARM_M - params.cable_rest_length_m - F_REF_N / params.cable_stiffness_npm;
    let mut io = SimIo {
        plant: TetherPlant::new(params, cable0, seed),
        path_start_m: 1.5 - ARM_M,
        path_end_m: 1.5 - ARM_M,
        inner_index: 0,
        inner_per_outer: 10,
        true_forces_n: Vec::new(),
    };
    io.plant.step(0.0, 1.5 - ARM_M, 0.01);
    let mut user_p_m = 0.0;
    let ticks = (duration_s / ts).round() as u32;
    let mut fault = None;
    for k in 0..ticks {
        let t = f64::from(k) * ts;
        let d_start = robot.position_m() - user_p_m;
        let v_ref = distance.step(&DistanceInput {
            d_m: d_start,
            d0_m: 1.5,
            v_robot_mps: robot.speed_mps(),
            v_user_mps: Some(user_speed_mps(t)),
        });
        robot.step_v_ref(v_ref, ts);
        user_p_m += 0.5 * (user_speed_mps(t) + user_speed_mps(t + ts)) * ts;
        io.path_start_m = d_start - ARM_M;
        io.path_end_m = robot.position_m() - user_p_m - ARM_M;
        io.inner_index = 0;
        let status = tether.step(TetherMode::Normal, F_REF_N, ts, &mut io);
        fault = fault.or(status.fault);
    }
    (io.true_forces_n, fault)
}

#[test]
fn guiding_keeps_force_near_reference_and_under_one_kgf() {
    let (forces, fault) = guide(120.0, 11);
    assert_eq!(fault, None);
    let within = forces
        .iter()
        .filter(|f| (**f - F_REF_N).abs() <= 2.0)
        .count();
    let fraction = within as f64 / forces.len() as f64;
    let max = forces.iter().fold(0.0_f64, |m, f| m.max(*f));
    let mean = forces.iter().sum::<f64>() / forces.len() as f64;
    println!(
        "tether: {:.2} % of samples within ±2 N of 5 N, max {max:.2} N, mean {mean:.2} N",
        100.0 * fraction
    );
    assert!(
        fraction >= 0.95,
        "only {:.1} % within ±2 N",
        100.0 * fraction
    );
    assert!(max < 9.81, "max handle force {max} N");
}

/// Wraps the plant and corrupts the readings.
struct FaultyIo {
    plant: TetherPlant,
    path_m: f64,
    corrupt: fn(TetherReading, u32) -> TetherReading,
    n: u32,
}

impl TetherIo for FaultyIo {
    fn read(&mut self) -> TetherReading {
        self.n += 1;
        (self.corrupt)(self.plant.read(), self.n)
    }
    fn command(&mut self, omega_ref_radps: f64, dt_s: f64) {
        self.plant.step(omega_ref_radps, self.path_m, dt_s);
    }
}

fn run_faulty(
    path_m: f64,
    corrupt: fn(TetherReading, u32) -> TetherReading,
    seconds: f64,
) -> Option<TetherFault> {
    let params = TetherParams::default();
    let cable0 = path_m - params.cable_rest_length_m - F_REF_N / params.cable_stiffness_npm;
    let mut io = FaultyIo {
        plant: TetherPlant::new(params, cable0.max(0.0), 5),
        path_m,
        corrupt,
        n: 0,
    };
    io.plant.step(0.0, path_m, 0.01);
    let mut c = TetherController::new(params, TetherGains::default());
    let mut fault = None;
    for _ in 0..(seconds / 0.1).round() as u32 {
        let status = c.step(TetherMode::Normal, F_REF_N, 0.1, &mut io);
        assert!(status.omega_ref_radps.is_finite());
        fault = fault.or(status.fault);
    }
    fault
}

#[test]
fn healthy_standing_user_raises_no_fault() {
    assert_eq!(run_faulty(1.2, |r, _| r, 5.0), None);
}

#[test]
fn slack_cable_raises_slack() {
    // The handle is closer than the rest length even with all cable reeled in.
    assert_eq!(run_faulty(0.4, |r, _| r, 3.0), Some(TetherFault::Slack));
}

#[test]
fn slack_clears_and_the_reel_pays_out_again_when_the_user_steps_back() {
    // The user came up to the robot (slack for 3 s), then the robot drew
    // away: the handle is 1.5 m off. A latched Slack would hold the reel and
    // the force would climb to k·stretch; cleared, the PI brings it back to
    // F_ref (±1 N after 3 s, the loop settles in well under a second).
    let params = TetherParams::default();
    let mut io = FaultyIo {
        plant: TetherPlant::new(params, 0.0, 5),
        path_m: 0.4,
        corrupt: |r, _| r,
        n: 0,
    };
    let mut c = TetherController::new(params, TetherGains::default());
    let mut slack_seen = false;
    for _ in 0..30 {
        let s = c.step(TetherMode::Normal, F_REF_N, 0.1, &mut io);
        slack_seen |= s.fault == Some(TetherFault::Slack);
    }
    assert!(slack_seen, "3 s without force reports Slack");
    for step in 0..30 {
        // The robot draws away at 0.5 m/s up to 1.5 m.
        io.path_m = (0.4 + 0.05 * f64::from(step + 1)).min(1.5);
        c.step(TetherMode::Normal, F_REF_N, 0.1, &mut io);
    }
    let s = c.step(TetherMode::Normal, F_REF_N, 0.1, &mut io);
    assert_eq!(s.fault, None, "slack cleared once the cable pulls");
    assert!(
        (s.force_n - F_REF_N).abs() < 1.0,
        "force back at the reference, got {} N",
        s.force_n
    );
}

#[test]
fn stuck_load_cell_is_detected() {
    let stuck = |r: TetherReading, n: u32| {
        if n > 20 {
            TetherReading { force_n: 4.87, ..r }
        } else {
            r
        }
    };
    assert_eq!(
        run_faulty(1.2, stuck, 2.0),
        Some(TetherFault::StuckLoadCell)
    );
}

#[test]
fn nan_load_cell_is_detected() {
    let nan = |r: TetherReading, n: u32| {
        if n == 30 {
            TetherReading {
                force_n: f64::NAN,
                ..r
            }
        } else {
            r
        }
    };
    assert_eq!(run_faulty(1.2, nan, 1.0), Some(TetherFault::NanReading));
}

#[test]
fn encoder_faults_are_detected() {
    let nan = |r: TetherReading, n: u32| {
        if n == 30 {
            TetherReading {
                cable_length_m: f64::NAN,
                ..r
            }
        } else {
            r
        }
    };
    assert_eq!(run_faulty(1.2, nan, 1.0), Some(TetherFault::EncoderFault));
    let jump = |r: TetherReading, n: u32| {
        if n >= 30 {
            TetherReading {
                cable_length_m: r.cable_length_m + 1.0,
                ..r
            }
        } else {
            r
        }
    };
    assert_eq!(run_faulty(1.2, jump, 1.0), Some(TetherFault::EncoderFault));
    let outside = |r: TetherReading, _| TetherReading {
        cable_length_m: 7.0,
        ..r
    };
    assert_eq!(
        run_faulty(1.2, outside, 1.0),
        Some(TetherFault::EncoderFault)
    );
}

#[test]
fn stop_mode_holds_length_without_slack_fault() {
    let params = TetherParams::default();
    let mut io = FaultyIo {
        plant: TetherPlant::new(params, 0.5, 9),
        path_m: 0.4,
        corrupt: |r, _| r,
        n: 0,
    };
    let mut c = TetherController::new(params, TetherGains::default());
    for _ in 0..30 {
        let s = c.step(TetherMode::Stop, F_REF_N, 0.1, &mut io);
        assert_eq!(s.omega_ref_radps, 0.0);
        assert_eq!(s.fault, None);
    }
    assert_eq!(io.plant.cable_length_m(), 0.5);
}

/// The user walked up to the stopped robot: the cable is slack and reeled
/// all the way in for 2 s. Then the robot draws away at `speed_mps` while
/// the user stands. Returns the largest true handle force (every inner
/// step) until the handle is 1.5 m off and the force has settled.
fn take_up_after_slack(speed_mps: f64) -> f64 {
    let params = TetherParams::default();
    let mut io = SimIo {
        plant: TetherPlant::new(params, 0.3, 5),
        path_start_m: 0.4,
        path_end_m: 0.4,
        inner_index: 0,
        inner_per_outer: 10,
        true_forces_n: Vec::new(),
    };
    let mut c = TetherController::new(params, TetherGains::default());
    let mut path = 0.4;
    // 2 s slack, the draw (at most 11 s), then 3 s to settle.
    for step in 0..160 {
        if step >= 20 {
            path = (path + speed_mps * 0.1).min(1.5);
        }
        io.path_start_m = io.path_end_m;
        io.path_end_m = path;
        io.inner_index = 0;
        c.step(TetherMode::Normal, F_REF_N, 0.1, &mut io);
    }
    if std::env::var("TETHER_DEBUG").is_ok() {
        for (i, f) in io.true_forces_n.iter().enumerate().step_by(10) {
            eprintln!("{:.1} s {f:.2} N", i as f64 * 0.01);
        }
    }
    let settled = io.true_forces_n[io.true_forces_n.len() - 10..].to_vec();
    for f in settled {
        assert!((f - F_REF_N).abs() < 1.0, "settled at {f} N");
    }
    io.true_forces_n.iter().copied().fold(0.0, f64::max)
}

/// Slack, then taut again: the integrator that reeled in while the cable
/// hung loose must not keep the reel from paying out (it would hold the
/// cable until the force error outweighed its memory: 25 N and more). With
/// the controller's own gains the overshoot past F_ref is the P loop's ramp
/// lag, v / (r · k_p) = 0.3 / (0.02 · 4) = 3.75 N at 0.3 m/s: under 1 kgf
/// at every inner step for draws up to 0.3 m/s.
#[test]
fn taking_up_a_slack_cable_stays_under_one_kgf() {
    for speed_mps in [0.3, 0.2, 0.1] {
        let peak = take_up_after_slack(speed_mps);
        assert!(peak <= 9.81, "{speed_mps} m/s: peak {peak:.2} N");
    }
}

/// The user fell behind (the cable paid out under load: the integrator holds
/// a pay-out demand), then walked up: the cable goes slack with the reel
/// far from its end. The slack is taken up and the force comes back to
/// F_ref; a kept pay-out memory would cancel the take-up and leave the
/// cable slack for good.
#[test]
fn a_slack_cable_paid_out_is_taken_up_again() {
    let params = TetherParams::default();
    let mut io = SimIo {
        plant: TetherPlant::new(params, 1.0, 5),
        path_start_m: 1.6,
        path_end_m: 1.6,
        inner_index: 0,
        inner_per_outer: 10,
        true_forces_n: Vec::new(),
    };
    let mut c = TetherController::new(params, TetherGains::default());
    let mut path: f64 = 1.6;
    for step in 0..120 {
        path = match step {
            // Falling behind at 0.4 m/s: the reel pays out under load.
            0..20 => path + 0.04,
            // Walking up at 0.6 m/s: the cable goes slack.
            20..40 => (path - 0.06).max(1.2),
            _ => 1.2,
        };
        io.path_start_m = io.path_end_m;
        io.path_end_m = path;
        io.inner_index = 0;
        c.step(TetherMode::Normal, F_REF_N, 0.1, &mut io);
    }
    let last = io.true_forces_n[io.true_forces_n.len() - 1];
    assert!(
        (last - F_REF_N).abs() < 1.0,
        "force back at F_ref, got {last:.2} N"
    );
}

/// The robot stands (STOP holds the cable) and the user is pushed away at
/// 0.15 m/s by a passer-by for 3 s: the hold slips above its limit, so the
/// true force stays under 1 kgf at every inner step, where a rigid hold
/// would climb by k_e · 0.45 m = 67 N.
#[test]
fn a_hold_slips_when_the_user_is_pushed_away() {
    let params = TetherParams::default();
    let path0 = 1.0;
    let cable0 = path0 - params.cable_rest_length_m - F_REF_N / params.cable_stiffness_npm;
    let mut io = SimIo {
        plant: TetherPlant::new(params, cable0, 5),
        path_start_m: path0,
        path_end_m: path0,
        inner_index: 0,
        inner_per_outer: 10,
        true_forces_n: Vec::new(),
    };
    // Settle the plant at the start path (its stretch rate starts at 0).
    io.plant.step(0.0, path0, params.inner_period_s);
    io.plant.step(0.0, path0, params.inner_period_s);
    let mut c = TetherController::new(params, TetherGains::default());
    let mut path: f64 = path0;
    for step in 0..50 {
        if (10..40).contains(&step) {
            path += 0.015;
        }
        io.path_start_m = io.path_end_m;
        io.path_end_m = path;
        io.inner_index = 0;
        c.step(TetherMode::Stop, F_REF_N, 0.1, &mut io);
    }
    let peak = io.true_forces_n.iter().copied().fold(0.0, f64::max);
    assert!(peak <= 9.81, "peak {peak:.2} N");
    // Still a hold: the cable did not reel in, and it paid out only what the push asked.
    assert!(io.plant.cable_length_m() >= cable0);
    assert!(io.plant.cable_length_m() <= cable0 + 0.45 + 1e-9);
}
