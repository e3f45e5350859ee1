//! Dry runs: the runner that steps the simulator and the stack and
//! hands every tick to its sinks, and the run summary (docs/design.md §6); the
//! localization dry run, driving the robot along a plan while the
//! stack's localization front estimates its pose.

pub mod campaign;
pub mod eager;
pub mod summary;
pub mod track_score;

pub use summary::{ErrorStats, Outcome, RunSummary, Stats, SummaryBuilder, SummaryHead};
pub mod localize;
pub mod localize_report;
pub mod pursuit;
pub mod runner;

pub use campaign::{CampaignAggregate, CampaignRecord, RunFailure, Spread};
pub use eager::run_eager;
pub use localize::{DOOR_RADIUS_M, LocalizationRun, LocalizeConfig};
pub use localize_report::{
    LocalizationBar, LocalizationReport, LocalizationTick, PositionErrorStats,
};
pub use pursuit::{PurePursuit, PursuitCommand, PursuitParams};
pub use runner::{AckPolicy, DryRun, RunConfig, RunError};
pub use track_score::{RunTrackingScorer, TrackingFigures};
