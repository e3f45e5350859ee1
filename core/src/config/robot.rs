//! The robot file `missions/robots/<name>.toml` (docs/design.md §3 "Robot", §4.1–§4.4, §4.14).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The robot: geometry, sensors, model, controller, tether and limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Robot name. Example: `name = "yape"`
    pub name: String,
    /// Mass, kilograms (paper: 40 kg). Example: `mass_kg = 40.0`
    pub mass_kg: f64,
    /// Footprint rectangle, centred on the wheel axle. Example: `[footprint]`
    pub footprint: Footprint,
    /// LiDAR mount and beams. Example: `[lidar]`
    pub lidar: Lidar,
    /// Longitudinal speed model (docs/design.md §4.1). Example: `[model]`
    pub model: Model,
    /// Distance controller weights and designed gains (docs/design.md §4.2–§4.3). Example: `[controller]`
    pub controller: Controller,
    /// Smart-tether constants (docs/design.md §4.4). Example: `[tether]`
    pub tether: Tether,
    /// Motion limits. Example: `[limits]`
    pub limits: Limits,
}

/// The robot's footprint, a rectangle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    /// Length along the heading, metres. Example: `length_m = 0.6`
    pub length_m: f64,
    /// Width across the heading, metres. Example: `width_m = 0.6`
    pub width_m: f64,
}

/// The 16-beam LiDAR (RoboSense RS16) and where it sits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Lidar {
    /// Forward offset from the axle centre, metres. Example: `x_m = 0.0`
    pub x_m: f64,
    /// Height of the optical centre above the ground, metres. Example: `z_m = 1.0`
    pub z_m: f64,
    /// Mount pitch, degrees, positive nose down. Example: `pitch_deg = 0.0`
    pub pitch_deg: f64,
    /// Number of lasers. Example: `lasers = 16`
    pub lasers: u32,
    /// Lowest laser elevation, degrees. Example: `min_elevation_deg = -15.0`
    pub min_elevation_deg: f64,
    /// Highest laser elevation, degrees. Example: `max_elevation_deg = 15.0`
    pub max_elevation_deg: f64,
    /// Columns per rotation. Example: `columns = 1800`
    pub columns: u32,
    /// Maximum range, metres. Example: `max_range_m = 30.0`
    pub max_range_m: f64,
    /// Range noise, one sigma, metres. Example: `range_noise_m = 0.02`
    pub range_noise_m: f64,
}

/// One transfer function F(s) = (1 + T s)/(1 + α s + β s²) from v_ref to v.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TransferFunction {
    /// Zero coefficient T, seconds (negative: non-minimum phase). Example: `zero_s = -0.3423`
    pub zero_s: f64,
    /// First-order denominator coefficient α, seconds. Example: `alpha_s = 2.3728`
    pub alpha_s: f64,
    /// Second-order denominator coefficient β, seconds squared. Example: `beta_s2 = 0.9681`
    pub beta_s2: f64,
}

/// The switching longitudinal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Control period, seconds (paper: 0.1 s). Example: `ts_s = 0.1`
    pub ts_s: f64,
    /// Accelerating mode. Example: `acc = { zero_s = -0.3423, alpha_s = 2.3728, beta_s2 = 0.9681 }`
    pub acc: TransferFunction,
    /// Decelerating mode. Example: `dec = { zero_s = -0.4255, alpha_s = 0.6187, beta_s2 = 0.2059 }`
    pub dec: TransferFunction,
}

/// Distance controller: which one, the H2 weights and the gains designed from them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    /// Controller 1 (no integrator) or 2 (with anti-windup integrator). Example: `kind = 2`
    pub kind: u8,
    /// Diagonal of the state weight Q for x = [v_ref, p, v, a]. Example: `q_diag = [1.0, 10.0, 1.0, 0.1]`
    pub q_diag: [f64; 4],
    /// Input weight R. Example: `r = 1.0`
    pub r: f64,
    /// Designed state-feedback gains K = [k1, k2, k3, k4] (`budde design --write`). Example: `k = [-1.2, -0.9, -1.5, -0.4]`
    pub k: [f64; 4],
    /// Integral gain of Controller 2; must be negative (docs/design.md §4.3). Example: `k5 = -0.1`
    pub k5: f64,
    /// SHA-256 of the model and weights the gains were designed from. Example: `model_sha256 = "3f5a…"`
    pub model_sha256: String,
}

/// Smart-tether constants (docs/design.md §4.4, §4.14).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tether {
    /// Elastic cable stiffness, N/m. Example: `stiffness_n_per_m = 150.0`
    pub stiffness_n_per_m: f64,
    /// Elastic cable rest length, metres. Example: `rest_length_m = 0.5`
    pub rest_length_m: f64,
    /// Winch travel (cable paid out), metres. Example: `travel_m = 2.5`
    pub travel_m: f64,
    /// Load cell full scale, newtons (5 kg). Example: `load_cell_max_n = 49.0`
    pub load_cell_max_n: f64,
    /// Inner force loop period, seconds. Example: `inner_period_s = 0.01`
    pub inner_period_s: f64,
}

/// Motion limits of the robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Highest speed while guiding, m/s (paper: 1.5). Example: `speed_max_mps = 1.5`
    pub speed_max_mps: f64,
    /// Highest yaw rate, rad/s. Example: `yaw_rate_max_rps = 1.0`
    pub yaw_rate_max_rps: f64,
    /// Highest acceleration, m/s². Example: `accel_max_mps2 = 0.8`
    pub accel_max_mps2: f64,
    /// Highest deceleration, m/s² (positive). Example: `decel_max_mps2 = 1.2`
    pub decel_max_mps2: f64,
    /// Highest yaw acceleration, rad/s². Example: `yaw_accel_max_rps2 = 2.0`
    pub yaw_accel_max_rps2: f64,
}

impl From<TransferFunction> for crate::model::TransferFunction {
    fn from(t: TransferFunction) -> Self {
        crate::model::TransferFunction {
            zero_s: t.zero_s,
            alpha_s: t.alpha_s,
            beta_s2: t.beta_s2,
        }
    }
}

impl Robot {
    /// The switching longitudinal model of this robot (docs/design.md §4.1).
    pub fn longitudinal_model(&self) -> crate::model::LongitudinalModel {
        crate::model::LongitudinalModel {
            acc: self.model.acc.into(),
            dec: self.model.dec.into(),
        }
    }

    /// The H2 design weights stored with the gains.
    pub fn weights(&self) -> crate::control::Weights {
        crate::control::Weights {
            q_diag: self.controller.q_diag,
            r: self.controller.r,
        }
    }

    /// The hash the stored gains must carry to match this file's model and weights.
    pub fn expected_model_sha256(&self) -> String {
        crate::control::model_sha256(&self.longitudinal_model(), &self.weights(), self.model.ts_s)
    }
}
