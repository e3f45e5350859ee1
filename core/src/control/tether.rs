//! Smart-tether force controller (docs/design.md §4.4, defaults §4.14): a PI loop on the
//! handle-force error commanding the reel speed, at an inner period (0.01 s) inside
//! the stack's 0.1 s tick, with anti-windup, cable-travel limits, NORMAL/STOP modes
//! and sensor-fault detection (stuck or NaN load cell, bad encoder, slack cable).

use serde::{Deserialize, Serialize};

use crate::model::{TetherParams, TetherReading};

/// NORMAL keeps the handle force constant; STOP (robot stopped) holds the cable length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TetherMode {
    Normal,
    Stop,
}

/// Faults the supervisor must hear about. The first sensor fault is latched
/// until `reset`; `Slack` is a condition, reported while it lasts: latching it
/// would hold the reel after the user came close or let go, and the robot
/// would then drag them on a cable that no longer pays out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TetherFault {
    /// Load-cell reading bit-identical for `stuck_samples` inner ticks while in range.
    StuckLoadCell,
    /// Load-cell reading NaN or infinite.
    NanReading,
    /// Encoder cable length non-finite, outside the travel, or jumping faster than the reel can move.
    EncoderFault,
    /// Force ≈ 0 for `slack_time_s` while NORMAL: the user let go or the
    /// cable is slack. Not latched: it clears when the force returns.
    Slack,
}

/// PI gains and fault thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TetherGains {
    /// Proportional gain, (rad/s)/N.
    pub kp_radps_per_n: f64,
    /// Integral gain, (rad/s)/(N·s).
    pub ki_radps_per_ns: f64,
    /// Force below which the cable counts as slack, newtons.
    pub slack_force_n: f64,
    /// Time below `slack_force_n` before `Slack` is raised, seconds.
    pub slack_time_s: f64,
    /// Identical consecutive in-range load-cell samples that mean "stuck".
    pub stuck_samples: u32,
    /// In STOP, the force above which the hold slips (the reel pays out), N.
    pub hold_force_max_n: f64,
}

impl Default for TetherGains {
    /// Tuned on the model of `model::tether` (force/reel-speed gain k_e·r = 3 N/rad):
    /// crossover ≈ 12 rad/s, below the 20 rad/s reel lag, PI zero at 5 rad/s.
    fn default() -> Self {
        Self {
            kp_radps_per_n: 4.0,
            ki_radps_per_ns: 20.0,
            slack_force_n: 0.5,
            slack_time_s: 1.0,
            stuck_samples: 50,
            hold_force_max_n: 7.0,
        }
    }
}

/// The hardware seen by the controller: read the sensors, command the reel for one
/// inner period (the simulator advances its tether physics there).
pub trait TetherIo {
    fn read(&mut self) -> TetherReading;
    fn command(&mut self, omega_ref_radps: f64, dt_s: f64);
}

/// What one outer tick reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TetherStatus {
    /// Last reel speed command, rad/s.
    pub omega_ref_radps: f64,
    /// Last load-cell reading, newtons (NaN if the sensor gave NaN).
    pub force_n: f64,
    /// Last encoder cable length, metres.
    pub cable_length_m: f64,
    /// Cable paid out to the end of its travel (docs/design.md §4.14 T5 trigger).
    pub at_full_travel: bool,
    pub fault: Option<TetherFault>,
}

/// PI force controller with fault latch.
#[derive(Debug, Clone, PartialEq)]
pub struct TetherController {
    params: TetherParams,
    gains: TetherGains,
    integral_ns: f64,
    fault: Option<TetherFault>,
    last_force_n: Option<f64>,
    same_force_count: u32,
    slack_time_s: f64,
    /// The cable has been slack for `slack_time_s` (not latched).
    slack: bool,
    last_length_m: Option<f64>,
    last_omega_radps: f64,
}

impl TetherController {
    pub fn new(params: TetherParams, gains: TetherGains) -> Self {
        Self {
            params,
            gains,
            integral_ns: 0.0,
            fault: None,
            last_force_n: None,
            same_force_count: 0,
            slack_time_s: 0.0,
            slack: false,
            last_length_m: None,
            last_omega_radps: 0.0,
        }
    }

    /// Clears the fault latch and the loop state (after a technician's check).
    pub fn reset(&mut self) {
        *self = Self::new(self.params, self.gains);
    }

    /// The latched sensor fault, else `Slack` while the cable is slack.
    pub fn fault(&self) -> Option<TetherFault> {
        self.fault.or(self.slack.then_some(TetherFault::Slack))
    }

