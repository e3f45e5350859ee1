//! Velocity selector (docs/design.md §4.11, paper §"Velocity Selector"): chooses the
//! (v_ref, ω_ref) sent to the vehicle from the local planner's (v_dwa, ω_dwa),
//! the distance controller's v_dist and the supervisor state.
//!
//! CRUISE: `v_ref = min(v_dwa, sat(v_dist))` with `sat(v_dist) = clamp(v_dist,
//! 0, v_max)`, and ω scaled so the arc keeps DWA's curvature. LOW SPEED: DWA's
//! pair is forwarded. LOST and both stopped states: (0, 0).

use super::SupervisorState;

/// Below this |v_dwa| (m/s) the DWA command is treated as a rotation in place,
/// where the ratio v_ref / v_dwa is numerically meaningless.
pub const PURE_ROTATION_SPEED_MPS: f64 = 1e-6;

/// The local planner's choice (docs/design.md §4.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DwaCommand {
    pub speed_mps: f64,
    pub yaw_rate_radps: f64,
}

/// The reference sent to the vehicle control unit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VelocityCommand {
    pub speed_mps: f64,
    pub yaw_rate_radps: f64,
}

impl VelocityCommand {
    /// Stand still.
    pub const STOP: Self = Self {
        speed_mps: 0.0,
        yaw_rate_radps: 0.0,
    };
}

/// Selects the velocity reference for `state`.
///
/// - `dwa`: the local planner's command, `None` when it found no viable
///   trajectory (then the robot stands still whatever the state).
/// - `v_dist_mps`: the distance controller's output (unbounded, docs/design.md §4.3).
/// - `v_max_mps`: the largest speed the local planner may select.
///
/// **Our reading of the yaw-rate formula.** The paper prints
/// `ω_ref = |v_dist / v_dwa| · ω_dwa`. That keeps DWA's curvature only when
/// `v_ref = v_dist`; when `v_dwa < v_dist` it would give `v_ref = v_dwa` with a
/// *larger* ω than DWA's, i.e. a tighter, unchecked arc, contradicting the
/// paper's own stated purpose ("an arc with the same curvature as the one
/// selected by the local planner"). We therefore use the selected speed:
/// `ω_ref = (v_ref / v_dwa) · ω_dwa`, whose ratio lies in [0, 1].
///
/// **The v_dwa → 0 case** (|v_dwa| < [`PURE_ROTATION_SPEED_MPS`], DWA asks for a
/// rotation in place). We take the limit of the formula above: the ratio
/// `min(v_dwa, v_dist_sat) / v_dwa` tends to 1 when `v_dist_sat > 0` and is 0
/// when `v_dist_sat = 0`. So the robot turns in place with DWA's ω when the
/// distance controller lets it go forward, and holds still when the distance
/// controller asks it to wait for the user.
///
/// **Hostile input.** Any non-finite input, or a non-finite or negative
/// `v_max_mps`, gives (0, 0). A negative `v_dwa` (reverse) is clamped to 0: the
/// guide never backs into the user it pulls. In LOW SPEED, a `v_dwa` above
/// `v_max_mps` is cut to `v_max_mps` with ω scaled to keep the curvature
/// (the planner should never exceed it; this only guards the invariant).
pub fn select_velocity(
    state: SupervisorState,
    dwa: Option<DwaCommand>,
    v_dist_mps: f64,
    v_max_mps: f64,
) -> VelocityCommand {
    let Some(dwa) = dwa else {
        return VelocityCommand::STOP;
    };
    let inputs_finite = dwa.speed_mps.is_finite()
        && dwa.yaw_rate_radps.is_finite()
        && v_max_mps.is_finite()
        && v_max_mps >= 0.0;
    if !inputs_finite {
        return VelocityCommand::STOP;
    }
    match state {
        SupervisorState::Lost | SupervisorState::StoppedHuman | SupervisorState::StoppedRobot => {
            VelocityCommand::STOP
        }
        SupervisorState::LowSpeed => scale_onto_arc(dwa, v_max_mps, v_max_mps),
        SupervisorState::Cruise => {
            if !v_dist_mps.is_finite() {
                return VelocityCommand::STOP;
            }
            let v_dist_sat_mps = v_dist_mps.clamp(0.0, v_max_mps);
            scale_onto_arc(dwa, v_dist_sat_mps, v_max_mps)
        }
    }
}

