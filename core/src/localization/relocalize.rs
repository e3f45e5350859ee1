//! Relocalization after the quality collapses (docs/design.md §4.7: wheel slip, kidnap).
//!
//! A wide sweep (default ±4 m, ±π around the last estimate) is spread over
//! several ticks: each hypothesis of a coarse (x, y, yaw) lattice is scored with
//! a subsample of the scan on the centred, wider max-pooled field. The best
//! distinct hypotheses are then refined every tick with the correlative matcher
//! (carried along by the odometry), and one is accepted when it scores well, is
//! clearly ahead of the runner-up and stays put for `confirm_ticks` ticks.

use super::likelihood::LikelihoodField;
use super::matcher::{MatchResult, MatcherParams, match_points};
use crate::geom::{Pose2, Vec2, wrap_angle};

#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct RelocalizeParams {
    /// Half-width of the sweep in x and y, m. Example: 4.0
    pub window_xy_m: f64,
    /// Half-width of the sweep in yaw, rad (π: all headings). Example: 3.1416
    pub window_yaw_rad: f64,
    /// Lattice step of the sweep in x and y, m. Example: 0.25
    pub step_xy_m: f64,
    /// Lattice step of the sweep in yaw, rad. Example: 0.1745
    pub step_yaw_rad: f64,
    /// Scan points used to score the sweep. Example: 90
    pub sweep_points: usize,
    /// Hypotheses scored per tick (bounds the cost of a tick: ~2 ms). Example: 2500
    pub hypotheses_per_tick: usize,
    /// Distinct hypotheses kept for refinement (each costs one match per tick). Example: 6
    pub keep_best: usize,
    /// A refined hypothesis must score at least this. Example: 0.6
    pub accept_score: f64,
    /// …and beat the runner-up by this much. Example: 0.05
    pub accept_margin: f64,
    /// …for this many consecutive ticks. Example: 3
    pub confirm_ticks: u32,
    /// Ticks of refinement without acceptance before a new sweep. Example: 30
    pub retry_after_ticks: u32,
}

