//! `budde tui [--site maps/niguarda] [--missions missions]` (issue 7 items
//! 2–3): the technician's terminal UI. Exit 0 on quit, 1 on usage or I/O.

use budde_tui::app::App;
use budde_tui::app::sim_launcher::SimLauncher;
use std::path::Path;
use std::process::ExitCode;

/// `budde tui`.
pub fn run(site: &Path, missions: &Path) -> ExitCode {
    for p in [site, missions] {
        if !p.is_dir() {
            eprintln!("error: {} is not a folder", p.display());
            eprintln!(
                "  help: run from the project root, or pass --site maps/<site> --missions missions"
            );
            return ExitCode::FAILURE;
        }
    }
    let mut app = App::new(site, missions, Box::new(SimLauncher::new(site, missions)));
    match budde_tui::app::terminal::run(&mut app) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the terminal failed: {e}");
            ExitCode::FAILURE
        }
    }
}
