//! Unit tests of the supervisor FSM: every transition, each hold time as an
//! exact tick count at 0.1 s, priorities, refusals and hostile input.

use super::*;

const DT_S: f64 = 0.1;

fn params() -> SupervisorParams {
    SupervisorParams {
        low_speed_min_s: 0.0,
        ..SupervisorParams::default()
    }
}

/// A calm tick: good localization, the user at d0 standing, a free path.
fn nominal() -> SupervisorInput {
    SupervisorInput {
        t_s: 0.0,
        localization_quality: 0.9,
        user: Some(UserObservation {
            distance_m: 1.5,
            speed_mps: 0.0,
        }),
        winch_at_full_travel: false,
        robot_speed_mps: 0.0,
        dwa_viable: true,
        acknowledged: false,
        manual_stop: false,
        destination_reached: false,
        tether_fault: false,
    }
}

fn moving() -> SupervisorInput {
    SupervisorInput {
        robot_speed_mps: 0.5,
        user: Some(UserObservation {
            distance_m: 1.5,
            speed_mps: 0.5,
        }),
        ..nominal()
    }
}

/// Brings a fresh run into some state.
type Setup = fn(&mut Run);

struct Run {
    sup: Supervisor,
    t_s: f64,
}

impl Run {
    fn new(params: SupervisorParams) -> Self {
        Self {
            sup: Supervisor::new(params).expect("valid params"),
            t_s: 0.0,
        }
    }

    fn tick(&mut self, input: SupervisorInput) -> SupervisorOutput {
        self.t_s += DT_S;
        self.sup.step(
            &SupervisorInput {
                t_s: self.t_s,
                ..input
            },
            DT_S,
        )
    }

    /// Ticks until a transition fires; returns its 1-based tick index.
    fn ticks_until_transition(
        &mut self,
        input: SupervisorInput,
        max: usize,
    ) -> Option<(usize, TransitionRecord)> {
        (1..=max).find_map(|n| self.tick(input).transition.map(|r| (n, r)))
    }

    fn enter_low_speed(&mut self) {
        let out = self.tick(SupervisorInput {
            acknowledged: true,
            ..nominal()
        });
        assert_eq!(out.state, SupervisorState::LowSpeed);
    }

    fn enter_cruise(&mut self) {
        self.enter_low_speed();
        let (_, r) = self.ticks_until_transition(moving(), 20).expect("T4");
        assert_eq!(r.transition, Transition::T4PickedUpSpeed);
    }

    fn enter_stopped_robot(&mut self) {
        self.enter_low_speed();
        let out = self.tick(SupervisorInput {
            dwa_viable: false,
            ..nominal()
        });
        assert_eq!(out.state, SupervisorState::StoppedRobot);
    }
}

#[test]
fn starts_stopped_human_with_reel_held() {
    let mut run = Run::new(params());
    assert_eq!(run.sup.state(), SupervisorState::StoppedHuman);
    let out = run.tick(nominal());
    assert_eq!(out.state, SupervisorState::StoppedHuman);
    assert_eq!(out.tether_mode, TetherMode::Stop);
    assert!(out.transition.is_none());
}

#[test]
fn t3_acknowledgement_starts_low_speed_with_normal_tether() {
    let mut run = Run::new(params());
    let out = run.tick(SupervisorInput {
        acknowledged: true,
        ..nominal()
    });
    assert_eq!(out.state, SupervisorState::LowSpeed);
    assert_eq!(out.tether_mode, TetherMode::Normal);
    let record = out.transition.expect("T3");
    assert_eq!(record.transition, Transition::T3Acknowledged);
    assert_eq!(
        (record.from, record.to),
        (SupervisorState::StoppedHuman, SupervisorState::LowSpeed)
    );
    assert!((record.t_s - 0.1).abs() < 1e-12);
}

#[test]
fn t3_refused_says_why() {
    let cases = [
        (
            SupervisorInput {
                localization_quality: 0.5,
                ..nominal()
            },
            "localization quality 0.50",
        ),
        (
            SupervisorInput {
                user: None,
                ..nominal()
            },
            "no user",
        ),
        (
            SupervisorInput {
                user: Some(UserObservation {
                    distance_m: 2.7,
                    speed_mps: 0.0,
                }),
                ..nominal()
            },
            "user 2.7 m behind",
        ),
        (
            SupervisorInput {
                winch_at_full_travel: true,
                ..nominal()
            },
            "winch at full travel",
        ),
        (
            SupervisorInput {
                tether_fault: true,
                ..nominal()
            },
            "tether fault",
        ),
        (
            SupervisorInput {
                manual_stop: true,
                ..nominal()
            },
            "manual stop",
        ),
    ];
    for (input, why) in cases {
        let mut run = Run::new(params());
        let out = run.tick(SupervisorInput {
            acknowledged: true,
            ..input
        });
        assert_eq!(out.state, SupervisorState::StoppedHuman, "{why}");
        let refused = out.acknowledgement_refused.expect("refusal");
        assert!(refused.contains(why), "{refused:?} should contain {why:?}");
    }
}

