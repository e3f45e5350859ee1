//! Robot–user distance controllers of docs/design.md §4.3 (the paper's Controllers 1 and 2):
//! implicit-Euler forms of u = +K(x − x°), x° = [v_VI, p_VI + d0, v_VI, a_VI], that
//! output the speed reference v_ref each period; Controller 2 adds an anti-windup
//! integral of the distance error.

use serde::{Deserialize, Serialize};

/// Bad controller parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("gain {name} = {value} is not finite")]
    NonFiniteGain { name: &'static str, value: f64 },
    #[error("k5 = {0} must be negative (same sign as k2, docs/design.md §4.3)")]
    NonNegativeK5(f64),
    #[error("1 − k1·Ts = {0} must be positive (implicit-Euler denominator)")]
    BadK1(f64),
    #[error("period ts_s = {0} must be finite and > 0")]
    BadPeriod(f64),
    #[error("v_max_mps = {0} must be finite and > 0")]
    BadSpeedCap(f64),
}

/// K = [k1, k2, k3, k4] (u = +K(x − x°)) and the integral gain k5 of Controller 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DistanceGains {
    pub k: [f64; 4],
    pub k5: f64,
}

impl DistanceGains {
    /// Robust H2 gains for the paper's model at Ts = 0.1 s with the default weights
    /// Q = diag(1, 10, 1, 0.1), R = 1 (`h2::design`, trace 2000.03, spectral radii
    /// 0.968 acc / 0.967 dec, certified). A test with `--features lmi` re-designs
    /// and compares. k5 = −0.3 minimizes the worst spectral radius of the loop
    /// augmented with the integrator over both modes (0.983 acc / 0.986 dec, scanned
    /// over −0.02…−2; beyond ≈ −1 the accelerating mode goes unstable). The clamp
    /// v_MAX/(3|k5|) bounds the integral term |k5|·i to v_MAX/3 whatever k5 is.
    pub const DEFAULT: Self = Self {
        k: [
            -6.627_198_191_340_792,
            -2.579_023_106_954_845,
            -3.741_790_407_936_039,
            -1.870_884_121_600_701,
        ],
        k5: -0.3,
    };

    /// Validated gains.
    pub fn new(k: [f64; 4], k5: f64) -> Result<Self, ControlError> {
        let g = Self { k, k5 };
        g.validate()?;
        Ok(g)
    }

    pub fn validate(&self) -> Result<(), ControlError> {
        const NAMES: [&str; 4] = ["k1", "k2", "k3", "k4"];
        for (name, value) in NAMES.iter().zip(self.k) {
            if !value.is_finite() {
                return Err(ControlError::NonFiniteGain { name, value });
            }
        }
        if !self.k5.is_finite() {
            return Err(ControlError::NonFiniteGain {
                name: "k5",
                value: self.k5,
            });
        }
        if self.k5 >= 0.0 {
            return Err(ControlError::NonNegativeK5(self.k5));
        }
        Ok(())
    }
}

impl Default for DistanceGains {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Controller 1 (state feedback) or Controller 2 (plus integral action; default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ControllerKind {
    One,
    #[default]
    Two,
}

/// One tick's measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceInput {
    /// Robot–user distance d = p − p_VI, metres (robot ahead: positive).
    pub d_m: f64,
    /// Reference distance d0, metres.
    pub d0_m: f64,
    /// Robot speed v, m/s.
    pub v_robot_mps: f64,
    /// User speed estimate v_VI, m/s; `None` when the tracker has none this tick.
    pub v_user_mps: Option<f64>,
}

/// Values of the previous tick used by the difference equation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Memory {
    v_ref_mps: f64,
    v_user_mps: f64,
    v_robot_mps: f64,
}

/// The distance controller: a pure function of its state and the inputs.
///
/// Missing user speed (`None` or non-finite): the last v_VI is held and the
/// integrator is frozen for that tick (the error is less trustworthy, and winding
/// up on it would be worse than pausing); before any estimate v_VI = 0 (a standing
/// user, the cautious guess). Non-finite d, d0 or v: the tick is rejected, the
/// state is unchanged and the previous v_ref is returned (0 before the first tick);
/// the supervisor decides on stopping. v_ref is not bounded here (§4.3: the
/// velocity selector saturates it).
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceController {
    gains: DistanceGains,
    kind: ControllerKind,
    ts_s: f64,
    v_max_mps: f64,
    integral_ms: f64,
    last_user_mps: Option<f64>,
    memory: Option<Memory>,
}