/// `v_ref = min(v_dwa, v_cap)` (with v_dwa clamped to [0, v_max]) and ω scaled
/// by `v_ref / v_dwa`, so that ω/v equals DWA's curvature.
fn scale_onto_arc(dwa: DwaCommand, v_cap_mps: f64, v_max_mps: f64) -> VelocityCommand {
    if dwa.speed_mps.abs() < PURE_ROTATION_SPEED_MPS {
        // Limit of the ratio as v_dwa → 0 (see `select_velocity`).
        let yaw_rate_radps = if v_cap_mps > 0.0 {
            dwa.yaw_rate_radps
        } else {
            0.0
        };
        return VelocityCommand {
            speed_mps: 0.0,
            yaw_rate_radps,
        };
    }
    if dwa.speed_mps < 0.0 {
        return VelocityCommand::STOP;
    }
    let v_dwa_mps = dwa.speed_mps.min(v_max_mps);
    let speed_mps = v_dwa_mps.min(v_cap_mps);
    let ratio = speed_mps / dwa.speed_mps;
    VelocityCommand {
        speed_mps,
        yaw_rate_radps: ratio * dwa.yaw_rate_radps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const ALL_STOPPED: [SupervisorState; 3] = [
        SupervisorState::Lost,
        SupervisorState::StoppedHuman,
        SupervisorState::StoppedRobot,
    ];

    fn dwa(speed_mps: f64, yaw_rate_radps: f64) -> Option<DwaCommand> {
        Some(DwaCommand {
            speed_mps,
            yaw_rate_radps,
        })
    }

    #[test]
    fn cruise_follows_distance_controller_when_slower_than_dwa() {
        // Hand computation: v_ref = min(1.2, 0.6) = 0.6; ω = 0.6/1.2 · 0.4 = 0.2.
        let out = select_velocity(SupervisorState::Cruise, dwa(1.2, 0.4), 0.6, 1.5);
        assert!((out.speed_mps - 0.6).abs() < 1e-12);
        assert!((out.yaw_rate_radps - 0.2).abs() < 1e-12);
    }

    #[test]
    fn cruise_keeps_dwa_pair_when_distance_controller_is_faster() {
        // The paper's |v_dist/v_dwa| would give ω = 1.0/0.5 · 0.3 = 0.6 here; ours keeps 0.3.
        let out = select_velocity(SupervisorState::Cruise, dwa(0.5, 0.3), 1.0, 1.5);
        assert_eq!(
            out,
            VelocityCommand {
                speed_mps: 0.5,
                yaw_rate_radps: 0.3
            }
        );
    }

    #[test]
    fn cruise_saturates_distance_controller_to_zero_and_v_max() {
        let back = select_velocity(SupervisorState::Cruise, dwa(1.0, 0.5), -0.7, 1.5);
        assert_eq!(back, VelocityCommand::STOP);
        // DWA above v_max (a planner bug) still cannot push past v_max.
        let fast = select_velocity(SupervisorState::Cruise, dwa(2.0, 0.4), 5.0, 1.5);
        assert!((fast.speed_mps - 1.5).abs() < 1e-12);
        assert!(
            (fast.yaw_rate_radps - 0.3).abs() < 1e-12,
            "curvature 0.2 1/m kept"
        );
    }

    #[test]
    fn pure_rotation_turns_only_when_distance_controller_lets_go() {
        let turn = select_velocity(SupervisorState::Cruise, dwa(0.0, 0.5), 0.4, 1.5);
        assert_eq!(
            turn,
            VelocityCommand {
                speed_mps: 0.0,
                yaw_rate_radps: 0.5
            }
        );
        let wait = select_velocity(SupervisorState::Cruise, dwa(0.0, 0.5), -0.2, 1.5);
        assert_eq!(wait, VelocityCommand::STOP);
    }

    #[test]
    fn pure_rotation_limit_matches_the_formula_near_zero() {
        // Second method: the general formula at v_dwa = 1e-4 (above ε) differs
        // from the ε-branch by at most the ratio's change, here exactly 0.
        let near = select_velocity(SupervisorState::Cruise, dwa(1e-4, 0.5), 0.4, 1.5);
        let at = select_velocity(SupervisorState::Cruise, dwa(0.0, 0.5), 0.4, 1.5);
        assert!((near.yaw_rate_radps - at.yaw_rate_radps).abs() < 1e-12);
        assert!((near.speed_mps - at.speed_mps).abs() <= 1e-4);
    }

    #[test]
    fn low_speed_forwards_dwa() {
        let out = select_velocity(SupervisorState::LowSpeed, dwa(0.8, -0.2), 0.1, 1.5);
        assert_eq!(
            out,
            VelocityCommand {
                speed_mps: 0.8,
                yaw_rate_radps: -0.2
            }
        );
    }

    #[test]
    fn stopped_states_and_no_trajectory_stand_still() {
        for state in ALL_STOPPED {
            assert_eq!(
                select_velocity(state, dwa(1.0, 0.3), 1.0, 1.5),
                VelocityCommand::STOP
            );
        }
        for state in SupervisorState::ALL {
            assert_eq!(
                select_velocity(state, None, 1.0, 1.5),
                VelocityCommand::STOP
            );
        }
    }

    #[test]
    fn hostile_input_stands_still() {
        for state in SupervisorState::ALL {
            for (v, w, d, m) in [
                (f64::NAN, 0.1, 1.0, 1.5),
                (1.0, f64::INFINITY, 1.0, 1.5),
                (1.0, 0.1, 1.0, f64::NAN),
                (1.0, 0.1, 1.0, -1.0),
                (-0.5, 0.1, 1.0, 1.5),
            ] {
                assert_eq!(
                    select_velocity(state, dwa(v, w), d, m),
                    VelocityCommand::STOP
                );
            }
        }
        let nan_dist = select_velocity(SupervisorState::Cruise, dwa(1.0, 0.1), f64::NAN, 1.5);
        assert_eq!(nan_dist, VelocityCommand::STOP);
    }

    fn any_state() -> impl Strategy<Value = SupervisorState> {
        prop::sample::select(SupervisorState::ALL.to_vec())
    }

    proptest! {
        #[test]
        fn speed_never_exceeds_planner_nor_v_max_nor_negative(
            state in any_state(),
            v_dwa in -2.0f64..3.0,
            w_dwa in -2.0f64..2.0,
            v_dist in -5.0f64..5.0,
            v_max in 0.0f64..2.0,
        ) {
            let out = select_velocity(state, dwa(v_dwa, w_dwa), v_dist, v_max);
            prop_assert!(out.speed_mps >= 0.0);
            prop_assert!(out.speed_mps <= v_max);
            prop_assert!(out.speed_mps <= v_dwa.max(0.0));
            prop_assert!(out.yaw_rate_radps.abs() <= w_dwa.abs() + 1e-12);
        }

        #[test]
        fn cruise_keeps_dwa_curvature_whenever_moving(
            v_dwa in 0.01f64..1.5,
            w_dwa in -1.0f64..1.0,
            v_dist in -2.0f64..3.0,
            v_max in 0.05f64..1.5,
        ) {
            let out = select_velocity(SupervisorState::Cruise, dwa(v_dwa, w_dwa), v_dist, v_max);
            if out.speed_mps > 0.0 {
                // Relative tolerance 1e-9 on the curvature ω/v (1/m).
                let kappa_dwa = w_dwa / v_dwa;
                let kappa = out.yaw_rate_radps / out.speed_mps;
                prop_assert!((kappa - kappa_dwa).abs() <= 1e-9 * (1.0 + kappa_dwa.abs()));
            }
        }
    }
}
