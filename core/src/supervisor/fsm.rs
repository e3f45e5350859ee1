//! Supervisor FSM (docs/design.md §4.12 with the thresholds of §4.14; paper §"Supervisor").
//!
//! One [`Supervisor::step`] per tick evaluates the transitions of the paper's
//! figure from the current state, takes at most one, logs it with a
//! human-readable reason and accumulates the time spent in each state.
//!
//! Which transitions are checked from which state:
//!
//! | from | checked, in priority order |
//! |---|---|
//! | LOST | T2 |
//! | STOPPED HUMAN | T1, T3 |
//! | STOPPED ROBOT | T1, T5, T7 |
//! | LOW SPEED | T1, T5, T6, T4 |
//! | CRUISE | T1, T5, T6 |
//!
//! Priorities when several fire in one tick: T1 > T5 > T6 (a lost robot cannot
//! trust anything else; a user-related stop needs an acknowledgement and so is
//! stickier than a robot stop). Within T5: manual stop > tether fault > user
//! lost > user too far > destination reached (the most urgent reason is the one
//! spoken and logged). T5 is not checked from STOPPED HUMAN (already there) nor
//! from LOST (T2 leads to STOPPED HUMAN anyway, so every stop reason is handled by
//! the acknowledgement that follows).
//!
//! **Tether fault** → `T5TetherFault`, a T5 variant we added: the handle force
//! can no longer be controlled, which is a user-related reason to stop (the
//! paper's T5 family) and must not restart without the user (T3 is refused while
//! the fault lasts).
//!
//! Hold times: a condition observed at n consecutive ticks has held for n·dt;
//! it fires once that reaches the hold time (with 0.1 s ticks: 0.3 s → 3rd tick,
//! 0.5 s → 5th, 1.0 s → 10th). Comparisons allow [`HOLD_TOLERANCE_S`] so that
//! ten sums of 0.1 reach 1.0.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::SupervisorState;
use super::fsm_reasons as reasons;

/// Slack on hold-time comparisons: repeated sums of 0.1 s fall short by ~1e-16 s.
pub const HOLD_TOLERANCE_S: f64 = 1e-9;

/// The transitions of the paper's FSM figure (T5 split by reason).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Transition {
    T1LocalizationPoor,
    T2LocalizationRecovered,
    T3Acknowledged,
    T4PickedUpSpeed,
    T5UserLost,
    T5UserTooFar,
    T5ManualStop,
    T5DestinationReached,
    /// Our addition (see the module header).
    T5TetherFault,
    T6NoViableTrajectory,
    T7TrajectoryFound,
}

impl Transition {
    /// The paper's number of the transition (T5 for every T5 variant).
    pub fn number(self) -> u8 {
        match self {
            Self::T1LocalizationPoor => 1,
            Self::T2LocalizationRecovered => 2,
            Self::T3Acknowledged => 3,
            Self::T4PickedUpSpeed => 4,
            Self::T5UserLost
            | Self::T5UserTooFar
            | Self::T5ManualStop
            | Self::T5DestinationReached
            | Self::T5TetherFault => 5,
            Self::T6NoViableTrajectory => 6,
            Self::T7TrajectoryFound => 7,
        }
    }
}

/// One logged transition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransitionRecord {
    pub t_s: f64,
    pub from: SupervisorState,
    pub to: SupervisorState,
    pub transition: Transition,
    /// For people, e.g. "user 2.7 m behind, more than d0 + 1.0 m (2.5 m)".
    pub reason: String,
}

/// The selected user track, as seen this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UserObservation {
    /// Robot–user distance d (m), positive with the user behind.
    pub distance_m: f64,
    pub speed_mps: f64,
}

/// What the supervisor sees each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupervisorInput {
    pub t_s: f64,
    /// Localization quality in [0, 1]; NaN counts as poor.
    pub localization_quality: f64,
    /// `None` when no user track is selected this tick.
    pub user: Option<UserObservation>,
    pub winch_at_full_travel: bool,
    pub robot_speed_mps: f64,
    /// Whether the local planner found a viable trajectory.
    pub dwa_viable: bool,
    /// Handle button or technician key pressed this tick.
    pub acknowledged: bool,
    pub manual_stop: bool,
    pub destination_reached: bool,
    pub tether_fault: bool,
}

