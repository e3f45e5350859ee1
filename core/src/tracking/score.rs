//! Tracking scores in simulation (docs/design.md §4.6 "Metrics"); the only place that
//! sees ground truth.
//!
//! - **User selection**: share of ticks (with the user present) where the
//!   selected track is within the gate of the true user and nearer to them than
//!   to anyone else; **user-ID switches**: changes of the selected track id
//!   between such correct ticks.
//! - **CLEAR MOT** (Bernardin & Stiefelhagen 2008): per frame, matches of the
//!   previous frame are carried over while still within the gate, the rest are
//!   matched optimally (Hungarian on Euclidean distance, gate `gate_m`); an ID
//!   switch is a truth matched to a hypothesis other than its last match.
//!   MOTA = 1 − (FN + FP + IDSW) / GT, MOTP = mean distance of matches.
//!   Only truths within `range_m` of the robot count; hypotheses up to
//!   `range_m + gate_m` may match them, and an unmatched hypothesis is a false
//!   positive only within `range_m` (so the range edge does not create FPs).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::assignment::solve_assignment;
use super::tracker::Track;
use crate::geom::{Pose2, Vec2};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScoreParams {
    /// Match gate, m. Example: `0.5`.
    pub gate_m: f64,
    /// Truths farther than this from the robot are ignored, m. Example: `10.0`.
    pub range_m: f64,
}

impl Default for ScoreParams {
    fn default() -> Self {
        Self {
            gate_m: 0.5,
            range_m: 10.0,
        }
    }
}

/// A ground-truth person at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthPerson {
    pub truth_id: u64,
    /// Map frame, m.
    pub position: Vec2,
}

/// A tracker output at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hypothesis {
    pub track_id: u64,
    /// Map frame, m.
    pub position: Vec2,
}

/// The tracker's reported output: confirmed tracks (tentative ones are not
/// reported, as in standard MOT evaluation).
pub fn confirmed_hypotheses(tracks: &[Track]) -> Vec<Hypothesis> {
    tracks
        .iter()
        .filter(|t| t.confirmed)
        .map(|t| Hypothesis {
            track_id: t.id,
            position: t.position,
        })
        .collect()
}

/// Totals over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TrackingScores {
    /// Ticks on which the user was present in the truth.
    pub user_ticks: u64,
    /// Of those, ticks on which the selected track was the user.
    pub user_selected_ticks: u64,
    pub user_id_switches: u64,
    /// Truth objects counted (sum over frames).
    pub gt: u64,
    pub matches: u64,
    pub false_negatives: u64,
    pub false_positives: u64,
    pub id_switches: u64,
    /// Sum of match distances, m.
    pub match_distance_sum_m: f64,
}

impl TrackingScores {
    /// Share of user ticks with the user selected; `None` without user ticks.
    pub fn user_selected_share(&self) -> Option<f64> {
        (self.user_ticks > 0).then(|| self.user_selected_ticks as f64 / self.user_ticks as f64)
    }

    /// `None` when no truth was in range.
    pub fn mota(&self) -> Option<f64> {
        (self.gt > 0).then(|| {
            1.0 - (self.false_negatives + self.false_positives + self.id_switches) as f64
                / self.gt as f64
        })
    }

    /// Mean match distance, m; `None` without matches.
    pub fn motp_m(&self) -> Option<f64> {
        (self.matches > 0).then(|| self.match_distance_sum_m / self.matches as f64)
    }
}

/// Accumulates the scores frame by frame.
#[derive(Debug, Clone)]
pub struct TrackingScorer {
    params: ScoreParams,
    /// truth id → hypothesis id matched in the previous frame (carry-over).
    previous: BTreeMap<u64, u64>,
    /// truth id → hypothesis id of its last match ever (ID switches).
    last_match: BTreeMap<u64, u64>,
    last_correct_user_track: Option<u64>,
    scores: TrackingScores,
}

impl TrackingScorer {
    pub fn new(params: ScoreParams) -> Self {
        Self {
            params,
            previous: BTreeMap::new(),
            last_match: BTreeMap::new(),
            last_correct_user_track: None,
            scores: TrackingScores::default(),
        }
    }

