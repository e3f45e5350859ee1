//! Unit tests of the cue engine: which cues each verbosity speaks, once each.

use super::*;
use crate::config::profile::CueVerbosity;
use crate::planning::routes::CueKind;

const MOVING: SupervisorState = SupervisorState::Cruise;

fn record(transition: Transition, t_s: f64) -> TransitionRecord {
    TransitionRecord {
        t_s,
        from: SupervisorState::StoppedHuman,
        to: fsm::target_of(transition),
        transition,
        reason: String::new(),
    }
}

/// entrance → bar (40 m) → cardiology (160 m); a door at 30 m, stairs at 100 m.
fn engine(verbosity: CueVerbosity) -> CueEngine {
    let planned = vec![
        PlannedCueInput {
            kind: CueKind::Stairs,
            station_m: 100.0,
            text: None,
        },
        PlannedCueInput {
            kind: CueKind::Door,
            station_m: 30.0,
            text: Some("automatic door".into()),
        },
    ];
    let stops = vec![
        StopCue {
            station_m: 160.0,
            name: "cardiology".into(),
            on_start: Some("Now to cardiology, about three minutes.".into()),
            on_approach: Some((10.0, "Cardiology is just ahead.".into())),
            on_arrival: Some("Cardiology, the desk is on your right.".into()),
        },
        StopCue {
            station_m: 40.0,
            name: "bar".into(),
            on_start: None,
            on_approach: None,
            on_arrival: None,
        },
    ];
    CueEngine::new(
        CueParams::for_profile(verbosity, "en"),
        planned,
        stops,
        160.0,
    )
}

/// Drives the whole mission at 1 m per tick, restarting at the bar; returns every cue.
fn drive(engine: &mut CueEngine) -> Vec<CueEvent> {
    let mut all = engine.step(
        0.0,
        SupervisorState::StoppedHuman,
        Some(&record(Transition::T3Acknowledged, 0.0)),
        Obstruction::Static,
        0.0,
    );
    for i in 1..=160 {
        let station_m = f64::from(i);
        let t_s = station_m;
        let mut cues = engine.step(station_m, MOVING, None, Obstruction::Static, t_s);
        let arrived_at_bar = cues
            .iter()
            .any(|c| c.kind == CueEventKind::Arrival && c.text.contains("bar"));
        all.append(&mut cues);
        if arrived_at_bar {
            let t3 = record(Transition::T3Acknowledged, t_s);
            all.extend(engine.step(
                station_m,
                SupervisorState::StoppedHuman,
                Some(&t3),
                Obstruction::Static,
                t_s,
            ));
        }
    }
    all
}

fn texts(cues: &[CueEvent], kind: CueEventKind) -> Vec<String> {
    cues.iter()
        .filter(|c| c.kind == kind)
        .map(|c| c.text.clone())
        .collect()
}

#[test]
fn normal_verbosity_speaks_the_whole_route_once() {
    let mut e = engine(CueVerbosity::Normal);
    let cues = drive(&mut e);
    assert_eq!(
        texts(&cues, CueEventKind::Start),
        [
            "Let's go to bar.",
            "Now to cardiology, about three minutes."
        ]
    );
    assert_eq!(
        texts(&cues, CueEventKind::Arrival),
        [
            "We have arrived at bar.",
            "Cardiology, the desk is on your right."
        ]
    );
    assert_eq!(
        texts(&cues, CueEventKind::Door),
        ["automatic door ahead, 5 metres."]
    );
    assert_eq!(
        texts(&cues, CueEventKind::Stairs),
        ["stairs ahead, 5 metres."]
    );
    assert_eq!(
        texts(&cues, CueEventKind::Approach),
        ["Cardiology is just ahead."]
    );
    // The bar is reached at 39 m (1 m radius), 121 m before cardiology: crossings of 100 and 50.
    assert_eq!(
        texts(&cues, CueEventKind::Remaining),
        ["100 metres to cardiology.", "50 metres to cardiology."]
    );
    assert!(e.is_finished());
    // The approach cue is spoken 10 m before cardiology, i.e. at station 150.
    let approach = cues
        .iter()
        .find(|c| c.kind == CueEventKind::Approach)
        .expect("approach");
    assert_eq!(approach.t_s, 150.0);
}

#[test]
fn verbose_announces_remaining_every_20_m() {
    let mut e = engine(CueVerbosity::Verbose);
    let cues = drive(&mut e);
    // Bar leg 0→40: crossing 20 m remaining at station 20. The bar is reached at 39 m
    // (1 m radius) with 121 m to cardiology; then 120, 100, 80, 60, 40, 20 are crossed.
    assert_eq!(
        texts(&cues, CueEventKind::Remaining),
        [
            "20 metres to bar.",
            "120 metres to cardiology.",
            "100 metres to cardiology.",
            "80 metres to cardiology.",
            "60 metres to cardiology.",
            "40 metres to cardiology.",
            "20 metres to cardiology."
        ]
    );
}

