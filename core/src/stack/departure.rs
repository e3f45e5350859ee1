//! The turn at a stop whose next leg leaves the way the robot came
//! (`docs/stops.md`): a room, a dead end, a desk the route comes back from.
//! The robot arrived with the user behind it, between it and the way out;
//! driving off would mean driving at the user. So, once the user has
//! acknowledged, the robot turns in place to the new leg's heading (the
//! footprint checked at every step of the turn), says so, and waits, still,
//! for the user to come round to the handle behind it (the user selector
//! sees them again in its region behind the robot); then the leg starts as
//! any other.
//!
//! While it turns and waits the user is out of the region the selector
//! watches by design: the supervisor is given the user's last observation
//! for at most [`AWAIT_USER_S`], every other check (localization, manual
//! stop, tether faults, the footprint) runs as always. After that the user
//! counts as lost and the usual stop (T5) and acknowledgement take over.

use crate::geom::{Pose2, wrap_angle};
use crate::planning::costmap::Costmap;
use crate::planning::dwa::Dwa;
use crate::supervisor::{DwaCommand, UserObservation};

/// A leg whose start heading differs from the robot's by more than this
/// starts with a turn in place, rad (100°).
pub const TURN_AROUND_MIN_RAD: f64 = 100.0 * std::f64::consts::PI / 180.0;
/// The turn ends within this of the leg's heading, rad (8°).
const ALIGNED_RAD: f64 = 8.0 * std::f64::consts::PI / 180.0;
/// Yaw-rate cap of the turn, rad/s, and its proportional gain, 1/s.
const TURN_RATE_MAX_RPS: f64 = 0.5;
const TURN_GAIN_PER_S: f64 = 1.2;
/// The footprint is checked along the next this many seconds of the turn.
const TURN_CHECK_S: f64 = 0.5;
/// Yaw step of that check, rad (3°).
const TURN_CHECK_STEP_RAD: f64 = 3.0 * std::f64::consts::PI / 180.0;
/// Longest time the turn and the wait for the user may take, s.
pub const AWAIT_USER_S: f64 = 25.0;
/// Where the leg's heading is read: a little way in, past any jitter of
/// the recording at its first point, m.
const HEADING_AT_M: f64 = 0.3;

/// Where a departure turn is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Departure {
    /// Turning in place to `yaw_rad`, since `since_s`; then waiting for the
    /// user if `await_user` (a turn round), else going on at once (a pivot,
    /// `pivot.rs`: the user stays behind, to one side, and the handle leads).
    Turning {
        yaw_rad: f64,
        since_s: f64,
        await_user: bool,
    },
    /// Turned; waiting for the user to come round, since `since_s` (the turn's start).
    AwaitingUser { since_s: f64 },
}

/// What a departure turn asks of this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepartureStep {
    pub command: DwaCommand,
    /// Whether the footprint is free over the next part of the turn.
    pub viable: bool,
    /// The user observation the supervisor is given.
    pub user: Option<UserObservation>,
    /// Whether the turn began this tick (its cue is spoken).
    pub began: bool,
}

/// Whether a leg starting with `leg_heading_rad` needs a turn from `pose`.
pub fn needs_turn(pose: Pose2, leg_heading_rad: f64) -> bool {
    wrap_angle(leg_heading_rad - pose.yaw_rad).abs() > TURN_AROUND_MIN_RAD
}

/// Heading of a leg at its start, for [`needs_turn`].
pub fn leg_start_heading(leg: &crate::planning::plan::MissionPlan) -> f64 {
    leg.heading_at(HEADING_AT_M.min(0.5 * leg.length_m()))
}

/// Advances `state` by one tick from `pose` at `t_s`: `None` when the
/// departure is over (the leg goes on as usual). `user_seen` says whether the
/// selector sees the user in its region this tick; `held` is the user's last
/// observation before the turn.
pub fn step(
    state: &mut Option<Departure>,
    pose: Pose2,
    t_s: f64,
    user_seen: bool,
    held: Option<UserObservation>,
    dwa: &mut Dwa,
    costmap: &Costmap,
) -> Option<DepartureStep> {
    let began = matches!(state, Some(Departure::Turning { since_s, .. }) if *since_s == t_s);
    let since = match *state {
        Some(Departure::Turning { since_s, .. } | Departure::AwaitingUser { since_s }) => since_s,
        None => return None,
    };
    if t_s - since > AWAIT_USER_S {
        *state = None;
        return None;
    }
    if let Some(Departure::Turning {
        yaw_rad,
        since_s,
        await_user,
    }) = *state
    {
        let err = wrap_angle(yaw_rad - pose.yaw_rad);
        if err.abs() > ALIGNED_RAD {
            let omega = (TURN_GAIN_PER_S * err).clamp(-TURN_RATE_MAX_RPS, TURN_RATE_MAX_RPS);
            let sweep = (omega * TURN_CHECK_S).abs().min(err.abs());
            let steps = (sweep / TURN_CHECK_STEP_RAD).ceil().max(1.0) as usize;
            let viable = (0..=steps).all(|k| {
                let yaw = pose.yaw_rad + err.signum() * sweep * k as f64 / steps as f64;
                dwa.pose_free(costmap, Pose2::new(pose.x_m, pose.y_m, yaw))
            });
            return Some(DepartureStep {
                command: DwaCommand {
                    speed_mps: 0.0,
                    yaw_rate_radps: if viable { omega } else { 0.0 },
                },
                viable,
                user: held,
                began,
            });
        }
        if !await_user {
            *state = None;
            return None;
        }
        *state = Some(Departure::AwaitingUser { since_s });
    }
    if user_seen {
        *state = None;
        return None;
    }
    Some(DepartureStep {
        command: DwaCommand {
            speed_mps: 0.0,
            yaw_rate_radps: 0.0,
        },
        viable: true,
        user: held,
        began,
    })
}
