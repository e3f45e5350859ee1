//! The run summary (docs/design.md §6): outcome and reason, times, distance, collisions,
//! clearance, handle force and robot–user distance statistics, time in each
//! FSM state, the transitions, user-selection accuracy, the tracking scores
//! (CLEAR MOT, user-ID switches; docs/design.md §4.6) and the cues. Ground truth is used
//! here, for scoring only.

use super::track_score::{RunTrackingScorer, TrackingFigures};
use crate::sim::GroundTruth;
use crate::stack::{Telemetry, TickRecord, TickSink};
use crate::supervisor::{SupervisorState, TransitionRecord};
use serde::Serialize;
use std::collections::BTreeMap;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Every stop reached.
    Arrived,
    /// Ended standing in a stopped state (or LOST) when time ran out.
    Stopped,
    /// Ended by a collision or an unrecoverable fault.
    Aborted,
}

/// Mean, 95th percentile and maximum of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Stats {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
    pub count: usize,
}

impl Stats {
    pub fn of(values: &[f64]) -> Stats {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Stats::default();
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        // Nearest-rank percentile.
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1;
        Stats {
            mean: v.iter().sum::<f64>() / n as f64,
            p95: v[rank],
            max: v[n - 1],
            count: n,
        }
    }
}

/// Root mean square and maximum absolute value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct ErrorStats {
    pub rmse: f64,
    pub max: f64,
    pub mean: f64,
}

impl ErrorStats {
    pub fn of(errors: &[f64]) -> ErrorStats {
        let v: Vec<f64> = errors.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return ErrorStats::default();
        }
        let n = v.len() as f64;
        ErrorStats {
            rmse: (v.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            max: v.iter().fold(0.0_f64, |m, e| m.max(e.abs())),
            mean: v.iter().sum::<f64>() / n,
        }
    }
}

/// A spoken cue, as the summary lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CueLine {
    pub t_s: f64,
    pub kind: String,
    pub text: String,
}

/// The whole summary; field names are stable (scripts read `--json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    pub mission: String,
    pub profile: String,
    pub seed: u64,
    pub outcome: Outcome,
    pub reason: String,
    /// The stops reached, in order.
    pub reached: Vec<String>,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    /// Distance driven by the robot (ground truth), m.
    pub distance_m: f64,
    /// Ticks on which the robot touched a solid or a person (collision onsets).
    pub collisions: u32,
    /// Collision onsets of the guided user.
    pub user_collisions: u32,
    /// Smallest clearance between the robot's footprint and any solid or
    /// passer-by (the guided user is scored by `user_collisions`) while the
    /// robot moves (true speed above 0.05 m/s), m: what the robot's driving
    /// answers for.
    pub min_clearance_m: f64,
    /// The same over every tick, standing still included (passers-by may
    /// brush past a stopped robot), m.
    pub min_clearance_any_m: f64,
    /// The same while the robot drives: moving (as for `min_clearance_m`)
    /// in a state that moves it on (CRUISE, LOW SPEED), not braking to a
    /// stop in a stopped state. A passer-by who walks up to a robot that
    /// brakes or stands counts in `min_clearance_m` or `min_clearance_any_m`
    /// only (docs/clearance.md), m.
    pub min_clearance_driving_m: f64,
    /// Ticks the robot's centre stood on a non-navigable cell of the navigability map.
    pub non_navigable_ticks: u32,
    /// Handle force while the FSM was moving (NORMAL tether mode), N.
    pub handle_force_n: Stats,
    /// Handle force over every tick, stops included, N.
    pub handle_force_all_n: Stats,
    /// True robot–user distance along the path minus d0, while moving, m.
    pub distance_error_m: ErrorStats,
    /// Mean true robot–user distance while moving, m.
    pub mean_user_distance_m: f64,
    pub fsm_time_s: BTreeMap<String, f64>,
    pub transitions: Vec<TransitionRecord>,
    /// Share of ticks (user within the ROI) where the selected track is the true user.
    pub user_selection_accuracy: f64,
    /// Tracking scores against the truth at each scan: `mota`, `motp_m`,
    /// `user_id_switches`, … (see [`TrackingFigures`]).
    pub tracking: TrackingFigures,
    pub cues: Vec<CueLine>,
}

/// The robot counts as moving for `min_clearance_m` above this true speed, m/s.
const ROBOT_MOVING_MPS: f64 = 0.05;

