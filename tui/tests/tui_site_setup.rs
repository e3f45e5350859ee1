//! Setting up a facility in the TUI (docs/site-setup.md, "In the TUI"), on a
//! SLAM-style map written by the test: the new-site form writes the site
//! folder and loads it; the POI editor adds, moves and removes POIs with the
//! cursor (and refuses a place that does not fit, and a POI that edges use);
//! a guided recording drives the pilot from POI to POI through the door and
//! the site validates; a guided recording through a wall is refused.

mod common;

use budde_core::config::validate::validate_paths;
use budde_core::geom::Vec2;
use budde_core::planning::routes::RouteGraph;
use budde_recorder::route::journal_path_for;
use budde_tui::app::{App, Mode, Popup};
use common::slam::{clinic_site, replay_app, sim_app, slam_project, write_slam_map};
use common::*;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use serde_json::Value;
use std::path::Path;

fn near(a: Vec2, x: f64, y: f64) -> bool {
    (a.x - x).abs() < 1e-9 && (a.y - y).abs() < 1e-9
}

fn graph_of(site: &Path) -> RouteGraph {
    RouteGraph::load(site.join("routes.geojson")).expect("routes")
}

fn yaw_deg_of(graph: &RouteGraph, name: &str) -> Option<f64> {
    graph
        .node_by_name(name)?
        .properties
        .get("metadata")?
        .get("yaw_deg")
        .and_then(Value::as_f64)
}

fn fill_new_site_form(app: &mut App, name: &str, map: &str, datum: &str) {
    press(app, KeyCode::Char('s'));
    assert!(
        matches!(app.popup, Some(Popup::NewSite(_))),
        "{:?}",
        app.popup
    );
    // The folder starts in the current site's folder, `maps/`.
    type_text(app, name);
    press(app, KeyCode::Tab);
    type_text(app, map);
    press(app, KeyCode::Tab);
    type_text(app, datum);
}

#[test]
fn the_new_site_form_writes_the_site_and_loads_it() {
    let dir = project_copy();
    let p = dir.path();
    write_slam_map(&p.join("slam"));
    let mut app = app(p);
    fill_new_site_form(&mut app, "clinic", "slam/clinic.yaml", "45.0,9.0,120");
    assert!(matches!(&app.popup, Some(Popup::NewSite(f)) if f.fields[0] == "maps/clinic"));
    insta::assert_snapshot!("new_site_form_80x24", render(&app, 80, 24).backend());
    press(&mut app, KeyCode::Enter);
    assert!(app.popup.is_none(), "{:?}", app.popup);
    let site = p.join("maps/clinic");
    for f in [
        "clinic.yaml",
        "clinic.pgm",
        "localization.yaml",
        "localization.pgm",
        "routes.geojson",
        "world.toml",
        "site.toml",
    ] {
        assert!(site.join(f).is_file(), "{f} missing: {}", app.status);
    }
    assert_eq!(
        std::fs::read(site.join("clinic.pgm")).expect("copy"),
        std::fs::read(p.join("slam/clinic.pgm")).expect("orig")
    );
    let toml = std::fs::read_to_string(site.join("site.toml")).expect("site.toml");
    assert!(toml.contains("lat0_deg = 45"), "{toml}");
    // The new site is the app's site now, validated.
    assert_eq!(app.site_dir, site);
    assert_eq!(app.site.as_ref().map(|s| s.name.as_str()), Some("clinic"));
    assert!(
        app.status
            .starts_with("created site `clinic` in maps/clinic"),
        "{}",
        app.status
    );
    // Its one error until POIs are placed: a route graph without a POI.
    let codes: Vec<&str> = app.catalog.entries[0]
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(codes, ["routes::no-poi"]);

    // Again into the same folder: refused in the form, nothing written.
    let before = std::fs::read(site.join("site.toml")).expect("site.toml");
    fill_new_site_form(&mut app, "clinic", "slam/clinic.yaml", "");
    press(&mut app, KeyCode::Enter);
    let Some(Popup::NewSite(form)) = &app.popup else {
        panic!("the form closed: {}", app.status);
    };
    let error = form.error.clone().unwrap_or_default();
    assert!(error.contains("exists already"), "{error}");
    insta::assert_snapshot!("new_site_form_error_80x24", render(&app, 80, 24).backend());
    assert_eq!(
        std::fs::read(site.join("site.toml")).expect("site.toml"),
        before
    );
    // A map that is not there, and a bad datum: said in the form, no panic.
    press(&mut app, KeyCode::Esc);
    fill_new_site_form(&mut app, "lab", "slam/nothing.yaml", "");
    press(&mut app, KeyCode::Enter);
    assert!(
        matches!(&app.popup, Some(Popup::NewSite(f)) if f.error.as_deref().is_some_and(|e| e.contains("nothing.yaml")))
    );
    press(&mut app, KeyCode::Esc);
    fill_new_site_form(&mut app, "lab", "slam/clinic.yaml", "45,9");
    press(&mut app, KeyCode::Enter);
    assert!(
        matches!(&app.popup, Some(Popup::NewSite(f)) if f.error.as_deref().is_some_and(|e| e.contains("three numbers")))
    );
    press(&mut app, KeyCode::Esc);
    assert!(app.popup.is_none());
    assert!(!p.join("maps/lab").exists());
}

