//! Multi-target tracker over human-sized detections (docs/design.md §4.6): one
//! constant-velocity Kalman filter per track, χ² gating on the Mahalanobis
//! distance, optimal (Hungarian) association, tentative births confirmed after
//! `min_hits` hits, deaths after `max_misses` consecutive misses.
//!
//! No motion cue is used, so a standing person is tracked like a walking one.
//! A newborn track is tentative; user selection (`user.rs`) may pick a tentative
//! track seen this tick inside the ROI, which is how the user is usable from
//! the first scan.

use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};

use super::assignment::solve_assignment;
use super::kalman::{CvKalman, KalmanParams};
use crate::geom::Vec2;

/// One human-sized cluster from perception, in the map frame. (No serde:
/// nalgebra's `serde-serialize` feature is off in the workspace.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Footprint centre, map frame, m.
    pub position: Vec2,
    /// Footprint box size (length, width), m.
    pub extent_m: Vec2,
    /// Cluster height above ground, m.
    pub height_m: f64,
}

impl Detection {
    /// A detection of a typical adult (0.5 × 0.5 m footprint, 1.7 m tall) at `position`.
    pub fn person_at(position: Vec2) -> Self {
        Self {
            position,
            extent_m: Vec2::new(0.5, 0.5),
            height_m: 1.7,
        }
    }
}

/// Tracker tuning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackerParams {
    pub kalman: KalmanParams,
    /// Gate on the squared Mahalanobis distance (χ², 2 dof). Example: `9.21` (99 %).
    pub gate_chi2: f64,
    /// Hits needed to confirm a tentative track. Example: `2`.
    pub min_hits: u32,
    /// Consecutive misses after which a confirmed track is deleted. Example: `5` (0.5 s at 10 Hz).
    pub max_misses: u32,
    /// Consecutive misses after which a tentative track is deleted. Example: `1`
    /// (one missed scan does not kill a newborn user track and change its id).
    pub tentative_max_misses: u32,
    /// Longest step the filters are predicted over; longer gaps are clamped, m s. Example: `1.0`.
    pub max_dt_s: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            kalman: KalmanParams::default(),
            gate_chi2: 9.21,
            min_hits: 2,
            max_misses: 5,
            tentative_max_misses: 1,
            max_dt_s: 1.0,
        }
    }
}

/// One tracked person. `position`, `velocity` and `covariance` mirror the filter.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Stable id, increasing in order of birth, never reused.
    pub id: u64,
    /// Map frame, m.
    pub position: Vec2,
    /// Map frame, m/s.
    pub velocity: Vec2,
    /// Covariance of `[x, y, vx, vy]`.
    pub covariance: Matrix4<f64>,
    pub confirmed: bool,
    /// Ticks since birth (0 on the tick it is born).
    pub age: u32,
    /// Detections associated so far.
    pub hits: u32,
    /// Consecutive ticks without a detection (0 = measured this tick).
    pub misses: u32,
    /// Size of the last associated detection, m.
    pub extent_m: Vec2,
    /// Height of the last associated detection, m.
    pub height_m: f64,
    filter: CvKalman,
}

impl Track {
    fn sync(&mut self) {
        self.position = self.filter.position();
        self.velocity = self.filter.velocity();
        self.covariance = self.filter.covariance;
    }

    /// Whether a detection was associated on the latest update.
    pub fn is_measured(&self) -> bool {
        self.misses == 0
    }
}

/// How the time step of the last update was interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StepQuality {
    Nominal,
    /// `dt_s` was NaN, infinite, zero or negative: no prediction, association only.
    InvalidDt,
    /// `dt_s` exceeded `max_dt_s` and was clamped.
    ClampedDt,
}

/// What happened on the last update (for telemetry and the supervisor).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UpdateReport {
    pub step: StepQuality,
    /// The step actually used for prediction, s.
    pub dt_used_s: f64,
    /// Detections dropped because their position was not finite.
    pub rejected_detections: usize,
}

/// The multi-target tracker. Deterministic: tracks are kept sorted by id.
#[derive(Debug, Clone)]
pub struct Tracker {
    params: TrackerParams,
    tracks: Vec<Track>,
    next_id: u64,
    last_report: UpdateReport,
}

impl Tracker {
    pub fn new(params: TrackerParams) -> Self {
        Self {
            params,
            tracks: Vec::new(),
            next_id: 1,
            last_report: UpdateReport {
                step: StepQuality::Nominal,
                dt_used_s: 0.0,
                rejected_detections: 0,
            },
        }
    }

