//! Shared fixtures of the TUI tests: a copy of the demo project in a
//! tempdir (the repository's `maps/` is never modified), an app on it,
//! rendering on `TestBackend`, keys, and scripted run frames.
#![allow(dead_code)] // Each test binary uses a different subset.

pub mod slam;

use budde_core::control::TetherMode;
use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::plan::MissionPlan;
use budde_core::planning::routes::RouteGraph;
use budde_core::sim::{GroundTruth, PersonTruth, Surface};
use budde_core::stack::{Outputs, Telemetry, TetherSetpoint, TrackView};
use budde_core::supervisor::{
    CueEvent, CueEventKind, SupervisorState, Transition, TransitionRecord,
};
use budde_tui::app::App;
use budde_tui::app::source::{ReplayLauncher, RunFrame};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::{Component, Path, PathBuf};

pub const RECORDED_AT: &str = "2026-12-13T10:00:00Z";

pub fn root() -> PathBuf {
    let mut out = PathBuf::new();
    for c in PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .components()
    {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    let mut entries: Vec<_> = std::fs::read_dir(from)
        .expect("read_dir")
        .flatten()
        .collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        let target = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &target);
        } else if !p.to_string_lossy().ends_with(".journal")
            && !p.to_string_lossy().ends_with(".undo")
        {
            std::fs::copy(&p, &target).expect("copy");
        }
    }
}

/// A copy of `maps/niguarda` and `missions/` in a fresh tempdir.
pub fn project_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    copy_dir(
        &root().join("maps/niguarda"),
        &dir.path().join("maps/niguarda"),
    );
    copy_dir(&root().join("missions"), &dir.path().join("missions"));
    dir
}

pub fn app_with(dir: &Path, frames: Vec<RunFrame>) -> App {
    App::new(
        &dir.join("maps/niguarda"),
        &dir.join("missions"),
        Box::new(ReplayLauncher {
            frames,
            recorded_at: RECORDED_AT.into(),
        }),
    )
}

pub fn app(dir: &Path) -> App {
    app_with(dir, Vec::new())
}

pub fn render(app: &App, width: u16, height: u16) -> Terminal<TestBackend> {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("terminal");
    terminal
        .draw(|f| f.render_widget(app, f.area()))
        .expect("draw");
    terminal
}

/// The screen as plain text, one line per row.
pub fn screen_text(terminal: &Terminal<TestBackend>) -> String {
    let buf = terminal.backend().buffer();
    let mut out = String::new();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            out.push_str(buf[(x, y)].symbol());
        }
        out.push('\n');
    }
    out
}

pub fn press(app: &mut App, code: KeyCode) {
    app.handle_key(KeyEvent::new(code, KeyModifiers::NONE));
}

pub fn press_n(app: &mut App, code: KeyCode, n: usize) {
    for _ in 0..n {
        press(app, code);
    }
}

pub fn type_text(app: &mut App, text: &str) {
    for ch in text.chars() {
        press(app, KeyCode::Char(ch));
    }
}

/// Selects the home entry called `name`.
pub fn select_home(app: &mut App, name: &str) {
    let i = app
        .catalog
        .entries
        .iter()
        .position(|e| e.name == name)
        .unwrap_or_else(|| panic!("no entry {name}"));
    app.home_selected = 0;
    press_n(app, KeyCode::Down, i);
    assert_eq!(app.home_selected, i);
}

/// 10 Hz frames of a scripted dry run along the demo mission
/// entrance → cardiology: LOW SPEED for 3 s, then CRUISE at 1.0 m/s, the
/// user 1.5 m behind, a pedestrian crossing ahead; cues at start and at 10 s.
pub fn scripted_frames(n: usize) -> Vec<RunFrame> {
    let graph = RouteGraph::load(root().join("maps/niguarda/routes.geojson")).expect("routes");
    let plan = MissionPlan::build(&graph, "entrance", &["cardiology"]).expect("plan");
    (1..=n)
        .map(|i| {
            let t_s = i as f64 * 0.1;
            let speed_mps = if t_s < 3.0 { 0.4 } else { 1.0 };
            let station_m = if t_s < 3.0 {
                0.4 * t_s
            } else {
                1.2 + (t_s - 3.0)
            };
            let p = plan.point_at(station_m);
            let yaw = plan.heading_at(station_m);
            let pose = Pose2::new(p.x, p.y, yaw);
            let user = plan.point_at((station_m - 1.5).max(0.0));
            let ped = Vec2::new(p.x + 4.0, p.y + 3.0 - 0.1 * t_s);
            let state = if t_s < 3.0 {
                SupervisorState::LowSpeed
            } else {
                SupervisorState::Cruise
            };
            let transition = (i == 30).then(|| TransitionRecord {
                t_s,
                from: SupervisorState::LowSpeed,
                to: SupervisorState::Cruise,
                transition: Transition::T4PickedUpSpeed,
                reason: "user walking at 0.9 m/s for 3.0 s".into(),
            });
            let mut cues = Vec::new();
            if i == 1 {
                cues.push(CueEvent {
                    t_s,
                    kind: CueEventKind::Start,
                    text: "We are going to cardiology.".into(),
                });
            }
            if i % 100 == 0 {
                cues.push(CueEvent {
                    t_s,
                    kind: CueEventKind::Remaining,
                    text: format!("{:.0} metres to go.", plan.length_m() - station_m),
                });
            }
            let force_n = 5.0 + (t_s * 0.7).sin();
            let outputs = Outputs {
                t_s,
                v_ref_mps: speed_mps,
                omega_ref_rps: 0.0,
                tether: TetherSetpoint {
                    mode: TetherMode::Normal,
                    force_ref_n: 5.0,
                },
                state,
                transition,
                cues,
                acknowledgement_refused: None,
                mission_complete: false,
                telemetry: Telemetry {
                    pose,
                    localization_quality: 1.0,
                    station_m,
                    remaining_m: plan.length_m() - station_m,
                    user_distance_m: Some(1.5 + 0.2 * (t_s * 0.5).sin()),
                    user_speed_mps: Some(speed_mps),
                    user_position: Some(user),
                    tracks: vec![TrackView {
                        id: 7,
                        position: ped,
                        velocity: Vec2::new(0.0, -1.0),
                        confirmed: true,
                        is_user: false,
                    }],
                    local_plan: (0..10)
                        .map(|k| {
                            let q = plan.point_at(station_m + 0.3 * k as f64);
                            Pose2::new(q.x, q.y, yaw)
                        })
                        .collect(),
                    handle_force_n: force_n,
                    ..Telemetry::default()
                },
            };
            let person = |id: u64, position: Vec2| PersonTruth {
                id,
                position,
                velocity: Vec2::zeros(),
                radius_m: 0.25,
                height_m: 1.7,
            };
            let truth = GroundTruth {
                t_s,
                robot: pose,
                robot_speed_mps: speed_mps,
                robot_pitch_rad: 0.0,
                user: person(0, user),
                pedestrians: vec![person(1, ped)],
                handle_force_n: force_n,
                user_holds_handle: true,
                robot_clearance_m: 1.0,
                robot_collision: false,
                user_collision: false,
                robot_surface: Surface::Floor,
                doors_open: Vec::new(),
            };
            RunFrame {
                t_s,
                outputs,
                truth: Some(truth),
            }
        })
        .collect()
}