#[test]
fn pois_are_added_moved_and_removed_with_the_cursor() {
    let project = slam_project();
    let p = project.path();
    let site = p.join("maps/clinic");
    budde_tui::setup::new_site::create_site(&site, &p.join("slam/clinic.yaml"), None)
        .expect("site");
    let mut app = replay_app(p, &site);
    press(&mut app, KeyCode::Char('p'));
    assert_eq!(app.mode, Mode::Poi, "{}", app.status);
    // The cursor starts at the map's centre (10, 4): on the room's west wall.
    let ed = app.poi.as_ref().expect("editor");
    assert!(near(ed.cursor, 10.0, 4.0), "{:?}", ed.cursor);
    assert!(ed.check.is_err());
    assert!(app.status.starts_with("does not fit"), "{}", app.status);
    assert_eq!((ed.rule.length_m, ed.rule.width_m), (0.6, 0.6));

    // To (2.5, 1.5) in the corridor: 7.5 m west, 2.5 m south.
    press_n(&mut app, KeyCode::Char('H'), 7);
    press_n(&mut app, KeyCode::Left, 5);
    // Shift with an arrow is the long step.
    app.handle_key(KeyEvent::new(KeyCode::Down, KeyModifiers::SHIFT));
    press(&mut app, KeyCode::Char('J'));
    press_n(&mut app, KeyCode::Char('j'), 5);
    let ed = app.poi.as_ref().expect("editor");
    assert!(near(ed.cursor, 2.5, 1.5), "{:?}", ed.cursor);
    assert!(ed.check.is_ok(), "{}", app.status);
    assert!(
        app.status.starts_with("fits at (2.50, 1.50) m"),
        "{}",
        app.status
    );
    insta::assert_snapshot!("poi_editor_80x24", render(&app, 80, 24).backend());
    press(&mut app, KeyCode::Char('a'));
    assert_eq!(app.popup, Some(Popup::NewPoiName(String::new())));
    type_text(&mut app, "entrance");
    press(&mut app, KeyCode::Enter);
    assert!(
        app.status.starts_with("added POI `entrance`"),
        "{}",
        app.status
    );
    let g = graph_of(&site);
    let entrance = g.node_by_name("entrance").expect("entrance");
    assert!(near(entrance.position, 2.5, 1.5), "{:?}", entrance.position);
    // No heading was fixed: none is written, as `site poi add --at X,Y`.
    assert_eq!(yaw_deg_of(&g, "entrance"), None);

    // Radiology in the room, facing the door (−90°: six presses of `]`).
    press_n(&mut app, KeyCode::Char('L'), 10);
    press_n(&mut app, KeyCode::Char('K'), 4);
    press_n(&mut app, KeyCode::Up, 5);
    press_n(&mut app, KeyCode::Char(']'), 6);
    assert_eq!(
        app.poi
            .as_ref()
            .and_then(|e| e.yaw_rad)
            .map(f64::to_degrees)
            .map(f64::round),
        Some(-90.0)
    );
    press(&mut app, KeyCode::Char('a'));
    type_text(&mut app, "radiology");
    press(&mut app, KeyCode::Enter);
    let g = graph_of(&site);
    assert!(near(
        g.node_by_name("radiology").expect("radiology").position,
        12.5,
        6.0
    ));
    assert_eq!(yaw_deg_of(&g, "radiology"), Some(-90.0));

    // Against the room's north wall: refused with the nearest place that fits.
    press_n(&mut app, KeyCode::Char('K'), 2);
    press(&mut app, KeyCode::Char('a'));
    assert_eq!(app.popup, None);
    assert!(
        app.status.starts_with("not added") && app.status.contains("nearest place that fits"),
        "{}",
        app.status
    );
    assert_eq!(graph_of(&site).node_count(), 2);

    // Move the entrance 0.5 m east: Tab selects it (the first by name), Enter
    // picks it up, Enter puts it down.
    press(&mut app, KeyCode::Tab);
    let ed = app.poi.as_ref().expect("editor");
    assert_eq!(ed.selected.as_deref(), Some("entrance"));
    assert!(near(ed.cursor, 2.5, 1.5));
    press(&mut app, KeyCode::Enter);
    assert_eq!(
        app.poi.as_ref().and_then(|e| e.moving.as_deref()),
        Some("entrance")
    );
    press_n(&mut app, KeyCode::Right, 5);
    press(&mut app, KeyCode::Enter);
    assert!(
        app.status.starts_with("moved POI `entrance`"),
        "{}",
        app.status
    );
    assert!(near(
        graph_of(&site)
            .node_by_name("entrance")
            .expect("e")
            .position,
        3.0,
        1.5
    ));

    // Remove radiology: `n` keeps it, `y` removes it.
    press(&mut app, KeyCode::Tab);
    press(&mut app, KeyCode::Char('x'));
    assert_eq!(app.popup, Some(Popup::ConfirmRemovePoi("radiology".into())));
    press(&mut app, KeyCode::Char('n'));
    assert!(graph_of(&site).node_by_name("radiology").is_some());
    press(&mut app, KeyCode::Char('x'));
    press(&mut app, KeyCode::Char('y'));
    assert!(
        app.status.starts_with("removed POI `radiology`"),
        "{}",
        app.status
    );
    let g = graph_of(&site);
    assert!(g.node_by_name("radiology").is_none() && g.node_by_name("entrance").is_some());
    // The map view shows the graph as written.
    assert_eq!(app.site.as_ref().expect("site").poi_names(), ["entrance"]);
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Home);
}