#[test]
fn t1_fires_on_the_third_poor_tick_from_every_state() {
    let poor = SupervisorInput {
        localization_quality: 0.1,
        ..moving()
    };
    let setups: [(SupervisorState, Setup); 4] = [
        (SupervisorState::StoppedHuman, |_| {}),
        (SupervisorState::LowSpeed, Run::enter_low_speed),
        (SupervisorState::Cruise, Run::enter_cruise),
        (SupervisorState::StoppedRobot, Run::enter_stopped_robot),
    ];
    for (from, setup) in setups {
        let mut run = Run::new(params());
        setup(&mut run);
        assert_eq!(run.sup.state(), from);
        // Keep STOPPED ROBOT blocked so T7 does not leave it first.
        let poor = SupervisorInput {
            dwa_viable: from != SupervisorState::StoppedRobot,
            ..poor
        };
        let (n, record) = run.ticks_until_transition(poor, 10).expect("T1");
        assert_eq!(n, 3, "0.3 s at 0.1 s ticks from {from}");
        assert_eq!(record.transition, Transition::T1LocalizationPoor);
        assert_eq!((record.from, record.to), (from, SupervisorState::Lost));
    }
}

#[test]
fn t1_hold_restarts_when_quality_recovers_briefly() {
    let mut run = Run::new(params());
    let poor = SupervisorInput {
        localization_quality: 0.1,
        ..nominal()
    };
    for input in [poor, poor, nominal(), poor, poor] {
        assert!(run.tick(input).transition.is_none());
    }
    assert!(
        run.tick(poor).transition.is_some(),
        "third consecutive poor tick"
    );
}

#[test]
fn nan_quality_counts_as_poor() {
    let mut run = Run::new(params());
    let nan = SupervisorInput {
        localization_quality: f64::NAN,
        ..nominal()
    };
    let (n, record) = run.ticks_until_transition(nan, 10).expect("T1");
    assert_eq!((n, record.transition), (3, Transition::T1LocalizationPoor));
}

#[test]
fn t2_after_ten_good_ticks_then_still_needs_acknowledgement() {
    let mut run = Run::new(params());
    run.ticks_until_transition(
        SupervisorInput {
            localization_quality: 0.1,
            ..nominal()
        },
        5,
    );
    assert_eq!(run.sup.state(), SupervisorState::Lost);
    // Acknowledging in LOST does nothing, and the band between poor and good does not count.
    assert!(
        run.tick(SupervisorInput {
            localization_quality: 0.5,
            acknowledged: true,
            ..nominal()
        })
        .transition
        .is_none()
    );
    let good_ack = SupervisorInput {
        acknowledged: true,
        ..nominal()
    };
    let (n, record) = run.ticks_until_transition(good_ack, 20).expect("T2");
    assert_eq!(n, 10, "1.0 s at 0.1 s ticks");
    assert_eq!(record.transition, Transition::T2LocalizationRecovered);
    assert_eq!(record.to, SupervisorState::StoppedHuman);
    assert_eq!(run.tick(nominal()).state, SupervisorState::StoppedHuman);
    assert_eq!(run.tick(good_ack).state, SupervisorState::LowSpeed);
}

#[test]
fn t4_after_five_ticks_at_pickup_speed() {
    let mut run = Run::new(params());
    run.enter_low_speed();
    let (n, record) = run.ticks_until_transition(moving(), 20).expect("T4");
    assert_eq!(n, 5, "0.5 s at 0.1 s ticks");
    assert_eq!(
        (record.from, record.to),
        (SupervisorState::LowSpeed, SupervisorState::Cruise)
    );
}