/// A run that never moved has no clearance figure: 0 (not +∞, which JSON cannot hold).
fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// Builds a [`RunSummary`] from the tick stream.
#[derive(Debug, Default)]
pub struct SummaryBuilder {
    d0_m: f64,
    ticks: u64,
    last_t_s: f64,
    last_robot: Option<crate::geom::Vec2>,
    distance_m: f64,
    collisions: u32,
    user_collisions: u32,
    in_collision: bool,
    user_in_collision: bool,
    min_clearance_m: f64,
    min_clearance_any_m: f64,
    min_clearance_driving_m: f64,
    non_navigable_ticks: u32,
    force_moving: Vec<f64>,
    force_all: Vec<f64>,
    distance_errors: Vec<f64>,
    user_distances: Vec<f64>,
    fsm_time_s: BTreeMap<String, f64>,
    transitions: Vec<TransitionRecord>,
    selection_ticks: u32,
    selection_correct: u32,
    cues: Vec<CueLine>,
    tracking: RunTrackingScorer,
    last_state: Option<SupervisorState>,
    pub navigability: Option<std::sync::Arc<crate::map::OccupancyGrid>>,
}

impl SummaryBuilder {
    pub fn new(d0_m: f64, navigability: Option<std::sync::Arc<crate::map::OccupancyGrid>>) -> Self {
        Self {
            d0_m,
            min_clearance_m: f64::INFINITY,
            min_clearance_any_m: f64::INFINITY,
            min_clearance_driving_m: f64::INFINITY,
            navigability,
            ..Self::default()
        }
    }

    pub fn last_state(&self) -> Option<SupervisorState> {
        self.last_state
    }

    pub fn collisions(&self) -> u32 {
        self.collisions
    }

    /// The summary so far.
    pub fn finish(&self, head: SummaryHead) -> RunSummary {
        RunSummary {
            mission: head.mission,
            profile: head.profile,
            seed: head.seed,
            outcome: head.outcome,
            reason: head.reason,
            reached: head.reached,
            sim_time_s: self.last_t_s,
            wall_time_s: head.wall_time_s,
            distance_m: self.distance_m,
            collisions: self.collisions,
            user_collisions: self.user_collisions,
            min_clearance_m: finite_or_zero(self.min_clearance_m),
            min_clearance_any_m: finite_or_zero(self.min_clearance_any_m),
            min_clearance_driving_m: finite_or_zero(self.min_clearance_driving_m),
            non_navigable_ticks: self.non_navigable_ticks,
            handle_force_n: Stats::of(&self.force_moving),
            handle_force_all_n: Stats::of(&self.force_all),
            distance_error_m: ErrorStats::of(&self.distance_errors),
            mean_user_distance_m: if self.user_distances.is_empty() {
                0.0
            } else {
                self.user_distances.iter().sum::<f64>() / self.user_distances.len() as f64
            },
            fsm_time_s: self.fsm_time_s.clone(),
            transitions: self.transitions.clone(),
            user_selection_accuracy: if self.selection_ticks == 0 {
                0.0
            } else {
                f64::from(self.selection_correct) / f64::from(self.selection_ticks)
            },
            tracking: self.tracking.figures(),
            cues: self.cues.clone(),
        }
    }

    /// Scores the tracks of one tick against the truth at that tick's scan
    /// (the world before it is stepped: the tick record's truth is after).
    pub fn record_tracking(&mut self, telemetry: &Telemetry, truth_at_scan: &GroundTruth) {
        self.tracking.add_tick(&telemetry.tracks, truth_at_scan);
    }
}

/// What the runner knows and the tick stream does not.
#[derive(Debug, Clone)]
pub struct SummaryHead {
    pub mission: String,
    pub profile: String,
    pub seed: u64,
    pub outcome: Outcome,
    pub reason: String,
    pub reached: Vec<String>,
    pub wall_time_s: f64,
}

