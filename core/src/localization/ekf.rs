//! Extended Kalman filter over the planar pose (x, y, yaw) (docs/design.md §4.7, upper
//! layer): prediction from wheel speed and yaw rate (IMU preferred, wheel
//! odometry as fallback), updates by the map-matched pose and by GNSS position,
//! each behind a χ² innovation gate so that outliers are rejected.

use crate::geom::{Pose2, wrap_angle};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

/// Noise model and gates of the filter.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct EkfParams {
    /// Wheel-speed noise independent of speed, m/s. Example: 0.02
    pub sigma_speed_mps: f64,
    /// Wheel-speed noise proportional to speed (slip, radius error), fraction. Example: 0.15
    pub sigma_speed_fraction: f64,
    /// Yaw-rate noise including an unmodelled gyro bias, rad/s. Example: 0.02
    pub sigma_yaw_rate_rps: f64,
    /// Speed uncertainty when odometry is missing or invalid, m/s. Example: 1.5
    pub sigma_speed_missing_mps: f64,
    /// Yaw-rate uncertainty when no yaw rate is valid, rad/s. Example: 1.0
    pub sigma_yaw_rate_missing_rps: f64,
    /// Floor on the map-match position standard deviation, m. Example: 0.03
    pub match_sigma_floor_m: f64,
    /// Floor on the map-match yaw standard deviation, rad. Example: 0.01
    pub match_sigma_floor_yaw_rad: f64,
    /// GNSS position σ per unit of HDOP (user equivalent range error), m. Example: 0.3
    pub gnss_sigma_per_hdop_m: f64,
    /// χ² gate of a 3-D pose innovation (99.9 %: 16.27). Example: 16.27
    pub gate_pose_chi2: f64,
    /// χ² gate of a 2-D position innovation (99.9 %: 13.82). Example: 13.82
    pub gate_position_chi2: f64,
}

impl Default for EkfParams {
    fn default() -> Self {
        Self {
            sigma_speed_mps: 0.02,
            sigma_speed_fraction: 0.15,
            sigma_yaw_rate_rps: 0.02,
            sigma_speed_missing_mps: 1.5,
            sigma_yaw_rate_missing_rps: 1.0,
            match_sigma_floor_m: 0.03,
            match_sigma_floor_yaw_rad: 0.01,
            gnss_sigma_per_hdop_m: 0.3,
            gate_pose_chi2: 16.27,
            gate_position_chi2: 13.82,
        }
    }
}

/// Outcome of one measurement update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UpdateOutcome {
    Accepted {
        mahalanobis_sq: f64,
    },
    Gated {
        mahalanobis_sq: f64,
    },
    /// Non-finite measurement or singular innovation covariance.
    Invalid,
}

impl UpdateOutcome {
    pub fn is_accepted(self) -> bool {
        matches!(self, Self::Accepted { .. })
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct PoseEkf {
    pub params: EkfParams,
    state: Vector3<f64>,
    covariance: Matrix3<f64>,
}

fn finite3(m: &Matrix3<f64>) -> bool {
    m.iter().all(|v| v.is_finite())
}

impl PoseEkf {
    pub fn new(params: EkfParams, pose: Pose2, covariance: Matrix3<f64>) -> Self {
        let mut ekf = Self {
            params,
            state: Vector3::zeros(),
            covariance: Matrix3::identity(),
        };
        ekf.reset(pose, covariance);
        ekf
    }

    /// Re-initialises at `pose`; non-finite inputs leave the previous state.
    pub fn reset(&mut self, pose: Pose2, covariance: Matrix3<f64>) {
        if pose.x_m.is_finite() && pose.y_m.is_finite() && pose.yaw_rad.is_finite() {
            self.state = Vector3::new(pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad));
        }
        if finite3(&covariance) {
            self.covariance = 0.5 * (covariance + covariance.transpose());
        }
    }

    pub fn pose(&self) -> Pose2 {
        Pose2::new(self.state.x, self.state.y, self.state.z)
    }

    pub fn covariance(&self) -> Matrix3<f64> {
        self.covariance
    }

    /// Motion over `dt_s`; `None` speed / yaw rate mean "unknown" (large noise, zero motion).
    pub fn predict(&mut self, dt_s: f64, speed_mps: Option<f64>, yaw_rate_rps: Option<f64>) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let p = &self.params;
        let (v, sigma_v) = match speed_mps.filter(|v| v.is_finite()) {
            Some(v) => (v, p.sigma_speed_mps + p.sigma_speed_fraction * v.abs()),
            None => (0.0, p.sigma_speed_missing_mps),
        };
        let (w, sigma_w) = match yaw_rate_rps.filter(|w| w.is_finite()) {
            Some(w) => (w, p.sigma_yaw_rate_rps),
            None => (0.0, p.sigma_yaw_rate_missing_rps),
        };
        let mid_yaw = self.state.z + 0.5 * w * dt_s;
        let (s, c) = mid_yaw.sin_cos();
        self.state += Vector3::new(v * dt_s * c, v * dt_s * s, w * dt_s);
        self.state.z = wrap_angle(self.state.z);
        let f = Matrix3::new(
            1.0,
            0.0,
            -v * dt_s * s,
            0.0,
            1.0,
            v * dt_s * c,
            0.0,
            0.0,
            1.0,
        );
        let g = nalgebra::Matrix3x2::new(c * dt_s, 0.0, s * dt_s, 0.0, 0.0, dt_s);
        let q = Matrix2::new(sigma_v * sigma_v, 0.0, 0.0, sigma_w * sigma_w);
        let next = f * self.covariance * f.transpose() + g * q * g.transpose();
        if finite3(&next) {
            self.covariance = 0.5 * (next + next.transpose());
        }
    }

