//! The modified Dynamic Window Approach local planner (docs/design.md §4.10, defaults
//! §4.14). Samples (v, ω) in the dynamic window, forward-simulates each at
//! constant (v, ω) over the horizon (exact arcs), rejects trajectories whose
//! footprint touches a blocked cell (`docs/clearance.md`: a wall, or the
//! keep-out of a sensed obstacle off the map) or leaves the window, checked at
//! ≤ one cell of travel (of the centre and of the footprint's corners), and
//! scores the rest with one cost field of the end point,
//! `w_path · (lateral_end² + lateral_mid²) − w_goal · (station_end − station_now)`
//! (the lateral offset at the horizon's end, and near a narrow place at its
//! middle too: ours, so an arc cannot cut a doorway's corner and end on the
//! path),
//! plus `w_clearance ·` the mean normalised cost under the centre, plus
//! `w_people ·` the cost of the closest predicted approach to a walking person
//! (our addition: the costmap's inflation only surrounds where people are now).
//!
//! Our additions, to make "no viable trajectory" and the goal well defined:
//! - a trajectory must travel at least `min_travel_m` over the horizon (pure
//!   rotations and creeping do not count as viable), so a blocked corridor
//!   gives [`DwaOutput::NoViableTrajectory`] (→ STOPPED ROBOT);
//! - in the last metres the speed is capped by the braking profile
//!   `v ≤ √(2 · goal_decel_mps2 · (remaining − goal_tolerance_m))`, and once
//!   within `goal_tolerance_m` of the final station and below `stopped_speed_mps`
//!   the planner answers [`DwaOutput::GoalReached`];
//! - the footprint is checked not only over the horizon but at least as far
//!   as the robot rolls before it stops from its *measured* speed
//!   (`stop_time_s`): a self-balancing robot brakes late (its deceleration
//!   response has a non-minimum-phase zero), and the window's speed is the
//!   command, not what the wheels do;
//! - through narrow places of the plan (a doorway) the speed is capped at
//!   `narrow_speed_mps`, with a braking profile before them;
//! - through the plan's turns the speed is capped by a lateral acceleration
//!   (`turn_lateral_accel_mps2`) and the yaw-rate cap, with the same braking
//!   profile before them: the constant arcs of the window cannot follow a
//!   corner at speed, and a self-balancing robot brakes late;
//! - people the tracker sees moving are checked where they will be at each
//!   step ([`MovingObstacle`]), since the costmap only holds where they are;
//! - a yaw rate is viable only if the footprint stays free while the robot
//!   turns at it for the plant's lag (`stop_time_s`) at its *measured* speed:
//!   the yaw rate follows a command within 0.15 s, the speed of a
//!   self-balancing robot within seconds, so a robot starting from rest by a
//!   doorway's jamb first turns nearly on the spot.

mod caps;
#[cfg(test)]
mod collision_tests;
mod footprint;
mod moving;
mod params;
mod people;
mod window;

pub use footprint::Footprint;
pub use moving::MovingObstacle;
pub use params::{DwaError, DwaParams};
pub use window::DynamicWindow;

use crate::geom::Pose2;
use crate::planning::costmap::{Costmap, MAX_NON_OBSTACLE};
use crate::planning::plan::MissionPlan;
use caps::{narrow_cap_mps, turn_cap_mps};
use people::NearPerson;
use rayon::prelude::*;

/// Yaw rates below this integrate as straight lines (avoids v/ω blowing up).
const STRAIGHT_OMEGA_RPS: f64 = 1e-9;

/// The planner's answer for one control period.
#[derive(Debug, Clone, PartialEq)]
pub enum DwaOutput {
    /// The best viable command and its trajectory (poses every `step_s`, the start included).
    Cmd {
        v_mps: f64,
        omega_rps: f64,
        score: f64,
        trajectory: Vec<Pose2>,
    },
    /// Every sampled trajectory collides or makes no progress (→ STOPPED ROBOT).
    NoViableTrajectory,
    /// Within `goal_tolerance_m` of the final station and stopped (→ T5 destination reached).
    GoalReached,
}