impl TickSink for SummaryBuilder {
    fn record(&mut self, tick: &TickRecord<'_>) {
        let out = tick.outputs;
        let dt = (out.t_s - self.last_t_s).max(0.0);
        self.ticks += 1;
        self.last_t_s = out.t_s;
        *self.fsm_time_s.entry(out.state.to_string()).or_insert(0.0) +=
            if self.ticks == 1 { 0.0 } else { dt };
        self.last_state = Some(out.state);
        if let Some(t) = &out.transition {
            self.transitions.push(t.clone());
        }
        for c in &out.cues {
            self.cues.push(CueLine {
                t_s: c.t_s,
                kind: format!("{:?}", c.kind).to_lowercase(),
                text: c.text.clone(),
            });
        }
        let Some(truth) = tick.truth else { return };
        let robot = truth.robot.position();
        if let Some(last) = self.last_robot {
            self.distance_m += (robot - last).norm();
        }
        self.last_robot = Some(robot);
        if truth.robot_collision && !self.in_collision {
            self.collisions += 1;
        }
        self.in_collision = truth.robot_collision;
        if truth.user_collision && !self.user_in_collision {
            self.user_collisions += 1;
        }
        self.user_in_collision = truth.user_collision;
        self.min_clearance_any_m = self.min_clearance_any_m.min(truth.robot_clearance_m);
        if truth.robot_speed_mps.abs() > ROBOT_MOVING_MPS {
            self.min_clearance_m = self.min_clearance_m.min(truth.robot_clearance_m);
            if out.state.is_moving() {
                self.min_clearance_driving_m =
                    self.min_clearance_driving_m.min(truth.robot_clearance_m);
            }
        }
        if let Some(map) = &self.navigability
            && map.world_to_cell(robot).and_then(|(x, y)| map.get(x, y)) != Some(0)
        {
            self.non_navigable_ticks += 1;
        }
        self.force_all.push(truth.handle_force_n);
        let moving = out.state.is_moving();
        let heading = crate::geom::Vec2::new(truth.robot.yaw_rad.cos(), truth.robot.yaw_rad.sin());
        let behind = (robot - truth.user.position).dot(&heading);
        if moving {
            self.force_moving.push(truth.handle_force_n);
            self.distance_errors.push(behind - self.d0_m);
            self.user_distances.push(behind);
        }
        // Selection is scored while the true user is where the ROI looks.
        let local = truth.robot.inverse_transform_point(truth.user.position);
        if (-4.0..=-0.3).contains(&local.x) && local.y.abs() <= 1.5 {
            self.selection_ticks += 1;
            if out
                .telemetry
                .user_position
                .is_some_and(|p| (p - truth.user.position).norm() <= 0.5)
            {
                self.selection_correct += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_match_hand_computed_values() {
        let v: Vec<f64> = (1..=20).map(f64::from).collect();
        let s = Stats::of(&v);
        assert_eq!(s.count, 20);
        assert!((s.mean - 10.5).abs() < 1e-12);
        assert_eq!(s.p95, 19.0); // nearest rank: ceil(0.95·20) = 19th value
        assert_eq!(s.max, 20.0);
        let e = ErrorStats::of(&[3.0, -4.0]);
        assert!((e.rmse - (12.5f64).sqrt()).abs() < 1e-12);
        assert_eq!(e.max, 4.0);
        assert!(Stats::of(&[f64::NAN]).count == 0);
    }

    /// The tracking section reaches the JSON under stable names, next to the
    /// existing ones: one tick, the user matched 0.1 m off by the selected
    /// track → MOTA 1, MOTP 0.1 m (tolerance 1e-9), no switches.
    #[test]
    fn tracking_figures_reach_the_json() {
        use crate::run::track_score::tests::{person, truth, view};
        let mut b = SummaryBuilder::new(1.5, None);
        let telemetry = Telemetry {
            tracks: vec![view(1, -1.4, 0.0, true, true)],
            ..Telemetry::default()
        };
        b.record_tracking(&telemetry, &truth(person(0, -1.5, 0.0), Vec::new()));
        let s = b.finish(SummaryHead {
            mission: "m".into(),
            profile: "p".into(),
            seed: 1,
            outcome: Outcome::Stopped,
            reason: String::new(),
            reached: Vec::new(),
            wall_time_s: 0.0,
        });
        let json = serde_json::to_value(&s).expect("serializable");
        let t = &json["tracking"];
        assert!(
            (t["mota"].as_f64().expect("mota") - 1.0).abs() < 1e-9,
            "{t}"
        );
        assert!(
            (t["motp_m"].as_f64().expect("motp") - 0.1).abs() < 1e-9,
            "{t}"
        );
        assert_eq!(t["user_id_switches"].as_u64(), Some(0));
        for key in [
            "user_selection_accuracy",
            "handle_force_n",
            "fsm_time_s",
            "cues",
        ] {
            assert!(json.get(key).is_some(), "{key} must keep its name");
        }
    }
}
