//! The localization stage (docs/design.md §4.7): one `step` per control tick fuses wheel
//! odometry and IMU yaw rate (prediction), the map match around the prediction
//! and GNSS (updates), reports a quality and LOST (§4.14 T1/T2), and runs the
//! wide relocalization search while the quality has collapsed.

use super::LocalizationParams;
use super::ekf::{PoseEkf, UpdateOutcome};
use super::gnss::Fix;
use super::likelihood::LikelihoodField;
use super::matcher::{is_usable_point, match_points, usable_points};
use super::quality::{LostDetector, QualityMonitor, TickEvidence};
use super::relocalize::Relocalizer;
use crate::geom::{Pose2, Vec2, wrap_angle};
use nalgebra::Matrix3;

/// Odometry beyond these is a sensor fault, not motion (the robot is capped at
/// 1.5 m/s and 1 rad/s, docs/design.md §4.14): treated as missing.
const MAX_PLAUSIBLE_SPEED_MPS: f64 = 5.0;
const MAX_PLAUSIBLE_YAW_RATE_RPS: f64 = 2.0 * std::f64::consts::PI;

/// Sensor data of one tick.
#[derive(Debug, Clone, Copy)]
pub struct LocalizationInput<'a> {
    pub dt_s: f64,
    /// Wheel-odometry forward speed, m/s.
    pub odom_v_mps: f64,
    /// Wheel-odometry yaw rate, rad/s (used when the IMU's is not finite).
    pub odom_yaw_rate_rps: f64,
    pub imu_yaw_rate_rps: f64,
    /// Horizontal slice of the LiDAR's non-ground points, robot frame.
    pub scan_points: &'a [Vec2],
    /// A GNSS fix in the map frame, when one arrived this tick (none indoors).
    pub gnss: Option<Fix>,
}

/// What the stage reports each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalizationOutput {
    pub pose: Pose2,
    /// Covariance of (x_m, y_m, yaw_rad).
    pub covariance: Matrix3<f64>,
    /// In [0, 1]; the supervisor thresholds it (T1/T2).
    pub quality: f64,
    /// Quality poor for `lost_after_s` and not yet good for `good_after_s`.
    pub is_lost: bool,
    /// The wide search is running.
    pub relocalizing: bool,
    /// This tick re-initialised the filter from a relocalization hypothesis.
    pub relocalized: bool,
    /// Score of this tick's tracking match, if one was made.
    pub match_score: Option<f64>,
    pub match_outcome: Option<UpdateOutcome>,
    pub gnss_outcome: Option<UpdateOutcome>,
}

#[derive(Debug, Clone)]
pub struct Localizer {
    pub params: LocalizationParams,
    ekf: PoseEkf,
    quality: QualityMonitor,
    lost: LostDetector,
    relocalizer: Relocalizer,
    last_quality: f64,
    /// Gated but mutually consistent GNSS fixes while relocalizing: (last fix, count).
    gnss_streak: Option<(Vec2, u32)>,
}

/// Consistent gated GNSS fixes needed to re-initialise the position from GNSS.
const GNSS_REINIT_FIXES: u32 = 3;

/// Pose `b` expressed in the frame of pose `a`.
fn relative(a: Pose2, b: Pose2) -> Pose2 {
    let p = a.inverse_transform_point(b.position());
    Pose2::new(p.x, p.y, wrap_angle(b.yaw_rad - a.yaw_rad))
}

impl Localizer {
    /// Starts at a known pose (the mission's start POI).
    pub fn new(params: LocalizationParams, initial_pose: Pose2) -> Self {
        let (sxy, syaw) = (params.initial_sigma_xy_m, params.initial_sigma_yaw_rad);
        let p0 = Matrix3::from_diagonal(&nalgebra::Vector3::new(sxy * sxy, sxy * sxy, syaw * syaw));
        Self {
            ekf: PoseEkf::new(params.ekf, initial_pose, p0),
            quality: QualityMonitor::new(params.quality),
            lost: LostDetector::new(),
            relocalizer: Relocalizer::new(params.relocalize),
            last_quality: 1.0,
            gnss_streak: None,
            params,
        }
    }

    pub fn pose(&self) -> Pose2 {
        self.ekf.pose()
    }

    /// Forces a re-initialisation (e.g. an operator places the robot).
    pub fn reset(&mut self, pose: Pose2) {
        *self = Self::new(self.params, pose);
    }