/// The local planner; holds its footprint samples, built for the costmap's cells.
#[derive(Debug, Clone)]
pub struct Dwa {
    params: DwaParams,
    footprint: Option<((f64, f64), Footprint)>,
    /// The walking people this cycle's window can reach (reused buffer).
    near: Vec<NearPerson>,
    /// Each sample's score (`None`: not viable), v-major (reused buffer).
    scores: Vec<Option<f64>>,
    /// Per yaw-rate sample, whether the turn at the measured speed over the
    /// plant's lag keeps the footprint free (reused buffer).
    lag_free: Vec<bool>,
    /// Whether far people are rejected cheaply (off only to test the bounds).
    filter_people: bool,
    /// A station short of the plan's end where the robot is to stop (a
    /// pivot, `stack/pivot.rs`): the braking profile and the goal test use
    /// it, and the path beyond it is not scored.
    stop_at_m: Option<f64>,
}

/// A trajectory under evaluation: its score and end state.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    v_mps: f64,
    omega_rps: f64,
    score: f64,
}

impl Dwa {
    pub fn new(params: DwaParams) -> Result<Self, DwaError> {
        params.validate()?;
        Ok(Dwa {
            params,
            footprint: None,
            near: Vec::new(),
            scores: Vec::new(),
            lag_free: Vec::new(),
            filter_people: true,
            stop_at_m: None,
        })
    }

    /// Stop at `station_m` of the plan instead of its end, from the next
    /// cycle on (`None`: the end). [`DwaOutput::GoalReached`] then means the
    /// robot stands at that station.
    pub fn set_stop_at(&mut self, station_m: Option<f64>) {
        self.stop_at_m = station_m.filter(|s| s.is_finite());
    }

    pub fn params(&self) -> &DwaParams {
        &self.params
    }

    /// The dynamic window around the current (v, ω).
    pub fn dynamic_window(&self, v_mps: f64, omega_rps: f64) -> DynamicWindow {
        DynamicWindow::new(v_mps, omega_rps, self.params.control_period_s, &self.params)
    }

    /// One planning cycle from `pose` moving at (`v_mps`, `omega_rps`), on
    /// `costmap` (already updated for this period), following `plan`; the
    /// robot's station is searched near `station_hint_m`. Non-finite input
    /// answers NoViableTrajectory (the safe stop). The robot is taken to be
    /// at the commanded speed and nobody moves: see [`Dwa::plan_among`].
    pub fn plan(
        &mut self,
        pose: Pose2,
        v_mps: f64,
        omega_rps: f64,
        costmap: &Costmap,
        plan: &MissionPlan,
        station_hint_m: f64,
    ) -> DwaOutput {
        self.plan_among(
            pose,
            v_mps,
            omega_rps,
            v_mps,
            costmap,
            plan,
            station_hint_m,
            &[],
        )
    }

