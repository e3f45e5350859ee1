//! Home screen: the listed files with their validation status, and the
//! diagnostics of a selected invalid file.

mod common;

use common::*;
use ratatui::crossterm::event::KeyCode;

#[test]
fn home_lists_the_demo_files_as_valid() {
    let dir = project_copy();
    let app = app(dir.path());
    let names: Vec<&str> = app
        .catalog
        .entries
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "niguarda",
            "cardiology-to-entrance",
            "entrance-bar-cardiology",
            "entrance-to-cardiology",
            "blind",
            "low-vision",
            "yape"
        ]
    );
    for e in &app.catalog.entries {
        assert_eq!(e.errors(), 0, "{}: {:?}", e.name, e.diagnostics);
    }
    insta::assert_snapshot!("home_80x24", render(&app, 80, 24).backend());
    insta::assert_snapshot!("home_120x40", render(&app, 120, 40).backend());
}

#[test]
fn selecting_an_invalid_profile_shows_its_diagnostic() {
    let dir = project_copy();
    // The `unknown-key` fixture: `d0` instead of `d0_m` on line 5.
    std::fs::copy(
        root().join("tests/invalid/unknown-key/profile.toml"),
        dir.path().join("missions/profiles/unknown-key.toml"),
    )
    .expect("copy fixture");
    let mut app = app(dir.path());
    select_home(&mut app, "unknown-key");
    let entry = &app.catalog.entries[app.home_selected];
    assert_eq!(entry.status(), "1 error");
    assert_eq!(entry.diagnostics[0].code, "config::unknown-key");
    assert_eq!(entry.diagnostics[0].line, 5);
    let terminal = render(&app, 80, 24);
    let text = screen_text(&terminal);
    assert!(
        text.contains("missions/profiles/unknown-key.toml:5:1"),
        "{text}"
    );
    assert!(text.contains("5 │ d0 = 1.5"), "{text}");
    insta::assert_snapshot!("home_diagnostic_80x24", terminal.backend());
}

#[test]
fn revalidate_picks_up_a_fixed_file() {
    let dir = project_copy();
    let bad = dir.path().join("missions/profiles/unknown-key.toml");
    std::fs::copy(root().join("tests/invalid/unknown-key/profile.toml"), &bad).expect("copy");
    let mut app = app(dir.path());
    select_home(&mut app, "unknown-key");
    assert_eq!(app.catalog.entries[app.home_selected].errors(), 1);
    let fixed = std::fs::read_to_string(&bad)
        .expect("read")
        .replace("d0 = 1.5", "d0_m = 1.5");
    std::fs::write(&bad, fixed).expect("write");
    press(&mut app, KeyCode::Char('v'));
    assert_eq!(app.catalog.entries[app.home_selected].errors(), 0);
    assert!(app.status.contains("0 errors"), "{}", app.status);
}
