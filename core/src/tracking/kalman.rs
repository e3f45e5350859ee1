//! Constant-velocity Kalman filter for one tracked person (docs/design.md §4.6).
//!
//! State `[x, y, vx, vy]` in the map frame (m, m/s). Process noise is the
//! discrete white-noise acceleration model (Bar-Shalom, "piecewise constant
//! acceleration"): over each step the acceleration is constant with standard
//! deviation σ_a per axis. Measurements are positions with isotropic noise σ_z.

use nalgebra::{Matrix2, Matrix2x4, Matrix4, Vector2, Vector4};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::geom::Vec2;

/// Noise parameters of the constant-velocity model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KalmanParams {
    /// Standard deviation of the (per-step constant) acceleration, m/s². Example: `1.0`.
    pub accel_sigma_mps2: f64,
    /// Standard deviation of a detection's position, per axis, m. Example: `0.08`.
    pub meas_sigma_m: f64,
    /// Prior standard deviation of the velocity of a newborn track, per axis, m/s. Example: `1.0`.
    pub initial_speed_sigma_mps: f64,
}

impl Default for KalmanParams {
    fn default() -> Self {
        Self {
            // Pedestrians change pace and direction within a second or two.
            accel_sigma_mps2: 1.0,
            // Cluster centroids jitter more than raw LiDAR points (σ ≈ 0.05 m in sim).
            meas_sigma_m: 0.08,
            // A person at birth may be standing or walking at up to ~1.5 m/s.
            initial_speed_sigma_mps: 1.0,
        }
    }
}

/// Why a filter step was refused (the state is left unchanged).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum KalmanError {
    #[error("innovation covariance is singular or not finite")]
    SingularInnovation,
    #[error("measurement is not finite")]
    NonFiniteMeasurement,
}

/// Mean and covariance of one constant-velocity target.
#[derive(Debug, Clone, PartialEq)]
pub struct CvKalman {
    /// `[x_m, y_m, vx_mps, vy_mps]`.
    pub state: Vector4<f64>,
    pub covariance: Matrix4<f64>,
    params: KalmanParams,
}

