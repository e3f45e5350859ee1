//! Closed-loop distance scenarios on the switching plant (docs/design.md §4.3, §5) and the
//! step-response metrics reported for them (settling time, overshoot, RMS error).
//! Shared by the tests in `core/tests/control_closed_loop.rs` and the README table.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use super::distance::{
    ControlError, ControllerKind, DistanceController, DistanceGains, DistanceInput,
};
use crate::model::{LongitudinalModel, ModelError, SwitchingPlant};

/// A user walking a straight line behind the robot, with a d0 schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceScenario {
    pub duration_s: f64,
    pub ts_s: f64,
    /// (start time s, d0 m), sorted by time; d0 holds until the next entry.
    pub d0_steps: Vec<(f64, f64)>,
    /// (time s, user speed m/s) knots, linearly interpolated, held after the last.
    pub user_speed_knots: Vec<(f64, f64)>,
    /// White noise on the user-speed estimate, m/s (σ per tick).
    pub speed_noise_sigma_mps: f64,
    /// Constant bias on the user-speed estimate, m/s.
    pub speed_bias_mps: f64,
    pub seed: u64,
    /// Robot–user distance at t = 0 (robot moving at the user's speed), m.
    pub initial_d_m: f64,
}

/// Sampled signals, one entry per control tick (values at the start of the tick).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trace {
    pub t_s: Vec<f64>,
    pub d_m: Vec<f64>,
    pub d0_m: Vec<f64>,
    pub v_robot_mps: Vec<f64>,
    pub v_user_mps: Vec<f64>,
    pub v_ref_mps: Vec<f64>,
}

/// Step-response figures for one segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepMetrics {
    /// Time after the step until |y − target| stays within 2% of the step size; None if never.
    pub settling_time_s: Option<f64>,
    /// Largest excursion past the target, percent of the step size.
    pub overshoot_pct: f64,
    /// RMS of y − target over the segment, in y's unit.
    pub rms_error: f64,
}

fn piecewise_constant(steps: &[(f64, f64)], t: f64) -> f64 {
    steps
        .iter()
        .take_while(|(t0, _)| *t0 <= t + 1e-12)
        .last()
        .or(steps.first())
        .map_or(0.0, |(_, v)| *v)
}

fn piecewise_linear(knots: &[(f64, f64)], t: f64) -> f64 {
    let Some(first) = knots.first() else {
        return 0.0;
    };
    if t <= first.0 {
        return first.1;
    }
    for w in knots.windows(2) {
        let ((t0, v0), (t1, v1)) = (w[0], w[1]);
        if t <= t1 {
            let span = t1 - t0;
            return if span > 0.0 {
                v0 + (v1 - v0) * (t - t0) / span
            } else {
                v1
            };
        }
    }
    knots.last().map_or(0.0, |k| k.1)
}

/// Runs `controller` against the paper's switching plant for the scenario.
pub fn simulate(
    scenario: &DistanceScenario,
    model: &LongitudinalModel,
    controller: &mut DistanceController,
) -> Result<Trace, ModelError> {
    let ts = scenario.ts_s;
    if !(ts.is_finite() && ts > 0.0) {
        return Err(ModelError::BadPeriod(ts));
    }
    let mut plant = SwitchingPlant::new(model)?;
    let v0 = piecewise_linear(&scenario.user_speed_knots, 0.0);
    plant.set_state(nalgebra::Vector4::new(v0, scenario.initial_d_m, v0, 0.0));
    let mut rng = ChaCha8Rng::seed_from_u64(scenario.seed);
    let sigma = scenario.speed_noise_sigma_mps.max(0.0);
    let mut user_p_m = 0.0;
    let mut trace = Trace::default();
    // Tick count is a finite, non-negative duration over a positive period.
    let ticks = (scenario.duration_s / ts).round().max(0.0) as u64;
    for k in 0..ticks {
        let t = k as f64 * ts;
        let v_user = piecewise_linear(&scenario.user_speed_knots, t);
        let d0 = piecewise_constant(&scenario.d0_steps, t);
        let d = plant.position_m() - user_p_m;
        let noise: f64 = StandardNormal.sample(&mut rng);
        let estimate = v_user + scenario.speed_bias_mps + sigma * noise;
        let v_ref = controller.step(&DistanceInput {
            d_m: d,
            d0_m: d0,
            v_robot_mps: plant.speed_mps(),
            v_user_mps: Some(estimate),
        });
        trace.t_s.push(t);
        trace.d_m.push(d);
        trace.d0_m.push(d0);
        trace.v_robot_mps.push(plant.speed_mps());
        trace.v_user_mps.push(v_user);
        trace.v_ref_mps.push(v_ref);
        plant.step_v_ref(v_ref, ts);
        // Trapezoid: exact for the piecewise-linear speed when knots sit on ticks.
        user_p_m += 0.5 * (v_user + piecewise_linear(&scenario.user_speed_knots, t + ts)) * ts;
    }
    Ok(trace)
}

