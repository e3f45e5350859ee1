//! Human-readable reasons for the supervisor's transitions (docs/design.md §4.12: "every
//! transition is logged with its reason"). Kept apart so `fsm.rs` reads as logic.

use super::fsm::{SupervisorInput, SupervisorParams, Transition};

pub(super) fn localization_poor(threshold: f64, hold_s: f64) -> (Transition, String) {
    (
        Transition::T1LocalizationPoor,
        format!("localization quality below {threshold:.2} for {hold_s:.1} s"),
    )
}

pub(super) fn localization_recovered(threshold: f64, hold_s: f64) -> (Transition, String) {
    (
        Transition::T2LocalizationRecovered,
        format!(
            "localization quality above {threshold:.2} for {hold_s:.1} s; waiting for acknowledgement"
        ),
    )
}

pub(super) fn refused_localization(quality: f64, threshold: f64) -> String {
    format!("localization quality {quality:.2} not above {threshold:.2}")
}

pub(super) fn user_lost(after_s: f64) -> (Transition, String) {
    (
        Transition::T5UserLost,
        format!("no user track for {after_s:.1} s"),
    )
}

pub(super) fn user_too_far(
    distance_m: f64,
    input: &SupervisorInput,
    p: &SupervisorParams,
) -> String {
    if distance_m > p.too_far_m() {
        format!(
            "user {distance_m:.1} m behind, more than d0 + {:.1} m ({:.1} m)",
            p.too_far_margin_m,
            p.too_far_m()
        )
    } else if input.winch_at_full_travel {
        "winch at full travel".to_owned()
    } else {
        format!("user {distance_m:.1} m behind")
    }
}

pub(super) fn picked_up_speed(
    input: &SupervisorInput,
    p: &SupervisorParams,
) -> (Transition, String) {
    let user_mps = input.user.map_or(f64::NAN, |u| u.speed_mps);
    (
        Transition::T4PickedUpSpeed,
        format!(
            "robot {:.2} m/s and user {user_mps:.2} m/s at or above {:.1} m/s for {:.1} s",
            input.robot_speed_mps, p.pickup_speed_mps, p.pickup_hold_s
        ),
    )
}

pub(super) fn trajectory_found() -> (Transition, String) {
    (
        Transition::T7TrajectoryFound,
        "local planner found a viable trajectory".to_owned(),
    )
}
