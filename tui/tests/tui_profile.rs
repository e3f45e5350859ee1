//! The profile form (docs/design.md §3 "Profiles"): validation as you type with the
//! validator's own checks, and writing with comments kept.

mod common;

use budde_tui::app::Mode;
use common::*;
use ratatui::crossterm::event::KeyCode;

fn open_blind(app: &mut budde_tui::app::App) {
    select_home(app, "blind");
    press(app, KeyCode::Char('e'));
    assert_eq!(app.mode, Mode::Profile);
}

#[test]
fn typing_an_out_of_range_value_shows_the_validators_error() {
    let dir = project_copy();
    let mut app = app(dir.path());
    open_blind(&mut app);
    assert_eq!(app.form.as_ref().expect("form").error_count(), 0);
    press_n(&mut app, KeyCode::Down, 4); // speed_cap_mps
    press(&mut app, KeyCode::Enter);
    press_n(&mut app, KeyCode::Backspace, 3);
    type_text(&mut app, "2.5");
    let form = app.form.as_ref().expect("form");
    assert_eq!(form.editing.as_deref(), Some("2.5"));
    let codes: Vec<&str> = form.diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert!(codes.contains(&"profile::speed-above-cap"), "{codes:?}");
    // Line 7 of blind.toml holds speed_cap_mps.
    assert!(form.diagnostics.iter().any(|d| d.line == 7));
    insta::assert_snapshot!("profile_error_80x24", render(&app, 80, 24).backend());
    // Writing is refused while there are errors.
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Char('w'));
    assert!(app.status.starts_with("not written"), "{}", app.status);
}

#[test]
fn writing_keeps_comments_and_changes_one_line() {
    let dir = project_copy();
    let path = dir.path().join("missions/profiles/blind.toml");
    let before = std::fs::read_to_string(&path).expect("read");
    let mut app = app(dir.path());
    open_blind(&mut app);
    press_n(&mut app, KeyCode::Down, 2); // d0_m
    press(&mut app, KeyCode::Enter);
    press_n(&mut app, KeyCode::Backspace, 3);
    type_text(&mut app, "1.8");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Char('w'));
    assert!(
        app.status.starts_with("wrote missions/profiles/blind.toml"),
        "{}",
        app.status
    );
    let after = std::fs::read_to_string(&path).expect("read");
    // Independent check: a line-by-line comparison finds exactly the d0_m line changed.
    let changed: Vec<(&str, &str)> = before
        .lines()
        .zip(after.lines())
        .filter(|(a, b)| a != b)
        .collect();
    assert_eq!(before.lines().count(), after.lines().count());
    assert_eq!(
        changed,
        [(
            "d0_m = 1.5                  # robot–user distance along the path",
            "d0_m = 1.8                  # robot–user distance along the path"
        )]
    );
    // The written file still validates.
    let blind = app
        .catalog
        .entries
        .iter()
        .find(|e| e.name == "blind")
        .expect("blind");
    assert_eq!(blind.errors(), 0, "{:?}", blind.diagnostics);
}

#[test]
fn a_new_profile_is_written_under_its_name() {
    let dir = project_copy();
    let mut app = app(dir.path());
    press(&mut app, KeyCode::Char('n'));
    assert!(app.form.as_ref().expect("form").is_new);
    press(&mut app, KeyCode::Enter); // name
    press_n(&mut app, KeyCode::Backspace, 20);
    type_text(&mut app, "slow-walker");
    press(&mut app, KeyCode::Enter);
    press(&mut app, KeyCode::Char('w'));
    let path = dir.path().join("missions/profiles/slow-walker.toml");
    let text = std::fs::read_to_string(&path).expect("written");
    assert!(text.contains("name = \"slow-walker\""), "{text}");
    assert!(text.starts_with("#:schema ../../schemas/profile.schema.json"));
    assert!(
        app.catalog
            .entries
            .iter()
            .any(|e| e.name == "slow-walker" && e.errors() == 0)
    );
}