#[test]
fn t4_needs_both_speeds_at_threshold_and_resets_on_a_dip() {
    let mut run = Run::new(params());
    run.enter_low_speed();
    let at = |robot: f64, user: f64| SupervisorInput {
        robot_speed_mps: robot,
        user: Some(UserObservation {
            distance_m: 1.5,
            speed_mps: user,
        }),
        ..nominal()
    };
    for input in [
        at(0.3, 0.29),
        at(0.29, 0.3),
        at(0.3, 0.3),
        at(0.3, 0.3),
        at(0.3, 0.3),
        at(0.3, 0.3),
        at(0.2, 0.3),
    ] {
        assert!(run.tick(input).transition.is_none());
    }
    let (n, _) = run.ticks_until_transition(at(0.3, 0.3), 10).expect("T4");
    assert_eq!(n, 5, "the dip restarted the 0.5 s hold; 0.3 m/s counts (≥)");
}

#[test]
fn t4_waits_for_the_profiles_low_speed_start() {
    let mut run = Run::new(SupervisorParams {
        low_speed_min_s: 3.0,
        ..params()
    });
    run.enter_low_speed();
    let (n, _) = run.ticks_until_transition(moving(), 50).expect("T4");
    assert_eq!(n, 30, "3.0 s in LOW SPEED at 0.1 s ticks");
}

#[test]
fn t5_user_lost_after_ten_ticks_without_track() {
    for setup in [
        Run::enter_low_speed as fn(&mut Run),
        Run::enter_cruise,
        Run::enter_stopped_robot,
    ] {
        let mut run = Run::new(params());
        setup(&mut run);
        let from = run.sup.state();
        let lost = SupervisorInput {
            user: None,
            dwa_viable: from != SupervisorState::StoppedRobot,
            ..moving()
        };
        let (n, record) = run.ticks_until_transition(lost, 20).expect("T5");
        assert_eq!(n, 10, "1.0 s at 0.1 s ticks from {from}");
        assert_eq!(record.transition, Transition::T5UserLost);
        assert_eq!(record.to, SupervisorState::StoppedHuman);
        assert_eq!(record.reason, "no user track for 1.0 s");
    }
}

#[test]
fn nan_user_track_counts_as_missing() {
    let mut run = Run::new(params());
    run.enter_cruise();
    let nan = SupervisorInput {
        user: Some(UserObservation {
            distance_m: f64::NAN,
            speed_mps: 0.4,
        }),
        ..moving()
    };
    let (n, record) = run.ticks_until_transition(nan, 20).expect("T5");
    assert_eq!((n, record.transition), (10, Transition::T5UserLost));
}

#[test]
fn t5_user_too_far_is_strictly_beyond_d0_plus_margin() {
    let mut run = Run::new(params());
    run.enter_cruise();
    let at = |d: f64| SupervisorInput {
        user: Some(UserObservation {
            distance_m: d,
            speed_mps: 0.5,
        }),
        ..moving()
    };
    assert!(
        run.tick(at(2.5)).transition.is_none(),
        "d = d0 + 1.0 exactly is not too far"
    );
    let record = run.tick(at(2.7)).transition.expect("T5");
    assert_eq!(record.transition, Transition::T5UserTooFar);
    assert_eq!(
        record.reason,
        "user 2.7 m behind, more than d0 + 1.0 m (2.5 m)"
    );
}

#[test]
fn t5_winch_manual_destination_and_tether_fault() {
    let cases = [
        (
            SupervisorInput {
                winch_at_full_travel: true,
                ..moving()
            },
            Transition::T5UserTooFar,
            "winch at full travel",
        ),
        (
            SupervisorInput {
                manual_stop: true,
                ..moving()
            },
            Transition::T5ManualStop,
            "manual stop requested",
        ),
        (
            SupervisorInput {
                destination_reached: true,
                ..moving()
            },
            Transition::T5DestinationReached,
            "destination reached",
        ),
        (
            SupervisorInput {
                tether_fault: true,
                ..moving()
            },
            Transition::T5TetherFault,
            "tether fault",
        ),
    ];
    for (input, transition, reason) in cases {
        for setup in [
            Run::enter_low_speed as fn(&mut Run),
            Run::enter_cruise,
            Run::enter_stopped_robot,
        ] {
            let mut run = Run::new(params());
            setup(&mut run);
            let record = run.tick(input).transition.expect("T5");
            assert_eq!(
                (record.transition, record.reason.as_str()),
                (transition, reason)
            );
            assert_eq!(record.to, SupervisorState::StoppedHuman);
            assert_eq!(transition.number(), 5);
        }
    }
}

