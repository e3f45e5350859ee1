//! `budde tui [--site maps/niguarda] [--missions missions] [--hardware FILE]`:
//! the technician's terminal UI; with a hardware file its run screen drives
//! the robot (docs/onboard.md). Exit 0 on quit, 1 on usage or I/O.

use budde_tui::app::App;
use budde_tui::app::hw_launcher::HardwareLauncher;
use budde_tui::app::sim_launcher::SimLauncher;
use std::path::Path;
use std::process::ExitCode;

/// `budde tui`.
pub fn run(site: &Path, missions: &Path, hardware: Option<&Path>) -> ExitCode {
    for p in [site, missions] {
        if !p.is_dir() {
            eprintln!("error: {} is not a folder", p.display());
            eprintln!(
                "  help: run from the project root, or pass --site maps/<site> --missions missions"
            );
            return ExitCode::FAILURE;
        }
    }
    let launcher: Box<dyn budde_tui::app::source::Launcher> = match hardware {
        Some(hw) => {
            // The file is checked now, not when the first run starts.
            if let Err(diagnostics) = budde_core::config::hardware::load_hardware(hw) {
                for d in &diagnostics {
                    eprintln!("{}", crate::render::render(d));
                }
                eprintln!("error: the hardware file is invalid: fix the errors above");
                return ExitCode::FAILURE;
            }
            Box::new(HardwareLauncher::new(site, missions, hw))
        }
        None => Box::new(SimLauncher::new(site, missions)),
    };
    let mut app = App::new(site, missions, launcher);
    match budde_tui::app::terminal::run(&mut app) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the terminal failed: {e}");
            ExitCode::FAILURE
        }
    }
}
