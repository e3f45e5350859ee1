//! User-track selection (docs/design.md §4.6, ROI and d0 from §4.14; paper §"Target
//! tracking"): tracks inside a region of interest behind the robot are
//! candidates; the selected one is the candidate closest to the point d0
//! behind the robot along its heading.
//!
//! Additions to the paper's rule, so that a person walking beside the user
//! does not steal the selection:
//! - **Hysteresis**: the current user track is kept while it is a candidate and
//!   its distance to the d0 point is at most `switch_margin_m` worse than the
//!   best candidate's.
//! - **First scan**: a tentative track measured this tick counts as a candidate
//!   (with lower confidence), so a standing user is usable immediately.
//! - **Re-acquisition**: when the current track leaves the ROI or dies, for
//!   `reacquire_window_ticks` only candidates within `reacquire_radius_m` of the
//!   user's last position (robot frame) are taken, so the robot does not latch
//!   onto a bystander while the user is occluded; after the window the plain
//!   rule applies again, as on start-up.

use serde::{Deserialize, Serialize};

use super::tracker::Track;
use crate::geom::{Pose2, Vec2};

/// The user ROI in the robot frame (x forward): a rectangle behind the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UserRoi {
    /// Nearest edge behind the robot centre, m. Example: `0.3`.
    pub min_behind_m: f64,
    /// Farthest edge behind the robot centre, m. Example: `4.0`.
    pub max_behind_m: f64,
    /// Half width to each side, m. Example: `1.5`.
    pub half_width_m: f64,
}

impl Default for UserRoi {
    fn default() -> Self {
        Self {
            min_behind_m: 0.3,
            max_behind_m: 4.0,
            half_width_m: 1.5,
        }
    }
}

impl UserRoi {
    /// Whether a point in the robot frame lies in the ROI.
    pub fn contains(&self, robot_local: Vec2) -> bool {
        let behind_m = -robot_local.x;
        behind_m >= self.min_behind_m
            && behind_m <= self.max_behind_m
            && robot_local.y.abs() <= self.half_width_m
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UserSelectorParams {
    /// Reference distance behind the robot, m (profile: 1.5 blind, 1.3 low vision). Example: `1.5`.
    pub d0_m: f64,
    pub roi: UserRoi,
    /// How much closer to the d0 point another candidate must be to take over, m. Example: `0.5`.
    pub switch_margin_m: f64,
    /// Time constant of the low-pass filter on the user's acceleration, s. Example: `0.3`.
    pub accel_tau_s: f64,
    /// Whether tentative tracks measured this tick may be selected (needed for the first scan). Example: `true`.
    pub select_tentative: bool,
    /// After losing the user, only candidates this close to their last position (robot frame) are taken, m. Example: `0.6`.
    pub reacquire_radius_m: f64,
    /// How long the re-acquisition restriction lasts, ticks. Example: `20` (2 s, longer than T5's 1 s).
    pub reacquire_window_ticks: u32,
}

impl Default for UserSelectorParams {
    fn default() -> Self {
        Self {
            d0_m: 1.5,
            roi: UserRoi::default(),
            // Neighbours walk 0.7–1.0 m to the side; the user may drift ~0.5 m
            // from the d0 point; a margin of 0.5 m covers the drift.
            switch_margin_m: 0.5,
            accel_tau_s: 0.3,
            select_tentative: true,
            reacquire_radius_m: 0.6,
            reacquire_window_ticks: 20,
        }
    }
}

/// The selected user, as the distance controller needs it (p_VI, v_VI, a_VI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UserEstimate {
    pub track_id: u64,
    /// Map frame, m.
    pub position: Vec2,
    /// Along the robot heading; positive = user behind the robot, m.
    pub distance_m: f64,
    /// Lateral offset in the robot frame; positive = to the robot's left, m.
    pub lateral_m: f64,
    /// User velocity projected on the robot heading, m/s.
    pub speed_along_mps: f64,
    /// Low-pass filtered derivative of `speed_along_mps`, m/s².
    pub accel_along_mps2: f64,
    /// Heuristic in [0, 1]: confirmed (1) or tentative (0.5), divided by
    /// (1 + misses), times exp(−σ_pos / 0.5 m).
    pub confidence: f64,
}

/// Stateful user selector (keeps the current user id and the acceleration filter).
#[derive(Debug, Clone)]
pub struct UserSelector {
    params: UserSelectorParams,
    current_id: Option<u64>,
    /// Robot-frame position of the user when last selected.
    last_user_local: Option<Vec2>,
    prev_speed_along_mps: Option<f64>,
    accel_along_mps2: f64,
    ticks_since_seen: u32,
}

impl UserSelector {
    pub fn new(params: UserSelectorParams) -> Self {
        Self {
            params,
            current_id: None,
            last_user_local: None,
            prev_speed_along_mps: None,
            accel_along_mps2: 0.0,
            ticks_since_seen: 0,
        }
    }

