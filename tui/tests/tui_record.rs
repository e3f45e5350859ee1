//! Record mode end to end on a COPY of the demo site: start
//! at POI `bar`, drive a short route with the keys, name the end POI
//! `pharmacy`, save, validate the site; undo; re-recording asks first;
//! journal recovery on entry.

mod common;

use budde_core::config::validate::validate_paths;
use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::journal_path_for;
use budde_tui::app::{App, Mode, Popup};
use common::*;
use ratatui::crossterm::event::KeyCode;
use std::path::Path;

/// From home: `r`, pick `bar` (first of the sorted POIs), Enter.
fn start_at_bar(app: &mut App) {
    press(app, KeyCode::Char('r'));
    assert_eq!(app.mode, Mode::Record);
    assert_eq!(app.site.as_ref().expect("site").poi_names()[0], "bar");
    press(app, KeyCode::Enter);
    assert!(app.record.is_driving(), "{}", app.record.message);
}

/// A right-hand arc (v = 0.5 m/s, ω = −0.5 rad/s, radius 1 m) for 3.1 s, then
/// 2 m straight: 0.5 · 3.1 + 0.5 · 4.0 = 3.55 m of driving.
fn drive_arc_then_straight(app: &mut App) {
    press_n(app, KeyCode::Up, 5);
    press_n(app, KeyCode::Right, 5);
    assert_eq!((app.record.v_mps, app.record.omega_rps), (0.5, -0.5));
    app.tick(31);
    press_n(app, KeyCode::Char('a'), 5);
    assert_eq!(app.record.omega_rps, 0.0);
    app.tick(40);
    press(app, KeyCode::Char(' '));
    assert_eq!((app.record.v_mps, app.record.omega_rps), (0.0, 0.0));
}

fn name_pharmacy_and_save(app: &mut App) {
    press(app, KeyCode::Char('n'));
    type_text(app, "pharmacy");
    press(app, KeyCode::Enter);
    assert_eq!(app.record.end_name.as_deref(), Some("pharmacy"));
    press(app, KeyCode::Char('t'));
    assert!(app.record.two_way);
    press(app, KeyCode::Enter);
}

#[test]
fn record_a_route_from_the_bar_to_a_new_pharmacy() {
    let dir = project_copy();
    let routes = dir.path().join("maps/niguarda/routes.geojson");
    let original = RouteGraph::load(&routes).expect("load");
    let mut app = app(dir.path());
    start_at_bar(&mut app);
    drive_arc_then_straight(&mut app);
    // The drive stays in free space (an empty area of the hall by the bar).
    let site = app.site.as_ref().expect("site");
    for p in app.record.trail() {
        assert!(site.map.is_free_at(p), "{p:?} is not free");
    }
    // Mid-edge: the journal exists while recording.
    assert!(journal_path_for(&routes).exists());
    name_pharmacy_and_save(&mut app);
    assert!(
        app.record.message.starts_with("saved edge"),
        "{}",
        app.record.message
    );
    assert!(!app.record.is_driving());
    assert!(!journal_path_for(&routes).exists());
    // The saved graph: two new edges (two-way) and the new POI.
    let g = RouteGraph::load(&routes).expect("reload");
    assert_eq!(g.edge_count(), original.edge_count() + 2);
    let bar = g.node_by_name("bar").expect("bar").id;
    let pharmacy = g.node_by_name("pharmacy").expect("pharmacy").id;
    let route = g.shortest_path(bar, pharmacy).expect("bar → pharmacy");
    // Reference: the closed-form length of the driven path, 3.55 m. Chords of
    // the decimated, Douglas–Peucker simplified (5 cm) arc of radius 1 m are
    // shorter by at most ~3 cm; tolerance 6 cm.
    assert!((route.length_m - 3.55).abs() < 0.06, "{}", route.length_m);
    assert!(g.shortest_path(pharmacy, bar).is_some(), "two-way");
    // The copied site validates without errors.
    let report = validate_paths(&[dir.path().join("maps/niguarda/site.toml")]);
    assert_eq!(report.error_count(), 0, "{:?}", report.diagnostics);
    // Undo restores the graph exactly, as our writer formats it.
    press(&mut app, KeyCode::Char('u'));
    assert!(
        app.record.message.starts_with("undone"),
        "{}",
        app.record.message
    );
    let undone = std::fs::read_to_string(&routes).expect("routes");
    assert!(
        undone == original.to_string(),
        "undo did not restore the graph"
    );
    // The repository's own site is untouched.
    assert!(
        RouteGraph::load(root().join("maps/niguarda/routes.geojson"))
            .expect("repo")
            .node_by_name("pharmacy")
            .is_none()
    );
}

#[test]
fn record_mode_mid_edge_snapshot() {
    let dir = project_copy();
    let mut app = app(dir.path());
    start_at_bar(&mut app);
    drive_arc_then_straight(&mut app);
    press(&mut app, KeyCode::Char('n'));
    type_text(&mut app, "pharm");
    insta::assert_snapshot!("record_naming_80x24", render(&app, 80, 24).backend());
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.popup, None);
    assert_eq!(app.record.end_name, None);
    insta::assert_snapshot!("record_mid_edge_80x24", render(&app, 80, 24).backend());
}

#[test]
fn re_recording_asks_before_replacing() {
    let dir = project_copy();
    let routes = dir.path().join("maps/niguarda/routes.geojson");
    let mut app = app(dir.path());
    start_at_bar(&mut app);
    drive_arc_then_straight(&mut app);
    name_pharmacy_and_save(&mut app);
    let after_first = std::fs::read_to_string(&routes).expect("routes");
    // The same drive again ends within the snap radius of `pharmacy`.
    start_at_bar(&mut app);
    drive_arc_then_straight(&mut app);
    name_pharmacy_and_save(&mut app);
    match &app.popup {
        Some(Popup::ConfirmReplace(lines)) => assert_eq!(lines.len(), 2, "{lines:?}"),
        other => panic!("expected a confirmation, got {other:?}"),
    }
    insta::assert_snapshot!("record_confirm_80x24", render(&app, 80, 24).backend());
    press(&mut app, KeyCode::Char('n'));
    let now = std::fs::read_to_string(&routes).expect("routes");
    assert!(now == after_first, "declining changed the routes file");
    assert!(!journal_path_for(&routes).exists());
}

fn leave_a_journal(dir: &Path) -> usize {
    let mut app = app(dir);
    start_at_bar(&mut app);
    drive_arc_then_straight(&mut app);
    app.record.trail().len()
    // Dropped without saving: the journal stays, as after a crash.
}

#[test]
fn a_cut_off_recording_is_offered_for_recovery() {
    let dir = project_copy();
    let poses = leave_a_journal(dir.path());
    let mut app = app(dir.path());
    press(&mut app, KeyCode::Char('r'));
    assert_eq!(app.popup, Some(Popup::RecoverJournal));
    press(&mut app, KeyCode::Char('y'));
    assert!(app.record.is_driving());
    assert_eq!(app.record.trail().len(), poses);
    // Driving on after recovery keeps time increasing: poses are accepted.
    press_n(&mut app, KeyCode::Up, 3);
    app.tick(10);
    assert_eq!(
        app.record.trail().len(),
        poses + 10,
        "{}",
        app.record.message
    );
    // Declining removes the journal.
    drop(app);
    let mut again = common::app(dir.path());
    press(&mut again, KeyCode::Char('r'));
    press(&mut again, KeyCode::Char('n'));
    assert!(!journal_path_for(&dir.path().join("maps/niguarda/routes.geojson")).exists());
    assert!(!again.record.is_driving());
}