#[test]
fn minimal_speaks_start_arrival_and_stop_reasons_only() {
    let mut e = engine(CueVerbosity::Minimal);
    let mut cues = drive(&mut e);
    cues.extend(e.step(
        160.0,
        SupervisorState::StoppedRobot,
        Some(&record(Transition::T6NoViableTrajectory, 200.0)),
        Obstruction::Static,
        200.0,
    ));
    let kinds: Vec<_> = cues.iter().map(|c| c.kind).collect();
    assert_eq!(
        kinds,
        [
            CueEventKind::Start,
            CueEventKind::Arrival,
            CueEventKind::Start,
            CueEventKind::Arrival,
            CueEventKind::StopReason
        ]
    );
}

#[test]
fn stop_reasons_from_transitions() {
    let mut e = engine(CueVerbosity::Minimal);
    let cases = [
        (
            Transition::T6NoViableTrajectory,
            Some("The way is blocked, waiting."),
        ),
        (Transition::T5UserLost, Some("Waiting for you.")),
        (
            Transition::T1LocalizationPoor,
            Some("I am lost, please wait."),
        ),
        (Transition::T5UserTooFar, Some("Waiting for you.")),
        (Transition::T7TrajectoryFound, None),
        (Transition::T4PickedUpSpeed, None),
    ];
    for (i, (transition, expected)) in cases.into_iter().enumerate() {
        // 40 s apart: past the reminder time, no repeat suppression.
        let t_s = 40.0 * i as f64;
        let cues = e.step(
            f64::NAN,
            SupervisorState::StoppedHuman,
            Some(&record(transition, t_s)),
            Obstruction::Static,
            t_s,
        );
        assert_eq!(
            cues.first().map(|c| c.text.as_str()),
            expected,
            "{transition:?}"
        );
        assert!(cues.iter().all(|c| c.kind == CueEventKind::StopReason));
    }
}

#[test]
fn verbose_says_going_on_after_t7() {
    let mut e = engine(CueVerbosity::Verbose);
    let cues = e.step(
        5.0,
        SupervisorState::LowSpeed,
        Some(&record(Transition::T7TrajectoryFound, 1.0)),
        Obstruction::Static,
        1.0,
    );
    assert_eq!(texts(&cues, CueEventKind::Resume), ["Going on."]);
    let mut n = engine(CueVerbosity::Normal);
    assert!(
        n.step(
            5.0,
            SupervisorState::LowSpeed,
            Some(&record(Transition::T7TrajectoryFound, 1.0)),
            Obstruction::Static,
            1.0
        )
        .is_empty()
    );
}

#[test]
fn chattering_stop_reason_is_said_once_per_stop() {
    let mut e = engine(CueVerbosity::Normal);
    let t6 = |t_s| record(Transition::T6NoViableTrajectory, t_s);
    let t7 = |t_s| record(Transition::T7TrajectoryFound, t_s);
    let stopped = SupervisorState::StoppedRobot;
    let said = |cues: Vec<CueEvent>| texts(&cues, CueEventKind::StopReason);
    assert_eq!(
        said(e.step(1.0, stopped, Some(&t6(1.0)), Obstruction::Static, 1.0)),
        ["The way is blocked, waiting."]
    );
    // T7, a second of low speed, T6 again: the same stop, nothing new said.
    e.step(
        1.0,
        SupervisorState::LowSpeed,
        Some(&t7(2.0)),
        Obstruction::Static,
        2.0,
    );
    e.step(
        1.1,
        SupervisorState::LowSpeed,
        None,
        Obstruction::Static,
        3.0,
    );
    assert!(said(e.step(1.1, stopped, Some(&t6(3.5)), Obstruction::Static, 3.5)).is_empty());
    // Still blocked 30 s after it was said: a reminder.
    assert_eq!(
        said(e.step(1.1, stopped, Some(&t6(31.5)), Obstruction::Static, 31.5)).len(),
        1
    );
    // Moving on for 3 s ends the stop; the next block is announced at once.
    for i in 0..=30 {
        let t_s = 32.0 + 0.1 * f64::from(i);
        e.step(2.0, SupervisorState::Cruise, None, Obstruction::Static, t_s);
    }
    assert_eq!(
        said(e.step(5.0, stopped, Some(&t6(35.5)), Obstruction::Static, 35.5)).len(),
        1
    );
}

#[test]
fn a_blocked_robot_says_what_blocks_it() {
    let t6 = record(Transition::T6NoViableTrajectory, 1.0);
    let stopped = SupervisorState::StoppedRobot;
    let mut e = engine(CueVerbosity::Minimal);
    let cues = e.step(1.0, stopped, Some(&t6), Obstruction::Person, 1.0);
    assert_eq!(
        texts(&cues, CueEventKind::StopReason),
        ["Person ahead, waiting."]
    );
    let mut e = engine(CueVerbosity::Minimal);
    let cues = e.step(1.0, stopped, Some(&t6), Obstruction::Static, 1.0);
    assert_eq!(
        texts(&cues, CueEventKind::StopReason),
        ["The way is blocked, waiting."]
    );
}

