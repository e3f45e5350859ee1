//! The technician's whole workflow in the TUI on a COPY of the demo site,
//! against the simulator: record bar → a new POI `pharmacy`
//! by driving the simulated robot with the keys (the recorder gets the
//! localizer's poses), save, validate, then run the mission bar → pharmacy
//! as a real dry run (the stack in `SimWorld`, no crowd) until the run
//! screen says it was completed.

mod common;

use budde_core::config::validate::validate_paths;
use budde_core::planning::routes::RouteGraph;
use budde_core::sim::{CrowdLevel, SimScenario};
use budde_core::supervisor::SupervisorState;
use budde_tui::app::sim_launcher::SimLauncher;
use budde_tui::app::{App, Mode};
use common::*;
use ratatui::crossterm::event::KeyCode;

/// The mission the technician runs after recording (the TUI has no mission
/// editor: the file is written as a technician would, before the app starts).
const MISSION: &str = "#:schema ../../../schemas/mission.schema.json\n\
name = \"bar-to-pharmacy\"\n\
site = \"../../../maps/niguarda/site.toml\"\n\
robot = \"../../robots/yape.toml\"\n\
profile = \"../../profiles/blind.toml\"\n\
start = \"bar\"\n\n\
[[stops]]\n\
poi = \"pharmacy\"\n";

#[test]
fn record_by_simulated_teleop_then_run_the_new_route_to_arrival() {
    let dir = project_copy();
    let routes = dir.path().join("maps/niguarda/routes.geojson");
    let original = RouteGraph::load(&routes).expect("load");
    std::fs::write(
        dir.path()
            .join("missions/sites/niguarda/bar-to-pharmacy.toml"),
        MISSION,
    )
    .expect("mission");
    let mut launcher = SimLauncher::new(
        &dir.path().join("maps/niguarda"),
        &dir.path().join("missions"),
    );
    launcher.scenario = SimScenario {
        seed: 3,
        crowd: CrowdLevel::None,
        ..SimScenario::default()
    };
    launcher.recorded_at = Some(RECORDED_AT.into());
    let mut app = App::new(
        &dir.path().join("maps/niguarda"),
        &dir.path().join("missions"),
        Box::new(launcher),
    );

    // Record: `r`, `bar` (first POI), Enter; 0.5 m/s straight east for 8 s.
    press(&mut app, KeyCode::Char('r'));
    assert_eq!(app.mode, Mode::Record);
    assert_eq!(app.site.as_ref().expect("site").poi_names()[0], "bar");
    press(&mut app, KeyCode::Enter);
    assert!(app.record.is_driving(), "{}", app.record.message);
    press_n(&mut app, KeyCode::Up, 5);
    app.tick(80);
    press(&mut app, KeyCode::Char(' '));
    // The localized trail moved east of the bar (12, 84), in free space.
    let trail = app.record.trail();
    let end = *trail.last().expect("a trail");
    assert!(end.x > 13.5 && (end.y - 84.0).abs() < 0.3, "{end:?}");
    let site = app.site.as_ref().expect("site");
    assert!(trail.iter().all(|p| site.map.is_free_at(*p)));
    press(&mut app, KeyCode::Char('n'));
    type_text(&mut app, "pharmacy");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Char('t'));
    press(&mut app, KeyCode::Enter);
    assert!(
        app.record.message.starts_with("saved edge"),
        "{}",
        app.record.message
    );
    let g = RouteGraph::load(&routes).expect("reload");
    assert_eq!(g.edge_count(), original.edge_count() + 2);
    let report = validate_paths(&[dir
        .path()
        .join("missions/sites/niguarda/bar-to-pharmacy.toml")]);
    assert_eq!(report.error_count(), 0, "{:?}", report.diagnostics);

    // Run: back home, `g`, the mission bar-to-pharmacy, the first profile, Enter.
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Home);
    press(&mut app, KeyCode::Char('g'));
    assert_eq!(app.mode, Mode::Run);
    let missions: Vec<String> = app
        .catalog
        .of_kind(budde_tui::app::home::EntryKind::Mission)
        .map(|e| e.name.clone())
        .collect();
    let k = missions
        .iter()
        .position(|m| m == "bar-to-pharmacy")
        .unwrap_or_else(|| panic!("{missions:?}"));
    press_n(&mut app, KeyCode::Down, k);
    press(&mut app, KeyCode::Enter);
    assert!(app.run.is_running(), "{}", app.status);
    assert!(
        app.run.title.starts_with("bar-to-pharmacy"),
        "{}",
        app.run.title
    );
    // At most 120 s of simulated time, 10 ticks per step. The robot starts
    // in STOPPED HUMAN (the paper's initial state): like a technician, press
    // the handle button (space) whenever it stands there.
    let mut presses = 0;
    for _ in 0..120 {
        let stopped = app
            .run
            .last
            .as_ref()
            .is_none_or(|f| f.outputs.state == SupervisorState::StoppedHuman);
        if stopped {
            press(&mut app, KeyCode::Char(' '));
            presses += 1;
        }
        app.tick(10);
        if app.run.finished.is_some() {
            break;
        }
    }
    let last = app
        .run
        .last
        .as_ref()
        .map(|f| (f.t_s, f.outputs.state, f.outputs.telemetry.remaining_m));
    assert!(presses >= 1, "the start needs the handle button");
    let finished = app
        .run
        .finished
        .clone()
        .unwrap_or_else(|| panic!("not finished: {last:?}, {:?}", app.run.last_transition));
    assert!(
        finished.starts_with("completed: reached pharmacy"),
        "{finished}"
    );
    let text = screen_text(&render(&app, 100, 30));
    assert!(text.contains("completed"), "{text}");
}
