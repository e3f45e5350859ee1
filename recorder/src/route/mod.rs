//! Route recording by driving (docs/design.md §3 "Route graph", §4.8).
//!
//! The flow: [`RecordingSession::start`] → [`RecordingSession::push_pose`]
//! per localized pose (journaled to `<routes>.journal`), [`annotate`] for
//! cues → [`RecordingSession::finish`] (decimate, Douglas–Peucker, snap the
//! ends, metadata) → [`RouteStore::commit_edge`] (diff and confirm when
//! re-recording; atomic write; journal removed; undo entry) →
//! [`RouteStore::undo`]. [`teleop`] reads `budde record --script` files; [`sim_drive`] drives
//! them (or the TUI's keys) through the simulator and the localizer.
//!
//! [`annotate`]: RecordingSession::annotate

pub mod atomic;
mod build;
pub mod decimate;
pub mod diff;
mod error;
mod features;
pub mod journal;
mod params;
pub mod pilot;
pub mod polyline;
pub mod script_gen;
mod session;
pub mod sim_drive;
pub mod simplify;
pub mod snap;
mod store;
pub mod teleop;
mod undo;

pub use atomic::FailPoint;
pub use build::{NewNode, PROVENANCE, RecordedEdge, RecordedRoute, RecordingStats};
pub use diff::EdgeDiff;
pub use error::RecorderError;
pub use features::RemovedFeature;
pub use journal::journal_path_for;
pub use params::{EndPoint, RecorderParams, StartPoint};
pub use pilot::{GuidedDrive, GuidedRoute, GuidedStep, PilotParams, parse_via, record_guided};
pub use session::{AcceptedPose, PendingCue, PoseVerdict, RecordingSession, RejectCounts};
pub use sim_drive::{DRIVE_DT_S, DrivenPose, SimSite, SimTeleop, record_script, script_start_pose};
pub use store::{CommitOutcome, RouteStore, undo_path_for};
pub use teleop::{TeleopScript, drive_unicycle};
pub use undo::UndoEntry;