    /// [`Dwa::plan`] with the window centred on the commanded (`v_mps`,
    /// `omega_rps`), the stopping distance from the measured speed
    /// `v_measured_mps`, and the people in `moving` checked where they will be.
    pub fn plan_among(
        &mut self,
        pose: Pose2,
        v_mps: f64,
        omega_rps: f64,
        v_measured_mps: f64,
        costmap: &Costmap,
        plan: &MissionPlan,
        station_hint_m: f64,
        moving: &[MovingObstacle],
    ) -> DwaOutput {
        let finite = [
            pose.x_m,
            pose.y_m,
            pose.yaw_rad,
            v_mps,
            omega_rps,
            v_measured_mps,
            station_hint_m,
        ];
        if !finite.iter().all(|x| x.is_finite()) {
            return DwaOutput::NoViableTrajectory;
        }
        let p = &self.params;
        let reach_m = p.v_max_mps * p.horizon_s + 1.0;
        let Some(now) = plan.project_in_window(pose.position(), Some(station_hint_m), reach_m)
        else {
            return DwaOutput::NoViableTrajectory;
        };
        let end_m = self
            .stop_at_m
            .map_or(plan.length_m(), |s| s.min(plan.length_m()));
        let remaining_m = end_m - now.station_m;
        let to_stop_m = (remaining_m - p.goal_tolerance_m).max(0.0);
        if to_stop_m <= 0.0 && v_mps.abs() <= p.stopped_speed_mps {
            return DwaOutput::GoalReached;
        }
        // The robot rolls this far before a lower command takes hold (the
        // plant's lag), so the braking profiles start that much earlier.
        let lag_m = v_measured_mps.abs() * p.stop_time_s;
        let narrow_cap = narrow_cap_mps(p, costmap, plan, pose, now.station_m, lag_m);
        let window = self
            .dynamic_window(v_mps, omega_rps)
            .with_v_cap((2.0 * p.goal_decel_mps2 * to_stop_m).sqrt())
            .with_v_cap(narrow_cap)
            .with_v_cap(turn_cap_mps(p, plan, pose, now.station_m, lag_m));
        let min_travel_m = p.min_travel_m.min(to_stop_m);
        self.ensure_footprint(costmap);
        let Some((_, footprint)) = &self.footprint else {
            return DwaOutput::NoViableTrajectory; // built just above
        };
        let p = &self.params;
        let circumscribed_m = footprint.circumscribed_radius_m;
        if self.filter_people {
            let v_abs_max_mps = (0..p.v_samples)
                .map(|i| window.v_sample(i, p.v_samples).abs())
                .fold(0.0, f64::max);
            // The largest arc radius is |v| / STRAIGHT_OMEGA_RPS (below it, lines).
            let arc_rounding_m = v_abs_max_mps / STRAIGHT_OMEGA_RPS * ARC_ROUNDING;
            people::people_in_reach(
                moving,
                pose.position(),
                v_abs_max_mps,
                p.horizon_s,
                arc_rounding_m,
                circumscribed_m,
                p.people_comfort_m,
                &mut self.near,
            );
        } else {
            people::all_people(moving, &mut self.near);
        }
        let check = Check {
            end_m,
            stop_distance_m: v_measured_mps.abs() * p.stop_time_s,
            people: &self.near,
            half_length_m: 0.5 * p.footprint_length_m,
            half_width_m: 0.5 * p.footprint_width_m,
            mid_lateral: narrow_cap.is_finite(),
        };
        let (s0, c0) = pose.yaw_rad.sin_cos();
        if !footprint.is_free(costmap, pose.x_m, pose.y_m, c0, s0) {
            return DwaOutput::NoViableTrajectory;
        }
        // The robot goes on at its measured speed for the plant's lag while
        // its yaw rate follows at once: near a wall, a yaw rate whose turn
        // at that speed sweeps a corner into it is not viable at any v.
        let n_omega = p.omega_samples;
        self.lag_free.clear();
        let clear_m = footprint.clear_distance_m(costmap, pose.x_m, pose.y_m);
        let lag_travel_m = v_measured_mps.abs() * p.stop_time_s;
        for j in 0..n_omega {
            let w = window.omega_sample(j, n_omega);
            let free = clear_m > lag_travel_m
                || lag_prefix_free(footprint, costmap, pose, v_measured_mps, w, p.stop_time_s);
            self.lag_free.push(free);
        }
        let lag_free = &self.lag_free;
        // Every sample is scored independently, the rows of v in parallel;
        // the choice is then made in the sample order with the strict tie
        // rule, so it does not depend on the thread count.
        self.scores.clear();
        self.scores.resize(p.v_samples * n_omega, None);
        self.scores
            .par_chunks_mut(n_omega)
            .enumerate()
            .for_each(|(i, row)| {
                let v = window.v_sample(i, p.v_samples);
                if v * p.horizon_s < min_travel_m {
                    return;
                }
                for (j, score) in row.iter_mut().enumerate() {
                    if !lag_free[j] {
                        continue;
                    }
                    let w = window.omega_sample(j, n_omega);
                    *score = evaluate(
                        p,
                        footprint,
                        costmap,
                        plan,
                        pose,
                        v,
                        w,
                        now.station_m,
                        reach_m,
                        &check,
                        None,
                    );
                }
            });
        let mut best: Option<Candidate> = None;
        for (k, score) in self.scores.iter().enumerate() {
            let Some(score) = *score else {
                continue;
            };
            // Strict: ties keep the first sample, so the choice is deterministic.
            if best.is_none_or(|b| score < b.score) {
                best = Some(Candidate {
                    v_mps: window.v_sample(k / n_omega, p.v_samples),
                    omega_rps: window.omega_sample(k % n_omega, n_omega),
                    score,
                });
            }
        }
        match best {
            Some(b) => {
                let mut trajectory = Vec::with_capacity(p.steps() + 1);
                evaluate(
                    p,
                    footprint,
                    costmap,
                    plan,
                    pose,
                    b.v_mps,
                    b.omega_rps,
                    now.station_m,
                    reach_m,
                    &check,
                    Some(&mut trajectory),
                );
                DwaOutput::Cmd {
                    v_mps: b.v_mps,
                    omega_rps: b.omega_rps,
                    score: b.score,
                    trajectory,
                }
            }
            None => DwaOutput::NoViableTrajectory,
        }
    }

