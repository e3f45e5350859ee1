//! Tracking and user selection (docs/design.md §4.6): a multi-target constant-velocity
//! Kalman tracker over perception's human-sized detections, the selection of
//! the user's track in the ROI behind the robot, and the simulation scores
//! (user-selection share, user-ID switches, CLEAR MOT).
//!
//! Data flow: `&[Detection]` → [`Tracker::update`] → `&[Track]` →
//! [`UserSelector::select`] → `Option<UserEstimate>` (distance controller).
//! [`TrackingScorer`] consumes tracks plus ground truth in simulation only.

pub mod assignment;
pub mod kalman;
pub mod score;
pub mod tracker;
pub mod user;

pub use assignment::{AssignmentError, solve_assignment};
pub use kalman::{CvKalman, KalmanError, KalmanParams};
pub use score::{
    Hypothesis, ScoreParams, TrackingScorer, TrackingScores, TruthPerson, confirmed_hypotheses,
};
pub use tracker::{Detection, StepQuality, Track, Tracker, TrackerParams, UpdateReport};
pub use user::{UserEstimate, UserRoi, UserSelector, UserSelectorParams};