    /// While lost outdoors: a run of good GNSS fixes that agree with each other
    /// but not with the filter re-initialises the position (heading kept, its
    /// variance widened; if it is wrong the matcher loses again and the sweep,
    /// now centred on the right place, fixes it).
    fn gnss_reinit(&mut self, fix: Vec2, sigma_m: f64) -> bool {
        if sigma_m > self.params.quality.gnss_sigma_good_m {
            return false;
        }
        let count = match self.gnss_streak {
            Some((last, n)) if (fix - last).norm() <= 3.0 * sigma_m + 0.5 => n + 1,
            _ => 1,
        };
        self.gnss_streak = Some((fix, count));
        if count < GNSS_REINIT_FIXES {
            return false;
        }
        let yaw = self.ekf.pose().yaw_rad;
        let yaw_var = self.ekf.covariance()[(2, 2)].max(0.3 * 0.3);
        let p = Matrix3::from_diagonal(&nalgebra::Vector3::new(
            sigma_m * sigma_m,
            sigma_m * sigma_m,
            yaw_var,
        ));
        self.ekf.reset(Pose2::new(fix.x, fix.y, yaw), p);
        self.quality.reset_evidence(self.params.quality.good_above);
        self.relocalizer.stop();
        self.gnss_streak = None;
        true
    }

    pub fn step(
        &mut self,
        input: &LocalizationInput<'_>,
        field: &LikelihoodField,
    ) -> LocalizationOutput {
        let dt_s = if input.dt_s.is_finite() && input.dt_s > 0.0 && input.dt_s <= 1.0 {
            input.dt_s
        } else {
            0.0
        };
        let speed =
            Some(input.odom_v_mps).filter(|v| v.is_finite() && v.abs() <= MAX_PLAUSIBLE_SPEED_MPS);
        let yaw_rate = [input.imu_yaw_rate_rps, input.odom_yaw_rate_rps]
            .into_iter()
            .find(|w| w.is_finite() && w.abs() <= MAX_PLAUSIBLE_YAW_RATE_RPS);
        let before = self.ekf.pose();
        self.ekf.predict(dt_s, speed, yaw_rate);
        let motion = relative(before, self.ekf.pose());

        let points = usable_points(input.scan_points, self.params.matcher.max_points);
        let n_finite = input
            .scan_points
            .iter()
            .filter(|p| is_usable_point(p))
            .count();
        let finite_point_fraction = if input.scan_points.is_empty() {
            1.0
        } else {
            n_finite as f64 / input.scan_points.len() as f64
        };
        let mut tick = TickEvidence {
            finite_point_fraction,
            is_odometry_valid: speed.is_some() && yaw_rate.is_some() && dt_s > 0.0,
            ..Default::default()
        };

        let mut relocalized = false;
        if self.relocalizer.is_active()
            && let Some(m) = self
                .relocalizer
                .step(field, &points, motion, &self.params.matcher)
        {
            // Inflate: the hypothesis is confirmed but the filter must still settle.
            self.ekf.reset(m.pose, m.covariance * 4.0);
            self.quality.reset_evidence(self.params.quality.good_above);
            relocalized = true;
        }

        let m = match_points(field, &points, self.ekf.pose(), &self.params.matcher);
        let match_score = m.map(|m| m.score);
        let match_outcome = m
            .filter(|m| m.score >= self.params.quality.score_bad)
            .map(|m| {
                let out = self.ekf.update_pose(m.pose, m.covariance);
                if out.is_accepted() {
                    tick.accepted_match_score = Some(m.score);
                }
                out
            });
        let gnss_outcome = match input.gnss.filter(|f| f.quality.is_satellite_fix()) {
            Some(f) => {
                let sigma_m = f.hdop * self.params.ekf.gnss_sigma_per_hdop_m;
                let out = self.ekf.update_position(f.x_m, f.y_m, sigma_m);
                if out.is_accepted() {
                    tick.accepted_gnss_sigma_m = Some(sigma_m);
                    self.gnss_streak = None;
                } else if matches!(out, UpdateOutcome::Gated { .. }) && self.relocalizer.is_active()
                {
                    relocalized |= self.gnss_reinit(Vec2::new(f.x_m, f.y_m), sigma_m);
                }
                Some(out)
            }
            None => None,
        };

        let tick_dt = if dt_s > 0.0 { dt_s } else { 0.1 };
        let quality = self
            .quality
            .update(tick_dt, &tick, self.ekf.position_sigma_m());
        let is_lost = self.lost.update(tick_dt, quality, &self.params.quality);
        if is_lost && quality < self.params.quality.lost_below {
            self.relocalizer.start(self.ekf.pose());
        } else if quality > self.params.quality.good_above {
            self.relocalizer.stop();
        }
        self.last_quality = quality;
        LocalizationOutput {
            pose: self.ekf.pose(),
            covariance: self.ekf.covariance(),
            quality,
            is_lost,
            relocalizing: self.relocalizer.is_active(),
            relocalized,
            match_score,
            match_outcome,
            gnss_outcome,
        }
    }
}
