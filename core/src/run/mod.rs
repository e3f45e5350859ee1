//! Dry runs (issue 6): the runner that steps the simulator and the stack and
//! hands every tick to its sinks, and the run summary (SPEC §6).

pub mod summary;
pub mod track_score;

pub use summary::{ErrorStats, Outcome, RunSummary, Stats, SummaryBuilder, SummaryHead};
pub mod runner;

pub use runner::{AckPolicy, DryRun, RunConfig, RunError};
pub use track_score::{RunTrackingScorer, TrackingFigures};
