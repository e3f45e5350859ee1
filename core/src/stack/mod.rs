//! The onboard stack as one deterministic tick (SPEC §2): localization →
//! perception → tracking → user selection → costmap → DWA → distance
//! controller → velocity selector → supervisor → tether setpoint → cues.

pub mod io;
pub mod record;

pub use io::{Buttons, Imu, Inputs, Odometry, Outputs, Telemetry, TetherReport, TetherSetpoint, TrackView};
pub use record::{TickRecord, TickSink};