/// Only the position is observed.
fn observation() -> Matrix2x4<f64> {
    Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

impl CvKalman {
    /// A track born at `position` with zero velocity and the prior velocity spread.
    pub fn new(position: Vec2, params: KalmanParams) -> Self {
        let pos_var = params.meas_sigma_m.powi(2);
        let vel_var = params.initial_speed_sigma_mps.powi(2);
        Self {
            state: Vector4::new(position.x, position.y, 0.0, 0.0),
            covariance: Matrix4::from_diagonal(&Vector4::new(pos_var, pos_var, vel_var, vel_var)),
            params,
        }
    }

    /// A filter from an explicit mean and covariance (used by tests and replays).
    pub fn from_parts(state: Vector4<f64>, covariance: Matrix4<f64>, params: KalmanParams) -> Self {
        Self {
            state,
            covariance,
            params,
        }
    }

    pub fn position(&self) -> Vec2 {
        Vec2::new(self.state[0], self.state[1])
    }

    pub fn velocity(&self) -> Vec2 {
        Vec2::new(self.state[2], self.state[3])
    }

    /// Propagates the mean and covariance by `dt_s` seconds. The caller sanitises
    /// `dt_s` (the tracker never passes a negative or non-finite step).
    pub fn predict(&mut self, dt_s: f64) {
        let f = Matrix4::new(
            1.0, 0.0, dt_s, 0.0, //
            0.0, 1.0, 0.0, dt_s, //
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0,
        );
        let q_var = self.params.accel_sigma_mps2.powi(2);
        let (dt2, dt3, dt4) = (dt_s * dt_s, dt_s.powi(3), dt_s.powi(4));
        let q = Matrix4::new(
            dt4 / 4.0,
            0.0,
            dt3 / 2.0,
            0.0, //
            0.0,
            dt4 / 4.0,
            0.0,
            dt3 / 2.0, //
            dt3 / 2.0,
            0.0,
            dt2,
            0.0, //
            0.0,
            dt3 / 2.0,
            0.0,
            dt2,
        ) * q_var;
        self.state = f * self.state;
        self.covariance = f * self.covariance * f.transpose() + q;
    }

    /// Innovation `z − Hx` and its covariance `S = HPHᵀ + R`.
    pub fn innovation(&self, z: Vec2) -> (Vector2<f64>, Matrix2<f64>) {
        let h = observation();
        let r = Matrix2::identity() * self.params.meas_sigma_m.powi(2);
        let y = Vector2::new(z.x, z.y) - h * self.state;
        let s = h * self.covariance * h.transpose() + r;
        (y, s)
    }

    /// Squared Mahalanobis distance of `z` and `ln det S` (for the association cost).
    pub fn mahalanobis_sq(&self, z: Vec2) -> Result<(f64, f64), KalmanError> {
        if !(z.x.is_finite() && z.y.is_finite()) {
            return Err(KalmanError::NonFiniteMeasurement);
        }
        let (y, s) = self.innovation(z);
        let det = s.determinant();
        let s_inv = s.try_inverse().ok_or(KalmanError::SingularInnovation)?;
        let d2 = (y.transpose() * s_inv * y)[(0, 0)];
        if !(d2.is_finite() && det > 0.0) {
            return Err(KalmanError::SingularInnovation);
        }
        Ok((d2, det.ln()))
    }

    /// Measurement update with a position `z`, in Joseph form so the covariance
    /// stays symmetric positive definite over long runs.
    pub fn update(&mut self, z: Vec2) -> Result<(), KalmanError> {
        if !(z.x.is_finite() && z.y.is_finite()) {
            return Err(KalmanError::NonFiniteMeasurement);
        }
        let h = observation();
        let r = Matrix2::identity() * self.params.meas_sigma_m.powi(2);
        let (y, s) = self.innovation(z);
        let s_inv = s.try_inverse().ok_or(KalmanError::SingularInnovation)?;
        let k = self.covariance * h.transpose() * s_inv;
        let i_kh = Matrix4::identity() - k * h;
        let state = self.state + k * y;
        let cov = i_kh * self.covariance * i_kh.transpose() + k * r * k.transpose();
        if !(state.iter().all(|v| v.is_finite()) && cov.iter().all(|v| v.is_finite())) {
            return Err(KalmanError::SingularInnovation);
        }
        self.state = state;
        // Symmetrise: rounding makes P drift from symmetry by ~1e-16 per step.
        self.covariance = (cov + cov.transpose()) * 0.5;
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// With no process noise and a vague prior, the filter's estimate after N
    /// measurements equals the batch least-squares line fit (closed form).
    #[test]
    fn matches_batch_least_squares_without_process_noise() {
        let params = KalmanParams {
            accel_sigma_mps2: 0.0,
            meas_sigma_m: 0.1,
            initial_speed_sigma_mps: 1e4,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.1).unwrap();
        let dt = 0.1;
        let (x0, v) = (2.0, 1.2);
        let n = 30;
        let zs: Vec<f64> = (0..n)
            .map(|i| x0 + v * dt * i as f64 + noise.sample(&mut rng))
            .collect();
        // Prior position σ = 1e4 m as well, so the prior weighs ~1e-10 of the data.
        let mut kf = CvKalman::from_parts(
            Vector4::new(zs[0], 0.0, 0.0, 0.0),
            Matrix4::from_diagonal(&Vector4::new(1e8, 1e8, 1e8, 1e8)),
            params,
        );
        for (i, z) in zs.iter().enumerate() {
            if i > 0 {
                kf.predict(dt);
            }
            kf.update(Vec2::new(*z, 0.0)).unwrap();
        }
        // Least squares on t_i = i·dt, evaluated at the last time.
        let ts: Vec<f64> = (0..n).map(|i| dt * i as f64).collect();
        let t_mean = ts.iter().sum::<f64>() / n as f64;
        let z_mean = zs.iter().sum::<f64>() / n as f64;
        let sxy: f64 = ts
            .iter()
            .zip(&zs)
            .map(|(t, z)| (t - t_mean) * (z - z_mean))
            .sum();
        let sxx: f64 = ts.iter().map(|t| (t - t_mean).powi(2)).sum();
        let slope = sxy / sxx;
        let at_end = z_mean + slope * (ts[n - 1] - t_mean);
        // Tolerance 1e-6: the prior's residual weight and rounding only.
        assert!(
            (kf.state[0] - at_end).abs() < 1e-6,
            "{} vs {at_end}",
            kf.state[0]
        );
        assert!(
            (kf.state[2] - slope).abs() < 1e-6,
            "{} vs {slope}",
            kf.state[2]
        );
        // Closed-form variance of the LS slope: σ²/Sxx.
        let var_slope = 0.01 / sxx;
        assert!((kf.covariance[(2, 2)] - var_slope).abs() / var_slope < 1e-6);
    }

    /// The predicted covariance matches a Monte-Carlo simulation of the model's
    /// own process (per-step constant acceleration with σ_a).
    #[test]
    fn predicted_covariance_matches_monte_carlo() {
        let params = KalmanParams {
            accel_sigma_mps2: 0.8,
            meas_sigma_m: 0.1,
            initial_speed_sigma_mps: 0.5,
        };
        let dt = 0.1;
        let steps = 20;
        let mut kf = CvKalman::new(Vec2::zeros(), params);
        for _ in 0..steps {
            kf.predict(dt);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let a_dist = Normal::new(0.0, 0.8).unwrap();
        let p0 = Normal::new(0.0, 0.1).unwrap();
        let v0 = Normal::new(0.0, 0.5).unwrap();
        let samples = 40_000;
        let (mut sxx, mut sxv, mut svv) = (0.0, 0.0, 0.0);
        for _ in 0..samples {
            let (mut x, mut v) = (p0.sample(&mut rng), v0.sample(&mut rng));
            for _ in 0..steps {
                let a = a_dist.sample(&mut rng);
                x += v * dt + 0.5 * a * dt * dt;
                v += a * dt;
            }
            sxx += x * x;
            sxv += x * v;
            svv += v * v;
        }
        let n = samples as f64;
        // Sampling error of a variance with 40k samples is ~0.7 %: allow 3 %.
        for (mc, kfv) in [
            (sxx / n, kf.covariance[(0, 0)]),
            (sxv / n, kf.covariance[(0, 2)]),
            (svv / n, kf.covariance[(2, 2)]),
        ] {
            assert!((mc - kfv).abs() / kfv < 0.03, "mc {mc} vs kf {kfv}");
        }
    }

    #[test]
    fn mahalanobis_matches_hand_computation() {
        let params = KalmanParams {
            accel_sigma_mps2: 1.0,
            meas_sigma_m: 0.1,
            initial_speed_sigma_mps: 1.0,
        };
        let kf = CvKalman::new(Vec2::new(1.0, 2.0), params);
        // P_pos = 0.01 I, R = 0.01 I → S = 0.02 I.
        let (d2, ln_det) = kf.mahalanobis_sq(Vec2::new(1.2, 1.9)).unwrap();
        let expected = (0.04 + 0.01) / 0.02;
        assert!((d2 - expected).abs() < 1e-12);
        assert!((ln_det - (0.02_f64 * 0.02).ln()).abs() < 1e-12);
    }

    #[test]
    fn rejects_non_finite_measurement_and_keeps_state() {
        let mut kf = CvKalman::new(Vec2::new(1.0, 2.0), KalmanParams::default());
        let before = kf.clone();
        assert_eq!(
            kf.update(Vec2::new(f64::NAN, 0.0)),
            Err(KalmanError::NonFiniteMeasurement)
        );
        assert_eq!(kf, before);
        assert!(kf.mahalanobis_sq(Vec2::new(f64::INFINITY, 0.0)).is_err());
    }
}