#[test]
fn an_intermediate_stop_speaks_its_own_arrival_and_the_next_legs_start() {
    // As the stack drives it: the station reaches the bar's arrival radius
    // first, then the supervisor's T5 fires at the bar's station, then the
    // acknowledgement starts the next leg.
    let mut e = engine(CueVerbosity::Minimal);
    let mut all = e.step(
        0.0,
        SupervisorState::StoppedHuman,
        Some(&record(Transition::T3Acknowledged, 0.0)),
        Obstruction::Static,
        0.0,
    );
    for i in 1..=39 {
        all.extend(e.step(
            f64::from(i),
            MOVING,
            None,
            Obstruction::Static,
            f64::from(i),
        ));
    }
    let t5 = record(Transition::T5DestinationReached, 40.0);
    all.extend(e.step(
        40.0,
        SupervisorState::StoppedHuman,
        Some(&t5),
        Obstruction::Static,
        40.0,
    ));
    let t3 = record(Transition::T3Acknowledged, 45.0);
    all.extend(e.step(
        40.0,
        SupervisorState::StoppedHuman,
        Some(&t3),
        Obstruction::Static,
        45.0,
    ));
    for i in 41..=160 {
        all.extend(e.step(
            f64::from(i),
            MOVING,
            None,
            Obstruction::Static,
            f64::from(i) + 5.0,
        ));
    }
    let t5 = record(Transition::T5DestinationReached, 166.0);
    all.extend(e.step(
        160.0,
        SupervisorState::StoppedHuman,
        Some(&t5),
        Obstruction::Static,
        166.0,
    ));
    let spoken: Vec<(CueEventKind, &str)> = all.iter().map(|c| (c.kind, c.text.as_str())).collect();
    assert_eq!(
        spoken,
        [
            (CueEventKind::Start, "Let's go to bar."),
            (CueEventKind::Arrival, "We have arrived at bar."),
            (
                CueEventKind::Start,
                "Now to cardiology, about three minutes."
            ),
            (
                CueEventKind::Arrival,
                "Cardiology, the desk is on your right."
            ),
        ]
    );
    assert!(e.is_finished());
}

#[test]
fn start_only_on_first_t3_of_a_leg_and_no_landmarks_while_stopped() {
    let mut e = engine(CueVerbosity::Normal);
    let t3 = record(Transition::T3Acknowledged, 0.0);
    assert_eq!(
        e.step(
            0.0,
            SupervisorState::LowSpeed,
            Some(&t3),
            Obstruction::Static,
            0.0
        )
        .len(),
        1
    );
    assert!(
        e.step(
            0.0,
            SupervisorState::LowSpeed,
            Some(&t3),
            Obstruction::Static,
            1.0
        )
        .is_empty(),
        "second T3 on the same leg: no new start"
    );
    assert!(
        e.step(
            26.0,
            SupervisorState::StoppedRobot,
            None,
            Obstruction::Static,
            2.0
        )
        .is_empty(),
        "stopped: the door is not announced"
    );
    assert_eq!(
        texts(
            &e.step(27.0, MOVING, None, Obstruction::Static, 3.0),
            CueEventKind::Door
        ),
        ["automatic door ahead, 3 metres."]
    );
}

#[test]
fn passed_landmarks_are_dropped_silently_and_nan_station_is_ignored() {
    let mut e = engine(CueVerbosity::Normal);
    assert!(
        e.step(f64::NAN, MOVING, None, Obstruction::Static, 0.0)
            .is_empty()
    );
    // Start beyond the door (e.g. a mission resumed mid-route): it is never announced.
    let cues = e.step(35.0, MOVING, None, Obstruction::Static, 1.0);
    assert!(texts(&cues, CueEventKind::Door).is_empty());
    let later: Vec<_> = (36..=45)
        .flat_map(|s| e.step(f64::from(s), MOVING, None, Obstruction::Static, 2.0))
        .collect();
    assert!(texts(&later, CueEventKind::Door).is_empty());
    assert_eq!(texts(&cues, CueEventKind::Arrival), Vec::<String>::new());
    assert_eq!(
        texts(&later, CueEventKind::Arrival),
        ["We have arrived at bar."]
    );
}

#[test]
fn destination_reached_transition_announces_arrival_once() {
    let mut e = engine(CueVerbosity::Minimal);
    let t5 = record(Transition::T5DestinationReached, 5.0);
    let cues = e.step(
        38.5,
        SupervisorState::StoppedHuman,
        Some(&t5),
        Obstruction::Static,
        5.0,
    );
    assert_eq!(
        texts(&cues, CueEventKind::Arrival),
        ["We have arrived at bar."]
    );
    assert!(
        e.step(40.0, MOVING, None, Obstruction::Static, 6.0)
            .is_empty(),
        "no second arrival at the bar"
    );
}

#[test]
fn unknown_language_falls_back_to_english() {
    let it = CueEngine::new(
        CueParams::for_profile(CueVerbosity::Normal, "it"),
        vec![],
        vec![],
        0.0,
    );
    assert!(it.language_fell_back());
    let en_gb = CueEngine::new(
        CueParams::for_profile(CueVerbosity::Normal, "en-GB"),
        vec![],
        vec![],
        0.0,
    );
    assert!(!en_gb.language_fell_back());
}