/// Thresholds of docs/design.md §4.14 (all configurable).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupervisorParams {
    /// Reference distance d0 (m), from the profile. Example: 1.5
    pub d0_m: f64,
    /// T5 user too far when d > d0 + this (m). Example: 1.0
    pub too_far_margin_m: f64,
    /// T5 user lost after this long without a selected track (s). Example: 1.0
    pub user_lost_after_s: f64,
    /// T4 robot and user speed threshold (m/s). Example: 0.3
    pub pickup_speed_mps: f64,
    /// T4 hold time (s). Example: 0.5
    pub pickup_hold_s: f64,
    /// T1 when quality is below this. Example: 0.3
    pub quality_poor: f64,
    /// T2 (and T3's check) when quality is above this. Example: 0.6
    pub quality_good: f64,
    /// T1 hold time (s). Example: 0.3
    pub poor_hold_s: f64,
    /// T2 hold time (s). Example: 1.0
    pub good_hold_s: f64,
    /// Minimum time in LOW SPEED before T4, the profile's low-speed start (s). Example: 3.0
    pub low_speed_min_s: f64,
}

impl Default for SupervisorParams {
    /// docs/design.md §4.14 with a blind user's d0 and the example profile's 3 s start.
    fn default() -> Self {
        Self {
            d0_m: 1.5,
            too_far_margin_m: 1.0,
            user_lost_after_s: 1.0,
            pickup_speed_mps: 0.3,
            pickup_hold_s: 0.5,
            quality_poor: 0.3,
            quality_good: 0.6,
            poor_hold_s: 0.3,
            good_hold_s: 1.0,
            low_speed_min_s: 3.0,
        }
    }
}

/// A rejected [`SupervisorParams`] field.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SupervisorParamsError {
    #[error("supervisor parameter `{field}` must be finite and ≥ 0, got {value}")]
    NotNonNegative { field: &'static str, value: f64 },
    #[error("quality_good ({good}) must not be below quality_poor ({poor})")]
    QualityThresholdsCrossed { poor: f64, good: f64 },
}

impl SupervisorParams {
    /// Checks that every field is finite and non-negative and the quality band is ordered.
    pub fn validate(&self) -> Result<(), SupervisorParamsError> {
        let fields = [
            ("d0_m", self.d0_m),
            ("too_far_margin_m", self.too_far_margin_m),
            ("user_lost_after_s", self.user_lost_after_s),
            ("pickup_speed_mps", self.pickup_speed_mps),
            ("pickup_hold_s", self.pickup_hold_s),
            ("quality_poor", self.quality_poor),
            ("quality_good", self.quality_good),
            ("poor_hold_s", self.poor_hold_s),
            ("good_hold_s", self.good_hold_s),
            ("low_speed_min_s", self.low_speed_min_s),
        ];
        for (field, value) in fields {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SupervisorParamsError::NotNonNegative { field, value });
            }
        }
        if self.quality_good < self.quality_poor {
            return Err(SupervisorParamsError::QualityThresholdsCrossed {
                poor: self.quality_poor,
                good: self.quality_good,
            });
        }
        Ok(())
    }

    /// The T5 "too far" distance, d0 + margin (m).
    pub fn too_far_m(&self) -> f64 {
        self.d0_m + self.too_far_margin_m
    }
}

/// Tether mode commanded with the state (docs/design.md §4.4): constant force while
/// moving, reel held while stopped. One type with the tether controller's.
pub use crate::control::TetherMode;

/// The supervisor's answer for one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct SupervisorOutput {
    /// The state after this tick.
    pub state: SupervisorState,
    pub transition: Option<TransitionRecord>,
    pub tether_mode: TetherMode,
    /// Why an acknowledgement this tick did not start the robot (T3 refused).
    pub acknowledgement_refused: Option<String>,
}

/// The supervisory FSM with its hold timers, transition log and time per state.
#[derive(Debug, Clone)]
pub struct Supervisor {
    params: SupervisorParams,
    state: SupervisorState,
    poor_for_s: f64,
    good_for_s: f64,
    user_missing_for_s: f64,
    picked_up_for_s: f64,
    in_state_for_s: f64,
    time_in_state_s: [f64; 5],
    log: Vec<TransitionRecord>,
}