    pub fn scores(&self) -> &TrackingScores {
        &self.scores
    }

    /// Scores one tick. `user_truth_id` names the user among `truth`;
    /// `selected` is the selected track (id, position) if any.
    pub fn add_frame(
        &mut self,
        robot: &Pose2,
        truth: &[TruthPerson],
        user_truth_id: Option<u64>,
        hypotheses: &[Hypothesis],
        selected: Option<(u64, Vec2)>,
    ) {
        self.add_frame_ignoring(robot, truth, user_truth_id, hypotheses, selected, &[]);
    }

    /// As [`TrackingScorer::add_frame`], with `ignored` people (e.g. hidden
    /// from the sensor by others) left out of CLEAR MOT as "don't care"
    /// objects: they are not counted as truths, and a hypothesis within the
    /// gate of one is neither a match nor a false positive. User selection
    /// is still scored over everybody in `truth`.
    pub fn add_frame_ignoring(
        &mut self,
        robot: &Pose2,
        truth: &[TruthPerson],
        user_truth_id: Option<u64>,
        hypotheses: &[Hypothesis],
        selected: Option<(u64, Vec2)>,
        ignored: &[u64],
    ) {
        self.score_user(truth, user_truth_id, selected);
        let counted: Vec<TruthPerson> = truth
            .iter()
            .filter(|p| !ignored.contains(&p.truth_id))
            .copied()
            .collect();
        let dont_care: Vec<Vec2> = truth
            .iter()
            .filter(|p| ignored.contains(&p.truth_id))
            .map(|p| p.position)
            .collect();
        self.score_clear_mot(robot, &counted, hypotheses, &dont_care);
    }

    fn score_user(
        &mut self,
        truth: &[TruthPerson],
        user_truth_id: Option<u64>,
        selected: Option<(u64, Vec2)>,
    ) {
        let Some(user) = user_truth_id.and_then(|id| truth.iter().find(|p| p.truth_id == id))
        else {
            return;
        };
        self.scores.user_ticks += 1;
        let Some((track_id, pos)) = selected else {
            return;
        };
        let d_user = (pos - user.position).norm();
        let nearest_is_user = truth
            .iter()
            .all(|p| p.truth_id == user.truth_id || (pos - p.position).norm() > d_user);
        if d_user <= self.params.gate_m && nearest_is_user {
            self.scores.user_selected_ticks += 1;
            if self
                .last_correct_user_track
                .is_some_and(|prev| prev != track_id)
            {
                self.scores.user_id_switches += 1;
            }
            self.last_correct_user_track = Some(track_id);
        }
    }

