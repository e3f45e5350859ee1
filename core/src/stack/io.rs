//! The sensor/actuator boundary of the onboard stack (docs/design.md §2): what the world
//! (the simulator or the hardware drivers) hands to [`super::Stack::tick`] each
//! 0.1 s, and what the tick hands back. Nothing else crosses it: the simulator
//! never gives the stack ground truth.

use crate::control::{TetherFault, TetherMode};
use crate::geom::{Pose2, Vec2};
use crate::perception::RangeImage;
use crate::supervisor::{CueEvent, SupervisorState, TransitionRecord};

/// Wheel odometry over the last tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Odometry {
    /// Forward speed from the wheel encoders, m/s.
    pub v_mps: f64,
    /// Yaw rate from the wheel encoders, rad/s.
    pub yaw_rate_rps: f64,
}

/// The IMU at the end of the tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Imu {
    pub yaw_rate_rps: f64,
    /// Body pitch, positive nose down (the robot is an inverted pendulum), rad.
    pub pitch_rad: f64,
    pub roll_rad: f64,
    /// Forward specific force, m/s².
    pub accel_x_mps2: f64,
}

/// What the smart tether's own controller reports (it runs its 100 Hz force
/// loop on the winch, docs/design.md §4.4; the stack only sets its mode and reference).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TetherReport {
    /// Load-cell force, N (may be NaN when the sensor fails).
    pub force_n: f64,
    /// Cable paid out, m.
    pub cable_length_m: f64,
    pub at_full_travel: bool,
    pub fault: Option<TetherFault>,
}

/// The handle button and the technician's keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Buttons {
    /// The handle button (or the technician's key): acknowledge, go on.
    pub acknowledge: bool,
    /// A manual stop request.
    pub manual_stop: bool,
}

/// Everything the stack receives in one tick.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// Time of this tick, s (monotonic; the stack never reads a clock).
    pub t_s: f64,
    /// The LiDAR scan completed during the tick, with per-column pitch/roll
    /// filled from the IMU; `None` on a dropout.
    pub scan: Option<RangeImage>,
    pub odometry: Odometry,
    pub imu: Imu,
    /// NMEA sentences received during the tick (GGA, RMC); empty indoors.
    pub nmea: Vec<String>,
    pub tether: TetherReport,
    pub buttons: Buttons,
}

/// The tether's setpoint for its inner loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherSetpoint {
    pub mode: TetherMode,
    pub force_ref_n: f64,
}

/// A track as the stack shows it (for the TUI and the logs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackView {
    pub id: u64,
    pub position: Vec2,
    pub velocity: Vec2,
    pub confirmed: bool,
    pub is_user: bool,
}

/// What the stack knows about itself this tick, for screens and logs.
#[derive(Debug, Clone, Default)]
pub struct Telemetry {
    /// Localized pose, map frame.
    pub pose: Pose2,
    pub localization_quality: f64,
    /// Arc length along the mission plan, m.
    pub station_m: f64,
    pub remaining_m: f64,
    /// Robot–user distance along the heading, when the user is tracked, m.
    pub user_distance_m: Option<f64>,
    pub user_speed_mps: Option<f64>,
    pub user_position: Option<Vec2>,
    pub tracks: Vec<TrackView>,
    /// The chosen DWA trajectory.
    pub local_plan: Vec<Pose2>,
    /// Distance controller output, m/s.
    pub v_dist_mps: f64,
    /// DWA command, when one exists.
    pub v_dwa_mps: Option<f64>,
    pub omega_dwa_rps: Option<f64>,
    /// Non-ground points this tick (map frame, decimated for display).
    pub obstacle_points: Vec<Vec2>,
    pub handle_force_n: f64,
}

/// Everything the stack sends out in one tick.
#[derive(Debug, Clone)]
pub struct Outputs {
    pub t_s: f64,
    /// Speed reference to the robot's balancing controller, m/s.
    pub v_ref_mps: f64,
    /// Yaw-rate reference, rad/s.
    pub omega_ref_rps: f64,
    pub tether: TetherSetpoint,
    pub state: SupervisorState,
    pub transition: Option<TransitionRecord>,
    pub cues: Vec<CueEvent>,
    /// Why the acknowledgement was refused this tick, if it was.
    pub acknowledgement_refused: Option<String>,
    pub mission_complete: bool,
    pub telemetry: Telemetry,
}