    pub fn params(&self) -> &TrackerParams {
        &self.params
    }

    /// The current tracks, tentative and confirmed, sorted by id.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    pub fn last_report(&self) -> &UpdateReport {
        &self.last_report
    }

    /// One tracking step: predict by `dt_s`, associate `detections`, update,
    /// confirm, delete and give birth. Never panics on hostile input.
    pub fn update(&mut self, detections: &[Detection], dt_s: f64) -> &[Track] {
        let (dt_used_s, step) = if !dt_s.is_finite() || dt_s <= 0.0 {
            // Time going backwards or a corrupt stamp: keep the state where it is.
            (0.0, StepQuality::InvalidDt)
        } else if dt_s > self.params.max_dt_s {
            (self.params.max_dt_s, StepQuality::ClampedDt)
        } else {
            (dt_s, StepQuality::Nominal)
        };
        for t in &mut self.tracks {
            if dt_used_s > 0.0 {
                t.filter.predict(dt_used_s);
                t.sync();
            }
        }

        let valid: Vec<&Detection> = detections
            .iter()
            .filter(|d| d.position.x.is_finite() && d.position.y.is_finite())
            .collect();
        self.last_report = UpdateReport {
            step,
            dt_used_s,
            rejected_detections: detections.len() - valid.len(),
        };

        let assigned = self.associate(&valid);
        let mut detection_used = vec![false; valid.len()];
        for (t, det_idx) in self.tracks.iter_mut().zip(&assigned) {
            let measured = match det_idx {
                Some(j) => {
                    let det = valid[*j];
                    let ok = t.filter.update(det.position).is_ok();
                    if ok {
                        detection_used[*j] = true;
                        t.extent_m = det.extent_m;
                        t.height_m = det.height_m;
                    }
                    ok
                }
                None => false,
            };
            if measured {
                t.hits = t.hits.saturating_add(1);
                t.misses = 0;
                t.confirmed |= t.hits >= self.params.min_hits;
            } else {
                t.misses = t.misses.saturating_add(1);
            }
            t.age = t.age.saturating_add(1);
            t.sync();
        }

        let (max_misses, tentative_max_misses) =
            (self.params.max_misses, self.params.tentative_max_misses);
        self.tracks.retain(|t| {
            let limit = if t.confirmed {
                max_misses
            } else {
                tentative_max_misses
            };
            t.misses <= limit
        });

        for (det, used) in valid.iter().zip(&detection_used) {
            if !used {
                self.birth(det);
            }
        }
        &self.tracks
    }

    /// Gated optimal association; returns, per track, the index into `valid`.
    fn associate(&self, valid: &[&Detection]) -> Vec<Option<usize>> {
        let (rows, cols) = (self.tracks.len(), valid.len());
        let mut costs = vec![f64::INFINITY; rows * cols];
        for (i, t) in self.tracks.iter().enumerate() {
            for (j, d) in valid.iter().enumerate() {
                if let Ok((d2, ln_det_s)) = t.filter.mahalanobis_sq(d.position)
                    && d2 <= self.params.gate_chi2
                {
                    // Negative log-likelihood (up to a constant): the ln det S
                    // term keeps coasting tracks with wide gates from winning
                    // detections that a well-localised track explains better.
                    costs[i * cols + j] = d2 + ln_det_s;
                }
            }
        }
        // Costs are finite or +∞ by construction, so the solver cannot fail; an
        // error would only mean "associate nothing this tick".
        solve_assignment(rows, cols, &costs).unwrap_or_else(|_| vec![None; rows])
    }

    fn birth(&mut self, det: &Detection) {
        let filter = CvKalman::new(det.position, self.params.kalman);
        let mut track = Track {
            id: self.next_id,
            position: det.position,
            velocity: Vec2::zeros(),
            covariance: filter.covariance,
            confirmed: self.params.min_hits <= 1,
            age: 0,
            hits: 1,
            misses: 0,
            extent_m: det.extent_m,
            height_m: det.height_m,
            filter,
        };
        track.sync();
        self.next_id += 1;
        self.tracks.push(track);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
mod tests {
    use super::*;

    fn det(x: f64, y: f64) -> Detection {
        Detection::person_at(Vec2::new(x, y))
    }

    #[test]
    fn birth_confirm_and_death() {
        let params = TrackerParams::default();
        let mut tr = Tracker::new(params);
        let t = tr.update(&[det(1.0, 0.0)], 0.1);
        assert_eq!(t.len(), 1);
        assert!(!t[0].confirmed);
        assert_eq!(t[0].id, 1);
        let t = tr.update(&[det(1.0, 0.0)], 0.1);
        assert!(t[0].confirmed && t[0].hits == 2);
        for k in 1..=params.max_misses {
            let t = tr.update(&[], 0.1);
            assert_eq!(t.len(), 1, "alive after {k} misses");
            assert_eq!(t[0].misses, k);
        }
        assert!(tr.update(&[], 0.1).is_empty());
        // Ids are never reused.
        assert_eq!(tr.update(&[det(1.0, 0.0)], 0.1)[0].id, 2);
    }

    #[test]
    fn tentative_survives_one_miss_then_dies() {
        let mut tr = Tracker::new(TrackerParams::default());
        tr.update(&[det(3.0, 3.0)], 0.1);
        assert_eq!(tr.update(&[], 0.1).len(), 1);
        assert!(tr.update(&[], 0.1).is_empty());
        // Re-hit after one miss: same id, confirmed on its second hit.
        tr.update(&[det(3.0, 3.0)], 0.1);
        tr.update(&[], 0.1);
        let t = tr.update(&[det(3.0, 3.0)], 0.1);
        assert_eq!(t.len(), 1);
        assert!(t[0].confirmed && t[0].id == 2);
    }

    /// A target at constant velocity: the estimate converges to the true
    /// velocity (tolerance 0.05 m/s after 3 s with noise-free detections).
    #[test]
    fn estimates_velocity() {
        let mut tr = Tracker::new(TrackerParams::default());
        let v = Vec2::new(1.2, -0.4);
        for k in 0..30 {
            let p = Vec2::new(0.0, 2.0) + v * (0.1 * k as f64);
            tr.update(&[det(p.x, p.y)], 0.1);
        }
        let t = &tr.tracks()[0];
        assert_eq!(tr.tracks().len(), 1);
        assert!((t.velocity - v).norm() < 0.05, "{:?}", t.velocity);
    }

    #[test]
    fn hostile_input_degrades_gracefully() {
        let mut tr = Tracker::new(TrackerParams::default());
        tr.update(&[det(1.0, 1.0)], 0.1);
        tr.update(&[det(1.0, 1.0)], 0.1);
        let before = tr.tracks()[0].position;
        let t = tr.update(&[det(f64::NAN, 1.0), det(1.0, 1.0)], f64::NAN);
        assert_eq!(t.len(), 1);
        assert!((t[0].position - before).norm() < 1e-9);
        assert_eq!(tr.last_report().step, StepQuality::InvalidDt);
        assert_eq!(tr.last_report().rejected_detections, 1);
        tr.update(&[det(1.0, 1.0)], -0.3);
        assert_eq!(tr.last_report().step, StepQuality::InvalidDt);
        tr.update(&[det(1.0, 1.0)], 1e9);
        assert_eq!(tr.last_report().step, StepQuality::ClampedDt);
        assert!(tr.tracks()[0].covariance.iter().all(|v| v.is_finite()));
        assert!(tr.update(&[], 0.1).iter().all(|t| t.position.x.is_finite()));
    }

    /// Two people crossing paths at right angles, passing 0.42 m apart at the
    /// closest, keep their ids: velocity-aware gates resolve the crossing.
    #[test]
    fn crossing_keeps_ids() {
        let mut tr = Tracker::new(TrackerParams::default());
        let (a0, va) = (Vec2::new(-3.0, 0.0), Vec2::new(1.0, 0.0));
        let (b0, vb) = (Vec2::new(0.0, -3.6), Vec2::new(0.0, 1.0));
        let mut ids = (0, 0);
        for k in 0..60 {
            let t = 0.1 * k as f64;
            let (a, b) = (a0 + va * t, b0 + vb * t);
            let tracks = tr.update(&[det(a.x, a.y), det(b.x, b.y)], 0.1);
            let near = |p: Vec2| {
                tracks
                    .iter()
                    .min_by(|x, y| (x.position - p).norm().total_cmp(&(y.position - p).norm()))
                    .map(|x| x.id)
                    .unwrap()
            };
            if k == 5 {
                ids = (near(a), near(b));
            } else if k > 5 {
                assert_eq!((near(a), near(b)), ids, "tick {k}");
            }
        }
        assert_eq!(tr.tracks().len(), 2);
    }
}
