//! A scripted mission through the whole supervisor stage (docs/design.md §4.11–§4.13):
//! FSM → velocity selector → cue engine → text sink, with a person blocking the
//! corridor, the user falling behind and the arrival. The kinematics are a toy
//! (the robot moves at the selected speed); the point is the stage's wiring.

use budde_core::config::profile::CueVerbosity;
use budde_core::planning::routes::CueKind;
use budde_core::supervisor::{
    CueEngine, CueEventKind, CueParams, CueSink, DwaCommand, Obstruction, PlannedCueInput, StopCue,
    Supervisor, SupervisorInput, SupervisorParams, SupervisorState, TextSink, Transition,
    UserObservation, select_velocity,
};

const DT_S: f64 = 0.1;
const V_MAX_MPS: f64 = 1.2;

#[test]
fn entrance_to_cardiology_with_a_blockage_and_a_lagging_user() {
    let params = SupervisorParams {
        low_speed_min_s: 3.0,
        ..SupervisorParams::default()
    };
    let mut sup = Supervisor::new(params).expect("valid params");
    let stops = vec![StopCue {
        station_m: 60.0,
        name: "cardiology".into(),
        on_start: None,
        on_approach: None,
        on_arrival: None,
    }];
    let planned = vec![PlannedCueInput {
        kind: CueKind::Door,
        station_m: 20.0,
        text: None,
    }];
    let mut cues = CueEngine::new(
        CueParams::for_profile(CueVerbosity::Normal, "en"),
        planned,
        stops,
        60.0,
    );
    let mut sink = TextSink::new();

    let mut station_m = 0.0;
    let mut speed_mps = 0.0;
    let mut transitions = Vec::new();
    let mut blocked_ticks_left = 20;
    for k in 0..2000 {
        let t_s = f64::from(k) * DT_S;
        // Script: a person blocks the way for 2 s at 30 m; the user lags 3 m behind for 1.5 s at 45 m.
        let blocked = station_m >= 30.0 && blocked_ticks_left > 0;
        if blocked {
            blocked_ticks_left -= 1;
        }
        let lagging =
            (45.0..46.0).contains(&station_m) && !transitions.contains(&Transition::T5UserTooFar);
        let input = SupervisorInput {
            t_s,
            localization_quality: 0.9,
            user: Some(UserObservation {
                distance_m: if lagging { 3.0 } else { 1.5 },
                speed_mps,
            }),
            winch_at_full_travel: false,
            robot_speed_mps: speed_mps,
            dwa_viable: !blocked,
            // The user presses the button whenever the robot waits for them.
            acknowledged: sup.state() == SupervisorState::StoppedHuman && t_s > 0.5,
            manual_stop: false,
            destination_reached: station_m >= 60.0,
            tether_fault: false,
        };
        let out = sup.step(&input, DT_S);
        if let Some(r) = &out.transition {
            transitions.push(r.transition);
        }
        let dwa = (!blocked).then_some(DwaCommand {
            speed_mps: 1.0,
            yaw_rate_radps: 0.1,
        });
        // Distance controller stand-in: wants 0.8 m/s.
        let cmd = select_velocity(out.state, dwa, 0.8, V_MAX_MPS);
        speed_mps = cmd.speed_mps;
        station_m += speed_mps * DT_S;
        // The blocker is a tracked person: the stack would say so.
        let obstruction = if blocked {
            Obstruction::Person
        } else {
            Obstruction::Static
        };
        for cue in cues.step(
            station_m,
            out.state,
            out.transition.as_ref(),
            obstruction,
            t_s,
        ) {
            sink.speak(&cue);
        }
        if cues.is_finished() && out.state == SupervisorState::StoppedHuman {
            break;
        }
    }

    use Transition::*;
    assert_eq!(
        transitions,
        [
            T3Acknowledged,
            T4PickedUpSpeed,
            T6NoViableTrajectory,
            T7TrajectoryFound,
            T4PickedUpSpeed,
            T5UserTooFar,
            T3Acknowledged,
            T4PickedUpSpeed,
            T5DestinationReached,
        ]
    );
    let spoken: Vec<_> = sink
        .events()
        .iter()
        .map(|c| (c.kind, c.text.as_str()))
        .collect();
    assert_eq!(
        spoken,
        [
            (CueEventKind::Start, "Let's go to cardiology."),
            // 50 m before cardiology is station 10, before the door at 20.
            (CueEventKind::Remaining, "50 metres to cardiology."),
            (CueEventKind::Door, "door ahead, 5 metres."),
            (CueEventKind::StopReason, "Person ahead, waiting."),
            (CueEventKind::StopReason, "Waiting for you."),
            (CueEventKind::Arrival, "We have arrived at cardiology."),
        ]
    );
    // Time bookkeeping: every tick is spent in exactly one state.
    let total_s: f64 = SupervisorState::ALL
        .iter()
        .map(|s| sup.time_in_state_s(*s))
        .sum();
    let ticks = sup.transitions().last().map_or(0.0, |r| r.t_s / DT_S + 1.0);
    assert!(
        (total_s - ticks * DT_S).abs() < 1e-6,
        "{total_s} vs {ticks} ticks"
    );
    assert!(sup.time_in_state_s(SupervisorState::StoppedRobot) > 1.5);
}