    /// Whether the footprint at `pose` touches no blocked cell of `costmap`
    /// (the planner's own pose test, for a turn in place).
    pub fn pose_free(&mut self, costmap: &Costmap, pose: Pose2) -> bool {
        self.ensure_footprint(costmap);
        let (s, c) = pose.yaw_rad.sin_cos();
        self.footprint
            .as_ref()
            .is_some_and(|(_, f)| f.is_free(costmap, pose.x_m, pose.y_m, c, s))
    }

    /// Builds the footprint samples for this costmap's cells (again if they change).
    fn ensure_footprint(&mut self, costmap: &Costmap) {
        let key = (costmap.resolution_m(), costmap.params().sensed_keepout_m);
        if self.footprint.as_ref().is_none_or(|(k, _)| *k != key) {
            let p = &self.params;
            let f = Footprint::new(p.footprint_length_m, p.footprint_width_m, costmap);
            self.footprint = Some((key, f));
        }
    }
}

/// Whether the footprint stays free over `lag_s` while the robot goes on at
/// `v_mps` (its measured speed) and turns at `w` (sampled so that no corner
/// moves more than a cell between checks).
fn lag_prefix_free(
    footprint: &Footprint,
    costmap: &Costmap,
    pose: Pose2,
    v_mps: f64,
    w: f64,
    lag_s: f64,
) -> bool {
    let sweep_m = (v_mps.abs() + w.abs() * footprint.circumscribed_radius_m) * lag_s;
    let n = ((sweep_m / costmap.resolution_m()).ceil() as usize).max(1);
    (1..=n).all(|k| {
        let t = lag_s * k as f64 / n as f64;
        let yaw = pose.yaw_rad + w * t;
        let (x, y) = if w.abs() < STRAIGHT_OMEGA_RPS {
            (
                pose.x_m + v_mps * t * pose.yaw_rad.cos(),
                pose.y_m + v_mps * t * pose.yaw_rad.sin(),
            )
        } else {
            let r = v_mps / w;
            (
                pose.x_m + r * (yaw.sin() - pose.yaw_rad.sin()),
                pose.y_m - r * (yaw.cos() - pose.yaw_rad.cos()),
            )
        };
        let (s, c) = yaw.sin_cos();
        footprint.is_free(costmap, x, y, c, s)
    })
}