impl DistanceController {
    pub fn new(
        gains: DistanceGains,
        kind: ControllerKind,
        ts_s: f64,
        v_max_mps: f64,
    ) -> Result<Self, ControlError> {
        gains.validate()?;
        if !(ts_s.is_finite() && ts_s > 0.0) {
            return Err(ControlError::BadPeriod(ts_s));
        }
        if !(v_max_mps.is_finite() && v_max_mps > 0.0) {
            return Err(ControlError::BadSpeedCap(v_max_mps));
        }
        let denom = 1.0 - gains.k[0] * ts_s;
        if denom <= 0.0 {
            return Err(ControlError::BadK1(denom));
        }
        Ok(Self {
            gains,
            kind,
            ts_s,
            v_max_mps,
            integral_ms: 0.0,
            last_user_mps: None,
            memory: None,
        })
    }

    /// Forgets the history (e.g. when guiding restarts).
    pub fn reset(&mut self) {
        self.integral_ms = 0.0;
        self.last_user_mps = None;
        self.memory = None;
    }

    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// Integrator state i_k, metre·seconds.
    pub fn integral_ms(&self) -> f64 {
        self.integral_ms
    }

    /// Anti-windup bound v_MAX/(3|k5|) (a tuning knob, see docs/design.md §4.3 notes).
    pub fn integral_limit_ms(&self) -> f64 {
        self.v_max_mps / (3.0 * self.gains.k5.abs())
    }

