//! Supervisor stage of the tick (docs/design.md §4.11–§4.14): the velocity selector that
//! fuses the local planner's and the distance controller's references, the
//! supervisory FSM of the paper (LOST, STOPPED HUMAN, STOPPED ROBOT, LOW SPEED,
//! CRUISE, transitions T1–T7), the spoken-cue engine and the cue sinks.
//!
//! Everything here is pure logic driven by the tick, except [`sink::EspeakSink`],
//! which spawns `espeak-ng` on a robot.

pub mod cues;
mod cues_text;
pub mod fsm;
mod fsm_reasons;
pub mod selector;
pub mod sink;

#[cfg(test)]
mod cues_tests;
#[cfg(test)]
mod fsm_tests;

pub use cues::{
    CueEngine, CueEvent, CueEventKind, CueParams, Obstruction, PlannedCueInput, StopCue,
};
pub use fsm::{
    Supervisor, SupervisorInput, SupervisorOutput, SupervisorParams, SupervisorParamsError,
    TetherMode, Transition, TransitionRecord, UserObservation,
};
pub use selector::{DwaCommand, VelocityCommand, select_velocity};
pub use sink::{CueSink, EspeakSink, TextSink};

use serde::{Deserialize, Serialize};

/// The five states of the paper's supervisory FSM (docs/design.md §4.12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum SupervisorState {
    /// Localization is poor: stand still until it recovers (T1 in, T2 out).
    Lost,
    /// A user-related stop (T5); only the user's acknowledgement (T3) restarts.
    StoppedHuman,
    /// The local planner found no viable trajectory (T6); restarts by itself (T7).
    StoppedRobot,
    /// Start-up phase: the local planner's velocities are forwarded directly.
    LowSpeed,
    /// Nominal guiding: the distance controller and the local planner are fused.
    Cruise,
}

impl SupervisorState {
    /// All states, in a fixed order (used to index per-state accumulators).
    pub const ALL: [Self; 5] = [
        Self::Lost,
        Self::StoppedHuman,
        Self::StoppedRobot,
        Self::LowSpeed,
        Self::Cruise,
    ];

    /// Position in [`Self::ALL`].
    pub fn index(self) -> usize {
        match self {
            Self::Lost => 0,
            Self::StoppedHuman => 1,
            Self::StoppedRobot => 2,
            Self::LowSpeed => 3,
            Self::Cruise => 4,
        }
    }

    /// Whether the velocity selector lets the robot move in this state.
    pub fn is_moving(self) -> bool {
        matches!(self, Self::LowSpeed | Self::Cruise)
    }

    /// The paper's name of the state, e.g. `STOPPED HUMAN`.
    pub fn paper_name(self) -> &'static str {
        match self {
            Self::Lost => "LOST",
            Self::StoppedHuman => "STOPPED HUMAN",
            Self::StoppedRobot => "STOPPED ROBOT",
            Self::LowSpeed => "LOW SPEED",
            Self::Cruise => "CRUISE",
        }
    }
}

impl std::fmt::Display for SupervisorState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.paper_name())
    }
}
