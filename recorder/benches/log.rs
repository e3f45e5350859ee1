//! Writing a run log: 1000 ticks without scans (tracks, plans, truth,
//! telemetry on every tick) into a fresh MCAP file.

use std::hint::black_box;

use budde_core::geom::{Pose2, Vec2};
use budde_core::sim::{GroundTruth, PersonTruth, Surface};
use budde_core::stack::{Inputs, Outputs, TickRecord, TickSink, TrackView};
use budde_core::stack::{Telemetry, TetherSetpoint};
use budde_core::supervisor::SupervisorState;
use budde_recorder::log::{LogContext, McapLog};
use criterion::{Criterion, criterion_group, criterion_main};

const TICKS: usize = 1000;

fn outputs(i: usize) -> Outputs {
    let pose = Pose2 {
        x_m: 0.05 * i as f64,
        y_m: 1.0,
        yaw_rad: 0.0,
    };
    let track = |id: u64, dx: f64| TrackView {
        id,
        position: Vec2::new(pose.x_m + dx, 1.0),
        velocity: Vec2::new(0.5, 0.0),
        confirmed: true,
        is_user: id == 1,
    };
    Outputs {
        t_s: 0.1 * i as f64,
        v_ref_mps: 0.5,
        omega_ref_rps: 0.0,
        tether: TetherSetpoint {
            mode: budde_core::control::TetherMode::Normal,
            force_ref_n: 5.0,
        },
        state: SupervisorState::Cruise,
        transition: None,
        cues: Vec::new(),
        acknowledgement_refused: None,
        mission_complete: false,
        telemetry: Telemetry {
            pose,
            tracks: vec![track(1, -1.0), track(2, 3.0), track(3, 5.0)],
            local_plan: (0..20)
                .map(|k| Pose2 {
                    x_m: pose.x_m + 0.1 * k as f64,
                    ..pose
                })
                .collect(),
            obstacle_points: (0..200).map(|k| Vec2::new(0.05 * k as f64, 3.0)).collect(),
            ..Telemetry::default()
        },
    }
}

fn truth(i: usize) -> GroundTruth {
    let person = |id: u64, x: f64| PersonTruth {
        id,
        position: Vec2::new(x, 1.0),
        velocity: Vec2::new(0.5, 0.0),
        radius_m: 0.25,
        height_m: 1.7,
    };
    GroundTruth {
        t_s: 0.1 * i as f64,
        robot: Pose2 {
            x_m: 0.05 * i as f64,
            y_m: 1.0,
            yaw_rad: 0.0,
        },
        robot_speed_mps: 0.5,
        robot_pitch_rad: 0.0,
        user: person(0, 0.05 * i as f64 - 1.0),
        pedestrians: vec![person(1, 3.0), person(2, 6.0)],
        handle_force_n: 5.0,
        user_holds_handle: true,
        robot_clearance_m: 1.0,
        robot_collision: false,
        user_collision: false,
        robot_surface: Surface::Floor,
        doors_open: Vec::new(),
    }
}

fn bench_log(c: &mut Criterion) {
    let ticks: Vec<(Inputs, Outputs, GroundTruth)> = (0..TICKS)
        .map(|i| {
            (
                Inputs {
                    t_s: 0.1 * i as f64,
                    ..Inputs::default()
                },
                outputs(i),
                truth(i),
            )
        })
        .collect();
    let dir = tempfile::tempdir().expect("tempdir");
    let mut run = 0_u64;
    c.bench_function("mcap_log_1000_ticks_no_scan", |b| {
        b.iter(|| {
            run += 1;
            let path = dir.path().join(format!("run-{run}.mcap"));
            let context = LogContext {
                mission: "m".into(),
                profile: "p".into(),
                plan: None,
                map: None,
            };
            let mut log = McapLog::create(&path, context).expect("create");
            for (i, (inputs, outputs, truth)) in ticks.iter().enumerate() {
                log.record(&TickRecord {
                    tick: i as u64,
                    inputs,
                    outputs,
                    truth: Some(truth),
                });
            }
            black_box(log.finish().expect("finish"));
            std::fs::remove_file(&path).expect("remove");
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench_log
}
criterion_main!(benches);