    /// One control period: returns v_ref,k.
    pub fn step(&mut self, input: &DistanceInput) -> f64 {
        if !(input.d_m.is_finite() && input.d0_m.is_finite() && input.v_robot_mps.is_finite()) {
            return self.memory.map_or(0.0, |m| m.v_ref_mps);
        }
        let fresh_user = input.v_user_mps.filter(|v| v.is_finite());
        let v_user = fresh_user.or(self.last_user_mps).unwrap_or(0.0);
        let v = input.v_robot_mps;
        // First tick: a bumpless start, as if the robot had been following its own
        // speed (v_ref,k−1 = v) with no derivative kick.
        let prev = self.memory.unwrap_or(Memory {
            v_ref_mps: v,
            v_user_mps: v_user,
            v_robot_mps: v,
        });
        let [k1, k2, k3, k4] = self.gains.k;
        let ts = self.ts_s;
        let error_m = input.d_m - input.d0_m;
        let mut bracket =
            (prev.v_ref_mps - prev.v_user_mps) + k2 * ts * error_m + (k3 * ts + k4) * (v - v_user)
                - k4 * (prev.v_robot_mps - prev.v_user_mps);
        if self.kind == ControllerKind::Two {
            bracket += self.gains.k5 * ts * self.integral_ms;
            if fresh_user.is_some() {
                let limit = self.integral_limit_ms();
                self.integral_ms = (self.integral_ms + ts * error_m).clamp(-limit, limit);
            }
        }
        let v_ref = v_user + bracket / (1.0 - k1 * ts);
        // Finite inputs and validated gains keep v_ref finite unless the inputs are
        // astronomically large; never let a non-finite value into the state.
        if !v_ref.is_finite() {
            return prev.v_ref_mps;
        }
        if fresh_user.is_some() {
            self.last_user_mps = fresh_user;
        }
        self.memory = Some(Memory {
            v_ref_mps: v_ref,
            v_user_mps: v_user,
            v_robot_mps: v,
        });
        v_ref
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;
    use crate::model::{DiscreteModels, LongitudinalModel};
    use nalgebra::SMatrix;

    fn ctl(kind: ControllerKind) -> DistanceController {
        DistanceController::new(DistanceGains::DEFAULT, kind, 0.1, 1.5).unwrap()
    }

    #[test]
    fn validation() {
        assert_eq!(
            DistanceGains::new([-1.0; 4], 0.5),
            Err(ControlError::NonNegativeK5(0.5))
        );
        assert!(DistanceGains::new([f64::NAN, 0.0, 0.0, 0.0], -1.0).is_err());
        let g = DistanceGains {
            k: [20.0, -1.0, -1.0, -1.0],
            k5: -1.0,
        };
        assert!(matches!(
            DistanceController::new(g, ControllerKind::One, 0.1, 1.5),
            Err(ControlError::BadK1(_))
        ));
        assert!(
            DistanceController::new(DistanceGains::DEFAULT, ControllerKind::Two, 0.0, 1.5).is_err()
        );
    }

    #[test]
    fn matches_hand_computed_difference_equation() {
        // Two ticks evaluated by hand from the docs/design.md §4.3 formula.
        let mut c = ctl(ControllerKind::Two);
        let [k1, k2, k3, k4] = DistanceGains::DEFAULT.k;
        let k5 = DistanceGains::DEFAULT.k5;
        let ts = 0.1;
        let in0 = DistanceInput {
            d_m: 2.0,
            d0_m: 1.5,
            v_robot_mps: 0.4,
            v_user_mps: Some(0.5),
        };
        let out0 = c.step(&in0);
        // Tick 0: v_ref,−1 = v_−1 = 0.4, v_VI,−1 = 0.5, i_0 = 0.
        let b0 = (0.4 - 0.5) + k2 * ts * 0.5 + (k3 * ts + k4) * (0.4 - 0.5) - k4 * (0.4 - 0.5);
        let exp0 = 0.5 + b0 / (1.0 - k1 * ts);
        assert!((out0 - exp0).abs() < 1e-12);
        let in1 = DistanceInput {
            d_m: 1.9,
            d0_m: 1.5,
            v_robot_mps: 0.6,
            v_user_mps: Some(0.55),
        };
        let out1 = c.step(&in1);
        let i1 = ts * 0.5;
        let b1 = (exp0 - 0.5) + k2 * ts * 0.4 + (k3 * ts + k4) * (0.6 - 0.55) - k4 * (0.4 - 0.5)
            + k5 * ts * i1;
        let exp1 = 0.55 + b1 / (1.0 - k1 * ts);
        assert!((out1 - exp1).abs() < 1e-12, "{out1} vs {exp1}");
    }

    #[test]
    fn missing_user_holds_speed_and_freezes_integrator() {
        let mut c = ctl(ControllerKind::Two);
        let with = DistanceInput {
            d_m: 2.5,
            d0_m: 1.5,
            v_robot_mps: 0.5,
            v_user_mps: Some(0.8),
        };
        c.step(&with);
        c.step(&with);
        let i_before = c.integral_ms();
        let mut twin = c.clone();
        let without = DistanceInput {
            v_user_mps: None,
            ..with
        };
        let out_missing = c.step(&without);
        assert_eq!(c.integral_ms(), i_before, "integrator frozen");
        // Holding v_VI = 0.8 means the output equals a tick where 0.8 was measured,
        // except for the integrator update that tick would have made (after use).
        let out_held = twin.step(&with);
        assert_eq!(out_missing, out_held);
        assert!(twin.integral_ms() > i_before);
        // Non-finite distance: state untouched, last v_ref returned.
        let snapshot = c.clone();
        let out_nan = c.step(&DistanceInput {
            d_m: f64::NAN,
            ..with
        });
        assert_eq!(out_nan, out_missing);
        assert_eq!(c, snapshot);
    }

    #[test]
    fn anti_windup_clamps_integrator() {
        let mut c = ctl(ControllerKind::Two);
        let far = DistanceInput {
            d_m: 10.0,
            d0_m: 1.5,
            v_robot_mps: 0.0,
            v_user_mps: Some(0.0),
        };
        for _ in 0..1000 {
            c.step(&far);
        }
        // Closed form of the bound: 1.5 / (3 · 0.3) = 5/3 m·s.
        assert!((c.integral_ms() - 5.0 / 3.0).abs() < 1e-12);
        c.reset();
        assert_eq!(c.integral_ms(), 0.0);
    }

    #[test]
    fn default_gains_with_integrator_stable_in_both_modes() {
        // Augmented discrete loop [x; i]: u = K x + k5 i, i⁺ = i + Ts p (error coordinates).
        let dm = DiscreteModels::from_model(&LongitudinalModel::paper(), 0.1).unwrap();
        let g = DistanceGains::DEFAULT;
        for m in [dm.acc, dm.dec] {
            let mut a = SMatrix::<f64, 5, 5>::zeros();
            let k = nalgebra::RowVector4::from(g.k);
            a.fixed_view_mut::<4, 4>(0, 0).copy_from(&(m.a + m.b * k));
            a.fixed_view_mut::<4, 1>(0, 4).copy_from(&(m.b * g.k5));
            a[(4, 1)] = 0.1;
            a[(4, 4)] = 1.0;
            let rho = a
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            assert!(rho < 1.0, "augmented spectral radius {rho}");
        }
    }

    proptest::proptest! {
        #[test]
        fn never_nan_for_finite_inputs(
            d in -50.0..50.0f64, d0 in 0.0..5.0f64, v in -3.0..3.0f64,
            vu in proptest::option::of(-3.0..3.0f64), kind_two in proptest::bool::ANY,
            ticks in 1usize..50,
        ) {
            let kind = if kind_two { ControllerKind::Two } else { ControllerKind::One };
            let mut c = ctl(kind);
            for i in 0..ticks {
                let scale = 1.0 + i as f64 * 0.01;
                let out = c.step(&DistanceInput { d_m: d * scale, d0_m: d0, v_robot_mps: v, v_user_mps: vu });
                proptest::prop_assert!(out.is_finite());
            }
        }
    }
}