/// From the record screen: `p` on the entrance, radiology as the end (`downs`
/// rows down the end list), through the door's corridor side, both ways.
fn start_guided_to_radiology(app: &mut App, downs: usize) {
    press(app, KeyCode::Char('r'));
    assert_eq!(app.mode, Mode::Record);
    press(app, KeyCode::Char('p'));
    assert!(app.guided.is_picking(), "{}", app.record.message);
    press_n(app, KeyCode::Down, downs);
    press(app, KeyCode::Char('v'));
    type_text(app, "12.5,1.5");
    press(app, KeyCode::Enter);
    press(app, KeyCode::Char('t'));
    press(app, KeyCode::Enter);
    assert!(app.guided.is_driving(), "{}", app.record.message);
}

#[test]
fn a_guided_recording_drives_from_poi_to_poi_and_the_site_validates() {
    let project = slam_project();
    let site = clinic_site(project.path());
    let mut app = sim_app(project.path(), &site);
    // The record screen's copy of the routes file is opened (an undo with
    // nothing to undo), then the POI editor adds `lab`: the recording must
    // not write the old graph back over it.
    press(&mut app, KeyCode::Char('r'));
    press(&mut app, KeyCode::Char('u'));
    assert!(
        app.record.message.starts_with("cannot undo"),
        "{}",
        app.record.message
    );
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('p'));
    press_n(&mut app, KeyCode::Char('L'), 7);
    press_n(&mut app, KeyCode::Char('J'), 2);
    press_n(&mut app, KeyCode::Down, 5);
    press(&mut app, KeyCode::Char('a'));
    type_text(&mut app, "lab");
    press(&mut app, KeyCode::Enter);
    assert!(app.status.starts_with("added POI `lab`"), "{}", app.status);
    press(&mut app, KeyCode::Esc);
    // The end POIs: lab, radiology.
    start_guided_to_radiology(&mut app, 1);
    let routes = site.join("routes.geojson");
    // Mid-drive: the journal exists, the progress shows.
    app.tick(60);
    assert!(app.guided.is_driving(), "{}", app.record.message);
    assert!(journal_path_for(&routes).exists());
    insta::assert_snapshot!("guided_mid_drive_80x24", render(&app, 80, 24).backend());
    // At most 200 s of driving.
    for _ in 0..200 {
        if !app.guided.is_driving() {
            break;
        }
        app.tick(10);
    }
    assert!(!app.guided.is_driving(), "the pilot did not arrive");
    assert!(
        app.record.message.starts_with("drove") && app.record.message.contains("saved edge"),
        "{}",
        app.record.message
    );
    assert!(!journal_path_for(&routes).exists());
    let g = graph_of(&site);
    assert_eq!(g.edge_count(), 2);
    assert!(
        g.node_by_name("lab").is_some(),
        "the POI added before was lost"
    );
    let radiology = g.node_by_name("radiology").expect("poi").id;
    assert!(g.edges().any(|e| e.end_id == radiology));
    // The edge is in the app's graph too, and the site validates alone.
    assert_eq!(app.site.as_ref().expect("site").graph.edge_count(), 2);
    let report = validate_paths(std::slice::from_ref(&site));
    assert_eq!(report.error_count(), 0, "{:?}", report.diagnostics);

    // The POIs the edges use can be neither removed nor moved; the edges are named.
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('p'));
    press_n(&mut app, KeyCode::Tab, 3);
    assert_eq!(
        app.poi.as_ref().and_then(|e| e.selected.as_deref()),
        Some("radiology")
    );
    press(&mut app, KeyCode::Char('x'));
    press(&mut app, KeyCode::Char('y'));
    assert!(
        app.status.contains("`radiology` is used by edges"),
        "{}",
        app.status
    );
    press(&mut app, KeyCode::Enter);
    assert!(app.status.contains("used by edges"), "{}", app.status);
    assert!(graph_of(&site).node_by_name("radiology").is_some());
}

