//! Recorder parameters and the choice of the edge's end nodes (docs/design.md §4.8).

use serde::{Deserialize, Serialize};

use super::RecorderError;

/// Tuning of decimation, simplification, snapping and pose gating.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecorderParams {
    /// Keep a pose once the robot has moved this far from the last kept one, e.g. 0.5.
    pub decimate_distance_m: f64,
    /// Keep a pose once the heading changed this much since the last kept one, e.g. 10° = 0.1745.
    pub decimate_heading_rad: f64,
    /// Douglas–Peucker tolerance, e.g. 0.05.
    pub simplify_tolerance_m: f64,
    /// Ends within this distance of an existing node snap to it, e.g. 1.0.
    pub snap_radius_m: f64,
    /// Poses implying a faster motion than this are localization jumps, e.g. 3.0
    /// (twice the 1.5 m/s guiding cap, so teleop never trips it).
    pub max_jump_speed_mps: f64,
    /// Distance always allowed between consecutive poses (localization jitter), e.g. 0.2.
    pub jump_slack_m: f64,
}

impl Default for RecorderParams {
    fn default() -> Self {
        Self {
            decimate_distance_m: 0.5,
            decimate_heading_rad: 10f64.to_radians(),
            simplify_tolerance_m: 0.05,
            snap_radius_m: 1.0,
            max_jump_speed_mps: 3.0,
            jump_slack_m: 0.2,
        }
    }
}

impl RecorderParams {
    /// Every field must be finite and positive (zero allowed for the slack).
    pub fn validate(&self) -> Result<(), RecorderError> {
        let fields = [
            ("decimate_distance_m", self.decimate_distance_m, false),
            ("decimate_heading_rad", self.decimate_heading_rad, false),
            ("simplify_tolerance_m", self.simplify_tolerance_m, false),
            ("snap_radius_m", self.snap_radius_m, true),
            ("max_jump_speed_mps", self.max_jump_speed_mps, false),
            ("jump_slack_m", self.jump_slack_m, true),
        ];
        for (field, value, zero_ok) in fields {
            let valid = value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0));
            if !valid {
                return Err(RecorderError::BadParams {
                    field,
                    message: format!("expected a finite positive number, found {value}"),
                });
            }
        }
        Ok(())
    }
}

/// Where the recorded edge starts.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartPoint {
    /// An existing POI or junction, by id; the edge starts exactly there.
    ExistingNode(u64),
    /// An existing POI, by name.
    ExistingPoi(String),
    /// A new POI at the first accepted pose.
    NewPoi(String),
    /// The nearest node within the snap radius of the first pose, else a new junction.
    Auto,
}

/// Where the recorded edge ends.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndPoint {
    /// The nearest existing node within the snap radius; an error if there is none.
    Snap,
    /// A POI with this name: the existing one if it is within the snap radius
    /// (re-recording), else a new one at the last pose.
    NewPoi(String),
    /// The nearest node within the snap radius, else a new junction at the last pose.
    Junction,
}