impl Default for RelocalizeParams {
    fn default() -> Self {
        Self {
            window_xy_m: 4.0,
            window_yaw_rad: std::f64::consts::PI,
            step_xy_m: 0.25,
            step_yaw_rad: 10f64.to_radians(),
            sweep_points: 90,
            hypotheses_per_tick: 2500,
            keep_best: 6,
            accept_score: 0.6,
            accept_margin: 0.05,
            confirm_ticks: 3,
            retry_after_ticks: 30,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Hypothesis {
    pose: Pose2,
    score: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Phase {
    Idle,
    /// Sweeping the lattice around `center`; `next` is the next lattice index.
    Sweep {
        center: Pose2,
        next: usize,
        best: Vec<Hypothesis>,
    },
    Refine {
        hypotheses: Vec<Hypothesis>,
        leader: Option<(Pose2, u32)>,
        ticks: u32,
        center: Pose2,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Relocalizer {
    pub params: RelocalizeParams,
    phase: Phase,
}

fn is_distinct(a: Pose2, b: Pose2) -> bool {
    (a.position() - b.position()).norm() > 0.5 || wrap_angle(a.yaw_rad - b.yaw_rad).abs() > 0.35
}

/// Keeps `list` sorted by score, at most `cap` long, one entry per neighbourhood.
fn insert_distinct(list: &mut Vec<Hypothesis>, h: Hypothesis, cap: usize) {
    if list.len() >= cap && list.last().is_some_and(|w| w.score >= h.score) {
        return;
    }
    if let Some(i) = list.iter().position(|o| !is_distinct(o.pose, h.pose)) {
        if list[i].score >= h.score {
            return;
        }
        list.remove(i);
    }
    let at = list
        .iter()
        .position(|o| o.score < h.score)
        .unwrap_or(list.len());
    list.insert(at, h);
    list.truncate(cap);
}

/// Applies the robot's own motion `delta` (in its previous frame) to a hypothesis.
fn compose(p: Pose2, delta: Pose2) -> Pose2 {
    let t = p.transform_point(delta.position());
    Pose2::new(t.x, t.y, wrap_angle(p.yaw_rad + delta.yaw_rad))
}

impl Relocalizer {
    pub fn new(params: RelocalizeParams) -> Self {
        Self {
            params,
            phase: Phase::Idle,
        }
    }

    pub fn is_active(&self) -> bool {
        !matches!(self.phase, Phase::Idle)
    }

    pub fn start(&mut self, center: Pose2) {
        if !self.is_active() {
            self.phase = Phase::Sweep {
                center,
                next: 0,
                best: Vec::new(),
            };
        }
    }

    pub fn stop(&mut self) {
        self.phase = Phase::Idle;
    }

    fn lattice_dims(&self) -> (usize, usize) {
        let p = &self.params;
        let n_xy = (p.window_xy_m / p.step_xy_m.max(1e-3)).round().max(0.0) as usize;
        let n_yaw = ((2.0 * p.window_yaw_rad) / p.step_yaw_rad.max(1e-3))
            .ceil()
            .max(1.0) as usize;
        (2 * n_xy + 1, n_yaw)
    }

    fn lattice_pose(&self, center: Pose2, index: usize) -> Pose2 {
        let p = &self.params;
        let (side, _) = self.lattice_dims();
        let half = (side / 2) as f64;
        let (ix, rest) = (index % side, index / side);
        let (iy, iyaw) = (rest % side, rest / side);
        Pose2::new(
            center.x_m + (ix as f64 - half) * p.step_xy_m,
            center.y_m + (iy as f64 - half) * p.step_xy_m,
            wrap_angle(center.yaw_rad - p.window_yaw_rad + iyaw as f64 * p.step_yaw_rad),
        )
    }

    /// One tick. `motion` is the robot's odometric motion since the last tick
    /// (in its previous frame); `points` are the usable scan points. Returns an
    /// accepted match when a hypothesis is confirmed.
    pub fn step(
        &mut self,
        field: &LikelihoodField,
        points: &[Vec2],
        motion: Pose2,
        matcher: &MatcherParams,
    ) -> Option<MatchResult> {
        let p = self.params;
        let (side, n_yaw) = self.lattice_dims();
        let total = side * side * n_yaw;
        let phase = std::mem::replace(&mut self.phase, Phase::Idle);
        self.phase = match phase {
            Phase::Idle => Phase::Idle,
            Phase::Sweep {
                center,
                mut next,
                mut best,
            } => {
                let center = compose(center, motion);
                for h in &mut best {
                    h.pose = compose(h.pose, motion);
                }
                let stride = (points.len() / p.sweep_points.max(1)).max(1);
                let sample: Vec<Vec2> = points.iter().step_by(stride).copied().collect();
                if sample.is_empty() {
                    Phase::Sweep { center, next, best }
                } else {
                    let end = (next + p.hypotheses_per_tick.max(1)).min(total);
                    for index in next..end {
                        let pose = self.lattice_pose(center, index);
                        let score = sweep_score(field, &sample, pose);
                        insert_distinct(&mut best, Hypothesis { pose, score }, p.keep_best.max(1));
                    }
                    next = end;
                    if next >= total {
                        Phase::Refine {
                            hypotheses: best,
                            leader: None,
                            ticks: 0,
                            center,
                        }
                    } else {
                        Phase::Sweep { center, next, best }
                    }
                }
            }
            Phase::Refine {
                hypotheses,
                leader,
                ticks,
                center,
            } => {
                return self.refine(
                    field, points, motion, matcher, hypotheses, leader, ticks, center,
                );
            }
        };
        None
    }

    fn refine(
        &mut self,
        field: &LikelihoodField,
        points: &[Vec2],
        motion: Pose2,
        matcher: &MatcherParams,
        hypotheses: Vec<Hypothesis>,
        leader: Option<(Pose2, u32)>,
        ticks: u32,
        center: Pose2,
    ) -> Option<MatchResult> {
        let p = self.params;
        let center = compose(center, motion);
        let mut refined: Vec<(Hypothesis, MatchResult)> = Vec::new();
        let mut kept: Vec<Hypothesis> = Vec::new();
        for h in hypotheses {
            let moved = compose(h.pose, motion);
            match match_points(field, points, moved, matcher) {
                Some(m) => {
                    let nh = Hypothesis {
                        pose: m.pose,
                        score: m.score,
                    };
                    refined.push((nh, m));
                    kept.push(nh);
                }
                None => kept.push(Hypothesis {
                    pose: moved,
                    score: h.score,
                }),
            }
        }
        refined.sort_by(|a, b| b.0.score.total_cmp(&a.0.score));
        let ticks = ticks + 1;
        let mut leader_next = None;
        if let Some((best, m)) = refined.first() {
            let runner_up = refined
                .iter()
                .skip(1)
                .find(|(o, _)| is_distinct(o.pose, best.pose))
                .map_or(0.0, |(o, _)| o.score);
            if best.score >= p.accept_score && best.score - runner_up >= p.accept_margin {
                let count = match leader {
                    Some((pose, n)) if !is_distinct(compose(pose, motion), best.pose) => n + 1,
                    _ => 1,
                };
                if count >= p.confirm_ticks.max(1) {
                    self.phase = Phase::Idle;
                    return Some(*m);
                }
                leader_next = Some((best.pose, count));
            }
        }
        // Merge duplicates that converged onto the same pose.
        let mut merged = Vec::new();
        for h in kept {
            insert_distinct(&mut merged, h, p.keep_best.max(1));
        }
        self.phase = if ticks >= p.retry_after_ticks.max(1) {
            Phase::Sweep {
                center,
                next: 0,
                best: Vec::new(),
            }
        } else {
            Phase::Refine {
                hypotheses: merged,
                leader: leader_next,
                ticks,
                center,
            }
        };
        None
    }
}

/// Mean pooled likelihood of `points` (robot frame) at map-frame `pose`.
fn sweep_score(field: &LikelihoodField, points: &[Vec2], pose: Pose2) -> f64 {
    let g = field.grid_from_map(pose);
    let res = field.resolution_m();
    let (s, c) = g.yaw_rad.sin_cos();
    let (w, h) = (field.width(), field.height());
    let sum: f64 = points
        .iter()
        .map(|q| {
            let (x, y) = (g.x_m + c * q.x - s * q.y, g.y_m + s * q.x + c * q.y);
            f64::from(field.global_pool.at(
                w,
                h,
                (x / res).floor() as i64,
                (y / res).floor() as i64,
            ))
        })
        .sum();
    sum / points.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(x: f64, score: f64) -> Hypothesis {
        Hypothesis {
            pose: Pose2::new(x, 0.0, 0.0),
            score,
        }
    }

    #[test]
    fn best_list_is_sorted_capped_and_distinct() {
        let mut list = Vec::new();
        for (x, s) in [
            (0.0, 0.5),
            (3.0, 0.9),
            (0.2, 0.7),
            (6.0, 0.1),
            (9.0, 0.8),
            (12.0, 0.6),
        ] {
            insert_distinct(&mut list, h(x, s), 3);
        }
        // (0.2, 0.7) replaced its neighbour (0.0, 0.5); the cap of 3 drops 0.6 and 0.1.
        let got: Vec<(f64, f64)> = list.iter().map(|h| (h.pose.x_m, h.score)).collect();
        assert_eq!(got, vec![(3.0, 0.9), (9.0, 0.8), (0.2, 0.7)]);
    }

    #[test]
    fn lattice_covers_the_window() {
        let r = Relocalizer::new(RelocalizeParams::default());
        let (side, n_yaw) = r.lattice_dims();
        // ±4 m at 0.25 m: 33 per axis; 2π at 10°: 36 headings.
        assert_eq!((side, n_yaw), (33, 36));
        let c = Pose2::new(1.0, 2.0, 0.0);
        let first = r.lattice_pose(c, 0);
        let last = r.lattice_pose(c, side * side * n_yaw - 1);
        assert!((first.x_m + 3.0).abs() < 1e-12 && (first.y_m + 2.0).abs() < 1e-12);
        assert!((last.x_m - 5.0).abs() < 1e-12 && (last.y_m - 6.0).abs() < 1e-12);
        assert!((wrap_angle(last.yaw_rad - first.yaw_rad) + 10f64.to_radians()).abs() < 1e-9);
    }
}
