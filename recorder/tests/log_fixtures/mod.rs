//! Hand-built ticks for the run-log tests: a small scan, three tracks, two
//! transitions, three cues, ground truth with two pedestrians.
#![allow(dead_code)] // Each test binary uses a different subset.

use budde_core::control::TetherMode;
use budde_core::geom::{Pose2, Vec2};
use budde_core::map::OccupancyGrid;
use budde_core::perception::RangeImage;
use budde_core::planning::plan::MissionPlan;
use budde_core::sim::{GroundTruth, PersonTruth, Surface};
use budde_core::stack::{Inputs, Outputs, Telemetry, TetherSetpoint, TrackView};
use budde_core::supervisor::{
    CueEvent, CueEventKind, SupervisorState, Transition, TransitionRecord,
};

pub const SENSOR_HEIGHT_M: f64 = 0.6;
pub const TICKS: usize = 5;
/// The first tick's time: not zero, so static messages must take the run's time.
pub const T0_S: f64 = 10.0;
pub const PERIOD_S: f64 = 0.1;

pub fn t_s(i: usize) -> f64 {
    T0_S + PERIOD_S * i as f64
}

/// The localized pose of tick `i` (values that are not round in binary).
pub fn pose(i: usize) -> Pose2 {
    Pose2 {
        x_m: 1.0 + 0.3 * i as f64 + 1e-3,
        y_m: -2.0 + 0.7 * i as f64,
        yaw_rad: 0.1 + 0.2 * i as f64,
    }
}

/// 2 rows (+1°, −1°) × 17 columns, returns only in columns 0, 5 and 8, level sensor.
pub fn tiny_scan() -> RangeImage {
    let (rows, cols) = (2, 17);
    let mut ranges_m = vec![0.0_f32; rows * cols];
    ranges_m[0] = 2.0; // row 0, col 0
    ranges_m[cols] = 3.0; // row 1, col 0
    ranges_m[5] = 4.0; // col 5: dropped by the every-8th-column decimation
    ranges_m[8] = 5.0; // row 0, col 8
    ranges_m[cols + 8] = f32::NAN; // hostile: no return
    RangeImage {
        rows,
        cols,
        ranges_m,
        row_elevation_rad: vec![1f64.to_radians(), (-1f64).to_radians()],
        col_azimuth_rad: (0..cols).map(|c| 0.1 * c as f64).collect(),
        col_pitch_rad: vec![0.0; cols],
        col_roll_rad: vec![0.0; cols],
        sensor_height_m: SENSOR_HEIGHT_M,
    }
}

pub fn tracks() -> Vec<TrackView> {
    let track = |id, x, confirmed, is_user| TrackView {
        id,
        position: Vec2::new(x, 1.0),
        velocity: Vec2::new(0.5, 0.0),
        confirmed,
        is_user,
    };
    vec![
        track(3, -1.0, true, true),
        track(7, 2.0, true, false),
        track(9, 4.0, false, false),
    ]
}

pub fn inputs(i: usize) -> Inputs {
    Inputs {
        t_s: t_s(i),
        // Scans on even ticks only: odd ticks are dropouts.
        scan: i.is_multiple_of(2).then(tiny_scan),
        ..Inputs::default()
    }
}

pub fn transition(i: usize) -> Option<TransitionRecord> {
    match i {
        1 => Some(TransitionRecord {
            t_s: t_s(i),
            from: SupervisorState::LowSpeed,
            to: SupervisorState::Cruise,
            transition: Transition::T4PickedUpSpeed,
            reason: "robot speed 0.45 m/s reached".to_string(),
        }),
        3 => Some(TransitionRecord {
            t_s: t_s(i),
            from: SupervisorState::Cruise,
            to: SupervisorState::StoppedHuman,
            transition: Transition::T5UserTooFar,
            reason: "user 2.7 m behind".to_string(),
        }),
        _ => None,
    }
}