#[test]
fn a_guided_recording_through_a_wall_is_refused_and_leaves_nothing() {
    let project = slam_project();
    let site = clinic_site(project.path());
    let routes = site.join("routes.geojson");
    let before = std::fs::read(&routes).expect("routes");
    let mut app = sim_app(project.path(), &site);
    press(&mut app, KeyCode::Char('r'));
    press(&mut app, KeyCode::Char('p'));
    // Straight from the entrance to radiology: through the room's wall.
    press(&mut app, KeyCode::Enter);
    assert!(!app.guided.is_driving());
    assert!(
        app.record.message.starts_with("not started") && app.record.message.contains("leg 1"),
        "{}",
        app.record.message
    );
    // Still choosing: the waypoints can be added and the drive tried again.
    assert!(app.guided.is_picking());
    press(&mut app, KeyCode::Char('v'));
    type_text(&mut app, "12.5;x");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Enter);
    assert!(
        app.record.message.contains("is not X,Y"),
        "{}",
        app.record.message
    );
    // A cut-off recording's journal is never overwritten.
    std::fs::write(journal_path_for(&routes), "{}\n").expect("journal");
    press(&mut app, KeyCode::Char('v'));
    press_n(&mut app, KeyCode::Backspace, 6);
    type_text(&mut app, "12.5,1.5");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Enter);
    assert!(
        app.record.message.contains("journal is in the way"),
        "{}",
        app.record.message
    );
    std::fs::remove_file(journal_path_for(&routes)).expect("rm journal");
    // Esc goes back to the start POIs; nothing was written.
    press(&mut app, KeyCode::Esc);
    assert!(!app.guided.is_picking());
    assert_eq!(std::fs::read(&routes).expect("routes"), before);
}

#[test]
fn a_guided_recording_stopped_with_esc_saves_nothing() {
    let project = slam_project();
    let site = clinic_site(project.path());
    let routes = site.join("routes.geojson");
    let before = std::fs::read(&routes).expect("routes");
    let mut app = sim_app(project.path(), &site);
    start_guided_to_radiology(&mut app, 0);
    app.tick(20);
    assert!(journal_path_for(&routes).exists());
    press(&mut app, KeyCode::Esc);
    assert!(!app.guided.is_driving());
    assert!(
        app.record.message.contains("nothing was saved"),
        "{}",
        app.record.message
    );
    assert!(!journal_path_for(&routes).exists());
    assert_eq!(std::fs::read(&routes).expect("routes"), before);
}
