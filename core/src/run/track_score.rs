//! Tracking scores of a simulated run (docs/design.md §4.6 "Metrics", §6): the stack's
//! reported tracks (`Telemetry::tracks`) against the simulator's ground truth,
//! through [`TrackingScorer`] (CLEAR MOT within 10 m, 0.5 m gate; user
//! selection and user-ID switches). Ground truth is read here only to score.

use serde::Serialize;

use crate::geom::Vec2;
use crate::sim::GroundTruth;
use crate::stack::TrackView;
use crate::tracking::{Hypothesis, ScoreParams, TrackingScorer, TrackingScores, TruthPerson};

/// The guided user's id in the ground truth.
pub const USER_TRUTH_ID: u64 = 0;

/// Everybody in the truth: the user (id 0) first, then the pedestrians.
pub fn truth_people(truth: &GroundTruth) -> Vec<TruthPerson> {
    std::iter::once(&truth.user)
        .chain(&truth.pedestrians)
        .map(|p| TruthPerson {
            truth_id: p.id,
            position: p.position,
        })
        .collect()
}

/// The tracker's reported output: confirmed tracks only (as in MOT evaluation).
pub fn reported_hypotheses(tracks: &[TrackView]) -> Vec<Hypothesis> {
    tracks
        .iter()
        .filter(|t| t.confirmed)
        .map(|t| Hypothesis {
            track_id: t.id,
            position: t.position,
        })
        .collect()
}

/// The selected user track (id, position), if any.
pub fn selected_track(tracks: &[TrackView]) -> Option<(u64, Vec2)> {
    tracks
        .iter()
        .find(|t| t.is_user)
        .map(|t| (t.id, t.position))
}

/// Scores a run tick by tick.
#[derive(Debug, Clone)]
pub struct RunTrackingScorer {
    scorer: TrackingScorer,
}

impl Default for RunTrackingScorer {
    fn default() -> Self {
        Self::new(ScoreParams::default())
    }
}

impl RunTrackingScorer {
    pub fn new(params: ScoreParams) -> Self {
        Self {
            scorer: TrackingScorer::new(params),
        }
    }

    /// Scores the tracks the stack reported on one tick against the truth
    /// *at the time of that tick's scan* (the world before it is stepped).
    pub fn add_tick(&mut self, tracks: &[TrackView], truth: &GroundTruth) {
        self.scorer.add_frame(
            &truth.robot,
            &truth_people(truth),
            Some(USER_TRUTH_ID),
            &reported_hypotheses(tracks),
            selected_track(tracks),
        );
    }

    pub fn scores(&self) -> &TrackingScores {
        self.scorer.scores()
    }

    /// The summary's figures.
    pub fn figures(&self) -> TrackingFigures {
        TrackingFigures::from(self.scores())
    }
}

/// The run summary's `tracking` section; names are stable (scripts read `--json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct TrackingFigures {
    /// CLEAR MOTA over every person within 10 m of the robot; `null` when
    /// nobody was in range.
    pub mota: Option<f64>,
    /// Mean distance of matched track–person pairs, m; `null` without matches.
    pub motp_m: Option<f64>,
    /// Changes of the selected track id between ticks where it was the true user.
    pub user_id_switches: u64,
    /// Share of ticks where the selected track was the true user (gate 0.5 m,
    /// nearer to them than to anyone else); `null` without a user.
    pub user_selected_share: Option<f64>,
    /// Person-ticks counted (within 10 m), and the CLEAR MOT error counts.
    pub ground_truth: u64,
    pub false_negatives: u64,
    pub false_positives: u64,
    pub id_switches: u64,
}

