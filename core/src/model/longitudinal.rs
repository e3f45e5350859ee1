//! Longitudinal model of the robot (docs/design.md §4.1): the speed v answers the reference
//! v_ref through F_i(s) = (1 + T_i s)/(1 + α_i s + β_i s²), one transfer function
//! while accelerating and one while decelerating. State x = [v_ref, p, v, a],
//! input u = a_ref = dv_ref/dt.

use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

/// Errors for model coefficients or sampling periods that cannot describe a plant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("model coefficient {name} = {value} is not finite")]
    NonFinite { name: &'static str, value: f64 },
    #[error("beta_s2 = {0} must be > 0 (second-order denominator)")]
    NonPositiveBeta(f64),
    #[error("sampling period ts_s = {0} must be finite and > 0")]
    BadPeriod(f64),
}

/// F(s) = (1 + T s)/(1 + α s + β s²); `zero_s` is T (negative: non-minimum phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TransferFunction {
    /// T_i, seconds (e.g. -0.3423).
    pub zero_s: f64,
    /// α_i, seconds.
    pub alpha_s: f64,
    /// β_i, seconds squared.
    pub beta_s2: f64,
}

impl TransferFunction {
    /// Checks the coefficients describe a proper second-order system.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (name, value) in [
            ("zero_s", self.zero_s),
            ("alpha_s", self.alpha_s),
            ("beta_s2", self.beta_s2),
        ] {
            if !value.is_finite() {
                return Err(ModelError::NonFinite { name, value });
            }
        }
        if self.beta_s2 <= 0.0 {
            return Err(ModelError::NonPositiveBeta(self.beta_s2));
        }
        Ok(())
    }
}

/// The two identified modes of the robot's speed response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LongitudinalModel {
    /// Used while v_ref > v (accelerating).
    pub acc: TransferFunction,
    /// Used otherwise (decelerating).
    pub dec: TransferFunction,
}

impl LongitudinalModel {
    /// The paper's identified models (docs/design.md §4.1).
    pub const fn paper() -> Self {
        Self {
            acc: TransferFunction {
                zero_s: -0.3423,
                alpha_s: 2.3728,
                beta_s2: 0.9681,
            },
            dec: TransferFunction {
                zero_s: -0.4255,
                alpha_s: 0.6187,
                beta_s2: 0.2059,
            },
        }
    }

    pub fn validate(&self) -> Result<(), ModelError> {
        self.acc.validate()?;
        self.dec.validate()
    }
}

impl Default for LongitudinalModel {
    fn default() -> Self {
        Self::paper()
    }
}

/// Continuous state-space (A, B) of one mode: dv_ref = u, dp = v, dv = a,
/// da = (−α a − v + v_ref + T u)/β. Caller validates `tf` (β > 0).
pub fn continuous(tf: &TransferFunction) -> (Matrix4<f64>, Vector4<f64>) {
    let inv_beta = 1.0 / tf.beta_s2;
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0,      0.0, 0.0,       0.0,
        0.0,      0.0, 1.0,       0.0,
        0.0,      0.0, 0.0,       1.0,
        inv_beta, 0.0, -inv_beta, -tf.alpha_s * inv_beta,
    );
    let b = Vector4::new(1.0, 0.0, 0.0, tf.zero_s * inv_beta);
    (a, b)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failing unwrap is a failing test
mod tests {
    use super::*;

    #[test]
    fn paper_values_and_validation() {
        let m = LongitudinalModel::paper();
        assert!(m.validate().is_ok());
        assert_eq!(m.acc.zero_s, -0.3423);
        let mut bad = m;
        bad.dec.beta_s2 = 0.0;
        assert_eq!(bad.validate(), Err(ModelError::NonPositiveBeta(0.0)));
        bad.dec.beta_s2 = f64::NAN;
        assert!(matches!(bad.validate(), Err(ModelError::NonFinite { .. })));
    }

    #[test]
    fn dc_gain_is_one() {
        // Closed form: F(0) = 1, so a constant v_ref = 1 has equilibrium v = 1, a = 0.
        let (a, _) = continuous(&LongitudinalModel::paper().acc);
        let x = Vector4::new(1.0, 0.0, 1.0, 0.0);
        let dx = a * x;
        assert!(dx[3].abs() < 1e-15, "da at equilibrium = {}", dx[3]);
    }
}