/// Metrics of `y` over samples with t in [t_start, t_end) for a step from `y_start`
/// to `y_target` at `t_start`.
pub fn step_metrics(
    t_s: &[f64],
    y: &[f64],
    y_start: f64,
    y_target: f64,
    t_start: f64,
    t_end: f64,
) -> StepMetrics {
    let step = y_target - y_start;
    let band = 0.02 * step.abs();
    let mut settling_time_s = None;
    let mut max_over = 0.0_f64;
    let mut sum_sq = 0.0;
    let mut n = 0_u32;
    for (&t, &v) in t_s.iter().zip(y) {
        if t < t_start || t >= t_end {
            continue;
        }
        let err = v - y_target;
        sum_sq += err * err;
        n += 1;
        if step != 0.0 {
            max_over = max_over.max(err * step.signum());
        }
        if err.abs() > band {
            settling_time_s = None;
        } else if settling_time_s.is_none() {
            settling_time_s = Some(t - t_start);
        }
    }
    StepMetrics {
        settling_time_s,
        overshoot_pct: if step != 0.0 {
            100.0 * max_over / step.abs()
        } else {
            0.0
        },
        rms_error: if n > 0 {
            (sum_sq / f64::from(n)).sqrt()
        } else {
            0.0
        },
    }
}

impl DistanceScenario {
    /// Test (a): user standing, d0 1.5 → 2.5 → 1.5 m every 20 s, the last value held
    /// 40 s more to show the steady state.
    pub fn d0_steps_standing_user(ts_s: f64) -> Self {
        Self {
            duration_s: 80.0,
            ts_s,
            d0_steps: vec![(0.0, 1.5), (20.0, 2.5), (40.0, 1.5)],
            user_speed_knots: vec![(0.0, 0.0)],
            speed_noise_sigma_mps: 0.0,
            speed_bias_mps: 0.0,
            seed: 1,
            initial_d_m: 1.5,
        }
    }

    /// Test (b): user at 0.5 m/s speeds up to 1.0 m/s over 5 s from t = 20 s; speed
    /// estimate with white noise σ = 0.05 m/s (seed 7).
    pub fn walking_user_noisy_estimate(ts_s: f64) -> Self {
        Self {
            duration_s: 60.0,
            ts_s,
            d0_steps: vec![(0.0, 1.5)],
            user_speed_knots: vec![(0.0, 0.5), (20.0, 0.5), (25.0, 1.0)],
            speed_noise_sigma_mps: 0.05,
            speed_bias_mps: 0.0,
            seed: 7,
            initial_d_m: 1.5,
        }
    }

    /// Test (c): user at 0.8 m/s, speed estimate biased by +0.1 m/s.
    pub fn biased_estimate(ts_s: f64) -> Self {
        Self {
            duration_s: 120.0,
            ts_s,
            d0_steps: vec![(0.0, 1.5)],
            user_speed_knots: vec![(0.0, 0.8)],
            speed_noise_sigma_mps: 0.0,
            speed_bias_mps: 0.1,
            seed: 3,
            initial_d_m: 1.5,
        }
    }
}

/// One row of the README's controller table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportRow {
    pub scenario: &'static str,
    pub controller: ControllerKind,
    pub metrics: StepMetrics,
    /// Largest |d − d0| over the run, metres.
    pub max_abs_error_m: f64,
    /// Mean d − d0 over the last 20 s, metres (steady-state error).
    pub final_error_m: f64,
}