impl From<&TrackingScores> for TrackingFigures {
    fn from(s: &TrackingScores) -> Self {
        Self {
            mota: s.mota(),
            motp_m: s.motp_m(),
            user_id_switches: s.user_id_switches,
            user_selected_share: s.user_selected_share(),
            ground_truth: s.gt,
            false_negatives: s.false_negatives,
            false_positives: s.false_positives,
            id_switches: s.id_switches,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
pub(crate) mod tests {
    use super::*;
    use crate::geom::Pose2;
    use crate::sim::{PersonTruth, Surface};

    pub(crate) fn person(id: u64, x: f64, y: f64) -> PersonTruth {
        PersonTruth {
            id,
            position: Vec2::new(x, y),
            velocity: Vec2::zeros(),
            radius_m: 0.25,
            height_m: 1.7,
        }
    }

    pub(crate) fn truth(user: PersonTruth, pedestrians: Vec<PersonTruth>) -> GroundTruth {
        GroundTruth {
            t_s: 0.0,
            robot: Pose2::default(),
            robot_speed_mps: 0.0,
            robot_pitch_rad: 0.0,
            user,
            pedestrians,
            handle_force_n: 0.0,
            user_holds_handle: true,
            robot_clearance_m: 1.0,
            robot_collision: false,
            user_collision: false,
            robot_surface: Surface::Floor,
            doors_open: Vec::new(),
        }
    }

    pub(crate) fn view(id: u64, x: f64, y: f64, confirmed: bool, is_user: bool) -> TrackView {
        TrackView {
            id,
            position: Vec2::new(x, y),
            velocity: Vec2::zeros(),
            confirmed,
            is_user,
        }
    }

    /// Hand-counted CLEAR MOT over three frames (user at (−1.5, 0), a
    /// pedestrian at (3, 0), a third person 12 m away, out of range):
    /// frame 1: user matched by track 1 at 0.1 m, pedestrian missed (FN),
    /// a confirmed ghost at (0, 5) (FP), a tentative track ignored;
    /// frame 2: both matched (0.1 m, 0.2 m);
    /// frame 3: the user matched by track 3 (ID switch, user-ID switch), 0.1 m.
    /// GT = 6, FN = 1, FP = 1, IDSW = 1 → MOTA = 1 − 3/6 = 0.5;
    /// MOTP = (0.1 + 0.1 + 0.2 + 0.1 + 0.2) / 5 = 0.14 m. Tolerance 1e-9.
    #[test]
    fn figures_match_a_hand_count() {
        let far = person(9, 12.0, 0.0);
        let tr = truth(person(0, -1.5, 0.0), vec![person(4, 3.0, 0.0), far]);
        let mut s = RunTrackingScorer::default();
        s.add_tick(
            &[
                view(1, -1.4, 0.0, true, true),
                view(2, 0.0, 5.0, true, false),
                view(7, 3.0, 0.0, false, false),
            ],
            &tr,
        );
        s.add_tick(
            &[
                view(1, -1.4, 0.0, true, true),
                view(5, 3.2, 0.0, true, false),
            ],
            &tr,
        );
        // Track 1 is gone; track 3 takes the user, track 5 keeps the pedestrian.
        s.add_tick(
            &[
                view(3, -1.6, 0.0, true, true),
                view(5, 3.2, 0.0, true, false),
            ],
            &tr,
        );
        let f = s.figures();
        assert_eq!(f.ground_truth, 6);
        assert_eq!(f.false_negatives, 1);
        assert_eq!(f.false_positives, 1);
        assert_eq!(f.id_switches, 1);
        assert!((f.mota.unwrap() - 0.5).abs() < 1e-9, "{f:?}");
        assert!((f.motp_m.unwrap() - 0.14).abs() < 1e-9, "{f:?}");
        assert_eq!(f.user_id_switches, 1);
        assert!((f.user_selected_share.unwrap() - 1.0).abs() < 1e-12);
        let json = serde_json::to_value(f).unwrap();
        for key in [
            "mota",
            "motp_m",
            "user_id_switches",
            "user_selected_share",
            "ground_truth",
            "false_negatives",
            "false_positives",
            "id_switches",
        ] {
            assert!(json.get(key).is_some(), "{key} missing from {json}");
        }
    }

    #[test]
    fn empty_run_gives_nulls() {
        let f = RunTrackingScorer::default().figures();
        assert_eq!(f.mota, None);
        assert_eq!(f.motp_m, None);
        let json = serde_json::to_string(&f).unwrap();
        assert!(json.contains("\"mota\":null"), "{json}");
    }
}
