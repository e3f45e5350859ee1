//! Property tests of the supervisor FSM (docs/design.md §4.12, docs/style.md "Tests, benchmarks, determinism"):
//! after STOPPED HUMAN it never moves without an acknowledgement, and from LOST
//! it never moves without a held quality recovery and then an acknowledgement.

use budde_core::supervisor::{
    Supervisor, SupervisorInput, SupervisorParams, SupervisorState, Transition, UserObservation,
};
use proptest::prelude::*;

const DT_S: f64 = 0.1;

fn any_input() -> impl Strategy<Value = SupervisorInput> {
    let quality = prop_oneof![
        3 => Just(0.9),
        1 => Just(0.45),
        1 => Just(0.1),
        1 => Just(f64::NAN),
        2 => 0.0f64..1.0,
    ];
    let user = prop_oneof![
        4 => (0.3f64..3.5, 0.0f64..1.0).prop_map(|(d, v)| Some(UserObservation { distance_m: d, speed_mps: v })),
        1 => Just(None),
    ];
    (
        quality,
        user,
        prop::bool::weighted(0.05),
        0.0f64..1.0,
        prop::bool::weighted(0.85),
        prop::bool::weighted(0.15),
        prop::bool::weighted(0.03),
        prop::bool::weighted(0.02),
        prop::bool::weighted(0.02),
    )
        .prop_map(
            |(q, user, winch, robot, viable, ack, manual, dest, fault)| SupervisorInput {
                t_s: 0.0,
                localization_quality: q,
                user,
                winch_at_full_travel: winch,
                robot_speed_mps: robot,
                dwa_viable: viable,
                acknowledged: ack,
                manual_stop: manual,
                destination_reached: dest,
                tether_fault: fault,
            },
        )
}

fn params() -> SupervisorParams {
    SupervisorParams {
        low_speed_min_s: 0.5,
        ..SupervisorParams::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn never_moves_after_stopped_human_without_acknowledgement(
        inputs in prop::collection::vec(any_input(), 1..300)
    ) {
        let mut sup = Supervisor::new(params()).expect("valid params");
        // Initial state is STOPPED HUMAN, so no acknowledgement has been seen yet.
        let mut acked_since_stopped_human = false;
        for (k, input) in inputs.iter().enumerate() {
            let input = SupervisorInput { t_s: k as f64 * DT_S, ..*input };
            let before = sup.state();
            if before == SupervisorState::StoppedHuman && input.acknowledged {
                acked_since_stopped_human = true;
            }
            let out = sup.step(&input, DT_S);
            if out.state == SupervisorState::StoppedHuman && before != SupervisorState::StoppedHuman {
                acked_since_stopped_human = false;
            }
            if out.state.is_moving() {
                prop_assert!(acked_since_stopped_human, "moving at tick {k} without acknowledgement");
            }
            if let Some(r) = &out.transition
                && r.from == SupervisorState::StoppedHuman
            {
                prop_assert!(matches!(r.transition, Transition::T1LocalizationPoor | Transition::T3Acknowledged));
                if r.transition == Transition::T3Acknowledged {
                    prop_assert!(input.acknowledged);
                }
            }
        }
    }

    #[test]
    fn leaves_lost_only_after_held_recovery_then_acknowledgement(
        inputs in prop::collection::vec(any_input(), 1..300)
    ) {
        let p = params();
        let mut sup = Supervisor::new(p).expect("valid params");
        // Ticks needed for the 1.0 s recovery hold at 0.1 s.
        let hold_ticks = (p.good_hold_s / DT_S).round() as usize;
        let mut history: Vec<f64> = Vec::new();
        let mut was_lost = false;
        let mut acked_after_lost = false;
        for (k, input) in inputs.iter().enumerate() {
            let input = SupervisorInput { t_s: k as f64 * DT_S, ..*input };
            history.push(input.localization_quality);
            let before = sup.state();
            let out = sup.step(&input, DT_S);
            if before == SupervisorState::Lost {
                prop_assert!(matches!(out.state, SupervisorState::Lost | SupervisorState::StoppedHuman));
                if out.state == SupervisorState::StoppedHuman {
                    prop_assert!(history.len() >= hold_ticks);
                    let recent = &history[history.len() - hold_ticks..];
                    prop_assert!(recent.iter().all(|q| *q > p.quality_good), "T2 without a held recovery: {recent:?}");
                    acked_after_lost = false;
                }
            }
            if out.state == SupervisorState::Lost {
                was_lost = true;
                acked_after_lost = false;
            } else if before == SupervisorState::StoppedHuman && input.acknowledged {
                acked_after_lost = true;
            }
            if was_lost && out.state.is_moving() {
                prop_assert!(acked_after_lost, "moved after LOST without acknowledgement at tick {k}");
            }
        }
    }
}
