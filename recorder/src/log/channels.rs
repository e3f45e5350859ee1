//! The run's channels on one Foxglove `Context`, and the publishing of a tick
//! onto them (shared by the MCAP file and the live view; docs/design.md §6). Log times are
//! the tick's `t_s` (simulation or robot time), never the wall clock.

use std::collections::BTreeMap;
use std::sync::Arc;

use budde_core::stack::TickRecord;
use foxglove::messages::{FrameTransforms, Grid, Log, PointCloud, PoseInFrame, SceneUpdate};
use foxglove::{Channel, Context, Encode};

use super::custom::{FsmState, TelemetryMessage};
use super::scene::{local_plan_scene, mission_plan_scene, people_scene, tracks_scene};
use super::schemas::{
    MAP_FRAME, ROBOT_FRAME, cue_log, map_to_base_link, obstacle_cloud, occupancy_grid, point_cloud,
    pose_in_frame, scan_points, time_ns, transition_log,
};
use super::{LogContext, LogError, topics};

/// Every 8th LiDAR column is drawn: 225 of an RS16's 1800 columns, 3600 points
/// (43 kB) a tick instead of 346 kB, still dense enough to see walls and legs.
pub const SCAN_COLUMN_STRIDE: usize = 8;

/// A typed channel plus its topic, so counting cannot drift from publishing.
#[derive(Debug)]
struct Topic<T: Encode> {
    name: &'static str,
    channel: Channel<T>,
}

impl<T: Encode> Topic<T> {
    fn new(ctx: &Arc<Context>, name: &'static str) -> Self {
        Self {
            name,
            channel: ctx.channel_builder(name).build(),
        }
    }
}

/// Messages published once per run (the live view repeats them for late clients).
#[derive(Debug, Clone, Default)]
pub(crate) struct StaticMessages {
    grid: Option<Grid>,
    mission_plan: Option<SceneUpdate>,
}

#[derive(Debug)]
pub(crate) struct RunChannels {
    robot_pose: Topic<PoseInFrame>,
    truth_robot: Topic<PoseInFrame>,
    truth_user: Topic<PoseInFrame>,
    lidar_points: Topic<PointCloud>,
    lidar_obstacles: Topic<PointCloud>,
    tracks: Topic<SceneUpdate>,
    plan: Topic<SceneUpdate>,
    people: Topic<SceneUpdate>,
    map: Topic<Grid>,
    transforms: Topic<FrameTransforms>,
    fsm: Topic<Log>,
    fsm_state: Topic<FsmState>,
    cues: Topic<Log>,
    telemetry: Topic<TelemetryMessage>,
    statics: StaticMessages,
    counts: BTreeMap<String, u64>,
    last_t_ns: Option<u64>,
    first_error: Option<LogError>,
    rejected_ticks: u64,
}

impl RunChannels {
    /// Declares the channels on `ctx` and converts the run's static data
    /// (a malformed map is refused here, before any tick).
    pub(crate) fn new(ctx: &Arc<Context>, context: &LogContext<'_>) -> Result<Self, LogError> {
        let statics = StaticMessages {
            // Stamped when first published; 0 is a placeholder.
            grid: context.map.map(|m| occupancy_grid(m, 0)).transpose()?,
            mission_plan: context.plan.map(|p| mission_plan_scene(p, 0)),
        };
        Ok(Self {
            robot_pose: Topic::new(ctx, topics::ROBOT_POSE),
            truth_robot: Topic::new(ctx, topics::TRUTH_ROBOT),
            truth_user: Topic::new(ctx, topics::TRUTH_USER),
            lidar_points: Topic::new(ctx, topics::LIDAR_POINTS),
            lidar_obstacles: Topic::new(ctx, topics::LIDAR_OBSTACLES),
            tracks: Topic::new(ctx, topics::SCENE_TRACKS),
            plan: Topic::new(ctx, topics::SCENE_PLAN),
            people: Topic::new(ctx, topics::SCENE_PEOPLE),
            map: Topic::new(ctx, topics::MAP),
            transforms: Topic::new(ctx, topics::TRANSFORMS),
            fsm: Topic::new(ctx, topics::FSM),
            fsm_state: Topic::new(ctx, topics::FSM_STATE),
            cues: Topic::new(ctx, topics::CUES),
            telemetry: Topic::new(ctx, topics::TELEMETRY),
            statics,
            counts: BTreeMap::new(),
            last_t_ns: None,
            first_error: None,
            rejected_ticks: 0,
        })
    }

    fn log<T: Encode>(counts: &mut BTreeMap<String, u64>, topic: &Topic<T>, msg: &T, t_ns: u64) {
        topic.channel.log_with_time(msg, t_ns);
        *counts.entry(topic.name.to_string()).or_insert(0) += 1;
    }