#[test]
fn t6_and_t7_without_acknowledgement() {
    for setup in [Run::enter_low_speed as Setup, Run::enter_cruise] {
        let mut run = Run::new(params());
        setup(&mut run);
        let from = run.sup.state();
        let out = run.tick(SupervisorInput {
            dwa_viable: false,
            ..moving()
        });
        let record = out.transition.expect("T6");
        assert_eq!(
            (record.from, record.transition),
            (from, Transition::T6NoViableTrajectory)
        );
        assert_eq!(out.tether_mode, TetherMode::Stop);
        assert!(
            run.tick(SupervisorInput {
                dwa_viable: false,
                ..nominal()
            })
            .transition
            .is_none()
        );
        let record = run.tick(nominal()).transition.expect("T7");
        assert_eq!(record.transition, Transition::T7TrajectoryFound);
        assert_eq!(record.to, SupervisorState::LowSpeed);
    }
}

#[test]
fn priorities_t1_over_t5_over_t6() {
    let mut run = Run::new(params());
    run.enter_cruise();
    let everything = SupervisorInput {
        localization_quality: 0.1,
        manual_stop: true,
        dwa_viable: false,
        ..moving()
    };
    // Ticks 1 and 2: T1 is not yet held, so T5 wins over T6.
    let first = run.tick(everything).transition.expect("T5");
    assert_eq!(first.transition, Transition::T5ManualStop);
    // Now in STOPPED HUMAN; the 3rd poor tick fires T1 despite the manual stop.
    assert!(run.tick(everything).transition.is_none());
    let third = run.tick(everything).transition.expect("T1");
    assert_eq!(third.transition, Transition::T1LocalizationPoor);

    let mut run = Run::new(params());
    run.enter_cruise();
    let (n, record) = run
        .ticks_until_transition(
            SupervisorInput {
                localization_quality: 0.1,
                ..moving()
            },
            2,
        )
        .map_or((0, None), |(n, r)| (n, Some(r)));
    assert!(record.is_none() && n == 0, "T1 not yet held after 2 ticks");
    let record = run
        .tick(SupervisorInput {
            localization_quality: 0.1,
            manual_stop: true,
            ..moving()
        })
        .transition
        .expect("T1");
    assert_eq!(
        record.transition,
        Transition::T1LocalizationPoor,
        "T1 beats T5 in the same tick"
    );
}

#[test]
fn time_in_state_and_log_accumulate() {
    let mut run = Run::new(params());
    for _ in 0..10 {
        run.tick(nominal());
    }
    run.enter_low_speed(); // this tick is spent in STOPPED HUMAN
    for _ in 0..4 {
        run.tick(moving());
    }
    run.tick(moving()); // 5th: T4, spent in LOW SPEED
    for _ in 0..7 {
        run.tick(moving());
    }
    let sh = run.sup.time_in_state_s(SupervisorState::StoppedHuman);
    let ls = run.sup.time_in_state_s(SupervisorState::LowSpeed);
    let cr = run.sup.time_in_state_s(SupervisorState::Cruise);
    // Reference: tick counts × 0.1 s; tolerance 1e-9 s for the float sums.
    assert!((sh - 1.1).abs() < 1e-9, "{sh}");
    assert!((ls - 0.5).abs() < 1e-9, "{ls}");
    assert!((cr - 0.7).abs() < 1e-9, "{cr}");
    let kinds: Vec<_> = run.sup.transitions().iter().map(|r| r.transition).collect();
    assert_eq!(
        kinds,
        [Transition::T3Acknowledged, Transition::T4PickedUpSpeed]
    );
}

#[test]
fn bad_dt_advances_no_timer() {
    let mut run = Run::new(params());
    run.enter_cruise();
    let poor = SupervisorInput {
        localization_quality: 0.1,
        ..moving()
    };
    for dt in [f64::NAN, -0.1, f64::INFINITY, 0.0, 0.0] {
        assert!(run.sup.step(&poor, dt).transition.is_none());
    }
    assert_eq!(run.sup.state(), SupervisorState::Cruise);
}

#[test]
fn invalid_params_are_rejected_by_field() {
    let err = Supervisor::new(SupervisorParams {
        poor_hold_s: f64::NAN,
        ..params()
    })
    .expect_err("NaN");
    assert!(err.to_string().contains("poor_hold_s"), "{err}");
    let err = Supervisor::new(SupervisorParams {
        d0_m: -1.0,
        ..params()
    })
    .expect_err("negative");
    assert!(err.to_string().contains("d0_m"), "{err}");
    let err = Supervisor::new(SupervisorParams {
        quality_poor: 0.7,
        quality_good: 0.6,
        ..params()
    })
    .expect_err("crossed");
    assert!(matches!(
        err,
        SupervisorParamsError::QualityThresholdsCrossed { .. }
    ));
}
