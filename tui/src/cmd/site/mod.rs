//! `budde site new` and `budde site poi`: a facility set up from its SLAM map
//! with the tool's own commands (docs/site-setup.md).
//!
//! - `site new maps/<name> --map <slam.yaml> [--datum LAT,LON,H]` writes the
//!   site folder: the map as it came (PGM or PNG, its YAML values kept), a
//!   localization map derived from it, an empty route graph, a `world.toml`
//!   extruded from the map, and `site.toml` naming them. The folder is built
//!   beside its final place and renamed into it, so a failure leaves nothing.
//! - `site poi maps/<name> add|move|remove|list`: POIs are named nodes of the
//!   route graph, checked where they are made (footprint free, room for the
//!   user d0 behind the robot), written atomically.
//!
//! The checks and the writing live in `budde_tui::setup`, which the TUI's
//! new-site form and POI editor call too; these modules parse and print.
mod new;
mod poi;

pub use new::{NewArgs, new_site};
pub use poi::{PoiAction, PoiArgs, poi};

use std::process::ExitCode;

fn fail_with_help(message: impl std::fmt::Display, help: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    eprintln!("  help: {help}");
    ExitCode::from(1)
}