    /// Publishes the map and the mission plan stamped `t_ns`.
    pub(crate) fn publish_static(&mut self, t_ns: u64) {
        if let Some(grid) = &self.statics.grid {
            let mut grid = grid.clone();
            grid.timestamp = Some(super::schemas::timestamp(t_ns));
            Self::log(&mut self.counts, &self.map, &grid, t_ns);
        }
        if let Some(plan) = &self.statics.mission_plan {
            let mut plan = plan.clone();
            for e in &mut plan.entities {
                e.timestamp = Some(super::schemas::timestamp(t_ns));
            }
            Self::log(&mut self.counts, &self.plan, &plan, t_ns);
        }
    }

    /// Checks the tick's time: finite, non-negative, not going backwards.
    fn tick_time_ns(&self, tick: &TickRecord<'_>) -> Result<u64, LogError> {
        let t_s = tick.outputs.t_s;
        let t_ns = time_ns(t_s).ok_or(LogError::BadTime {
            tick: tick.tick,
            t_s,
        })?;
        match self.last_t_ns {
            Some(last) if t_ns < last => Err(LogError::TimeWentBackwards {
                tick: tick.tick,
                t_s,
                last_t_s: last as f64 * 1e-9,
            }),
            _ => Ok(t_ns),
        }
    }

    /// Publishes one tick; a tick with a bad time is skipped and remembered.
    /// Returns the tick's log time when it was published.
    pub(crate) fn publish_tick(&mut self, tick: &TickRecord<'_>) -> Option<u64> {
        let t_ns = match self.tick_time_ns(tick) {
            Ok(t_ns) => t_ns,
            Err(e) => {
                self.rejected_ticks += 1;
                self.first_error.get_or_insert(e);
                return None;
            }
        };
        if self.last_t_ns.is_none() {
            // Static data goes out with the first tick, so the log's time range
            // starts at the run's first tick, not at an arbitrary zero.
            self.publish_static(t_ns);
        }
        self.last_t_ns = Some(t_ns);
        let counts = &mut self.counts;
        let out = tick.outputs;
        let telemetry = &out.telemetry;

        Self::log(
            counts,
            &self.robot_pose,
            &pose_in_frame(&telemetry.pose, MAP_FRAME, t_ns),
            t_ns,
        );
        Self::log(
            counts,
            &self.transforms,
            &map_to_base_link(&telemetry.pose, t_ns),
            t_ns,
        );
        if let Some(scan) = &tick.inputs.scan {
            // An invalid scan is a sensor fault, shown by its absence, not a log error.
            if let Ok(points) = scan_points(scan, SCAN_COLUMN_STRIDE) {
                Self::log(
                    counts,
                    &self.lidar_points,
                    &point_cloud(&points, ROBOT_FRAME, t_ns),
                    t_ns,
                );
            }
        }
        Self::log(
            counts,
            &self.lidar_obstacles,
            &obstacle_cloud(&telemetry.obstacle_points, t_ns),
            t_ns,
        );
        Self::log(
            counts,
            &self.tracks,
            &tracks_scene(&telemetry.tracks, t_ns),
            t_ns,
        );
        Self::log(
            counts,
            &self.plan,
            &local_plan_scene(&telemetry.local_plan, t_ns),
            t_ns,
        );
        if let Some(record) = &out.transition {
            Self::log(counts, &self.fsm, &transition_log(record, t_ns), t_ns);
        }
        let state = FsmState {
            state: out.state.paper_name().to_string(),
            t_s: out.t_s,
        };
        Self::log(counts, &self.fsm_state, &state, t_ns);
        for cue in &out.cues {
            Self::log(counts, &self.cues, &cue_log(cue, t_ns), t_ns);
        }
        Self::log(
            counts,
            &self.telemetry,
            &TelemetryMessage::from_outputs(out),
            t_ns,
        );
        if let Some(truth) = tick.truth {
            Self::log(
                counts,
                &self.truth_robot,
                &pose_in_frame(&truth.robot, MAP_FRAME, t_ns),
                t_ns,
            );
            let user = budde_core::geom::Pose2 {
                x_m: truth.user.position.x,
                y_m: truth.user.position.y,
                // The user's heading is not simulated: face along their velocity.
                yaw_rad: truth.user.velocity.y.atan2(truth.user.velocity.x),
            };
            Self::log(
                counts,
                &self.truth_user,
                &pose_in_frame(&user, MAP_FRAME, t_ns),
                t_ns,
            );
            Self::log(counts, &self.people, &people_scene(truth, t_ns), t_ns);
        }
        Some(t_ns)
    }

    /// Messages published per topic so far.
    pub(crate) fn counts(&self) -> &BTreeMap<String, u64> {
        &self.counts
    }

    /// Whether any tick was published yet.
    pub(crate) fn has_published(&self) -> bool {
        self.last_t_ns.is_some()
    }

    /// The first rejected tick's error and how many were rejected.
    pub(crate) fn take_error(&mut self) -> Option<LogError> {
        self.first_error
            .take()
            .map(|first| LogError::RejectedTicks {
                count: self.rejected_ticks,
                first: Box::new(first),
            })
    }
}