impl Supervisor {
    /// A supervisor in STOPPED HUMAN (the paper's initial state).
    pub fn new(params: SupervisorParams) -> Result<Self, SupervisorParamsError> {
        params.validate()?;
        Ok(Self {
            params,
            state: SupervisorState::StoppedHuman,
            poor_for_s: 0.0,
            good_for_s: 0.0,
            user_missing_for_s: 0.0,
            picked_up_for_s: 0.0,
            in_state_for_s: 0.0,
            time_in_state_s: [0.0; 5],
            log: Vec::new(),
        })
    }

    pub fn state(&self) -> SupervisorState {
        self.state
    }

    pub fn params(&self) -> &SupervisorParams {
        &self.params
    }

    /// Every transition taken so far, in order.
    pub fn transitions(&self) -> &[TransitionRecord] {
        &self.log
    }

    /// Total time spent in `state` (s).
    pub fn time_in_state_s(&self, state: SupervisorState) -> f64 {
        self.time_in_state_s[state.index()]
    }

    /// Advances one tick of `dt_s` seconds. A non-finite or negative `dt_s`
    /// counts as 0 (no timer advances; instantaneous conditions still apply).
    pub fn step(&mut self, input: &SupervisorInput, dt_s: f64) -> SupervisorOutput {
        let dt_s = if dt_s.is_finite() && dt_s > 0.0 {
            dt_s
        } else {
            0.0
        };
        self.time_in_state_s[self.state.index()] += dt_s;
        self.in_state_for_s += dt_s;
        self.update_timers(input, dt_s);

        let mut acknowledgement_refused = None;
        let fired = match self.state {
            SupervisorState::Lost => self.check_t2(),
            SupervisorState::StoppedHuman => self.check_t1().or_else(|| {
                let t3 = self.check_t3(input);
                match t3 {
                    Ok(fired) => fired,
                    Err(why) => {
                        acknowledgement_refused = Some(why);
                        None
                    }
                }
            }),
            SupervisorState::StoppedRobot => self
                .check_t1()
                .or_else(|| self.check_t5(input))
                .or_else(|| input.dwa_viable.then(reasons::trajectory_found)),
            SupervisorState::LowSpeed => self
                .check_t1()
                .or_else(|| self.check_t5(input))
                .or_else(|| Self::check_t6(input))
                .or_else(|| self.check_t4(input)),
            SupervisorState::Cruise => self
                .check_t1()
                .or_else(|| self.check_t5(input))
                .or_else(|| Self::check_t6(input)),
        };

        let transition = fired.map(|(transition, reason)| {
            let record = TransitionRecord {
                t_s: input.t_s,
                from: self.state,
                to: target_of(transition),
                transition,
                reason,
            };
            self.enter(record.to);
            self.log.push(record.clone());
            record
        });
        SupervisorOutput {
            state: self.state,
            transition,
            tether_mode: if self.state.is_moving() {
                TetherMode::Normal
            } else {
                TetherMode::Stop
            },
            acknowledgement_refused,
        }
    }

    fn enter(&mut self, state: SupervisorState) {
        self.state = state;
        self.in_state_for_s = 0.0;
        self.picked_up_for_s = 0.0;
        if state == SupervisorState::Lost {
            // Recovery must be observed afresh after entering LOST.
            self.good_for_s = 0.0;
        }
    }

    fn update_timers(&mut self, input: &SupervisorInput, dt_s: f64) {
        let quality = input.localization_quality;
        // NaN counts as poor, never as good.
        let poor = quality.is_nan() || quality < self.params.quality_poor;
        let good = quality > self.params.quality_good;
        self.poor_for_s = if poor { self.poor_for_s + dt_s } else { 0.0 };
        self.good_for_s = if good { self.good_for_s + dt_s } else { 0.0 };
        self.user_missing_for_s = if usable_user(input).is_some() {
            0.0
        } else {
            self.user_missing_for_s + dt_s
        };
        let p = self.params.pickup_speed_mps;
        let picked_up = self.state == SupervisorState::LowSpeed
            && input.robot_speed_mps >= p
            && usable_user(input).is_some_and(|u| u.speed_mps >= p);
        self.picked_up_for_s = if picked_up {
            self.picked_up_for_s + dt_s
        } else {
            0.0
        };
    }