/// What a trajectory is checked against besides the costmap.
#[derive(Debug, Clone, Copy)]
struct Check<'a> {
    /// The station the robot is to stop at: points beyond it are scored
    /// against it (their station is it, their lateral offset the distance to it).
    end_m: f64,
    /// The footprint is checked at least this far along the trajectory, metres.
    stop_distance_m: f64,
    /// The walking people who may matter, with their cheap rejection bound.
    people: &'a [NearPerson],
    half_length_m: f64,
    half_width_m: f64,
    /// Score the lateral offset at the horizon's middle too: a narrow place
    /// is near, where an arc must not cut the corner of a doorway.
    mid_lateral: bool,
}

/// Bound on the relative rounding of an arc's positions, per metre of its
/// radius: `radius · (sin − sin₀)` carries the heading recurrence's rounding
/// (≈ 10⁻¹⁶ a step, ≤ 360 steps) times the radius, metres at 10⁹ m radii.
const ARC_ROUNDING: f64 = 1e-12;

/// Checking beyond the horizon for the stopping distance stops after this
/// many horizons (a creeping candidate would otherwise run for minutes).
const MAX_CHECK_HORIZONS: usize = 4;

/// Simulates (v, ω) from `pose`; `None` if the footprint hits a blocked cell
/// (within the horizon or the stopping distance) or a moving person (within
/// the horizon), else the score. With `out`, records the poses every step of
/// the horizon (start included).
fn evaluate(
    p: &DwaParams,
    footprint: &Footprint,
    costmap: &Costmap,
    plan: &MissionPlan,
    pose: Pose2,
    v: f64,
    w: f64,
    station_now_m: f64,
    reach_m: f64,
    check: &Check<'_>,
    mut out: Option<&mut Vec<Pose2>>,
) -> Option<f64> {
    let steps = p.steps();
    // Steps to cover the stopping distance too (collision check only).
    let step_travel_m = v.abs() * p.step_s;
    let check_steps = if step_travel_m * steps as f64 >= check.stop_distance_m {
        steps
    } else if step_travel_m > 0.0 {
        ((check.stop_distance_m / step_travel_m).ceil() as usize).min(steps * MAX_CHECK_HORIZONS)
    } else {
        steps
    };
    let (mut end_x, mut end_y) = (pose.x_m, pose.y_m);
    // The lateral offset is scored at the horizon's middle too, so a
    // trajectory cannot cut a corner (a doorway's jamb) and end on the path.
    let mid_step = steps.div_ceil(2);
    let (mut mid_x, mut mid_y) = (pose.x_m, pose.y_m);
    let res = costmap.resolution_m();
    // Sub-steps so that neither the centre nor a corner moves more than a cell.
    let corner_speed = v.abs() + w.abs() * footprint.circumscribed_radius_m;
    let sub = ((corner_speed * p.step_s / res).ceil() as usize).max(1);
    let dt = p.step_s / sub as f64;
    let (s0, c0) = pose.yaw_rad.sin_cos();
    let (sd, cd) = (w * dt).sin_cos();
    let straight = w.abs() < STRAIGHT_OMEGA_RPS;
    let radius = if straight { 0.0 } else { v / w };
    let (mut s, mut c) = (s0, c0);
    let position = |c: f64, s: f64, t: f64| {
        if straight {
            (pose.x_m + v * t * c0, pose.y_m + v * t * s0)
        } else {
            (pose.x_m + radius * (s - s0), pose.y_m - radius * (c - c0))
        }
    };
    // Two proofs let sub-steps go unchecked: the centre has travelled (|v|·t)
    // less than the clear radius around the last proven pose, for any
    // heading; or no point of the footprint has swept (corner_speed·t) farther
    // than the last check's margin, less the rounding of the arc's positions
    // (which grows with its radius). Each only skips poses whose footprint is
    // free, so the answer is the sample test's at every sub-step.
    let mut clear_until_m = 0.0;
    let mut swept_clear_until_m = 0.0;
    let rounding_m = radius.abs() * ARC_ROUNDING;
    let mut cost_sum = 0.0;
    // The closest predicted approach to a walking person, as a cost in [0, 1].
    let mut people_cost: f64 = 0.0;
    if let Some(o) = out.as_deref_mut() {
        o.push(pose);
    }
    for k in 1..=check_steps {
        let last = k * sub;
        let t_last = last as f64 * dt;
        // Travel grows along the step: if it ends inside a proven radius, no
        // sub-step needs a check and only the heading is carried (the same
        // rotations as a checked step, so the arithmetic is identical).
        if v.abs() * t_last < clear_until_m || corner_speed * t_last < swept_clear_until_m {
            for _ in 0..sub {
                (c, s) = (c * cd - s * sd, s * cd + c * sd);
            }
        } else {
            for j in (last - sub + 1)..=last {
                // Rotate the heading by ω·dt exactly (no per-step sin/cos).
                (c, s) = (c * cd - s * sd, s * cd + c * sd);
                let t = j as f64 * dt;
                let travelled_m = v.abs() * t;
                let swept_m = corner_speed * t;
                if travelled_m >= clear_until_m && swept_m >= swept_clear_until_m {
                    let (x, y) = position(c, s, t);
                    let clear = footprint.clear_distance_m(costmap, x, y);
                    if clear > 0.0 {
                        clear_until_m = travelled_m + clear;
                    } else {
                        let margin_m = footprint.free_margin_m(costmap, x, y, c, s)?;
                        swept_clear_until_m = swept_m + margin_m - rounding_m;
                    }
                }
            }
        }
        if k <= steps {
            let t = last as f64 * dt;
            let (x, y) = position(c, s, t);
            for near in check.people {
                if near.is_beyond(t, x, y) {
                    continue; // the exact gap is beyond the comfort gap: no cost
                }
                let m = &near.obstacle;
                let gap_m = m.gap_m(t, x, y, c, s, check.half_length_m, check.half_width_m);
                if gap_m < 0.0 {
                    return None;
                }
                people_cost =
                    people_cost.max(MovingObstacle::approach_cost(gap_m, p.people_comfort_m));
            }
            cost_sum += f64::from(costmap.cost_at(crate::geom::Vec2::new(x, y)));
            if let Some(o) = out.as_deref_mut() {
                o.push(Pose2::new(x, y, pose.yaw_rad + w * t));
            }
            if k == steps {
                (end_x, end_y) = (x, y);
            }
            if k == mid_step {
                (mid_x, mid_y) = (x, y);
            }
        }
    }
    let end = project_until(
        plan,
        crate::geom::Vec2::new(end_x, end_y),
        station_now_m,
        reach_m,
        check.end_m,
    )?;
    let mid_lateral_m = if check.mid_lateral {
        project_until(
            plan,
            crate::geom::Vec2::new(mid_x, mid_y),
            station_now_m,
            reach_m,
            check.end_m,
        )?
        .lateral_m
    } else {
        0.0
    };
    let clearance = cost_sum / (steps as f64 * f64::from(MAX_NON_OBSTACLE));
    Some(
        p.w_path * (end.lateral_m * end.lateral_m + mid_lateral_m * mid_lateral_m)
            - p.w_goal * (end.station_m - station_now_m)
            + p.w_clearance * clearance
            + p.w_people * people_cost,
    )
}

/// `p` projected on the plan near `station_now_m`; beyond `end_m` (a stop
/// short of the plan's end) the projection is the point at `end_m` and the
/// offset the distance to it, so a trajectory that turns early for the path
/// past the stop scores as far off.
fn project_until(
    plan: &MissionPlan,
    p: crate::geom::Vec2,
    station_now_m: f64,
    reach_m: f64,
    end_m: f64,
) -> Option<crate::planning::plan::Projection> {
    let proj = plan.project_in_window(p, Some(station_now_m), reach_m)?;
    if proj.station_m <= end_m {
        return Some(proj);
    }
    let q = plan.point_at(end_m);
    Some(crate::planning::plan::Projection {
        station_m: end_m,
        lateral_m: (p - q).norm(),
        point: q,
    })
}