    /// Update by a full pose measurement (the map match) with covariance `r`.
    pub fn update_pose(&mut self, z: Pose2, r: Matrix3<f64>) -> UpdateOutcome {
        if !(z.x_m.is_finite() && z.y_m.is_finite() && z.yaw_rad.is_finite() && finite3(&r)) {
            return UpdateOutcome::Invalid;
        }
        let p = &self.params;
        let mut r = r;
        r[(0, 0)] = r[(0, 0)].max(p.match_sigma_floor_m.powi(2));
        r[(1, 1)] = r[(1, 1)].max(p.match_sigma_floor_m.powi(2));
        r[(2, 2)] = r[(2, 2)].max(p.match_sigma_floor_yaw_rad.powi(2));
        let y = Vector3::new(
            z.x_m - self.state.x,
            z.y_m - self.state.y,
            wrap_angle(z.yaw_rad - self.state.z),
        );
        let s = self.covariance + r;
        let Some(s_inv) = s.try_inverse() else {
            return UpdateOutcome::Invalid;
        };
        let d2 = (y.transpose() * s_inv * y).x;
        if !d2.is_finite() {
            return UpdateOutcome::Invalid;
        }
        if d2 > p.gate_pose_chi2 {
            return UpdateOutcome::Gated { mahalanobis_sq: d2 };
        }
        let k = self.covariance * s_inv;
        // Joseph form keeps P symmetric positive semi-definite.
        let i_k = Matrix3::identity() - k;
        let next = i_k * self.covariance * i_k.transpose() + k * r * k.transpose();
        self.state += k * y;
        self.state.z = wrap_angle(self.state.z);
        self.covariance = 0.5 * (next + next.transpose());
        UpdateOutcome::Accepted { mahalanobis_sq: d2 }
    }

    /// Update by a position measurement (GNSS) with isotropic σ.
    pub fn update_position(&mut self, x_m: f64, y_m: f64, sigma_m: f64) -> UpdateOutcome {
        if !(x_m.is_finite() && y_m.is_finite() && sigma_m.is_finite() && sigma_m > 0.0) {
            return UpdateOutcome::Invalid;
        }
        let h = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let r = Matrix2::identity() * sigma_m * sigma_m;
        let y = Vector2::new(x_m - self.state.x, y_m - self.state.y);
        let s = h * self.covariance * h.transpose() + r;
        let Some(s_inv) = s.try_inverse() else {
            return UpdateOutcome::Invalid;
        };
        let d2 = (y.transpose() * s_inv * y).x;
        if !d2.is_finite() {
            return UpdateOutcome::Invalid;
        }
        if d2 > self.params.gate_position_chi2 {
            return UpdateOutcome::Gated { mahalanobis_sq: d2 };
        }
        let k = self.covariance * h.transpose() * s_inv;
        let i_kh = Matrix3::identity() - k * h;
        let next = i_kh * self.covariance * i_kh.transpose() + k * r * k.transpose();
        self.state += k * y;
        self.state.z = wrap_angle(self.state.z);
        self.covariance = 0.5 * (next + next.transpose());
        UpdateOutcome::Accepted { mahalanobis_sq: d2 }
    }

