//! The key table feeds both the key bar and the `?` help overlay: in every
//! scope, every live binding appears in both (docs/style.md "TUI"); `q` quits;
//! the screens lay out at 80 × 24 and on resize.

mod common;

use budde_tui::app::keys::{BINDINGS, Scope, bindings_of};
use budde_tui::app::{Action, App, Popup};
use common::*;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Puts a fresh app on a fresh copy (no journal left by another scope) into
/// `scope` through the keys a technician would press.
fn app_in(scope: Scope) -> (tempfile::TempDir, App) {
    let dir = project_copy();
    let mut app = app_with(dir.path(), scripted_frames(50));
    match scope {
        Scope::Global | Scope::Home => {}
        Scope::Map => press(&mut app, KeyCode::Char('m')),
        Scope::RecordPick => press(&mut app, KeyCode::Char('r')),
        Scope::Record => {
            press(&mut app, KeyCode::Char('r'));
            press(&mut app, KeyCode::Enter);
        }
        Scope::RunPick => press(&mut app, KeyCode::Char('g')),
        Scope::Running => {
            press(&mut app, KeyCode::Char('g'));
            press(&mut app, KeyCode::Enter);
        }
        Scope::Profile => {
            select_home(&mut app, "blind");
            press(&mut app, KeyCode::Char('e'));
        }
        Scope::Confirm => app.popup = Some(Popup::RecoverJournal),
        Scope::Text => {
            press(&mut app, KeyCode::Char('r'));
            press(&mut app, KeyCode::Enter);
            press(&mut app, KeyCode::Char('n'));
        }
        Scope::PoiEdit => press(&mut app, KeyCode::Char('p')),
        Scope::GuidedPick => {
            press(&mut app, KeyCode::Char('r'));
            press(&mut app, KeyCode::Char('p'));
        }
        Scope::Form => press(&mut app, KeyCode::Char('s')),
        Scope::Guided => {
            // The pilot needs the simulator: the clinic site, from the
            // entrance through the door to radiology.
            let project = slam::slam_project();
            let site = slam::clinic_site(project.path());
            let mut app = slam::sim_app(project.path(), &site);
            press(&mut app, KeyCode::Char('r'));
            press(&mut app, KeyCode::Char('p'));
            press(&mut app, KeyCode::Char('v'));
            type_text(&mut app, "12.5,1.5");
            press(&mut app, KeyCode::Enter);
            press(&mut app, KeyCode::Enter);
            assert!(app.guided.is_driving(), "{}", app.record.message);
            return (project, app);
        }
    }
    (dir, app)
}

#[test]
fn every_binding_is_in_the_key_bar_and_the_help() {
    let mut covered = 0;
    for scope in Scope::ALL {
        let (_dir, mut app) = app_in(scope);
        let scopes = app.scopes();
        assert!(scopes.contains(&scope), "{scope:?}: app is in {scopes:?}");
        let bar_text = screen_text(&render(&app, 80, 24));
        let bar: String = bar_text
            .lines()
            .rev()
            .take(3)
            .collect::<Vec<_>>()
            .join("\n");
        // The help overlay: `?` (typed text in a text field, so set directly there).
        if matches!(scope, Scope::Text | Scope::Form) {
            app.show_help = true;
        } else {
            press(&mut app, KeyCode::Char('?'));
        }
        assert!(app.show_help);
        let help = screen_text(&render(&app, 80, 24));
        for b in bindings_of(&scopes) {
            let entry = format!("{} {}", b.label, b.short);
            assert!(
                bar.contains(&entry),
                "{scope:?}: `{entry}` not in the key bar:\n{bar}"
            );
            assert!(
                help.contains(b.label),
                "{scope:?}: `{}` not in help:\n{help}",
                b.label
            );
            assert!(
                help.contains(b.description),
                "{scope:?}: `{}` not in help:\n{help}",
                b.description
            );
            covered += 1;
        }
    }
    // Every row of the table was seen in some scope (Global once per scope with it).
    let global = BINDINGS.iter().filter(|b| b.scope == Scope::Global).count();
    assert!(covered >= BINDINGS.len() - global);
    for b in BINDINGS {
        assert!(Scope::ALL.contains(&b.scope));
    }
}

#[test]
fn help_overlay_snapshot() {
    let (_dir, mut app) = app_in(Scope::Record);
    press(&mut app, KeyCode::Char('?'));
    insta::assert_snapshot!("help_record_80x24", render(&app, 80, 24).backend());
    press(&mut app, KeyCode::Char('?'));
    assert!(!app.show_help);
}

#[test]
fn q_quits_from_every_screen_but_text_input() {
    for scope in Scope::ALL {
        let (_dir, mut app) = app_in(scope);
        let action = app.handle_key(KeyEvent::new(KeyCode::Char('q'), KeyModifiers::NONE));
        let expected = if matches!(scope, Scope::Text | Scope::Form) {
            Action::Continue
        } else {
            Action::Quit
        };
        assert_eq!(action, expected, "{scope:?}");
        // Ctrl-C always quits.
        let ctrl_c = app.handle_key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
        assert_eq!(ctrl_c, Action::Quit, "{scope:?}");
    }
}

#[test]
fn screens_lay_out_at_small_and_large_sizes() {
    for scope in Scope::ALL {
        let (_dir, app) = app_in(scope);
        // A resize is a new draw at the new size: none may panic, down to tiny.
        for (w, h) in [(80, 24), (120, 40), (40, 12), (10, 5), (1, 1)] {
            let _ = render(&app, w, h);
        }
    }
}