/// Runs tests (a)–(c) for both controllers with `gains` on the paper's model.
/// For (a) the metrics are those of the final 2.5 → 1.5 m step (t = 40…80 s); for
/// (b) and (c) they are of d around d0 over the whole run.
pub fn controller_report(
    gains: DistanceGains,
    ts_s: f64,
    v_max_mps: f64,
) -> Result<Vec<ReportRow>, ReportError> {
    let model = LongitudinalModel::paper();
    let scenarios = [
        (
            "a: d0 steps, user standing",
            DistanceScenario::d0_steps_standing_user(ts_s),
        ),
        (
            "b: walking user, noisy speed",
            DistanceScenario::walking_user_noisy_estimate(ts_s),
        ),
        (
            "c: biased speed estimate",
            DistanceScenario::biased_estimate(ts_s),
        ),
    ];
    let mut rows = Vec::new();
    for (name, scenario) in &scenarios {
        for kind in [ControllerKind::One, ControllerKind::Two] {
            let mut c = DistanceController::new(gains, kind, ts_s, v_max_mps)?;
            let tr = simulate(scenario, &model, &mut c)?;
            let (from, t0) = if scenario.d0_steps.len() > 1 {
                (2.5, 40.0)
            } else {
                (1.5, 0.0)
            };
            let metrics = step_metrics(&tr.t_s, &tr.d_m, from, 1.5, t0, scenario.duration_s);
            let errors: Vec<f64> = tr.d_m.iter().zip(&tr.d0_m).map(|(d, d0)| d - d0).collect();
            let tail: Vec<f64> = tr
                .t_s
                .iter()
                .zip(&errors)
                .filter(|(t, _)| **t >= scenario.duration_s - 20.0)
                .map(|(_, e)| *e)
                .collect();
            rows.push(ReportRow {
                scenario: name,
                controller: kind,
                metrics,
                max_abs_error_m: errors.iter().fold(0.0, |m, e| m.max(e.abs())),
                final_error_m: tail.iter().sum::<f64>() / tail.len().max(1) as f64,
            });
        }
    }
    Ok(rows)
}

/// Why the report could not be produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Control(#[from] ControlError),
    #[error(transparent)]
    Model(#[from] ModelError),
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_first_order_response() {
        // y = 1 − e^{−t/τ}, τ = 1 s: 2% settling at τ·ln 50 = 3.912 s (within one
        // 0.01 s sample), no overshoot; RMS over [0, 40) from the closed form
        // sqrt(τ/2 · (1 − e^{−80}) / 40) = 0.1118 (1e-3 with the 0.01 s rectangle rule).
        let t: Vec<f64> = (0..4000).map(|k| f64::from(k) * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
        let m = step_metrics(&t, &y, 0.0, 1.0, 0.0, 40.0);
        let ts = m.settling_time_s.unwrap();
        assert!((ts - 50f64.ln()).abs() <= 0.01, "{ts}");
        assert_eq!(m.overshoot_pct, 0.0);
        assert!(
            (m.rms_error - (0.5f64 / 40.0).sqrt()).abs() < 1e-3,
            "{}",
            m.rms_error
        );
        // An underdamped response overshoots: y = 1 − e^{−t}(cos 3t) peaks above 1.
        let y2: Vec<f64> = t
            .iter()
            .map(|t| 1.0 - (-t).exp() * (3.0 * t).cos())
            .collect();
        assert!(step_metrics(&t, &y2, 0.0, 1.0, 0.0, 40.0).overshoot_pct > 10.0);
    }

    #[test]
    fn schedules_interpolate() {
        let knots = [(0.0, 0.5), (10.0, 1.0)];
        assert_eq!(piecewise_linear(&knots, 5.0), 0.75);
        assert_eq!(piecewise_linear(&knots, 20.0), 1.0);
        let steps = [(0.0, 1.5), (20.0, 2.5)];
        assert_eq!(piecewise_constant(&steps, 19.9), 1.5);
        assert_eq!(piecewise_constant(&steps, 20.0), 2.5);
    }
}