    /// Id of the track selected on the last call.
    pub fn current_id(&self) -> Option<u64> {
        self.current_id
    }

    /// Ticks since the selected user track was last measured (0 = this tick).
    /// Counts up while nothing is selected or the selected track only coasts;
    /// the supervisor's "user track lost" (T5) is `ticks_since_seen · Ts ≥ 1 s`.
    pub fn ticks_since_seen(&self) -> u32 {
        self.ticks_since_seen
    }

    /// Selects the user among `tracks` given the robot pose in the map frame.
    pub fn select(&mut self, tracks: &[Track], robot: &Pose2, dt_s: f64) -> Option<UserEstimate> {
        let estimate = self.select_inner(tracks, robot, dt_s);
        match &estimate {
            Some(_)
                if tracks
                    .iter()
                    .any(|t| Some(t.id) == self.current_id && t.is_measured()) =>
            {
                self.ticks_since_seen = 0;
            }
            _ => self.ticks_since_seen = self.ticks_since_seen.saturating_add(1),
        }
        estimate
    }

    fn select_inner(&mut self, tracks: &[Track], robot: &Pose2, dt_s: f64) -> Option<UserEstimate> {
        let pose_ok = robot.x_m.is_finite() && robot.y_m.is_finite() && robot.yaw_rad.is_finite();
        if !pose_ok {
            self.reset();
            return None;
        }
        let target = Vec2::new(-self.params.d0_m, 0.0);
        // (cost to the d0 point, track); iteration in id order keeps ties deterministic.
        let mut candidates: Vec<(f64, &Track)> = tracks
            .iter()
            .filter(|t| t.confirmed || (self.params.select_tentative && t.is_measured()))
            .filter(|t| t.position.x.is_finite() && t.position.y.is_finite())
            .filter_map(|t| {
                let local = robot.inverse_transform_point(t.position);
                self.params
                    .roi
                    .contains(local)
                    .then(|| ((local - target).norm(), t))
            })
            .collect();
        let current_is_candidate = candidates
            .iter()
            .any(|(_, t)| Some(t.id) == self.current_id);
        if let (Some(_), Some(last)) = (self.current_id, self.last_user_local)
            && !current_is_candidate
            && self.ticks_since_seen < self.params.reacquire_window_ticks
        {
            candidates.retain(|(_, t)| {
                (robot.inverse_transform_point(t.position) - last).norm()
                    <= self.params.reacquire_radius_m
            });
        }
        let best = candidates
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)))?;
        let kept = self.current_id.and_then(|id| {
            candidates
                .iter()
                .find(|(cost, t)| t.id == id && *cost <= best.0 + self.params.switch_margin_m)
        });
        let (_, chosen) = kept.unwrap_or(best);
        let chosen: &Track = chosen;

        if self.current_id != Some(chosen.id) {
            // A new person: the old speed history says nothing about them.
            self.prev_speed_along_mps = None;
            self.accel_along_mps2 = 0.0;
        }
        self.current_id = Some(chosen.id);
        self.last_user_local = Some(robot.inverse_transform_point(chosen.position));

        let heading = Vec2::new(robot.yaw_rad.cos(), robot.yaw_rad.sin());
        let local = robot.inverse_transform_point(chosen.position);
        let speed_along_mps = chosen.velocity.dot(&heading);
        if let Some(prev) = self.prev_speed_along_mps
            && dt_s.is_finite()
            && dt_s > 0.0
        {
            let raw = (speed_along_mps - prev) / dt_s;
            let alpha = dt_s / (self.params.accel_tau_s.max(0.0) + dt_s);
            self.accel_along_mps2 += alpha * (raw - self.accel_along_mps2);
        }
        self.prev_speed_along_mps = Some(speed_along_mps);

        Some(UserEstimate {
            track_id: chosen.id,
            position: chosen.position,
            distance_m: -local.x,
            lateral_m: local.y,
            speed_along_mps,
            accel_along_mps2: self.accel_along_mps2,
            confidence: confidence(chosen),
        })
    }

    fn reset(&mut self) {
        self.current_id = None;
        self.last_user_local = None;
        self.prev_speed_along_mps = None;
        self.accel_along_mps2 = 0.0;
    }
}

