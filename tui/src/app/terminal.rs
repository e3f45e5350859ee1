//! The terminal: raw mode and the alternate screen on entry, restored on
//! exit, on error and on panic (a panic hook restores the terminal before the
//! message is printed), and the one `event::poll` loop. Wall time lives only
//! here: the loop turns elapsed time into a number of [`App::tick`] steps.

use super::{Action, App, StepRate};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::event::{self, Event, KeyEventKind};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode,
};
use std::io::{self, Stdout};
use std::time::{Duration, Instant};

/// A frame every 33 ms (≈ 30 Hz) is smooth enough and leaves the CPU to the simulator.
const FRAME: Duration = Duration::from_millis(33);
/// At most this many steps per frame at a fixed rate (a stalled terminal
/// must not make the next frame run minutes of simulation at once).
const MAX_STEPS_PER_FRAME: f64 = 1000.0;

/// Leaves raw mode and the alternate screen; safe to call twice.
pub fn restore() -> io::Result<()> {
    disable_raw_mode()?;
    execute!(io::stdout(), LeaveAlternateScreen)?;
    Ok(())
}

/// Restores the terminal when dropped (early returns, errors).
#[derive(Debug)]
struct Guard;

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = restore();
    }
}

/// Chains a panic hook that restores the terminal before the default hook prints.
fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = restore();
        previous(info);
    }));
}

/// Runs the app until it asks to quit.
pub fn run(app: &mut App) -> io::Result<()> {
    install_panic_hook();
    enable_raw_mode()?;
    let _guard = Guard;
    execute!(io::stdout(), EnterAlternateScreen)?;
    let mut terminal: Terminal<CrosstermBackend<Stdout>> =
        Terminal::new(CrosstermBackend::new(io::stdout()))?;
    terminal.clear()?;
    event_loop(&mut terminal, app)
}

fn event_loop(terminal: &mut Terminal<CrosstermBackend<Stdout>>, app: &mut App) -> io::Result<()> {
    let mut last = Instant::now();
    let mut owed_steps = 0.0_f64;
    loop {
        terminal.draw(|frame| frame.render_widget(&*app, frame.area()))?;
        if event::poll(FRAME)? {
            // A resize needs nothing here: the next draw lays the screen out for the new size.
            if let Event::Key(key) = event::read()?
                && key.kind == KeyEventKind::Press
                && app.handle_key(key) == Action::Quit
            {
                return Ok(());
            }
        }
        let now = Instant::now();
        let elapsed_s = now.duration_since(last).as_secs_f64();
        last = now;
        match app.step_rate() {
            StepRate::Idle => owed_steps = 0.0,
            StepRate::PerSecond(rate) => {
                owed_steps = (owed_steps + elapsed_s * rate).min(MAX_STEPS_PER_FRAME);
                let whole = owed_steps.floor();
                owed_steps -= whole;
                app.tick(whole as u32);
            }
            StepRate::AsFastAsPossible => {
                owed_steps = 0.0;
                let start = Instant::now();
                while start.elapsed() < FRAME && app.step_rate() == StepRate::AsFastAsPossible {
                    app.tick(10);
                }
            }
        }
    }
}