    fn check_t1(&self) -> Option<(Transition, String)> {
        held(self.poor_for_s, self.params.poor_hold_s)
            .then(|| reasons::localization_poor(self.params.quality_poor, self.params.poor_hold_s))
    }

    fn check_t2(&self) -> Option<(Transition, String)> {
        held(self.good_for_s, self.params.good_hold_s).then(|| {
            reasons::localization_recovered(self.params.quality_good, self.params.good_hold_s)
        })
    }

    /// `Ok(Some)` starts, `Ok(None)` means no acknowledgement this tick,
    /// `Err(why)` an acknowledgement that was refused.
    fn check_t3(&self, input: &SupervisorInput) -> Result<Option<(Transition, String)>, String> {
        if !input.acknowledged {
            return Ok(None);
        }
        let quality = input.localization_quality;
        if quality.is_nan() || quality <= self.params.quality_good {
            return Err(reasons::refused_localization(
                quality,
                self.params.quality_good,
            ));
        }
        if input.manual_stop {
            return Err("manual stop still requested".to_owned());
        }
        if input.tether_fault {
            return Err("tether fault".to_owned());
        }
        let Some(user) = usable_user(input) else {
            return Err("no user at the handle".to_owned());
        };
        if user.distance_m > self.params.too_far_m() || input.winch_at_full_travel {
            return Err(reasons::user_too_far(user.distance_m, input, &self.params));
        }
        Ok(Some((
            Transition::T3Acknowledged,
            "acknowledged by the user".to_owned(),
        )))
    }

    fn check_t4(&self, input: &SupervisorInput) -> Option<(Transition, String)> {
        let speed_held = held(self.picked_up_for_s, self.params.pickup_hold_s);
        let start_elapsed = held(self.in_state_for_s, self.params.low_speed_min_s);
        (speed_held && start_elapsed).then(|| reasons::picked_up_speed(input, &self.params))
    }

    fn check_t5(&self, input: &SupervisorInput) -> Option<(Transition, String)> {
        if input.manual_stop {
            return Some((Transition::T5ManualStop, "manual stop requested".to_owned()));
        }
        if input.tether_fault {
            return Some((Transition::T5TetherFault, "tether fault".to_owned()));
        }
        if held(self.user_missing_for_s, self.params.user_lost_after_s) {
            return Some(reasons::user_lost(self.params.user_lost_after_s));
        }
        if let Some(user) = usable_user(input)
            && user.distance_m > self.params.too_far_m()
        {
            return Some((
                Transition::T5UserTooFar,
                reasons::user_too_far(user.distance_m, input, &self.params),
            ));
        }
        if input.winch_at_full_travel {
            return Some((Transition::T5UserTooFar, "winch at full travel".to_owned()));
        }
        if input.destination_reached {
            return Some((
                Transition::T5DestinationReached,
                "destination reached".to_owned(),
            ));
        }
        None
    }

    fn check_t6(input: &SupervisorInput) -> Option<(Transition, String)> {
        (!input.dwa_viable).then(|| {
            (
                Transition::T6NoViableTrajectory,
                "local planner found no viable trajectory".to_owned(),
            )
        })
    }
}

/// The state each transition leads to.
pub fn target_of(transition: Transition) -> SupervisorState {
    match transition {
        Transition::T1LocalizationPoor => SupervisorState::Lost,
        Transition::T2LocalizationRecovered
        | Transition::T5UserLost
        | Transition::T5UserTooFar
        | Transition::T5ManualStop
        | Transition::T5DestinationReached
        | Transition::T5TetherFault => SupervisorState::StoppedHuman,
        Transition::T3Acknowledged | Transition::T7TrajectoryFound => SupervisorState::LowSpeed,
        Transition::T4PickedUpSpeed => SupervisorState::Cruise,
        Transition::T6NoViableTrajectory => SupervisorState::StoppedRobot,
    }
}

fn held(elapsed_s: f64, hold_s: f64) -> bool {
    elapsed_s >= hold_s - HOLD_TOLERANCE_S
}

/// The user observation if its numbers are finite; a NaN track counts as no track.
fn usable_user(input: &SupervisorInput) -> Option<UserObservation> {
    input
        .user
        .filter(|u| u.distance_m.is_finite() && u.speed_mps.is_finite())
}
