//! Run mode from a `ScriptedRun`: live FSM state and the
//! last transition's reason, remaining distance, speed, sparklines over the
//! last 30 s, spoken cues; acknowledge, stop and simulation speed keys.

mod common;

use budde_core::geom::Pose2;
use budde_tui::app::run::HISTORY_S;
use budde_tui::app::source::{
    Launcher, RunFrame, RunSource, ScriptedRun, TeleopSource, UnicycleTeleop,
};
use budde_tui::app::{App, Mode, StepRate};
use common::*;
use ratatui::crossterm::event::KeyCode;
use std::cell::Cell;
use std::path::Path;
use std::rc::Rc;

/// A scripted run that counts the handle-button presses it receives.
struct CountingRun {
    inner: ScriptedRun,
    acknowledged: Rc<Cell<usize>>,
}

impl RunSource for CountingRun {
    fn step(&mut self) -> Option<RunFrame> {
        self.inner.step()
    }
    fn acknowledge(&mut self) {
        self.acknowledged.set(self.acknowledged.get() + 1);
    }
    fn manual_stop(&mut self) {
        self.inner.manual_stop();
    }
    fn summary(&self) -> Option<String> {
        self.inner.summary()
    }
}

struct CountingLauncher {
    frames: Vec<RunFrame>,
    acknowledged: Rc<Cell<usize>>,
}

impl Launcher for CountingLauncher {
    fn start_run(&mut self, _m: &Path, _p: &Path) -> Result<Box<dyn RunSource>, String> {
        Ok(Box::new(CountingRun {
            inner: ScriptedRun::new(self.frames.clone()),
            acknowledged: self.acknowledged.clone(),
        }))
    }
    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Result<Box<dyn TeleopSource>, String> {
        Ok(Box::new(UnicycleTeleop {
            t_s: t0_s,
            pose: start,
        }))
    }
    fn recorded_at(&mut self) -> String {
        RECORDED_AT.into()
    }
}

/// From home: `g`, the third mission (entrance-to-cardiology), the first profile, Enter.
fn start_run(app: &mut App) {
    press(app, KeyCode::Char('g'));
    assert_eq!(app.mode, Mode::Run);
    press_n(app, KeyCode::Down, 2);
    press(app, KeyCode::Enter);
    assert!(app.run.is_running(), "{}", app.status);
    assert_eq!(app.run.title, "entrance-to-cardiology with blind");
}

#[test]
fn run_mode_mid_run_snapshot() {
    let dir = project_copy();
    let mut app = app_with(dir.path(), scripted_frames(400));
    start_run(&mut app);
    assert_eq!(app.step_rate(), StepRate::PerSecond(10.0));
    app.tick(120);
    let frame = app.run.last.as_ref().expect("a frame");
    assert!((frame.t_s - 12.0).abs() < 1e-9);
    assert_eq!(app.run.cues.len(), 2, "{:?}", app.run.cues);
    assert_eq!(
        app.run.last_transition.as_deref(),
        Some("LOW SPEED → CRUISE: user walking at 0.9 m/s for 3.0 s")
    );
    let text = screen_text(&render(&app, 80, 24));
    assert!(text.contains(" CRUISE "), "{text}");
    assert!(text.contains("We are going to cardiology."), "{text}");
    insta::assert_snapshot!("run_mid_run_80x24", render(&app, 80, 24).backend());
}

#[test]
fn history_keeps_the_last_30_seconds() {
    let dir = project_copy();
    let mut app = app_with(dir.path(), scripted_frames(400));
    start_run(&mut app);
    app.tick(400);
    let first = app.run.history.front().expect("history").t_s;
    let last = app.run.history.back().expect("history").t_s;
    // 10 Hz samples from 40.0 − 30 s: 10.0 ..= 40.0 s, 301 samples (±1e-9 s).
    assert!(last - first <= HISTORY_S + 1e-9 && last - first > HISTORY_S - 0.1 - 1e-9);
    assert_eq!(app.run.history.len(), 301);
    // The next tick finds the script's end.
    app.tick(1);
    assert_eq!(
        app.run.finished.as_deref(),
        Some("scripted run finished after 400 ticks")
    );
    assert_eq!(app.step_rate(), StepRate::Idle);
}

#[test]
fn keys_reach_the_run_source() {
    let dir = project_copy();
    let acknowledged = Rc::new(Cell::new(0));
    let mut app = App::new(
        &dir.path().join("maps/niguarda"),
        &dir.path().join("missions"),
        Box::new(CountingLauncher {
            frames: scripted_frames(100),
            acknowledged: acknowledged.clone(),
        }),
    );
    start_run(&mut app);
    press(&mut app, KeyCode::Char(' '));
    press(&mut app, KeyCode::Char(' '));
    assert_eq!(acknowledged.get(), 2);
    press(&mut app, KeyCode::Char('2'));
    assert_eq!(app.step_rate(), StepRate::PerSecond(100.0));
    press(&mut app, KeyCode::Char('3'));
    assert_eq!(app.step_rate(), StepRate::AsFastAsPossible);
    press(&mut app, KeyCode::Char('1'));
    assert_eq!(app.step_rate(), StepRate::PerSecond(10.0));
    app.tick(5);
    press(&mut app, KeyCode::Char('x'));
    app.tick(1);
    assert_eq!(
        app.run.finished.as_deref(),
        Some("scripted run stopped by the technician after 5 ticks")
    );
    press(&mut app, KeyCode::Esc);
    assert!(!app.run.is_running());
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Home);
}

#[test]
fn a_run_that_cannot_start_says_why() {
    let dir = project_copy();
    let mut app = app(dir.path()); // no frames: the launcher refuses
    press(&mut app, KeyCode::Char('g'));
    press(&mut app, KeyCode::Enter);
    assert!(!app.run.is_running());
    assert!(app.status.contains("not available"), "{}", app.status);
}