fn confidence(t: &Track) -> f64 {
    let base = if t.confirmed { 1.0 } else { 0.5 };
    let sigma_pos_m = (0.5 * (t.covariance[(0, 0)] + t.covariance[(1, 1)]))
        .max(0.0)
        .sqrt();
    let c = base / (1.0 + f64::from(t.misses)) * (-sigma_pos_m / 0.5).exp();
    if c.is_finite() {
        c.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
mod tests {
    use super::*;
    use crate::tracking::{Detection, Tracker, TrackerParams};

    fn tracks_at(points: &[Vec2], ticks: usize) -> Tracker {
        let mut tr = Tracker::new(TrackerParams::default());
        let dets: Vec<Detection> = points.iter().map(|p| Detection::person_at(*p)).collect();
        for _ in 0..ticks {
            tr.update(&dets, 0.1);
        }
        tr
    }

    #[test]
    fn roi_bounds() {
        let roi = UserRoi::default();
        assert!(roi.contains(Vec2::new(-0.3, 1.5)));
        assert!(roi.contains(Vec2::new(-4.0, -1.5)));
        assert!(!roi.contains(Vec2::new(-0.29, 0.0)));
        assert!(!roi.contains(Vec2::new(-4.01, 0.0)));
        assert!(!roi.contains(Vec2::new(-1.0, 1.51)));
        assert!(!roi.contains(Vec2::new(1.0, 0.0)));
    }

    /// Robot at (5, 5) heading +y: "behind" is −y in the map frame. Closed-form
    /// distance and lateral offset, tolerance 1e-9.
    #[test]
    fn picks_closest_to_d0_point_in_rotated_frame() {
        let robot = Pose2::new(5.0, 5.0, std::f64::consts::FRAC_PI_2);
        // Person A 1.6 m behind, person B 1.0 m behind and 0.8 m to the side,
        // person C in front (outside the ROI), D behind but 2 m to the side.
        let pts = [
            Vec2::new(5.0, 3.4),
            Vec2::new(5.8, 4.0),
            Vec2::new(5.0, 6.5),
            Vec2::new(3.0, 3.5),
        ];
        let tr = tracks_at(&pts, 3);
        let mut sel = UserSelector::new(UserSelectorParams::default());
        let est = sel.select(tr.tracks(), &robot, 0.1).unwrap();
        assert_eq!(est.track_id, tr.tracks()[0].id);
        assert!((est.distance_m - 1.6).abs() < 1e-9);
        assert!(est.lateral_m.abs() < 1e-9);
        assert_eq!(sel.ticks_since_seen(), 0);
        assert!(est.confidence > 0.5 && est.confidence <= 1.0);
    }

    #[test]
    fn first_scan_selects_tentative_track() {
        let tr = tracks_at(&[Vec2::new(-1.5, 0.0)], 1);
        assert!(!tr.tracks()[0].confirmed);
        let mut sel = UserSelector::new(UserSelectorParams::default());
        let est = sel.select(tr.tracks(), &Pose2::default(), 0.1).unwrap();
        assert!((est.distance_m - 1.5).abs() < 1e-9);
        assert!(est.confidence <= 0.5);
        let mut strict = UserSelector::new(UserSelectorParams {
            select_tentative: false,
            ..UserSelectorParams::default()
        });
        assert!(strict.select(tr.tracks(), &Pose2::default(), 0.1).is_none());
        assert_eq!(strict.ticks_since_seen(), 1);
    }

    /// The user drifts 0.4 m off the d0 point while a neighbour sits nearer it:
    /// hysteresis keeps the user; beyond the margin the neighbour takes over.
    #[test]
    fn hysteresis_keeps_current_user() {
        let robot = Pose2::default();
        let mut sel = UserSelector::new(UserSelectorParams::default());
        let tr = tracks_at(&[Vec2::new(-1.5, 0.0), Vec2::new(-1.5, 0.9)], 3);
        let user_id = sel.select(tr.tracks(), &robot, 0.1).unwrap().track_id;
        // User now 0.6 m from the d0 point, neighbour 0.2 m: 0.4 < 0.5 margin.
        let tr = tracks_at(&[Vec2::new(-2.1, 0.0), Vec2::new(-1.5, 0.2)], 3);
        assert_eq!(
            sel.select(tr.tracks(), &robot, 0.1).unwrap().track_id,
            user_id
        );
        // User 1.0 m off, neighbour 0.2 m: 0.8 > 0.5, switch.
        let tr = tracks_at(&[Vec2::new(-2.5, 0.0), Vec2::new(-1.5, 0.2)], 3);
        assert_ne!(
            sel.select(tr.tracks(), &robot, 0.1).unwrap().track_id,
            user_id
        );
    }

    /// Speed along the heading and its filtered derivative for a user
    /// accelerating at 0.5 m/s² (noise-free): after 4 s the low-pass filter has
    /// settled; tolerance 0.05 m/s² (filter and Kalman lag).
    #[test]
    fn speed_and_accel_along_heading() {
        let mut tr = Tracker::new(TrackerParams::default());
        let mut sel = UserSelector::new(UserSelectorParams::default());
        let mut est = None;
        for k in 0..40 {
            let t = 0.1 * k as f64;
            let x = 0.25 * t * t; // user along +x, a = 0.5 m/s²
            let robot = Pose2::new(x + 1.5, 0.0, 0.0);
            tr.update(&[Detection::person_at(Vec2::new(x, 0.0))], 0.1);
            est = sel.select(tr.tracks(), &robot, 0.1);
        }
        let est = est.unwrap();
        // In steady state the CV filter's velocity lags by a constant, so the
        // derivative still converges to the true acceleration.
        assert!(
            (est.accel_along_mps2 - 0.5).abs() < 0.05,
            "{}",
            est.accel_along_mps2
        );
        // Projection of the track velocity on the heading (+x here), exact.
        assert!((est.speed_along_mps - tr.tracks()[0].velocity.x).abs() < 1e-12);
        // Versus the true 1.95 m/s: the constant-velocity model lags by about
        // a·0.36 s ≈ 0.18 m/s under constant acceleration; allow 0.25 m/s.
        assert!(
            (est.speed_along_mps - 0.5 * 3.9).abs() < 0.25,
            "{}",
            est.speed_along_mps
        );
    }

    #[test]
    fn hostile_pose_gives_none_and_reacquires() {
        let tr = tracks_at(&[Vec2::new(-1.5, 0.0)], 3);
        let mut sel = UserSelector::new(UserSelectorParams::default());
        assert!(
            sel.select(tr.tracks(), &Pose2::new(f64::NAN, 0.0, 0.0), 0.1)
                .is_none()
        );
        assert!(sel.select(&[], &Pose2::default(), 0.1).is_none());
        assert_eq!(sel.ticks_since_seen(), 2);
        assert!(
            sel.select(tr.tracks(), &Pose2::default(), f64::NAN)
                .is_some()
        );
        assert_eq!(sel.ticks_since_seen(), 0);
    }
}
