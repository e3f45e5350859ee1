//! `Stack::tick`: one 0.1 s step of the whole onboard pipeline (docs/design.md §2).
//!
//! Order inside a tick: localization → perception → tracking → user
//! selection → costmap → DWA (or a departure turn, `departure.rs`) →
//! distance controller → supervisor → velocity selector → tether setpoint →
//! cues. The supervisor runs before the selector
//! (docs/design.md §2 lists it after) so that a stop decided this tick also stops the
//! command of this tick, not the next one.

use super::Stack;
use super::departure::{self, Departure};
use super::io::{Inputs, Outputs, Telemetry, TetherSetpoint, TrackView};
use crate::control::{DistanceInput, TetherFault, TetherMode};
use crate::geom::Vec2;
use crate::planning::dwa::{DwaOutput, MovingObstacle};
use crate::supervisor::{
    DwaCommand, Obstruction, SupervisorInput, SupervisorState, UserObservation, select_velocity,
};
use crate::tracking::Detection;

/// The tether switches to STOP (reel held) below this robot speed, m/s.
const TETHER_HOLD_BELOW_MPS: f64 = 0.05;
/// The planner is told to stop at a pivot once it is this close ahead, m
/// (beyond the braking distance from the low speed near a narrow place).
const PIVOT_APPROACH_M: f64 = 3.0;
/// A pivot the robot has passed by this much is dropped (it was driven
/// through without the turn: a person in the way, a restart), m.
const PIVOT_PASSED_M: f64 = 0.3;
/// The zone behind the robot where the user holds the handle: its length
/// from the rear edge and its half width, metres.
const HANDLE_ZONE_LENGTH_M: f64 = 1.5;
const HANDLE_ZONE_HALF_WIDTH_M: f64 = 0.45;
/// Detections centred nearer the localization map's structure than this are
/// dropped as parts of it, m.
const ON_STRUCTURE_M: f64 = 0.12;
/// Tracks at least this fast are predicted forward in the DWA, m/s.
const MOVING_PERSON_MIN_MPS: f64 = 0.3;
/// Clearance kept around a walking person's predicted centre, metres: a
/// shoulder half-width (0.25) plus 0.15 of room.
const MOVING_PERSON_RADIUS_M: f64 = 0.4;
/// A tracked person (not the user) this far ahead of the robot's centre and
/// this far to either side blocks the way "as a person" in the T6 cue, m.
const PERSON_AHEAD_M: f64 = 3.0;
const PERSON_AHEAD_HALF_WIDTH_M: f64 = 1.0;

