//! Switching longitudinal plant for the simulator and closed-loop tests (docs/design.md §4.1,
//! §5): the continuous dynamics of the active mode (acc while v_ref > v, else dec)
//! integrated with RK4 on a fine internal step, input a_ref held over each sub-step.

use nalgebra::{Matrix4, Vector4};

use super::longitudinal::{LongitudinalModel, ModelError, continuous};

/// Which transfer function drives the speed right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantMode {
    Accelerating,
    Decelerating,
}

/// Continuous switching plant with state x = [v_ref, p, v, a].
#[derive(Debug, Clone)]
pub struct SwitchingPlant {
    acc: (Matrix4<f64>, Vector4<f64>),
    dec: (Matrix4<f64>, Vector4<f64>),
    state: Vector4<f64>,
    internal_step_s: f64,
}

impl SwitchingPlant {
    /// Default internal step: 1 ms RK4 (the fastest pole, ~0.2 s, is well resolved).
    pub const DEFAULT_INTERNAL_STEP_S: f64 = 1e-3;

    /// Plant at rest at position 0.
    pub fn new(model: &LongitudinalModel) -> Result<Self, ModelError> {
        model.validate()?;
        Ok(Self {
            acc: continuous(&model.acc),
            dec: continuous(&model.dec),
            state: Vector4::zeros(),
            internal_step_s: Self::DEFAULT_INTERNAL_STEP_S,
        })
    }

    /// Sets the full state [v_ref, p, v, a].
    pub fn set_state(&mut self, state: Vector4<f64>) {
        self.state = state;
    }

    pub fn state(&self) -> Vector4<f64> {
        self.state
    }
    pub fn v_ref_mps(&self) -> f64 {
        self.state[0]
    }
    pub fn position_m(&self) -> f64 {
        self.state[1]
    }
    pub fn speed_mps(&self) -> f64 {
        self.state[2]
    }
    pub fn accel_mps2(&self) -> f64 {
        self.state[3]
    }

    /// Mode rule of docs/design.md §4.1: accelerating while v_ref > v.
    pub fn mode(&self) -> PlantMode {
        if self.state[0] > self.state[2] {
            PlantMode::Accelerating
        } else {
            PlantMode::Decelerating
        }
    }

    /// Advances by `duration_s` with a_ref held; the mode is re-evaluated every sub-step.
    /// Non-finite or non-positive durations are ignored (the plant does not move).
    pub fn step_a_ref(&mut self, a_ref_mps2: f64, duration_s: f64) {
        if !(duration_s.is_finite() && duration_s > 0.0 && a_ref_mps2.is_finite()) {
            return;
        }
        // ceil of a finite positive ratio; at least one sub-step.
        let n = (duration_s / self.internal_step_s).ceil().max(1.0) as u64;
        let h = duration_s / n as f64;
        for _ in 0..n {
            let (a, b) = match self.mode() {
                PlantMode::Accelerating => self.acc,
                PlantMode::Decelerating => self.dec,
            };
            let f = |x: &Vector4<f64>| a * x + b * a_ref_mps2;
            let x = self.state;
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (h / 2.0)));
            let k3 = f(&(x + k2 * (h / 2.0)));
            let k4 = f(&(x + k3 * h));
            self.state = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
    }

    /// Applies a speed reference computed by a controller: v_ref ramps linearly from
    /// its current value to `v_ref_mps` over `period_s` (a_ref held, the ZOH the
    /// discrete design assumes), so a step in v_ref never becomes an impulse in a.
    pub fn step_v_ref(&mut self, v_ref_mps: f64, period_s: f64) {
        if !(period_s.is_finite() && period_s > 0.0 && v_ref_mps.is_finite()) {
            return;
        }
        let a_ref = (v_ref_mps - self.state[0]) / period_s;
        self.step_a_ref(a_ref, period_s);
        // Remove round-off so v_ref lands exactly on the commanded value.
        self.state[0] = v_ref_mps;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;
    use crate::model::discretize::DiscreteModels;

    #[test]
    fn single_mode_matches_zoh_discretization() {
        // While the mode does not switch, 1 ms RK4 must match x⁺ = A_d x + B_d u (1e-9).
        let model = LongitudinalModel::paper();
        let dm = DiscreteModels::from_model(&model, 0.1).unwrap();
        let mut plant = SwitchingPlant::new(&model).unwrap();
        // v_ref well above v: stays in acc mode for these steps.
        let mut x = Vector4::new(1.0, 0.0, 0.0, 0.0);
        plant.set_state(x);
        for _ in 0..5 {
            plant.step_a_ref(0.2, 0.1);
            x = dm.acc.a * x + dm.acc.b * 0.2;
            assert_eq!(plant.mode(), PlantMode::Accelerating);
        }
        assert!((plant.state() - x).abs().max() < 1e-9);
    }

    #[test]
    fn step_response_settles_to_reference_with_undershoot() {
        // DC gain 1, and T < 0 gives an initial undershoot of a (non-minimum phase).
        let mut plant = SwitchingPlant::new(&LongitudinalModel::paper()).unwrap();
        plant.step_v_ref(1.0, 0.1);
        assert!(plant.accel_mps2() < 0.0, "NMP undershoot expected");
        for _ in 0..300 {
            plant.step_v_ref(1.0, 0.1);
        }
        assert!((plant.speed_mps() - 1.0).abs() < 1e-3);
        plant.step_a_ref(f64::NAN, 0.1);
        assert!(plant.state().iter().all(|v| v.is_finite()));
    }
}