    /// Largest standard deviation of the position, m (√ of the larger eigenvalue).
    pub fn position_sigma_m(&self) -> f64 {
        let (a, b, c) = (
            self.covariance[(0, 0)],
            self.covariance[(0, 1)],
            self.covariance[(1, 1)],
        );
        let half_trace = 0.5 * (a + c);
        let disc = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        (half_trace + disc).max(0.0).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_and_arc_prediction_match_closed_form() {
        // Constant v, ω for 1 s in 100 steps: midpoint integration vs the exact arc, 1e-6 m.
        let mut ekf = PoseEkf::new(
            EkfParams::default(),
            Pose2::default(),
            Matrix3::identity() * 1e-6,
        );
        let (v, w) = (1.0, 0.5);
        for _ in 0..100 {
            ekf.predict(0.01, Some(v), Some(w));
        }
        let p = ekf.pose();
        let (rx, ry) = (
            v / w * (w * 1.0f64).sin(),
            v / w * (1.0 - (w * 1.0f64).cos()),
        );
        assert!(
            (p.x_m - rx).abs() < 1e-6 && (p.y_m - ry).abs() < 1e-6,
            "{p:?}"
        );
        assert!((p.yaw_rad - 0.5).abs() < 1e-12);
    }

    #[test]
    fn scalar_update_matches_kalman_closed_form() {
        // Prior σ² = 0.04 on x, measurement σ² = 0.01: posterior mean 0.8·z, variance 0.008.
        let mut p0 = Matrix3::identity() * 0.04;
        p0[(2, 2)] = 0.01;
        let mut ekf = PoseEkf::new(EkfParams::default(), Pose2::default(), p0);
        let out = ekf.update_position(0.1, 0.0, 0.1);
        assert!(out.is_accepted());
        assert!((ekf.pose().x_m - 0.08).abs() < 1e-12);
        assert!((ekf.covariance()[(0, 0)] - 0.008).abs() < 1e-12);
    }

    #[test]
    fn outliers_are_gated_and_nan_ignored() {
        let mut ekf = PoseEkf::new(
            EkfParams::default(),
            Pose2::default(),
            Matrix3::identity() * 0.01,
        );
        // 3 m away with σ ≈ 0.14 m total: d² ≈ 450 > 13.82.
        assert!(matches!(
            ekf.update_position(3.0, 0.0, 0.1),
            UpdateOutcome::Gated { .. }
        ));
        assert_eq!(
            ekf.update_position(f64::NAN, 0.0, 0.1),
            UpdateOutcome::Invalid
        );
        assert_eq!(
            ekf.update_pose(Pose2::new(0.0, f64::INFINITY, 0.0), Matrix3::identity()),
            UpdateOutcome::Invalid
        );
        ekf.predict(f64::NAN, Some(1.0), Some(0.0));
        ekf.predict(0.1, Some(f64::NAN), None);
        let p = ekf.pose();
        assert!(p.x_m == 0.0 && p.y_m == 0.0 && p.yaw_rad == 0.0);
        assert!(ekf.covariance().iter().all(|v| v.is_finite()));
        // Missing odometry inflates the covariance: (1.5 m/s · 0.1 s)² added along x.
        assert!(ekf.covariance()[(0, 0)] > 0.01 + 0.02);
    }

    #[test]
    fn yaw_innovation_wraps() {
        let mut ekf = PoseEkf::new(
            EkfParams::default(),
            Pose2::new(0.0, 0.0, 3.1),
            Matrix3::identity() * 0.01,
        );
        let out = ekf.update_pose(Pose2::new(0.0, 0.0, -3.1), Matrix3::identity() * 0.01);
        assert!(out.is_accepted());
        // Halfway between 3.1 and -3.1 across ±π is π, not 0.
        assert!((ekf.pose().yaw_rad.abs() - std::f64::consts::PI).abs() < 1e-3);
    }
}