    /// Inner ticks per outer period (0.1 s / 0.01 s = 10); at least one.
    fn inner_ticks(&self, outer_period_s: f64) -> u32 {
        let n = (outer_period_s / self.params.inner_period_s).round();
        if n.is_finite() && n >= 1.0 {
            n.min(10_000.0) as u32
        } else {
            1
        }
    }

    /// One outer period (`outer_period_s`, 0.1 s): runs the inner loop against `io`.
    pub fn step(
        &mut self,
        mode: TetherMode,
        f_ref_n: f64,
        outer_period_s: f64,
        io: &mut impl TetherIo,
    ) -> TetherStatus {
        let dt = self.params.inner_period_s;
        let mut last = TetherReading {
            force_n: f64::NAN,
            cable_length_m: f64::NAN,
        };
        let mut omega = 0.0;
        for _ in 0..self.inner_ticks(outer_period_s) {
            last = io.read();
            omega = self.inner_step(mode, f_ref_n, &last);
            io.command(omega, dt);
        }
        TetherStatus {
            omega_ref_radps: omega,
            force_n: last.force_n,
            cable_length_m: last.cable_length_m,
            at_full_travel: last.cable_length_m >= self.params.cable_max_m - 1e-3,
            fault: self.fault.or(self.slack.then_some(TetherFault::Slack)),
        }
    }

    /// One inner period: fault checks, then the PI law. Returns ω_ref (rad/s; > 0 reels in).
    pub fn inner_step(&mut self, mode: TetherMode, f_ref_n: f64, reading: &TetherReading) -> f64 {
        self.detect_faults(mode, reading);
        if self.fault.is_none()
            && mode == TetherMode::Stop
            && reading.force_n > self.gains.hold_force_max_n
        {
            // A hold that slips: when the user is pushed or steps away from
            // a standing robot, the reel pays out above the hold limit
            // instead of letting the force climb with the cable's stretch
            // (docs/tether.md). Proportional only; the integrator is kept.
            let omega = (self.gains.kp_radps_per_n
                * (self.gains.hold_force_max_n - reading.force_n))
                .max(-self.params.reel_speed_max_radps);
            let at_max = reading.cable_length_m >= self.params.cable_max_m - 1e-3;
            let omega = if at_max { 0.0 } else { omega };
            self.last_omega_radps = omega;
            return omega;
        }
        if self.fault.is_some() || mode == TetherMode::Stop {
            // Hold the cable length; in STOP the integrator is kept for a smooth restart.
            if self.fault.is_some() {
                self.integral_ns = 0.0;
            }
            self.last_omega_radps = 0.0;
            return 0.0;
        }
        let p = &self.params;
        let dt = p.inner_period_s;
        let f_ref = if f_ref_n.is_finite() {
            f_ref_n.clamp(0.0, p.load_cell_max_n)
        } else {
            0.0
        };
        let error_n = f_ref - reading.force_n;
        let omega_max = p.reel_speed_max_radps;
        let at_min = reading.cable_length_m <= p.cable_min_m + 1e-3;
        let at_max = reading.cable_length_m >= p.cable_max_m - 1e-3;
        // Anti-windup at the ends of travel: the integrator keeps no memory of
        // a reel direction the winch cannot move in (cable all in: no reel-in
        // demand; all out: no pay-out demand). Else, after the user had come
        // up to the robot, the stored reel-in demand would hold the reel while
        // the robot drew away, until the force error outweighed it (docs/tether.md).
        if at_min {
            self.integral_ns = self.integral_ns.min(0.0);
        }
        if at_max {
            self.integral_ns = self.integral_ns.max(0.0);
        }
        // A slack cable is taken up by the proportional part alone (k_p · F_ref,
        // 0.4 m/s with the defaults), with the integrator cleared: integrating
        // the whole reference while the cable hangs loose would reel in at full
        // speed and hit the handle with it when the cable comes taut, and a
        // pay-out memory kept from before would cancel the take-up and leave
        // the cable slack for good.
        let slack = reading.force_n < self.gains.slack_force_n;
        if slack {
            self.integral_ns = 0.0;
        }
        let candidate = self.integral_ns + error_n * dt;
        let unsat = self.gains.kp_radps_per_n * error_n + self.gains.ki_radps_per_ns * candidate;
        // Reeling in (ω > 0) is impossible at the lower end of travel, paying out at the upper end.
        let blocked = (unsat > 0.0 && at_min) || (unsat < 0.0 && at_max);
        let saturated = unsat.abs() > omega_max;
        // Conditional integration: stop integrating when the output cannot
        // follow, unless the error drives the output back from its limit.
        let unwinding = error_n * unsat < 0.0;
        if !slack && (!(blocked || saturated) || unwinding) {
            self.integral_ns = candidate;
        }
        let omega = if blocked {
            0.0
        } else {
            unsat.clamp(-omega_max, omega_max)
        };
        self.last_omega_radps = omega;
        omega
    }

