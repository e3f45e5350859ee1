//! The onboard stack as one deterministic tick (docs/design.md §2): localization →
//! perception → tracking → user selection → costmap → DWA → distance
//! controller → supervisor → velocity selector → tether setpoint → cues.
//! No I/O, no clock, no threads: given the same configuration and inputs it
//! gives bit-identical outputs.

mod build;
mod departure;
pub mod front;
pub mod io;
pub mod params;
mod pivot;
pub mod record;
mod slice;
mod tick;

pub use build::{SiteMaps, StackError, mission_plan};
pub use front::{FrontOutput, LocalizationFront};
pub use io::{
    Buttons, Imu, Inputs, Odometry, Outputs, Telemetry, TetherReport, TetherSetpoint, TrackView,
};
pub use params::StackParams;
pub use record::{TickRecord, TickSink};

use crate::control::DistanceController;
use crate::geom::{Pose2, Vec2};
use crate::map::OccupancyGrid;
use crate::planning::costmap::Costmap;
use crate::planning::dwa::Dwa;
use crate::planning::plan::MissionPlan;
use crate::supervisor::{CueEngine, Supervisor, SupervisorState};
use crate::tracking::{Tracker, UserSelector};
use std::sync::Arc;

/// The whole onboard stack for one mission.
#[derive(Debug, Clone)]
pub struct Stack {
    params: StackParams,
    front: LocalizationFront,
    moving: Vec<crate::planning::dwa::MovingObstacle>,
    tracker: Tracker,
    user_selector: UserSelector,
    user_missing_s: f64,
    costmap: Costmap,
    costmap_points: Vec<Vec2>,
    free_local: Vec<Vec2>,
    free_points: Vec<Vec2>,
    map: Arc<OccupancyGrid>,
    lidar_x_m: f64,
    whole: MissionPlan,
    legs: Vec<MissionPlan>,
    /// Each leg's pivots (`pivot.rs`), in station order.
    pivots: Vec<Vec<pivot::Pivot>>,
    /// How many of the current leg's pivots are behind the robot.
    pivots_done: usize,
    /// The side of the pivot turn that begins this tick, for its cue.
    pivot_turn_left: Option<bool>,
    leg: usize,
    station_m: f64,
    leg_offset_m: f64,
    total_length_m: f64,
    dwa_low: Dwa,
    dwa_cruise: Dwa,
    v_cmd_mps: f64,
    omega_cmd_rps: f64,
    distance: DistanceController,
    supervisor: Supervisor,
    cues: CueEngine,
    mission_complete: bool,
    start_pose: Pose2,
    /// A leg has begun (or the mission): check, when it moves, whether it
    /// starts with a turn in place (`departure.rs`).
    departure_pending: bool,
    departure: Option<departure::Departure>,
    /// The user's last observation, given to the supervisor during a departure turn.
    last_user_obs: Option<crate::supervisor::UserObservation>,
}

impl Stack {
    pub fn params(&self) -> &StackParams {
        &self.params
    }

    /// Where the mission starts (the start POI, heading along the route).
    pub fn start_pose(&self) -> Pose2 {
        self.start_pose
    }

    /// The whole mission's plan.
    pub fn plan(&self) -> &MissionPlan {
        &self.whole
    }

    pub fn state(&self) -> SupervisorState {
        self.supervisor.state()
    }

    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// The local costmap of the last tick (for screens and diagnosis).
    pub fn costmap(&self) -> &Costmap {
        &self.costmap
    }

    pub fn is_complete(&self) -> bool {
        self.mission_complete
    }

    /// The localization front end (perception, slice, localizer) as it stands.
    pub fn front(&self) -> &LocalizationFront {
        &self.front
    }
}