pub fn state(i: usize) -> SupervisorState {
    match i {
        0 => SupervisorState::LowSpeed,
        1 | 2 => SupervisorState::Cruise,
        _ => SupervisorState::StoppedHuman,
    }
}

pub fn cues(i: usize) -> Vec<CueEvent> {
    let cue = |kind, text: &str| CueEvent {
        t_s: t_s(i),
        kind,
        text: text.to_string(),
    };
    match i {
        0 => vec![cue(CueEventKind::Start, "Starting to cardiology.")],
        4 => vec![
            cue(CueEventKind::StopReason, "Stopping: please come closer."),
            cue(CueEventKind::Door, "Door in 5 metres."),
        ],
        _ => Vec::new(),
    }
}

pub fn outputs(i: usize) -> Outputs {
    Outputs {
        t_s: t_s(i),
        v_ref_mps: 0.1 * i as f64,
        omega_ref_rps: -0.05 * i as f64,
        tether: TetherSetpoint {
            mode: TetherMode::Normal,
            force_ref_n: 5.0,
        },
        state: state(i),
        transition: transition(i),
        cues: cues(i),
        acknowledgement_refused: None,
        mission_complete: false,
        telemetry: Telemetry {
            pose: pose(i),
            localization_quality: 0.9,
            station_m: 0.3 * i as f64,
            remaining_m: 40.0 - 0.3 * i as f64,
            // The user is lost on the last tick.
            user_distance_m: (i < 4).then_some(1.2),
            user_speed_mps: (i < 4).then_some(0.4),
            user_position: None,
            tracks: tracks(),
            // No DWA trajectory on tick 2 (its entity must be deleted).
            local_plan: if i == 2 {
                Vec::new()
            } else {
                vec![
                    pose(i),
                    Pose2 {
                        x_m: pose(i).x_m + 0.5,
                        ..pose(i)
                    },
                ]
            },
            v_dist_mps: 0.3,
            v_dwa_mps: Some(0.4),
            omega_dwa_rps: None,
            obstacle_points: vec![Vec2::new(3.0, 1.0), Vec2::new(f64::NAN, 0.0)],
            handle_force_n: 4.5 + 0.1 * i as f64,
        },
    }
}

fn person(id: u64, x: f64) -> PersonTruth {
    PersonTruth {
        id,
        position: Vec2::new(x, 1.0),
        velocity: Vec2::new(0.0, 0.5),
        radius_m: 0.25,
        height_m: 1.75,
    }
}

pub fn truth(i: usize) -> GroundTruth {
    GroundTruth {
        t_s: t_s(i),
        robot: Pose2 {
            x_m: pose(i).x_m + 0.01,
            ..pose(i)
        },
        robot_speed_mps: 0.4,
        robot_pitch_rad: 0.02,
        user: person(0, -1.0),
        pedestrians: vec![person(1, 2.0), person(2, 4.0)],
        handle_force_n: 4.5,
        user_holds_handle: true,
        robot_clearance_m: 0.8,
        robot_collision: false,
        user_collision: false,
        robot_surface: Surface::Floor,
        doors_open: Vec::new(),
    }
}

/// 3 × 2 cells at 0.5 m, origin (−1, −2) yaw 0.3: free, one occupied, one unknown.
pub fn grid() -> OccupancyGrid {
    let mut g = OccupancyGrid::filled(
        3,
        2,
        0.5,
        Pose2 {
            x_m: -1.0,
            y_m: -2.0,
            yaw_rad: 0.3,
        },
        0,
    );
    g.set(2, 1, 100);
    g.set(0, 1, -1);
    g
}

pub fn plan() -> MissionPlan {
    MissionPlan {
        legs: Vec::new(),
        polyline: vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(10.0, 5.0),
        ],
        stations_m: vec![0.0, 10.0, 15.0],
        pois: vec![
            ("entrance".to_string(), 0.0),
            ("cardiology".to_string(), 15.0),
        ],
        cues: Vec::new(),
    }
}