    fn detect_faults(&mut self, mode: TetherMode, reading: &TetherReading) {
        if self.fault.is_some() {
            return;
        }
        let p = &self.params;
        let dt = p.inner_period_s;
        let force = reading.force_n;
        let length = reading.cable_length_m;
        if !force.is_finite() {
            self.fault = Some(TetherFault::NanReading);
            return;
        }
        let max_jump_m = 2.0 * p.reel_radius_m * p.reel_speed_max_radps * dt + 0.01;
        let jumped = self
            .last_length_m
            .is_some_and(|l| (length - l).abs() > max_jump_m);
        if !length.is_finite()
            || length < p.cable_min_m - 0.05
            || length > p.cable_max_m + 0.05
            || jumped
        {
            self.fault = Some(TetherFault::EncoderFault);
            return;
        }
        self.last_length_m = Some(length);
        // A live load cell is noisy: exact repeats inside its range mean a frozen ADC.
        let in_range = force > 0.0 && force < p.load_cell_max_n;
        if in_range && self.last_force_n == Some(force) {
            self.same_force_count += 1;
        } else {
            self.same_force_count = 0;
        }
        self.last_force_n = Some(force);
        if self.same_force_count + 1 >= self.gains.stuck_samples {
            self.fault = Some(TetherFault::StuckLoadCell);
            return;
        }
        if mode == TetherMode::Normal && force < self.gains.slack_force_n {
            self.slack_time_s += dt;
        } else {
            self.slack_time_s = 0.0;
        }
        self.slack = self.slack_time_s >= self.gains.slack_time_s - 1e-9;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    fn reading(force_n: f64, cable_length_m: f64) -> TetherReading {
        TetherReading {
            force_n,
            cable_length_m,
        }
    }

    #[test]
    fn pi_sign_and_limits() {
        let mut c = TetherController::new(TetherParams::default(), TetherGains::default());
        // Force below reference: reel in (ω > 0), P part = kp·e = 4·3 plus one I step.
        let w = c.inner_step(TetherMode::Normal, 5.0, &reading(2.0, 1.0));
        assert!((w - (4.0 * 3.0 + 20.0 * 3.0 * 0.01)).abs() < 1e-12);
        // At the lower travel end, reeling in is blocked and the integrator frozen.
        let mut c = TetherController::new(TetherParams::default(), TetherGains::default());
        assert_eq!(
            c.inner_step(TetherMode::Normal, 5.0, &reading(2.0, 0.0)),
            0.0
        );
        assert_eq!(c.integral_ns, 0.0);
        // STOP holds the length.
        assert_eq!(c.inner_step(TetherMode::Stop, 5.0, &reading(2.1, 0.0)), 0.0);
    }

    #[test]
    fn saturation_stops_integration() {
        let mut c = TetherController::new(TetherParams::default(), TetherGains::default());
        for i in 0..100 {
            // Large error keeps the output at ω_max; vary slightly to avoid "stuck".
            let w = c.inner_step(
                TetherMode::Normal,
                40.0,
                &reading(1.0 + 1e-3 * f64::from(i), 1.0),
            );
            assert_eq!(w, 100.0);
        }
        assert_eq!(c.integral_ns, 0.0);
    }

    proptest::proptest! {
        #[test]
        fn output_always_finite_and_bounded(
            readings in proptest::collection::vec((proptest::num::f64::ANY, proptest::num::f64::ANY), 1..200),
            f_ref in proptest::num::f64::ANY, stop in proptest::bool::ANY,
        ) {
            let mut c = TetherController::new(TetherParams::default(), TetherGains::default());
            let mode = if stop { TetherMode::Stop } else { TetherMode::Normal };
            for (force_n, cable_length_m) in readings {
                let w = c.inner_step(mode, f_ref, &reading(force_n, cable_length_m));
                proptest::prop_assert!(w.is_finite() && w.abs() <= 100.0);
            }
        }
    }
}