impl Stack {
    /// One tick. Pure: the same stack and inputs give the same outputs.
    pub fn tick(&mut self, inputs: &Inputs, dt_s: f64) -> Outputs {
        let dt_s = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        let t_s = inputs.t_s;

        // Perception, the matcher's slice and localization.
        let front = self.front.step(inputs, dt_s);
        let have_scan = front.have_scan;
        let loc = front.localization;
        let pose = loc.pose;

        // Tracking and user selection, in the map frame.
        let detections: Vec<Detection> = self
            .front
            .perceived
            .clusters
            .iter()
            .filter(|c| c.is_human)
            .map(|c| Detection {
                position: pose.transform_point(c.obb.center),
                extent_m: c.obb.half_extents_m * 2.0,
                height_m: c.height_m,
            })
            // A person-sized cluster centred on the mapped structure (a desk's
            // corner, a pillar) is the structure: a person's centre stands a
            // body's half width off any wall.
            .filter(|d| self.front.field().distance_at_m(d.position) >= ON_STRUCTURE_M)
            .collect();
        let tracks = if have_scan {
            self.tracker.update(&detections, dt_s).to_vec()
        } else {
            self.tracker.tracks().to_vec()
        };
        let user = self.user_selector.select(&tracks, &pose, dt_s);
        let user_seen = user.is_some() && self.user_selector.ticks_since_seen() == 0;
        if user_seen {
            self.user_missing_s = 0.0;
        } else {
            self.user_missing_s += dt_s;
        }

        // Costmap from the map window and the obstacle points (the user's excluded).
        self.costmap_points.clear();
        let user_pos = user.as_ref().map(|u| u.position);
        // Behind the robot, within the tether's reach, is where the user
        // holds the handle: those points are the user's even on a tick the
        // tracker lost them (a user who walked up to a stopped robot would
        // otherwise wall it in from behind).
        let rear_x_m = -0.5 * self.params.dwa.footprint_length_m;
        let handle_zone = |p: &Vec2| {
            p.x <= rear_x_m
                && p.x >= rear_x_m - HANDLE_ZONE_LENGTH_M
                && p.y.abs() <= HANDLE_ZONE_HALF_WIDTH_M
        };
        let to_map = pose.to_parent();
        for p in &self.front.obstacle_local {
            if handle_zone(p) {
                continue;
            }
            let w = to_map.apply(*p);
            if user_pos.is_some_and(|u| (w - u).norm() < 0.5) {
                continue;
            }
            self.costmap_points.push(w);
        }
        let sensor = pose.transform_point(Vec2::new(self.lidar_x_m, 0.0));
        self.free_points.clear();
        if have_scan && let Some(scan) = &inputs.scan {
            ground_points(
                scan,
                &self.front.perceived.ground_mask,
                4,
                &mut self.free_local,
            );
            self.free_points
                .extend(self.free_local.iter().map(|p| to_map.apply(*p)));
        }
        self.costmap.update_clearing(
            pose,
            &self.map,
            &self.costmap_points,
            &self.free_points,
            sensor,
        );

        // Station along the current leg.
        let leg = &self.legs[self.leg];
        if let Some(proj) = leg.project(pose.position(), Some(self.station_m)) {
            self.station_m = proj.station_m;
        }
        let leg_length = leg.length_m();

        // DWA with the cap of the state we are in.
        let state_before = self.supervisor.state();
        let dwa = if state_before == SupervisorState::Cruise {
            &mut self.dwa_cruise
        } else {
            &mut self.dwa_low
        };
        // People walking (not the user): checked where they will be.
        let user_track_id = user.as_ref().map(|u| u.track_id);
        self.moving.clear();
        self.moving.extend(
            tracks
                .iter()
                .filter(|t| t.confirmed && Some(t.id) != user_track_id)
                .filter(|t| t.velocity.norm() >= MOVING_PERSON_MIN_MPS)
                .map(|t| MovingObstacle {
                    position: t.position,
                    velocity: t.velocity,
                    radius_m: MOVING_PERSON_RADIUS_M,
                }),
        );
        // A pivot ahead on this leg (pivot.rs): the planner stops at it.
        let pivots = &self.pivots[self.leg];
        while pivots
            .get(self.pivots_done)
            .is_some_and(|p| self.station_m > p.station_m + PIVOT_PASSED_M)
        {
            self.pivots_done += 1; // driven past (the turn was not needed)
        }
        let pivot = pivots
            .get(self.pivots_done)
            .filter(|p| p.station_m - self.station_m < PIVOT_APPROACH_M)
            .copied();
        dwa.set_stop_at(pivot.map(|p| p.station_m));
        let dwa_out = dwa.plan_among(
            pose,
            self.v_cmd_mps,
            self.omega_cmd_rps,
            inputs.odometry.v_mps,
            &self.costmap,
            leg,
            self.station_m,
            &self.moving,
        );
        let (mut dwa_cmd, mut dwa_viable, mut at_goal, mut local_plan) = match dwa_out {
            DwaOutput::Cmd {
                v_mps,
                omega_rps,
                trajectory,
                ..
            } => (
                Some(DwaCommand {
                    speed_mps: v_mps,
                    yaw_rate_radps: omega_rps,
                }),
                true,
                false,
                trajectory,
            ),
            DwaOutput::NoViableTrajectory => (None, false, false, Vec::new()),
            DwaOutput::GoalReached => (
                Some(DwaCommand {
                    speed_mps: 0.0,
                    yaw_rate_radps: 0.0,
                }),
                true,
                true,
                Vec::new(),
            ),
        };

        // At a pivot the robot stands at the corner: it turns in place to
        // the run after it, then goes on.
        if let Some(p) = pivot
            && at_goal
            && state_before.is_moving()
        {
            self.pivots_done += 1;
            at_goal = false;
            self.departure = Some(Departure::Turning {
                yaw_rad: p.heading_out_rad,
                since_s: t_s,
                await_user: false,
            });
            self.pivot_turn_left = Some(p.turn_rad > 0.0);
        }

        // A leg that leaves the way the robot came starts with a turn in
        // place and a wait for the user (departure.rs): it replaces the
        // planner's command while it lasts.
        if self.departure_pending && state_before.is_moving() {
            self.departure_pending = false;
            let heading = departure::leg_start_heading(leg);
            if departure::needs_turn(pose, heading) {
                self.departure = Some(Departure::Turning {
                    yaw_rad: heading,
                    since_s: t_s,
                    await_user: true,
                });
            }
        }
        let turn = if state_before.is_moving() {
            departure::step(
                &mut self.departure,
                pose,
                t_s,
                user_seen,
                self.last_user_obs,
                dwa,
                &self.costmap,
            )
        } else {
            None
        };
        if let Some(step) = &turn {
            dwa_cmd = Some(step.command);
            dwa_viable = step.viable;
            at_goal = false;
            local_plan = Vec::new();
        }

        // Distance controller: keep the robot d0 ahead of the user.
        let moving = state_before.is_moving();
        let v_dist = match (&user, moving) {
            (Some(u), true) => self.distance.step(&DistanceInput {
                d_m: u.distance_m,
                d0_m: self.params.d0_m,
                v_robot_mps: inputs.odometry.v_mps,
                v_user_mps: user_seen.then_some(u.speed_along_mps),
            }),
            (None, true) => self.distance.step(&DistanceInput {
                d_m: self.params.d0_m,
                d0_m: self.params.d0_m,
                v_robot_mps: inputs.odometry.v_mps,
                v_user_mps: None,
            }),
            (_, false) => {
                self.distance.reset();
                0.0
            }
        };

        // Supervisor.
        let user_obs = user
            .as_ref()
            .filter(|_| self.user_missing_s < self.params.supervisor.user_lost_after_s)
            .map(|u| UserObservation {
                distance_m: u.distance_m,
                speed_mps: u.speed_along_mps,
            });
        let user_obs = match &turn {
            Some(step) => step.user,
            None => {
                if user_obs.is_some() {
                    self.last_user_obs = user_obs;
                }
                user_obs
            }
        };
        let arrived = at_goal
            || (leg_length - self.station_m < 0.3 && inputs.odometry.v_mps.abs() < 0.05 && moving);
        let sup = self.supervisor.step(
            &SupervisorInput {
                t_s,
                localization_quality: loc.quality,
                user: user_obs,
                winch_at_full_travel: inputs.tether.at_full_travel,
                robot_speed_mps: inputs.odometry.v_mps,
                dwa_viable,
                acknowledged: inputs.buttons.acknowledge,
                manual_stop: inputs.buttons.manual_stop,
                destination_reached: arrived,
                // A slack cable is not a sensor fault: the user let go or came
                // close; the user track and the distance (T5) handle that.
                tether_fault: matches!(
                    inputs.tether.fault,
                    Some(
                        TetherFault::StuckLoadCell
                            | TetherFault::NanReading
                            | TetherFault::EncoderFault
                    )
                ),
            },
            dt_s,
        );
        let mut mission_complete = self.mission_complete;
        if sup
            .transition
            .as_ref()
            .is_some_and(|t| t.transition == crate::supervisor::Transition::T5DestinationReached)
        {
            if self.leg + 1 < self.legs.len() {
                self.leg_offset_m += leg_length;
                self.leg += 1;
                self.pivots_done = 0;
                self.station_m = 0.0;
                self.departure_pending = true;
            } else {
                mission_complete = true;
            }
        }
        self.mission_complete = mission_complete;

        // Velocity selector.
        let v_max = if sup.state == SupervisorState::Cruise {
            self.params.cruise_speed_mps
        } else {
            self.params.low_speed_mps
        };
        let cmd = if mission_complete {
            crate::supervisor::VelocityCommand::STOP
        } else {
            select_velocity(sup.state, dwa_cmd, v_dist, v_max)
        };
        self.v_cmd_mps = cmd.speed_mps;
        self.omega_cmd_rps = cmd.yaw_rate_radps;

        // Tether setpoint: lighter in curves.
        let turning = cmd.yaw_rate_radps.abs() > self.params.curve_yaw_rate_rps;
        let force_ref_n = (self.params.force_ref_n
            + if turning {
                self.params.curve_force_change_n
            } else {
                0.0
            })
        .max(1.0);
        let tether = TetherSetpoint {
            // The reel holds its length only once the robot has stopped: while
            // it still rolls out of a stop, holding would stretch the cable.
            mode: if (mission_complete || sup.tether_mode == TetherMode::Stop)
                && inputs.odometry.v_mps.abs() < TETHER_HOLD_BELOW_MPS
            {
                TetherMode::Stop
            } else if mission_complete || sup.tether_mode == TetherMode::Stop {
                TetherMode::Normal
            } else {
                sup.tether_mode
            },
            force_ref_n,
        };

        // Cues over the whole mission's stations.
        let mission_station = self.leg_offset_m + self.station_m;
        let person_in_way = tracks
            .iter()
            .filter(|t| t.confirmed && Some(t.id) != user_track_id)
            .any(|t| {
                let p = pose.inverse_transform_point(t.position);
                p.x > 0.0 && p.x <= PERSON_AHEAD_M && p.y.abs() <= PERSON_AHEAD_HALF_WIDTH_M
            });
        let obstruction = if person_in_way {
            Obstruction::Person
        } else {
            Obstruction::Static
        };
        let mut cues = self.cues.step(
            mission_station,
            sup.state,
            sup.transition.as_ref(),
            obstruction,
            t_s,
        );
        if turn.is_some_and(|step| step.began) {
            cues.push(match self.pivot_turn_left.take() {
                Some(left) => self.cues.turn(t_s, left),
                None => self.cues.turn_around(t_s),
            });
        }

        let user_track = user.as_ref().map(|u| u.track_id);
        let telemetry = Telemetry {
            pose,
            localization_quality: loc.quality,
            station_m: mission_station,
            remaining_m: (self.total_length_m - mission_station).max(0.0),
            user_distance_m: user.as_ref().map(|u| u.distance_m),
            user_speed_mps: user.as_ref().map(|u| u.speed_along_mps),
            user_position: user_pos,
            tracks: tracks
                .iter()
                .map(|t| TrackView {
                    id: t.id,
                    position: t.position,
                    velocity: t.velocity,
                    confirmed: t.confirmed,
                    is_user: Some(t.id) == user_track,
                })
                .collect(),
            local_plan,
            v_dist_mps: v_dist,
            v_dwa_mps: dwa_cmd.map(|c| c.speed_mps),
            omega_dwa_rps: dwa_cmd.map(|c| c.yaw_rate_radps),
            obstacle_points: self.costmap_points.iter().step_by(8).copied().collect(),
            handle_force_n: inputs.tether.force_n,
        };
        Outputs {
            t_s,
            v_ref_mps: cmd.speed_mps,
            omega_ref_rps: cmd.yaw_rate_radps,
            tether,
            state: sup.state,
            transition: sup.transition,
            cues,
            acknowledgement_refused: sup.acknowledgement_refused,
            mission_complete,
            telemetry,
        }
    }
}

/// Ground returns of every `stride`-th column, projected on the level plane
/// in the robot frame: the rays to them crossed free space.
fn ground_points(
    scan: &crate::perception::RangeImage,
    ground: &[bool],
    stride: usize,
    out: &mut Vec<Vec2>,
) {
    out.clear();
    if ground.len() != scan.ranges_m.len() {
        return;
    }
    // One sin/cos per column, not per pixel.
    let columns: Vec<(usize, f64, f64)> = (0..scan.cols)
        .step_by(stride.max(1))
        .filter_map(|c| {
            let (sa, ca) = scan.col_azimuth_rad.get(c)?.sin_cos();
            Some((c, sa, ca))
        })
        .collect();
    for r in 0..scan.rows {
        let ce = scan.row_elevation_rad[r].cos();
        for &(c, sa, ca) in &columns {
            let k = r * scan.cols + c;
            let range = f64::from(scan.ranges_m[k]);
            if !ground[k] || !range.is_finite() || range <= 0.0 {
                continue;
            }
            out.push(Vec2::new(range * ce * ca, range * ce * sa));
        }
    }
}