    fn score_clear_mot(
        &mut self,
        robot: &Pose2,
        truth: &[TruthPerson],
        hyps: &[Hypothesis],
        dont_care: &[Vec2],
    ) {
        let origin = robot.position();
        let (gate, range) = (self.params.gate_m, self.params.range_m);
        let objects: Vec<&TruthPerson> = truth
            .iter()
            .filter(|p| (p.position - origin).norm() <= range)
            .collect();
        let hyps: Vec<&Hypothesis> = hyps
            .iter()
            .filter(|h| (h.position - origin).norm() <= range + gate)
            .collect();
        let mut obj_match: Vec<Option<usize>> = vec![None; objects.len()];
        let mut hyp_used = vec![false; hyps.len()];

        // 1. Carry-over of the previous frame's correspondences.
        for (i, o) in objects.iter().enumerate() {
            let Some(&prev_h) = self.previous.get(&o.truth_id) else {
                continue;
            };
            if let Some(j) = hyps.iter().position(|h| h.track_id == prev_h)
                && !hyp_used[j]
                && (hyps[j].position - o.position).norm() <= gate
            {
                obj_match[i] = Some(j);
                hyp_used[j] = true;
            }
        }
        // 2. Optimal matching of the rest.
        let free_o: Vec<usize> = (0..objects.len())
            .filter(|&i| obj_match[i].is_none())
            .collect();
        let free_h: Vec<usize> = (0..hyps.len()).filter(|&j| !hyp_used[j]).collect();
        let mut costs = vec![f64::INFINITY; free_o.len() * free_h.len()];
        for (a, &i) in free_o.iter().enumerate() {
            for (b, &j) in free_h.iter().enumerate() {
                let d = (hyps[j].position - objects[i].position).norm();
                if d <= gate {
                    costs[a * free_h.len() + b] = d;
                }
            }
        }
        // Distances are finite or +∞, so the solver cannot fail.
        let solution = solve_assignment(free_o.len(), free_h.len(), &costs)
            .unwrap_or_else(|_| vec![None; free_o.len()]);
        for (a, b) in solution.iter().enumerate() {
            if let Some(b) = b {
                let (i, j) = (free_o[a], free_h[*b]);
                obj_match[i] = Some(j);
                hyp_used[j] = true;
                let tid = objects[i].truth_id;
                if self
                    .last_match
                    .get(&tid)
                    .is_some_and(|&h| h != hyps[j].track_id)
                {
                    self.scores.id_switches += 1;
                }
            }
        }

        // 3. Totals and the mapping for the next frame.
        self.previous.clear();
        self.scores.gt += objects.len() as u64;
        for (i, m) in obj_match.iter().enumerate() {
            match m {
                Some(j) => {
                    let h = hyps[*j];
                    self.scores.matches += 1;
                    self.scores.match_distance_sum_m += (h.position - objects[i].position).norm();
                    self.previous.insert(objects[i].truth_id, h.track_id);
                    self.last_match.insert(objects[i].truth_id, h.track_id);
                }
                None => self.scores.false_negatives += 1,
            }
        }
        self.scores.false_positives += hyps
            .iter()
            .zip(&hyp_used)
            .filter(|(h, used)| {
                !**used
                    && (h.position - origin).norm() <= range
                    && dont_care.iter().all(|p| (h.position - p).norm() > gate)
            })
            .count() as u64;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
mod tests {
    use super::*;

    fn person(id: u64, x: f64, y: f64) -> TruthPerson {
        TruthPerson {
            truth_id: id,
            position: Vec2::new(x, y),
        }
    }

    fn hyp(id: u64, x: f64, y: f64) -> Hypothesis {
        Hypothesis {
            track_id: id,
            position: Vec2::new(x, y),
        }
    }

    /// One frame, three people: A tracked, B ignored (hidden) but covered by a
    /// coasting track, C ignored and untracked; a ghost track far from all.
    /// Counted: GT 1 (A), 1 match, FP 1 (the ghost only), FN 0 → MOTA 0.
    /// Without ignoring: GT 3, matches 2, FN 1, FP 1 → MOTA 1 − 2/3.
    /// Tolerance 1e-12.
    #[test]
    fn ignored_people_are_dont_care() {
        let truth = [
            person(1, 2.0, 0.0),
            person(2, 4.0, 0.0),
            person(3, 6.0, 0.0),
        ];
        let hyps = [hyp(10, 2.1, 0.0), hyp(11, 4.2, 0.0), hyp(12, 0.0, 6.0)];
        let mut s = TrackingScorer::new(ScoreParams::default());
        s.add_frame_ignoring(&Pose2::default(), &truth, None, &hyps, None, &[2, 3]);
        let sc = s.scores();
        assert_eq!(
            (sc.gt, sc.matches, sc.false_negatives, sc.false_positives),
            (1, 1, 0, 1)
        );
        assert!(sc.mota().unwrap().abs() < 1e-12);
        let mut all = TrackingScorer::new(ScoreParams::default());
        all.add_frame(&Pose2::default(), &truth, None, &hyps, None);
        let sc = all.scores();
        assert_eq!(
            (sc.gt, sc.matches, sc.false_negatives, sc.false_positives),
            (3, 2, 1, 1)
        );
        assert!((sc.mota().unwrap() - (1.0 - 2.0 / 3.0)).abs() < 1e-12);
    }
}
