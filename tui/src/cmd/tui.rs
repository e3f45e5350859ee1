//! `budde tui [--site maps/niguarda] [--missions missions]` (issue 7 items
//! 2–3): the technician's terminal UI. Exit 0 on quit, 2 on usage or I/O.

use budde_core::geom::Pose2;
use budde_tui::app::App;
use budde_tui::app::source::{Launcher, RunSource, TeleopSource, UnicycleTeleop, rfc3339_utc};
use std::path::Path;
use std::process::ExitCode;

/// Until the simulator runner is wired in: no dry runs; teleop drives an
/// exact unicycle (recording works end to end on the map).
#[derive(Debug, Default)]
struct StandaloneLauncher;

impl Launcher for StandaloneLauncher {
    fn start_run(
        &mut self,
        _mission: &Path,
        _profile: &Path,
    ) -> Result<Box<dyn RunSource>, String> {
        Err("dry runs need the simulator runner, which is not wired into this build yet".into())
    }

    fn start_teleop(&mut self, start: Pose2, t0_s: f64) -> Box<dyn TeleopSource> {
        Box::new(UnicycleTeleop {
            t_s: t0_s,
            pose: start,
        })
    }

    fn recorded_at(&mut self) -> String {
        let unix_s = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        rfc3339_utc(unix_s)
    }
}

/// The lead's clap variant calls this.
#[allow(dead_code)] // until the `Tui` subcommand is added to main.rs
pub fn run(site: &Path, missions: &Path) -> ExitCode {
    for p in [site, missions] {
        if !p.is_dir() {
            eprintln!("error: {} is not a folder", p.display());
            eprintln!(
                "  help: run from the project root, or pass --site maps/<site> --missions missions"
            );
            return ExitCode::from(2);
        }
    }
    let mut app = App::new(site, missions, Box::new(StandaloneLauncher));
    match budde_tui::app::terminal::run(&mut app) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the terminal failed: {e}");
            ExitCode::from(2)
        }
    }
}
