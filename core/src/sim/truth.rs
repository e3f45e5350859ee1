//! Ground truth of a simulated tick: used only to score runs and draw them,
//! never fed to the stack (docs/design.md §5 "honest").

use crate::geom::{Pose2, Vec2};
use crate::sim::Surface;

/// One simulated person.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonTruth {
    /// Stable id; the guided user is id 0.
    pub id: u64,
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius_m: f64,
    pub height_m: f64,
}

/// The whole simulated world at the end of a tick.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    pub t_s: f64,
    pub robot: Pose2,
    pub robot_speed_mps: f64,
    /// Body pitch, positive nose down, rad.
    pub robot_pitch_rad: f64,
    /// The guided user (id 0).
    pub user: PersonTruth,
    /// Everyone else.
    pub pedestrians: Vec<PersonTruth>,
    /// Force on the handle, N.
    pub handle_force_n: f64,
    /// Whether the user holds the handle.
    pub user_holds_handle: bool,
    /// Distance from the robot's footprint to the nearest solid or passer-by
    /// (the guided user excluded), m (negative when overlapping).
    pub robot_clearance_m: f64,
    pub robot_collision: bool,
    pub user_collision: bool,
    /// What the robot's centre stands on.
    pub robot_surface: Surface,
    /// Open fraction of each door, in the world's order.
    pub doors_open: Vec<f64>,
}
